// The wasm32 half of the determinism check: runs the core compiled to wasm32 and compares
// its report with the golden file the native build wrote. Usage: node determinism.mjs WASM GOLDEN
import { readFileSync } from 'node:fs';

const [wasmPath, goldenPath] = process.argv.slice(2);
const { instance } = await WebAssembly.instantiate(readFileSync(wasmPath), {});
const e = instance.exports;
const code = e.report();
const bytes = new Uint8Array(e.memory.buffer, e.report_ptr(), e.report_len());
const report = new TextDecoder().decode(bytes).trim();
const golden = readFileSync(goldenPath, 'utf8').trim();
if (code !== 0) {
  console.error(`wasm32 run failed: ${report}`);
  process.exit(1);
}
if (report !== golden) {
  const a = report.split('\n'), b = golden.split('\n');
  const i = a.findIndex((line, k) => line !== b[k]);
  console.error(`wasm32 report differs from ${goldenPath} at line ${i + 1}:\n  wasm32: ${a[i]}\n  native: ${b[i]}`);
  process.exit(1);
}
console.log(`wasm32 determinism: ${Object.keys(JSON.parse(report)).length} cases identical to the native golden file`);
