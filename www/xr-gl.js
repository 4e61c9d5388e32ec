// @ts-check
// The headset's renderer: a small WebGL2 renderer of the scene the 2D views draw (wgpu
// reaches an XR layer only through WebGL2): the floor grid, the virtual layout's walls and
// obstacles as boxes, the next target as a beacon, a head-locked panel (the distance
// walked, the reset prompt), and the physical room's walls and obstacles fading in within
// 0.5 m of the head, whatever the controller does. Scene coordinates are WebXR's: room or
// virtual (x, z) is (x, y, -z).

/** The boundary shows within this distance (m) of a physical wall or obstacle. */
export const BOUNDARY_M = 0.5;
const WALL_H = 2.5, OBSTACLE_H = 1.0, BEACON_H = 4.0;

const VS = `#version 300 es
layout(location = 0) in vec3 p;
layout(location = 1) in vec4 c;
uniform mat4 mvp;
uniform float alpha;
out vec4 vc;
void main() { vc = vec4(c.rgb, c.a * alpha); gl_Position = mvp * vec4(p, 1.0); }`;
const FS = `#version 300 es
precision mediump float;
in vec4 vc;
out vec4 o;
void main() { o = vc; }`;
const TVS = `#version 300 es
layout(location = 0) in vec3 p;
layout(location = 1) in vec2 uv;
uniform mat4 mvp;
out vec2 v;
void main() { v = uv; gl_Position = mvp * vec4(p, 1.0); }`;
const TFS = `#version 300 es
precision mediump float;
in vec2 v;
uniform sampler2D tex;
out vec4 o;
void main() { o = texture(tex, v); }`;

/** a * b, column-major 4x4. */
export function mul(a, b) {
  const o = new Float32Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      o[c * 4 + r] = s;
    }
  }
  return o;
}
/** The rotation by `rot` (rad, counter-clockwise seen from above) then translation to room (x, z), in WebXR axes. */
export function yawMatrix(rot, x, z) {
  const c = Math.cos(rot), s = Math.sin(rot);
  return new Float32Array([c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, x, 0, -z, 1]);
}
const translate = (x, y, z) => new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1]);

function shader(gl, vs, fs) {
  const p = gl.createProgram();
  for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`shader: ${gl.getShaderInfoLog(s)}`);
    gl.attachShader(p, s);
  }
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`shader: ${gl.getProgramInfoLog(p)}`);
  return p;
}

/** Vertices `[x, y, z, r, g, b, a, ...]` as a buffer of triangles or lines. */
function mesh(gl, data, mode) {
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const buf = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buf);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 28, 0);
  gl.enableVertexAttribArray(1);
  gl.vertexAttribPointer(1, 4, gl.FLOAT, false, 28, 12);
  gl.bindVertexArray(null);
  return { vao, count: data.length / 7, mode };
}

/** A quad's two triangles, corners (x, y, z) in order. */
function quad(out, a, b, c, d, col) {
  for (const p of [a, b, c, a, c, d]) out.push(p[0], p[1], p[2], ...col);
}
/** The vertical sides of a prism over room outline `pts` ([x, z]), from y0 to y1 (a wall or an obstacle). */
function sides(out, pts, y0, y1, col, closed = true) {
  const n = pts.length;
  for (let i = 0; i < (closed ? n : n - 1); i++) {
    const [ax, az] = pts[i], [bx, bz] = pts[(i + 1) % n];
    quad(out, [ax, y0, -az], [bx, y0, -bz], [bx, y1, -bz], [ax, y1, -az], col);
  }
}
/** The top of a prism (a fan: exact for convex outlines, which boxes and most obstacles are). */
function top(out, pts, y, col) {
  for (let i = 1; i + 1 < pts.length; i++) {
    for (const [x, z] of [pts[0], pts[i], pts[i + 1]]) out.push(x, y, -z, ...col);
  }
}
/** A wall from a to b as a box `t` thick. */
function wallBox(out, a, b, t, h, col) {
  const dx = b[0] - a[0], dz = b[1] - a[1], l = Math.hypot(dx, dz) || 1;
  const nx = (-dz / l) * t / 2, nz = (dx / l) * t / 2;
  const pts = [[a[0] + nx, a[1] + nz], [b[0] + nx, b[1] + nz], [b[0] - nx, b[1] - nz], [a[0] - nx, a[1] - nz]];
  sides(out, pts, 0, h, col);
  top(out, pts, h, col);
}
/** An obstacle's outline (room or virtual): its polygon, or its box. */
export function obstacleOutline(o) {
  if (o.polygon) return o.polygon.map(([dx, dz]) => [o.x + dx, o.z + dz]);
  const w = o.width / 2, d = o.depth / 2;
  return [[o.x - w, o.z - d], [o.x + w, o.z - d], [o.x + w, o.z + d], [o.x - w, o.z + d]];
}
/** The distance (m) from point p to segment a-b. */
export function segmentDistance(p, a, b) {
  const dx = b[0] - a[0], dz = b[1] - a[1];
  const l2 = dx * dx + dz * dz;
  const t = l2 > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dz) / l2)) : 0;
  return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dz);
}
/** The distance (m) from p to a closed outline's edges. */
export function outlineDistance(p, pts) {
  let d = Infinity;
  for (let i = 0; i < pts.length; i++) d = Math.min(d, segmentDistance(p, pts[i], pts[(i + 1) % pts.length]));
  return d;
}
/** How much of the boundary shows at distance d: 0 beyond BOUNDARY_M, 1 at contact. */
export const boundaryAlpha = (d) => Math.max(0, Math.min(1, 1 - d / BOUNDARY_M));

/**
 * @typedef {{polygon: [number, number][], obstacles: {x: number, z: number, width: number, depth: number, polygon?: [number, number][]}[]}} Outline
 * @typedef {{text: string[], warn: boolean}} Panel
 */

/** The renderer of one XR session's WebGL2 context. */
export class XrRenderer {
  /**
   * @param {WebGL2RenderingContext} gl
   * @param {Outline} room the physical room (room frame)
   * @param {Outline | null} layout the virtual layout, null on the open plane
   */
  constructor(gl, room, layout) {
    this.gl = gl;
    this.prog = shader(gl, VS, FS);
    this.tprog = shader(gl, TVS, TFS);
    this.u = { mvp: gl.getUniformLocation(this.prog, 'mvp'), alpha: gl.getUniformLocation(this.prog, 'alpha') };
    this.tu = { mvp: gl.getUniformLocation(this.tprog, 'mvp'), tex: gl.getUniformLocation(this.tprog, 'tex') };
    const grid = [];
    const g = [0.45, 0.5, 0.55, 1], R = 50;
    for (let i = -R; i <= R; i++) {
      grid.push(i, 0, -R, ...g, i, 0, R, ...g, -R, 0, i, ...g, R, 0, i, ...g);
    }
    this.grid = mesh(gl, grid, gl.LINES);
    const world = [];
    if (layout) {
      const pts = layout.polygon;
      for (let i = 0; i < pts.length; i++) wallBox(world, pts[i], pts[(i + 1) % pts.length], 0.1, WALL_H, [0.75, 0.72, 0.65, 1]);
      for (const o of layout.obstacles) { const p = obstacleOutline(o); sides(world, p, 0, OBSTACLE_H, [0.45, 0.55, 0.7, 1]); top(world, p, OBSTACLE_H, [0.55, 0.65, 0.8, 1]); }
    }
    this.world = world.length ? mesh(gl, world, gl.TRIANGLES) : null;
    const beacon = [];
    const b = 0.15;
    const bp = [[-b, -b], [b, -b], [b, b], [-b, b]];
    sides(beacon, bp, 0, BEACON_H, [1, 0.8, 0.1, 0.9]);
    top(beacon, bp, BEACON_H, [1, 0.9, 0.3, 1]);
    this.beacon = mesh(gl, beacon, gl.TRIANGLES);
    // The boundary: one mesh per wall and per obstacle, each faded by its own distance.
    this.walls = room.polygon.map((a, i) => {
      const out = [], bb = room.polygon[(i + 1) % room.polygon.length];
      sides(out, [a, bb], 0, WALL_H, [1, 0.25, 0.2, 0.6], false);
      return { a, b: bb, mesh: mesh(gl, out, gl.TRIANGLES) };
    });
    this.obstacles = room.obstacles.map((o) => {
      const pts = obstacleOutline(o), out = [];
      sides(out, pts, 0, OBSTACLE_H, [1, 0.25, 0.2, 0.6]);
      return { pts, mesh: mesh(gl, out, gl.TRIANGLES) };
    });
    // The panel: a canvas drawn when its text changes, shown 1.5 m ahead of the eyes.
    this.panel = document.createElement('canvas');
    this.panel.width = 512; this.panel.height = 192;
    this.panelText = '';
    this.tex = gl.createTexture();
    const pv = [], w = 0.6, h = 0.225;
    for (const [x, y, u, v] of [[-w, -h, 0, 1], [w, -h, 1, 1], [w, h, 1, 0], [-w, -h, 0, 1], [w, h, 1, 0], [-w, h, 0, 0]]) pv.push(x, y, 0, u, v);
    this.panelVao = gl.createVertexArray();
    gl.bindVertexArray(this.panelVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(pv), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 20, 0);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 2, gl.FLOAT, false, 20, 12);
    gl.bindVertexArray(null);
    /** What the last frame drew of the boundary: the largest alpha shown. */
    this.boundaryShown = 0;
    /** Wait for the GPU at the end of `draw` (tests/e2e/measure-xr.mjs times the whole render). */
    this.finish = false;
  }

  /** @param {Panel} p */
  setPanel(p) {
    const key = `${p.warn}|${p.text.join('\n')}`;
    if (key === this.panelText) return;
    this.panelText = key;
    const c = /** @type {CanvasRenderingContext2D} */ (this.panel.getContext('2d'));
    c.clearRect(0, 0, 512, 192);
    c.fillStyle = p.warn ? 'rgba(150, 20, 10, 0.85)' : 'rgba(10, 20, 30, 0.55)';
    c.fillRect(0, 0, 512, 192);
    c.fillStyle = '#fff';
    c.textAlign = 'center';
    p.text.forEach((line, i) => { c.font = i === 0 && p.warn ? 'bold 40px sans-serif' : '30px sans-serif'; c.fillText(line, 256, 56 + i * 52); });
    const gl = this.gl;
    gl.bindTexture(gl.TEXTURE_2D, this.tex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, gl.RGBA, gl.UNSIGNED_BYTE, this.panel);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  }

  /**
   * Draws one frame into the layer's framebuffer: every view of `pose` (the viewer pose in
   * the virtual space). `scene`: the world transform (room -> virtual: rotation, x, z), the
   * physical head (room x, z), the virtual position and target.
   * @param {any} layer XRWebGLLayer
   * @param {any} pose XRViewerPose
   * @param {{rotation: number, tx: number, tz: number, head: [number, number], virt: ArrayLike<number>, target: ArrayLike<number>}} scene
   */
  draw(layer, pose, scene) {
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, layer.framebuffer);
    gl.clearColor(0.08, 0.1, 0.13, 1);
    gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.disable(gl.CULL_FACE);
    const phys = yawMatrix(scene.rotation, scene.tx, scene.tz);
    const gridAt = translate(Math.round(scene.virt[0]), 0, -Math.round(scene.virt[1]));
    const beaconAt = translate(scene.target[0], 0, -scene.target[1]);
    const wallAlpha = this.walls.map((w) => boundaryAlpha(segmentDistance(scene.head, w.a, w.b)));
    const obstacleAlpha = this.obstacles.map((o) => boundaryAlpha(outlineDistance(scene.head, o.pts)));
    this.boundaryShown = Math.max(0, ...wallAlpha, ...obstacleAlpha);
    const headAt = pose.transform.matrix;
    for (const view of pose.views) {
      const vp = layer.getViewport(view);
      gl.viewport(vp.x, vp.y, vp.width, vp.height);
      const pv = mul(view.projectionMatrix, view.transform.inverse.matrix);
      gl.useProgram(this.prog);
      const put = (m, model, alpha) => {
        gl.uniformMatrix4fv(this.u.mvp, false, mul(pv, model));
        gl.uniform1f(this.u.alpha, alpha);
        gl.bindVertexArray(m.vao);
        gl.drawArrays(m.mode, 0, m.count);
      };
      put(this.grid, gridAt, 1);
      if (this.world) put(this.world, translate(0, 0, 0), 1);
      put(this.beacon, beaconAt, 1);
      // The boundary over the scene: seen through the world transform, without depth.
      gl.disable(gl.DEPTH_TEST);
      this.walls.forEach((w, i) => { if (wallAlpha[i] > 0) put(w.mesh, phys, wallAlpha[i]); });
      this.obstacles.forEach((o, i) => { if (obstacleAlpha[i] > 0) put(o.mesh, phys, obstacleAlpha[i]); });
      gl.useProgram(this.tprog);
      gl.uniformMatrix4fv(this.tu.mvp, false, mul(pv, mul(headAt, translate(0, -0.15, -1.5))));
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, this.tex);
      gl.uniform1i(this.tu.tex, 0);
      gl.bindVertexArray(this.panelVao);
      gl.drawArrays(gl.TRIANGLES, 0, 6);
      gl.enable(gl.DEPTH_TEST);
    }
    gl.bindVertexArray(null);
    if (this.finish) gl.finish();
  }
}
