// @ts-check
// Crowds (issue 25), loaded after the first frame: the users count and the rule users reset
// each other by (the controls), the user the views follow, and the room editor's two tools:
// placing the users' starts (press where a user starts, drag toward its heading, once per
// user) and drawing a moving obstacle's path (click its waypoints, then finish). Every edit
// goes through the walk (`Playground.setUsers`, `setUserStarts`, `setMoving`,
// `setCrowdRule`), which checks it with the core: a refused one changes nothing and its
// message names the field (`users[2]`, `obstacles.moving[0].path`). The walk owns the
// scenario; this module keeps only the tool in progress.
import { st, scenario, edit, onChange } from './state.js';
import { say, errText } from './messages.js';
import { extra, snapped, setProblem, draw as drawEditor } from './room-editor.js';
import * as rdw from './pkg/rdw_web.js';
import { $ } from './dom.js';

/** A drag shorter than this (m) keeps the default heading (facing +z, 90 degrees). */
const MIN_HEADING_DRAG = 0.2;

let colours = null;
const colourOf = (i) => { colours ??= rdw.laneColours(); return colours[i % colours.length]; };

/** The users the scenario walks (`[[users]]`'s, else `crowd.count`). */
const userCount = (s) => (s.users?.length ? s.users.length : (s.crowd?.count ?? 1));

/**
 * The tool in progress: `users` (the starts placed so far, the press of the one being
 * placed) or `moving` (the waypoints clicked so far), and the mouse.
 * @type {{kind: 'users', starts: {x: number, z: number, heading: number}[], press: [number, number] | null, want: number, mouse: number[] | null} | {kind: 'moving', path: [number, number][], mouse: number[] | null} | null}
 */
let tool = null;

/** An edit of the crowd: refused, its reason goes to the editor's problem line too. */
function crowdEdit(f, what) {
  let reason = null;
  const ok = edit((pg) => { try { f(pg); } catch (e) { reason = errText(e); throw e; } }, { what });
  if (st.room.open) setProblem(ok ? null : `${what} refused: ${reason}`);
  return ok;
}

function stop(message) {
  tool = null;
  extra.tool = null;
  if (message) say(message);
  drawEditor();
}

// ---------- users' starts ----------

function placeUsers() {
  const want = userCount(scenario());
  tool = { kind: 'users', starts: [], press: null, want, mouse: null };
  extra.tool = usersTool;
  say(`press where user 1 of ${want} starts and drag toward its heading; Enter ends with the users placed, Escape cancels`, 'ok');
  drawEditor();
}

const heading = (a, b) => {
  const dx = b[0] - a[0], dz = b[1] - a[1];
  return Math.hypot(dx, dz) < MIN_HEADING_DRAG ? 90 : +((Math.atan2(dz, dx) * 180) / Math.PI).toFixed(1);
};

function finishUsers() {
  if (tool?.kind !== 'users') return;
  const starts = tool.starts;
  stop(null);
  if (!starts.length) { say('users: none placed'); return; }
  if (crowdEdit((pg) => pg.setUserStarts(starts), 'users')) say(`${starts.length} user start(s) placed`, 'ok');
}

/** @type {import('./room-editor.js').Tool} */
const usersTool = {
  down(w) { if (tool?.kind === 'users') tool.press = snapped(w); },
  move(w) { if (tool) tool.mouse = w; },
  up(w) {
    if (tool?.kind !== 'users' || !tool.press) return;
    const [x, z] = tool.press;
    tool.starts.push({ x, z, heading: heading(tool.press, snapped(w)) });
    tool.press = null;
    if (tool.starts.length >= tool.want) finishUsers();
    else say(`user ${tool.starts.length + 1} of ${tool.want}: press where it starts`, 'ok');
  },
  context() { if (tool?.kind === 'users') tool.starts.pop(); },
  key(e) {
    if (e.code === 'Enter') { finishUsers(); return true; }
    if (e.code === 'Escape') { stop('placing users cancelled'); return true; }
    return false;
  },
};

// ---------- moving obstacles ----------

function drawMoving() {
  tool = { kind: 'moving', path: [], mouse: null };
  extra.tool = movingTool;
  say('click the moving obstacle\'s waypoints, then "finish path" (or Enter); right-click takes the last back, Escape cancels', 'ok');
  drawEditor();
}

function finishMoving() {
  if (tool?.kind !== 'moving') { say('moving obstacle: press "moving obstacle" and click its waypoints first'); return; }
  const path = tool.path;
  stop(null);
  if (path.length < 2) { say('obstacles.moving: a path needs at least 2 waypoints', 'error'); return; }
  const speed = Number($('moving-speed').value), radius = Number($('moving-radius').value);
  const list = [...(scenario().obstacles.moving ?? []), { path, speed, radius }];
  if (crowdEdit((pg) => pg.setMoving(list), 'moving obstacle')) say(`moving obstacle ${list.length} added`, 'ok');
}

/** @type {import('./room-editor.js').Tool} */
const movingTool = {
  down(w) { if (tool?.kind === 'moving') tool.path.push(snapped(w)); },
  move(w) { if (tool) tool.mouse = w; },
  context() { if (tool?.kind === 'moving') tool.path.pop(); },
  key(e) {
    if (e.code === 'Enter') { finishMoving(); return true; }
    if (e.code === 'Escape') { stop('moving obstacle cancelled'); return true; }
    return false;
  },
};

// ---------- the editor's overlay ----------

/** Draws the users' starts and where they are, the moving obstacles' paths and outlines, and
 * the tool in progress. */
function overlay(g, px) {
  const s = scenario();
  const line = (pts, colour, dash = []) => {
    if (pts.length < 2) return;
    g.beginPath();
    pts.forEach((p, i) => { const [a, b] = px(p[0], p[1]); if (i === 0) g.moveTo(a, b); else g.lineTo(a, b); });
    g.setLineDash(dash); g.strokeStyle = colour; g.lineWidth = 2; g.stroke(); g.setLineDash([]); g.lineWidth = 1;
  };
  const arrow = (x, z, deg, colour, label) => {
    const [a, b] = px(x, z), t = (deg * Math.PI) / 180;
    g.fillStyle = colour; g.strokeStyle = colour;
    g.beginPath(); g.arc(a, b, 5, 0, 2 * Math.PI); g.fill();
    g.beginPath(); g.moveTo(a, b); g.lineTo(a + 16 * Math.cos(t), b - 16 * Math.sin(t)); g.lineWidth = 2; g.stroke(); g.lineWidth = 1;
    g.fillText(label, a + 7, b + 12);
  };
  for (const m of s.obstacles.moving ?? []) line(m.path, 'rgba(204,77,64,.8)', [6, 4]);
  const c = st.pg.crowd();
  for (const m of c?.movers ?? []) {
    g.beginPath();
    m.outline.forEach((p, i) => { const [a, b] = px(p[0], p[1]); if (i === 0) g.moveTo(a, b); else g.lineTo(a, b); });
    g.closePath(); g.fillStyle = 'rgba(204,77,64,.45)'; g.fill();
  }
  (s.users ?? []).forEach((u, i) => arrow(u.x, u.z, u.heading ?? 90, colourOf(i), `start ${i + 1}`));
  // Where each user is now.
  if (c) (st.lastStats ?? []).forEach((u, i) => { const [a, b] = px(u.pos[0], u.pos[1]); g.fillStyle = colourOf(i); g.beginPath(); g.arc(a, b, 3.5, 0, 2 * Math.PI); g.fill(); });
  if (tool?.kind === 'users') {
    tool.starts.forEach((u, i) => arrow(u.x, u.z, u.heading, colourOf(i), `user ${i + 1}`));
    if (tool.press && tool.mouse) { const k = tool.starts.length; arrow(tool.press[0], tool.press[1], heading(tool.press, tool.mouse), colourOf(k), `user ${k + 1}`); }
  } else if (tool?.kind === 'moving') {
    line(tool.mouse ? [...tool.path, snapped(tool.mouse)] : tool.path, '#c44', [3, 3]);
    tool.path.forEach((p) => { const [a, b] = px(p[0], p[1]); g.fillStyle = '#c44'; g.fillRect(a - 3, b - 3, 6, 6); });
  }
}

// ---------- the controls ----------

function syncCrowdControls() {
  const s = scenario();
  $('users').value = userCount(s);
  $('crowd-rule').value = s.crowd?.rule ?? 'openrdw';
}

/** The tool in progress, for the tests: `{kind, points}` or null. */
export function crowdTool() {
  if (!tool) return null;
  return { kind: tool.kind, points: tool.kind === 'users' ? tool.starts.length : tool.path.length };
}

export function wireCrowd() {
  extra.overlay = overlay;
  extra.toolState = crowdTool;
  $('users').onchange = () => {
    const n = Number($('users').value);
    if (n === userCount(scenario()) && !scenario().users?.length) return;
    crowdEdit((pg) => pg.setUsers(n), 'users');
  };
  $('crowd-rule').onchange = () => crowdEdit((pg) => pg.setCrowdRule($('crowd-rule').value), 'crowd.rule');
  $('crowd-user').onchange = () => { st.crowdUser = Number($('crowd-user').value) || 0; st.dirty = true; };
  $('room-users').onclick = () => { if (!st.room.draft?.closed) { say('close the room\'s outline first'); return; } placeUsers(); };
  $('room-moving').onclick = () => { if (!st.room.draft?.closed) { say('close the room\'s outline first'); return; } drawMoving(); };
  $('room-moving-done').onclick = () => finishMoving();
  $('room-moving-clear').onclick = () => crowdEdit((pg) => pg.setMoving([]), 'moving obstacles');
  onChange(() => { syncCrowdControls(); if (st.room.open) drawEditor(); });
  syncCrowdControls();
  st.crowdReady = true;
}
