// @ts-check
// Starter code for "your controller". Each function is optional and gets one context object:
//   ctx.phys, ctx.virt   {x, z, heading}: positions (m) and headings (radians, counter-clockwise from +x)
//   ctx.target           {x, z}: the virtual target; ctx.remaining: virtual metres left to it
//   ctx.room             {polygon: [[x, z], ...], centre: {x, z}, obstacles: [{x, z, width, depth, polygon?}], bounds}
//                        (a polygon obstacle: its corners [dx, dz] from (x, z), counter-clockwise; width, depth its box)
//   ctx.rays             60 free distances (m) around the user, from the heading (read only if the code names them)
//   ctx.last             {translation, curvature, rotation}: the gains of the previous step
//   ctx.step, ctx.time   steps walked, seconds; ctx.turning: virtual turn left (rad) while turning in place, else null
//   ctx.resetBuffer      metres from walls at which a reset triggers
// Return: translationGain g_T (0.86 to 1.26), curvatureGain g_C (radians per metre, positive
// clockwise, at most 1/7.5), rotationGain g_R (0.67 to 1.24), resetHeading (the new physical
// heading, radians). Gains outside the ranges are clamped and counted; a call may take 20 ms (three
// calls in a row over it stop the lane).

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

const APF = `// Thomas & Rosenberg 2019's artificial potential field (IEEE VR), as the built-in
// thomas-apf (apf, r2g, apf): steer at full curvature toward the field's negative gradient
// (terms d / |d|^3 from every wall and obstacle), g_T = 1.26 while walking against it,
// rotation gain 0.67 / 1.24 by the turn's side, and at a reset face the gradient (terms
// d / |d|^2, OpenRDW2's R2G) unless it points into the nearest surface: then its normal.
const MAX_CURVATURE = 1 / 7.5;
const ALIGNED_COS = 0.9999111; // within one step's turn of the direction: turn just onto it
const STEP = 0.1;

function nearestOnSegment(px, pz, a, b) {
  const ex = b[0] - a[0], ez = b[1] - a[1], l2 = ex * ex + ez * ez;
  if (l2 <= 0) return [a[0], a[1]];
  const t = Math.min(1, Math.max(0, ((px - a[0]) * ex + (pz - a[1]) * ez) / l2));
  return [a[0] + t * ex, a[1] + t * ez];
}
// The nearest point of an obstacle's outline and the outline's outward normal there.
function nearestOnBox(px, pz, o) {
  if (o.polygon) {
    // Each edge's nearest point; the normal of the nearest edge (counter-clockwise: its right).
    let m = [Infinity, 0, 0, 1, 0];
    const n = o.polygon.length;
    for (let i = 0; i < n; i++) {
      const a = [o.x + o.polygon[i][0], o.z + o.polygon[i][1]], b = [o.x + o.polygon[(i + 1) % n][0], o.z + o.polygon[(i + 1) % n][1]];
      const [qx, qz] = nearestOnSegment(px, pz, a, b);
      const d2 = (px - qx) ** 2 + (pz - qz) ** 2, l = Math.hypot(b[0] - a[0], b[1] - a[1]) || 1;
      if (d2 < m[0]) m = [d2, qx, qz, (b[1] - a[1]) / l, -(b[0] - a[0]) / l];
    }
    return [m[1], m[2], m[3], m[4]];
  }
  const lo = [o.x - o.width / 2, o.z - o.depth / 2], hi = [o.x + o.width / 2, o.z + o.depth / 2];
  const qx = Math.min(hi[0], Math.max(lo[0], px)), qz = Math.min(hi[1], Math.max(lo[1], pz));
  const sides = [[px - lo[0], -1, 0], [hi[0] - px, 1, 0], [pz - lo[1], 0, -1], [hi[1] - pz, 0, 1]];
  let m = [Infinity, 1, 0];
  for (const s of sides) if (s[0] < m[0]) m = s;
  if (qx !== px || qz !== pz) return [qx, qz, m[1], m[2]];
  return [px + m[0] * m[1], pz + m[0] * m[2], m[1], m[2]];
}
// The field's negative gradient at (px, pz), normalised; k = 3 (the paper) or 2 (R2G's).
function gradient(room, px, pz, k) {
  const poly = room.polygon, n = poly.length;
  let gx = 0, gz = 0;
  const term = (dx, dz) => {
    const r2 = dx * dx + dz * dz;
    const f = k === 3 ? r2 * Math.sqrt(r2) : r2;
    gx += dx / f; gz += dz / f;
  };
  for (let i = 0; i < n; i++) {
    const a = poly[i], b = poly[(i + 1) % n];
    const [qx, qz] = nearestOnSegment(px, pz, a, b);
    const dx = px - qx, dz = pz - qz;
    // Only from the room's side of the wall (the polygon is counter-clockwise).
    if (dx * dx + dz * dz < 1e-12 || -(b[1] - a[1]) * dx + (b[0] - a[0]) * dz <= 0) continue;
    term(dx, dz);
  }
  for (const o of room.obstacles) {
    const [qx, qz] = nearestOnBox(px, pz, o);
    const dx = px - qx, dz = pz - qz;
    if (dx * dx + dz * dz < 1e-12) continue;
    term(dx, dz);
  }
  const l = Math.hypot(gx, gz);
  return l > 0 ? [gx / l, gz / l] : [0, 0];
}
// +1 to turn counter-clockwise toward (wx, wz), -1 clockwise (also straight behind), 0 along it.
function turnSign(hx, hz, wx, wz) {
  const cross = hx * wz - hz * wx;
  if (cross > 0) return 1;
  if (cross < 0 || hx * wx + hz * wz < 0) return -1;
  return 0;
}

function curvatureGain(ctx) {
  const p = ctx.phys, hx = Math.cos(p.heading), hz = Math.sin(p.heading);
  const [wx, wz] = gradient(ctx.room, p.x, p.z, 3);
  const side = turnSign(hx, hz, wx, wz);
  if (side === 0) return 0;
  let g = MAX_CURVATURE;
  const dot = hx * wx + hz * wz;
  if (dot > ALIGNED_COS) g = Math.min(g, Math.atan2(Math.abs(hx * wz - hz * wx), dot) / STEP);
  return -side * g; // counter-clockwise turns are negative
}

function translationGain(ctx) {
  const p = ctx.phys;
  const [gx, gz] = gradient(ctx.room, p.x, p.z, 3);
  return gx * Math.cos(p.heading) + gz * Math.sin(p.heading) < 0 ? 1.26 : 1;
}

function rotationGain(ctx) {
  const turn = ctx.turning;
  if (turn === null || turn === 0) return 1;
  const p = ctx.phys;
  const [wx, wz] = gradient(ctx.room, p.x, p.z, 3);
  const side = turnSign(Math.cos(p.heading), Math.sin(p.heading), wx, wz);
  if (side === 0) return 1;
  return Math.sign(turn) === side ? 0.67 : 1.24;
}

function resetHeading(ctx) {
  const p = ctx.phys, room = ctx.room;
  const g = gradient(room, p.x, p.z, 2);
  // The nearest wall or obstacle, and the unit vector from it toward the user.
  let best = [p.x, p.z, Infinity, 0, 1];
  const poly = room.polygon, n = poly.length;
  for (let i = 0; i < n; i++) {
    const a = poly[i], b = poly[(i + 1) % n];
    const [qx, qz] = nearestOnSegment(p.x, p.z, a, b);
    const d2 = (p.x - qx) ** 2 + (p.z - qz) ** 2;
    const l = Math.hypot(b[0] - a[0], b[1] - a[1]) || 1;
    if (d2 < best[2]) best = [qx, qz, d2, -(b[1] - a[1]) / l, (b[0] - a[0]) / l];
  }
  for (const o of room.obstacles) {
    const [qx, qz, nx, nz] = nearestOnBox(p.x, p.z, o);
    const inside = Math.abs(p.x - o.x) <= o.width / 2 && Math.abs(p.z - o.z) <= o.depth / 2;
    const d2 = inside ? 0 : (p.x - qx) ** 2 + (p.z - qz) ** 2;
    if (d2 < best[2]) best = [qx, qz, d2, nx, nz];
  }
  const [qx, qz, d2, sx, sz] = best;
  const away = d2 >= 1e-12 ? [(p.x - qx) / Math.sqrt(d2), (p.z - qz) / Math.sqrt(d2)] : [sx, sz];
  const dir = away[0] * g[0] + away[1] * g[1] > 0 ? g : away;
  return Math.atan2(dir[1], dir[0]);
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
  { name: 'APF (Thomas & Rosenberg 2019)', code: APF },
  { name: 'empty: every function', code: EMPTY },
];
