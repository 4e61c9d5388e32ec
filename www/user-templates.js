// Starter code for "your controller". Each function is optional and gets one context object:
//   ctx.phys, ctx.virt   {x, z, heading}: positions (m) and headings (radians, counter-clockwise from +x)
//   ctx.target           {x, z}: the virtual target; ctx.remaining: virtual metres left to it
//   ctx.room             {polygon: [[x, z], ...], centre: {x, z}, obstacles: [{x, z, width, depth}], bounds}
//   ctx.rays             60 free distances (m) around the user, from the heading (read only if the code names them)
//   ctx.last             {translation, curvature, rotation}: the gains of the previous step
//   ctx.step, ctx.time   steps walked, seconds; ctx.turning: virtual turn left (rad) while turning in place, else null
//   ctx.resetBuffer      metres from walls at which a reset triggers
// Return: translationGain g_T (0.86 to 1.26), curvatureGain g_C (radians per metre, positive
// clockwise, at most 1/7.5), rotationGain g_R (0.67 to 1.24), resetHeading (the new physical
// heading, radians). Gains outside the ranges are clamped and counted; a call may take 20 ms.

const S2C = `// Steer-to-centre (Razzaque 2005; Hodgson et al. 2011), as the built-in S2C:
// full curvature toward the room centre, faded at small bearings and near the target,
// smoothed; a temporary target 4 m to the side while the centre is 160 degrees or more behind.
// With no translationGain and no resetHeading: g_T = 1 and the T2F reset, i.e. (NONE, T2F, S2C).
const MAX_CURVATURE = 1 / 7.5; // per metre: a 7.5 m radius
const SMOOTHING = 1 - 0.875 ** 6; // the toolkits' 0.875 per frame, 6 frames a step
let last = 0;
let temp = null;

function curvatureGain(ctx) {
  const p = ctx.phys;
  const hx = Math.cos(p.heading), hz = Math.sin(p.heading);
  const c = ctx.room.centre;
  const cx = c.x - p.x, cz = c.z - p.z;
  if (hx * cx + hz * cz > Math.hypot(cx, cz) * Math.cos((160 * Math.PI) / 180)) {
    temp = null;
  } else if (!temp) {
    const a = p.heading + (hx * cz - hz * cx >= 0 ? Math.PI / 2 : -Math.PI / 2);
    temp = { x: p.x + 4 * Math.cos(a), z: p.z + 4 * Math.sin(a) };
  }
  const t = temp ?? c;
  const wx = t.x - p.x, wz = t.z - p.z, dist = Math.hypot(wx, wz);
  let raw = 0;
  if (dist > 1e-6) {
    const cross = hx * wz - hz * wx, dot = hx * wx + hz * wz;
    let g = MAX_CURVATURE;
    if (dot >= dist * Math.SQRT1_2) {
      const bearingDeg = (Math.atan2(Math.abs(cross), dot) * 180) / Math.PI;
      g *= Math.sin((Math.PI / 2) * (bearingDeg / 45));
    }
    if (dist < 1.25) g *= dist / 1.25;
    raw = cross > 0 ? -g : g; // counter-clockwise turns are negative
  }
  last = (1 - SMOOTHING) * last + SMOOTHING * raw;
  return last;
}
`;

const EMPTY = `// Your controller: define any of these (see the page's help for ctx).
function translationGain(ctx) {
  return 1;
}

function curvatureGain(ctx) {
  return 0;
}

// function rotationGain(ctx) { return 1; }
// function resetHeading(ctx) { return ctx.phys.heading + Math.PI; }
`;

export const TEMPLATES = [
  { name: 'S2C (steer to centre)', code: S2C },
  { name: 'empty: every function', code: EMPTY },
];
