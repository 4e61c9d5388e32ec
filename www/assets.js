// @ts-check
// What a worker needs to build the page's walks: the models, recorded walks and SRL nets the
// page was given (a worker has its own wasm instance, so each registers them again).

/**
 * The models (name, ONNX bytes), recorded walks (name, CSV) and SRL nets (index, bytes) a
 * worker registers: fields of its first message.
 * @typedef {{models?: [string, Uint8Array][], walks?: [string, string][], srl?: [number, Uint8Array][]}} Assets
 */

/**
 * The page's models, walks and SRL nets, as a message field: `{models, walks, srl}`.
 * @param {import('./state.js').State} st
 * @returns {Assets}
 */
export const assets = (st) => ({ models: [...st.modelBytes], walks: [...st.walkTexts], srl: [...st.srlBytes] });

/**
 * In a worker: registers the `{models, walks, srl}` the page sent with `rdw`.
 * @param {{addModel: (name: string, bytes: Uint8Array) => number, addWalk: (name: string, csv: string) => number, addSrlNet: (index: number, bytes: Uint8Array) => void}} rdw
 * @param {Assets} sent
 */
export function register(rdw, { models, walks, srl }) {
  for (const [name, bytes] of models || []) rdw.addModel(name, bytes);
  for (const [name, text] of walks || []) rdw.addWalk(name, text);
  for (const [i, bytes] of srl || []) rdw.addSrlNet(i, bytes);
}

/** The five SRL nets' files (Strauss et al. 2020, OpenRDW's), in `rdw_policy::srl::SIZES` order. */
export const SRL_FILES = [10, 20, 30, 40, 50].map((m) => `models/srl/SRLNet_${m}.onnx`);
