// @ts-check
// "enter VR": the only XR code of the first paint. The button shows where `navigator.xr`
// supports immersive-vr; pressing it asks for the session at once (a browser grants it only
// within the press) and imports the VR mode (xr.js, its renderer and views) only then. A
// tab that is not in VR follows a session of another tab through a BroadcastChannel.
import * as rdw from './pkg/rdw_web.js';
import { st, onChange } from './state.js';
import { say, errText } from './messages.js';
import { $ } from './dom.js';

/** The channel's name: every tab of the page's origin hears a VR session's frames. */
export const CHANNEL = 'rdw-xr';

/** The session's options: local-floor required, bounded-floor wanted. */
export const SESSION_INIT = { requiredFeatures: ['local-floor'], optionalFeatures: ['bounded-floor'] };

async function supported() {
  try {
    const xr = /** @type {any} */ (navigator).xr;
    return Boolean(xr && (await xr.isSessionSupported('immersive-vr')));
  } catch (_) {
    return false; // a browser that refuses the question has no VR for the page
  }
}

async function enter() {
  const xr = /** @type {any} */ (navigator).xr;
  let session;
  try {
    session = await xr.requestSession('immersive-vr', SESSION_INIT);
  } catch (e) {
    say(`enter VR: ${errText(e)}`, 'error');
    return;
  }
  try {
    const mode = await import('./xr.js');
    await mode.run(session);
  } catch (e) {
    say(`VR: ${errText(e)}`, 'error');
    try { await session.end(); } catch (_) { /* already ended */ }
  }
}

/** The alignment step for the room on screen: where to stand and which way to face. */
function showStart() {
  if (!st.pg || st.xr) return;
  try {
    const s = new rdw.XrSession(st.pg.scenarioJson(), undefined, undefined, undefined);
    const [x, z, h] = s.start();
    s.free();
    $('xr-status').textContent = `Stand at x ${x.toFixed(2)} m, z ${z.toFixed(2)} m of the room (the room editor's frame), facing ${(h * 180 / Math.PI).toFixed(0)}° (counter-clockwise from +x), then press "enter VR". A headset that reports its bounds gives the room itself.`;
  } catch (e) {
    $('xr-status').textContent = `VR: ${errText(e)}`;
  }
}

/** Shows "enter VR" where it works, and follows another tab's session. */
export async function wireXr() {
  const button = $('xr-enter');
  button.onclick = () => { enter(); };
  if (await supported()) {
    button.hidden = false;
    showStart();
    onChange((what) => { if (what === 'build' || what === 'scenario') showStart(); });
  }
  if (typeof BroadcastChannel !== 'function') return;
  const ch = new BroadcastChannel(CHANNEL);
  ch.onmessage = async (e) => {
    try {
      const view = await import('./xr-view.js');
      view.follow(e.data);
    } catch (err) {
      say(`following VR: ${errText(err)}`, 'error');
    }
  };
}
