// @ts-check
// The playground page: starts the wasm module, builds the walk from the link, and runs the
// frame loop. The concerns live in their own modules: state.js (the state and its edits),
// controls.js, views.js, readout.js, models.js, bench.js, board.js (the leaderboard view),
// rank.js ("rank for my room"), room-editor.js (the room editor), crowd.js (several users
// and moving obstacles), train.js ("train for this room"), first-person.js (the first-person view), url.js, page-api.js.
import init, * as rdw from './pkg/rdw_web.js';
import { st, onChange, changed, applyRace } from './state.js';
import { say, errText } from './messages.js';
import { readUrl, writeUrl, linkParts } from './url.js';
import { loadBundled } from './models.js';
import { SRL_FILES } from './assets.js';
import { fillControllerSelects, syncControls, wireControls, setRaceLanes } from './controls.js';
import { makeMainViews, layoutViews, draw } from './views.js';
import { showStats } from './readout.js';
import { wireBench } from './bench.js';
import { wireBoard } from './board.js';
import { wireRank } from './rank.js';
import { wireRoomEditor, draw as drawRoomEditor } from './room-editor.js';
import { wireThresholds } from './thresholds.js';
import { wireUser, tickUser, holdsPage } from './user-controller.js';
import { wireIntro } from './intro.js';
import { wireFirstPerson, drawFirstPerson } from './first-person.js';
import { installPageApi } from './page-api.js';
import { wireXr } from './xr-button.js';
import { $ } from './dom.js';

const t0 = performance.now();
const WALK = 'openrdw-props-searching-user0-1';

let firstFrame;
const ready = new Promise((ok, fail) => { firstFrame = { ok, fail }; });
ready.catch(() => {}); // the start error is a message; a test awaiting `ready` sees it too
installPageApi(ready);

function frame() {
  const start = performance.now();
  let stepped = start, drawn = start;
  try {
    // The lanes race "your controller" step for step: they wait while it is behind.
    if (st.playing && !holdsPage()) st.pg.step(st.speed);
    tickUser();
    stepped = drawn = performance.now();
    // Paused and unchanged: nothing to draw.
    if (st.playing || st.dirty) {
      st.dirty = false;
      draw();
      drawFirstPerson();
      drawn = performance.now();
      if (st.firstDrawMs === null) { st.firstDrawMs = performance.now(); st.moduleMs = st.firstDrawMs - t0; performance.mark('rdw-first-draw'); }
      showStats();
      if (st.room.open && st.frames % 10 === 0) drawRoomEditor();
      firstFrame.ok();
    }
  } catch (e) {
    say(`frame: ${errText(e)}`, 'error');
  }
  st.frames++;
  const now = performance.now();
  // Main-thread time of a frame (step, draw, counters, plots), smoothed.
  st.workMs = st.workMs === undefined ? now - start : 0.95 * st.workMs + 0.05 * (now - start);
  st.frameParts.push([stepped - start, drawn - stepped, now - drawn]);
  if (st.frameParts.length > 600) st.frameParts.shift();
  if (now - st.fpsT >= 1000) {
    st.fps = (st.frames * 1000) / (now - st.fpsT);
    st.frames = 0; st.fpsT = now;
    $('fps').textContent = `${st.fps.toFixed(0)} fps`;
  }
  requestAnimationFrame(frame);
}

/** After every edit: the controls, the link and the views from the state. */
onChange((what) => {
  // Models first for the room they were trained for: the menus follow the room.
  if (what === 'models' || what === 'build') fillControllerSelects();
  if (!st.pg) return;
  syncControls();
  writeUrl();
  if (what === 'build' || what === 'race') layoutViews();
});

async function loadWalk() {
  try {
    const r = await fetch(`data/openrdw/${WALK.replace('openrdw-', '')}.csv`);
    if (!r.ok) throw new Error(`HTTP ${r.status}`);
    const text = await r.text();
    rdw.addWalk(WALK, text);
    st.walkTexts.set(WALK, text);
  } catch (e) { say(`recorded walk: ${errText(e)}`, 'error'); }
}

/** The SRL nets (0.8 MB), which the module no longer carries: SRL walks once they are here. */
async function loadSrl() {
  if (!st.names.rl) return;
  for (const [i, file] of SRL_FILES.entries()) {
    try {
      const r = await fetch(file);
      if (!r.ok) throw new Error(`HTTP ${r.status}`);
      const bytes = new Uint8Array(await r.arrayBuffer());
      rdw.addSrlNet(i, bytes);
      st.srlBytes.set(i, bytes);
    } catch (e) { say(`${file}: ${errText(e)}`, 'error'); }
  }
}

async function main() {
  await init();
  st.names = rdw.partNames();
  try { st.catalogue = rdw.catalogue(); } catch (e) { say(`catalogue: ${errText(e)}`, 'error'); }
  st.prefer = new URLSearchParams(location.search).get('renderer') || 'auto';
  $('path').replaceChildren(...st.names.paths.map((p) => new Option(p, p)), new Option('recorded walk (OpenRDW)', `replay:${WALK}`));
  // The views first, so the first drawing does not wait for the models.
  await makeMainViews();
  // The models, the recorded walk and the SRL nets load after the first frame (they are not
  // part of the first paint), unless the link names one of them: then before it is read.
  const link = linkParts();
  const early = /"(rl|replay):|"srl"/.test(`${link.s ?? ''}${link.race ?? ''}`);
  const assets = async () => { try { await loadWalk(); await loadBundled(); await loadSrl(); } finally { st.assetsReady = true; } };
  if (early) await assets();
  fillControllerSelects();
  const race = readUrl();
  if (race) { setRaceLanes(race); applyRace(); } else changed('build');
  wireControls();
  wireBench();
  wireBoard();
  wireRank();
  wireRoomEditor();
  wireThresholds();
  wireUser();
  wireIntro();
  wireFirstPerson();
  wireXr().catch((e) => say(`VR: ${errText(e)}`, 'error'));
  $('heat').onchange = () => { st.heat = $('heat').checked; st.dirty = true; };
  requestAnimationFrame(frame);
  await ready.catch(() => {});
  // Crowds' controls and editor tools after the first frame: not part of the first paint.
  try { (await import('./crowd.js')).wireCrowd(); } catch (e) { say(`crowd: ${errText(e)}`, 'error'); st.crowdReady = true; }
  if (!early) await assets();
  // "Train for this room" after the first frame: its modules are not part of the first paint
  // (its wasm loads only in its worker, when a training starts).
  await ready.catch(() => {});
  try { await (await import('./train.js')).wireTrain(); } catch (e) { say(`train: ${errText(e)}`, 'error'); }
}

main().catch((e) => {
  say(`start: ${errText(e)}`, 'error');
  firstFrame.fail(e);
});
