// @ts-check
// The worker that runs a controller written in JavaScript: it compiles the user's code, walks
// one lane with it (`rdw.UserLane`: the Rust simulation calls `decide` for each decision)
// and reports after every batch of steps. The page terminates this worker when a batch does
// not come back in time (an endless loop); here every call is timed, and an exception, a
// call over the limit or a value that is not a finite number stops the lane with the line and
// column in the code (a call over the limit: three in a row).
import init, * as rdw from './pkg/rdw_web.js';

const ready = init();
/** The longest a call may take (ms). */
import { CALL_LIMIT_MS, LATE_CALLS } from './user-limits.js';
const NAMES = ['translationGain', 'curvatureGain', 'rotationGain', 'resetHeading'];
// `new Function` puts two lines before the code ("function anonymous(\n) {").
const OFFSET = 2;
let lane = null;

/** "line L, column C" of the first frame in the user's code of an error's stack, or ''. */
function where(e) {
  const m = /controller\.js:(\d+):(\d+)/.exec(String(e && e.stack));
  return m ? `line ${Number(m[1]) - OFFSET}, column ${m[2]}` : '';
}
/** The line a function is defined on, for the messages about what it returned. */
function defined(code, name) {
  const i = code.search(new RegExp(`\\b${name}\\b`));
  return i < 0 ? '' : `line ${code.slice(0, i).split('\n').length}`;
}

/** The user's functions (null for those the code does not define). */
function compile(code) {
  const body = `${code}\n;return [${NAMES.map((n) => `typeof ${n} === 'function' ? ${n} : null`).join(', ')}];\n//# sourceURL=controller.js`;
  // eslint-disable-next-line no-new-func
  return new Function(body)();
}

/** The context object the user's functions read (one object, updated before each call). */
function makeContext(room) {
  return {
    phys: { x: 0, z: 0, heading: 0 },
    virt: { x: 0, z: 0, heading: 0 },
    target: { x: 0, z: 0 },
    remaining: 0,
    step: 0,
    time: 0,
    last: { translation: 1, curvature: 0, rotation: 1 },
    turning: null,
    resetBuffer: 0,
    rays: null,
    room: {
      polygon: room.polygon,
      centre: { x: room.centre[0], z: room.centre[1] },
      obstacles: room.obstacles,
      bounds: room.bounds,
    },
  };
}
function fill(ctx, s) {
  ctx.phys.x = s[0]; ctx.phys.z = s[1]; ctx.phys.heading = s[2];
  ctx.virt.x = s[3]; ctx.virt.z = s[4]; ctx.virt.heading = s[5];
  ctx.target.x = s[6]; ctx.target.z = s[7];
  ctx.remaining = s[8]; ctx.step = s[9]; ctx.time = s[10];
  ctx.last.translation = s[11]; ctx.last.curvature = s[12]; ctx.last.rotation = s[13];
  ctx.turning = Number.isNaN(s[14]) ? null : s[14];
  ctx.resetBuffer = s[15];
  ctx.rays = s.length > 16 ? s.subarray(16) : null;
}

/** The `decide(kind, state)` the Rust lane calls: the user's function, timed and checked. */
function decider(code, fns) {
  let ctx = null;
  let late = 0;
  const decide = (kind, state) => {
    const f = fns[kind], name = NAMES[kind];
    fill(ctx, state);
    const t = performance.now();
    let r;
    try {
      r = f(ctx);
    } catch (e) {
      const at = where(e);
      throw new Error(`${name}: ${e && e.name ? `${e.name}: ` : ''}${e && e.message ? e.message : String(e)}${at ? ` (${at})` : ''}`);
    }
    const ms = performance.now() - t;
    // A lone late call is the machine (a busy core, the garbage collector), not the code: the
    // lane stops at the third call in a row over the limit.
    late = ms > CALL_LIMIT_MS ? late + 1 : 0;
    if (late >= LATE_CALLS) throw new Error(`${name} took ${ms.toFixed(0)} ms, more than the limit of ${CALL_LIMIT_MS} ms (${LATE_CALLS} calls in a row; ${defined(code, name)})`);
    if (typeof r !== 'number' || !Number.isFinite(r)) throw new Error(`${name} returned ${typeof r === 'number' ? r : typeof r}, not a finite number (${defined(code, name)})`);
    return r;
  };
  return { decide, setContext: (c) => { ctx = c; } };
}

/** The user's functions, a syntax error or none of them defined said with its place. */
function compileChecked(code) {
  let fns;
  try {
    fns = compile(code);
  } catch (e) {
    const at = where(e);
    throw new Error(`${e && e.name ? `${e.name}: ` : ''}${e && e.message ? e.message : String(e)}${at ? ` (${at})` : ''}`);
  }
  if (!fns.some(Boolean)) throw new Error(`the code defines none of ${NAMES.join(', ')}`);
  return fns;
}

/** The decider of a VR session (`vr`), or null. */
let vr = null;

/** @param {UserRequest["start"]} s */
function start({ scenario, code, trail, km, run }) {
  const fns = compileChecked(code);
  const d = decider(code, fns);
  lane?.free();
  lane = new rdw.UserLane(scenario, d.decide, new Uint8Array(fns.map((f) => (f ? 1 : 0))), /\brays\b/.test(code), trail, km ?? undefined, Boolean(run));
  d.setContext(makeContext(lane.room()));
}

/**
 * What the page asks: `start` a walk of the code (the scenario as JSON, the code, points
 * kept per trail, or `km` and `run` for a benchmark or a rank run), walk `step` steps in
 * chunks of `chunk` (with the trail when `trail`), or walk a benchmark to its stop rule
 * (`bench`, in batches).
 * In VR (xr.js) it answers decisions instead of walking: `vr` compiles the code for the room
 * (answered with `has`, which functions it defines), and each `decide: [kind, state]` is
 * answered with `answer: [kind, value]` (the headset's session applies it one decision late).
 * @typedef {{start?: {scenario: string, code: string, trail: number, km?: number | null, run?: boolean}, step?: number, chunk?: number, trail?: boolean, bench?: {batch: number, run?: boolean}, vr?: {code: string, room: object}, decide?: [number, Float64Array]}} UserRequest
 * What it answers: the lane's `stats` (`LaneStats`) with what was asked (`started` and the
 * `room`; the `trail`, `gains` and `beyond`; `done` with the `summary`, the seconds and a
 * rank run's `metrics`), a chunk's `progress`, or an error.
 * @typedef {{has?: boolean[], answer?: [number, number], stats?: import('./state.js').LaneStats, started?: boolean, room?: object, trail?: object, gains?: Float32Array, beyond?: object[], done?: boolean, summary?: object, seconds?: number, metrics?: object, progress?: number, error?: string}} UserReply
 */
/** @type {(m: UserReply) => void} */
const reply = (m) => postMessage(m);
/** @param {UserReply} [extra] */
const report = (extra = {}) => reply({ stats: lane.stats(), ...extra });

onmessage = async (/** @type {MessageEvent<UserRequest>} */ e) => {
  const m = e.data;
  try {
    await ready;
    if (m.decide) {
      const [kind, state] = m.decide;
      reply({ answer: [kind, vr.decide(kind, state)] });
    } else if (m.vr) {
      const fns = compileChecked(m.vr.code);
      vr = decider(m.vr.code, fns);
      vr.setContext(makeContext(m.vr.room));
      reply({ has: fns.map(Boolean) });
    } else if (m.start) {
      start(m.start);
      report({ started: true, room: lane.room() });
    } else if (m.step !== undefined) {
      // In chunks, with a word after each: the page's watchdog waits for a chunk, not for
      // the whole batch.
      const chunk = m.chunk ?? m.step;
      for (let left = m.step; left > 0; left -= chunk) {
        lane.advance(Math.min(chunk, left));
        if (left > chunk) reply({ progress: 1 - left / m.step });
      }
      report(m.trail ? { trail: lane.trail(), gains: lane.gains(), beyond: lane.beyond() } : {});
    } else if (m.bench) {
      // The benchmark (or a run of "rank for my room", `run`): batches of steps, a report
      // after each, to the stop rule.
      const t = performance.now();
      let p = 0;
      while (p < 1) {
        p = lane.advanceToStop(m.bench.batch);
        reply({ progress: p });
      }
      const ran = m.bench.run && !lane.stats().error ? { metrics: lane.runMetrics() } : {};
      report({ done: true, summary: lane.summary(), seconds: (performance.now() - t) / 1000, ...ran });
    }
  } catch (err) {
    reply({ error: err && err.message ? err.message : String(err) });
  }
};
