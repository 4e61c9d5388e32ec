//! Drawing: a view turns a lane into a [`Scene`] (shapes in canvas pixels) and hands it to a
//! [`Renderer`]: wgpu (WebGPU where present, WebGL2 otherwise) or Canvas2D.

mod canvas2d;
#[cfg(all(feature = "gpu", target_arch = "wasm32"))]
mod gpu;

use crate::Playground;
use rdw_core::Vec2;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

pub type Rgba = [f32; 4];

/// One thing to draw, in canvas pixels (y down).
pub enum Shape {
    Line {
        pts: Vec<[f32; 2]>,
        width: f32,
        color: Rgba,
        closed: bool,
    },
    Rect {
        min: [f32; 2],
        max: [f32; 2],
        color: Rgba,
    },
    Dot {
        at: [f32; 2],
        radius: f32,
        color: Rgba,
    },
    /// A filled simple polygon: its outline (Canvas2D fills the path) and the same area as
    /// triangles (the GPU draws those).
    Polygon {
        outline: Vec<[f32; 2]>,
        tris: Vec<[[f32; 2]; 3]>,
        color: Rgba,
    },
}

/// A frame of one view.
pub struct Scene {
    pub width: f32,
    pub height: f32,
    pub background: Rgba,
    pub shapes: Vec<Shape>,
}

/// A drawing backend.
pub trait Renderer {
    fn draw(&mut self, scene: &Scene) -> Result<(), String>;
    fn name(&self) -> &'static str;
}

/// World (x, z; metres, z up) to canvas pixels.
#[derive(Clone, Copy, Debug)]
pub struct Transform {
    pub scale: f32,
    pub centre: Vec2,
    pub half_px: [f32; 2],
}

impl Transform {
    /// Fits the box `lo..hi` into a `w` x `h` canvas with a margin.
    pub fn fit(lo: Vec2, hi: Vec2, w: f32, h: f32) -> Transform {
        let e = (hi - lo).max(Vec2::splat(1e-3));
        let scale = ((w - 16.0) / e.x).min((h - 16.0) / e.y).max(1e-6);
        Transform {
            scale,
            centre: (lo + hi) / 2.0,
            half_px: [w / 2.0, h / 2.0],
        }
    }
    pub fn px(&self, p: Vec2) -> [f32; 2] {
        [
            self.half_px[0] + (p.x - self.centre.x) * self.scale,
            self.half_px[1] - (p.y - self.centre.y) * self.scale,
        ]
    }
    pub fn world(&self, x: f32, y: f32) -> Vec2 {
        Vec2::new(
            self.centre.x + (x - self.half_px[0]) / self.scale,
            self.centre.y - (y - self.half_px[1]) / self.scale,
        )
    }
}

const BG: Rgba = [0.98, 0.98, 0.96, 1.0];
const WALL: Rgba = [0.15, 0.15, 0.2, 1.0];
const OBSTACLE: Rgba = [0.45, 0.45, 0.5, 0.85];
const SELECTED: Rgba = [0.95, 0.55, 0.0, 0.9];
/// Each lane's colour (trail, counter, plot line), and each crowd user's (a race's four
/// lanes take the first four): the one list the page reads back too (`laneColours`), so
/// lanes and users match on the canvases and in the plots.
pub const LANE_COLOURS: [[u8; 3]; 8] = [
    [0x22, 0x66, 0xdd],
    [0xdd, 0x44, 0x22],
    [0x22, 0xaa, 0x55],
    [0xaa, 0x22, 0xaa],
    [0xcc, 0x99, 0x00],
    [0x00, 0x99, 0xaa],
    [0x88, 0x55, 0x22],
    [0x55, 0x55, 0x55],
];

fn lane_trail(lane: usize) -> Rgba {
    let [r, g, b] = LANE_COLOURS[lane % LANE_COLOURS.len()];
    [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 0.8]
}

/// The lane colours as CSS hex strings.
#[wasm_bindgen(js_name = laneColours)]
pub fn lane_colours() -> Vec<String> {
    LANE_COLOURS
        .iter()
        .map(|[r, g, b]| format!("#{r:02x}{g:02x}{b:02x}"))
        .collect()
}
const VIRT_TRAIL: Rgba = [0.1, 0.6, 0.3, 0.8];
const RESET: Rgba = [0.85, 0.15, 0.15, 0.9];
const USER: Rgba = [0.0, 0.0, 0.0, 1.0];
const TARGET: Rgba = [0.95, 0.55, 0.0, 1.0];
/// A moving obstacle (issue 25): a warm red, apart from the fixed ones' grey.
const MOVING: Rgba = [0.8, 0.3, 0.25, 0.75];

/// A space's boundary (closed line) and obstacles (filled rects and polygons; `selected`
/// highlighted),
/// the first shapes of both views: the tracked room and the virtual layout.
fn space_shapes(t: &Transform, space: &rdw_core::Space, selected: i32) -> Vec<Shape> {
    space_shapes_moving(t, space, selected, usize::MAX)
}

/// The same, the obstacles from index `moving_from` on drawn as moving ones (a crowd's
/// spaces hold the moving obstacles where they are after the fixed ones).
fn space_shapes_moving(
    t: &Transform,
    space: &rdw_core::Space,
    selected: i32,
    moving_from: usize,
) -> Vec<Shape> {
    let mut shapes = Vec::with_capacity(8 + space.obstacles().len());
    shapes.push(Shape::Line {
        pts: space.boundary().iter().map(|p| t.px(*p)).collect(),
        width: 3.0,
        color: WALL,
        closed: true,
    });
    for (i, o) in space.obstacles().iter().enumerate() {
        let color = if i as i32 == selected {
            SELECTED
        } else if i >= moving_from {
            MOVING
        } else {
            OBSTACLE
        };
        if o.polygon.is_some() {
            shapes.push(Shape::Polygon {
                outline: o.corners().iter().map(|p| t.px(*p)).collect(),
                tris: o
                    .triangles()
                    .iter()
                    .map(|tri| tri.map(|p| t.px(p)))
                    .collect(),
                color,
            });
            continue;
        }
        let a = t.px(o.centre - o.half);
        let b = t.px(o.centre + o.half);
        shapes.push(Shape::Rect {
            min: [a[0], b[1]],
            max: [b[0], a[1]],
            color,
        });
    }
    shapes
}

/// Pieces a trail is drawn in, the oldest faintest.
pub const TRAIL_PIECES: usize = 8;

/// Pixels a trail's drawn point must be from the last one drawn: closer points add nothing
/// one can see and most of the vertices (a 0.1 m step is 1.5-3 px in these views).
pub const TRAIL_MIN_PX: f32 = 3.0;

/// The points of a polyline (pixels) without those within `TRAIL_MIN_PX` of the last kept
/// one; the first and last are always kept, so pieces still meet.
fn decimated(pts: impl Iterator<Item = [f32; 2]>) -> Vec<[f32; 2]> {
    let mut out: Vec<[f32; 2]> = Vec::new();
    let mut last_skipped = None;
    for p in pts {
        match out.last() {
            Some(q) if (p[0] - q[0]).hypot(p[1] - q[1]) < TRAIL_MIN_PX => last_skipped = Some(p),
            _ => {
                out.push(p);
                last_skipped = None;
            }
        }
    }
    out.extend(last_skipped);
    out
}

/// A trail as `TRAIL_PIECES` lines whose opacity grows with recency (each piece shares its
/// last point with the next, so the line is unbroken).
fn faded_trail(
    t: &Transform,
    pts: &std::collections::VecDeque<Vec2>,
    color: Rgba,
    out: &mut Vec<Shape>,
) {
    let n = pts.len();
    if n < 2 {
        return;
    }
    let per = n.div_ceil(TRAIL_PIECES);
    for k in 0..TRAIL_PIECES {
        let a = k * per;
        if a + 1 >= n {
            break;
        }
        let b = ((k + 1) * per + 1).min(n);
        let age = (k + 1) as f32 / TRAIL_PIECES as f32;
        out.push(Shape::Line {
            pts: decimated(pts.range(a..b).map(|p| t.px(*p))),
            width: 1.5,
            color: [color[0], color[1], color[2], color[3] * (0.1 + 0.9 * age)],
            closed: false,
        });
    }
}

/// The reset heat map: one rectangle per cell with resets, from pale yellow (few) to dark
/// red (the most), by the square root of its share of the busiest cell's count.
fn heat_shapes(t: &Transform, h: &crate::lane::Heat, out: &mut Vec<Shape>) {
    if h.max == 0 {
        return;
    }
    for j in 0..h.nz {
        for i in 0..h.nx {
            let c = h.counts[j * h.nx + i];
            if c == 0 {
                continue;
            }
            let f = (c as f32 / h.max as f32).sqrt();
            let lo = h.lo + Vec2::new(i as f32, j as f32) * h.cell;
            let (a, b) = (t.px(lo), t.px(lo + Vec2::splat(h.cell)));
            out.push(Shape::Rect {
                min: [a[0], b[1]],
                max: [b[0], a[1]],
                color: [
                    1.0 - 0.35 * f,
                    0.85 * (1.0 - f),
                    0.2 * (1.0 - f),
                    0.35 + 0.6 * f,
                ],
            });
        }
    }
}

fn heading_tick(t: &Transform, p: Vec2, heading: f32, px: f32) -> Shape {
    let a = t.px(p);
    let d = Vec2::new(heading.cos(), heading.sin()) * (px / t.scale);
    Shape::Line {
        pts: vec![a, t.px(p + d)],
        width: 2.0,
        color: USER,
        closed: false,
    }
}

/// A canvas and its renderer; remembers the last transform for mouse picking.
#[wasm_bindgen]
pub struct View {
    renderer: Box<dyn Renderer>,
    width: f32,
    height: f32,
    last: Option<Transform>,
    /// The physical view shows the resets as a heat map instead of dots.
    heat: bool,
}

#[wasm_bindgen]
impl View {
    /// A view on `canvas`. `prefer`: "auto" (wgpu if it starts, else Canvas2D), "gpu", "webgl" or "2d".
    /// A canvas whose GPU start failed cannot take a 2d context: the page then passes a fresh one.
    pub async fn create(canvas: HtmlCanvasElement, prefer: String) -> Result<View, JsError> {
        let (w, h) = (canvas.width() as f32, canvas.height() as f32);
        #[cfg(all(feature = "gpu", target_arch = "wasm32"))]
        let mut gpu_error = String::new();
        #[cfg(all(feature = "gpu", target_arch = "wasm32"))]
        if prefer != "2d" {
            match gpu::Gpu::new(canvas.clone(), prefer != "webgl").await {
                Ok(g) => {
                    return Ok(View {
                        renderer: Box::new(g),
                        width: w,
                        height: h,
                        last: None,
                        heat: false,
                    });
                }
                Err(e) if prefer == "gpu" || prefer == "webgl" => {
                    return Err(JsError::new(&format!("wgpu: {e}")));
                }
                Err(e) => gpu_error = e,
            }
        }
        #[cfg(not(all(feature = "gpu", target_arch = "wasm32")))]
        if prefer == "gpu" || prefer == "webgl" {
            return Err(JsError::new(
                "wgpu: this build has no GPU renderer (feature `gpu` off)",
            ));
        }
        match canvas2d::Canvas2d::new(&canvas) {
            Ok(c) => Ok(View {
                renderer: Box::new(c),
                width: w,
                height: h,
                last: None,
                heat: false,
            }),
            #[cfg(all(feature = "gpu", target_arch = "wasm32"))]
            Err(e) if !gpu_error.is_empty() => Err(JsError::new(&format!(
                "{e} (after wgpu failed: {gpu_error})"
            ))),
            Err(e) => Err(JsError::new(&e)),
        }
    }

    /// Resets drawn as a heat map (true) or as dots (false) in the physical view.
    #[wasm_bindgen(js_name = setHeatMap)]
    pub fn set_heat_map(&mut self, on: bool) {
        self.heat = on;
    }

    /// "webgpu", "webgl2" or "canvas2d".
    pub fn backend(&self) -> String {
        self.renderer.name().into()
    }

    /// Draws the background only (the page checks with it that the canvas shows what is drawn).
    pub fn clear(&mut self) -> Result<(), JsError> {
        self.renderer
            .draw(&Scene {
                width: self.width,
                height: self.height,
                background: BG,
                shapes: Vec::new(),
            })
            .map_err(|e| JsError::new(&e))
    }

    /// Draws the physical space of a lane: boundary, obstacles, trail, reset marks, user.
    #[wasm_bindgen(js_name = drawPhysical)]
    pub fn draw_physical(
        &mut self,
        pg: &Playground,
        lane: usize,
        selected: i32,
    ) -> Result<(), JsError> {
        if let Some(c) = pg.walk().crowd() {
            return self.draw_crowd(pg, c, lane, selected);
        }
        let l = pg
            .lane(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        let space = l.sim().space();
        let (lo, hi) = space.bounds();
        let t = Transform::fit(lo, hi, self.width, self.height);
        let mut shapes = space_shapes(&t, space, selected);
        if self.heat {
            heat_shapes(&t, &l.history.heat, &mut shapes);
        }
        faded_trail(&t, &l.history.phys, lane_trail(lane), &mut shapes);
        if !self.heat {
            for p in &l.history.reset_marks {
                shapes.push(Shape::Dot {
                    at: t.px(*p),
                    radius: 3.0,
                    color: RESET,
                });
            }
        }
        let u = l.sim().user();
        shapes.push(Shape::Dot {
            at: t.px(u.phys_pos),
            radius: 5.0,
            color: USER,
        });
        shapes.push(heading_tick(&t, u.phys_pos, u.phys_heading, 14.0));
        self.present(t, shapes)
    }

    /// Draws the virtual space of a lane: the layout (boundary and obstacles) when the
    /// scenario has one, the virtual trail, the target and the user. The view fits the
    /// layout, or on the open plane the trail (at least the room's extent).
    #[wasm_bindgen(js_name = drawVirtual)]
    pub fn draw_virtual(&mut self, pg: &Playground, lane: usize) -> Result<(), JsError> {
        let l = pg.walker(lane)?;
        let u = l.sim.user();
        let layout = l.sim.world().map(|w| w.space());
        let (t, mut shapes) = match layout {
            Some(space) => {
                let (lo, hi) = space.bounds();
                let t = Transform::fit(lo, hi, self.width, self.height);
                (t, space_shapes(&t, space, -1))
            }
            None => {
                let (mut lo, mut hi) = (u.target.min(u.virt_pos), u.target.max(u.virt_pos));
                for p in &l.history.virt {
                    lo = lo.min(*p);
                    hi = hi.max(*p);
                }
                let c = (lo + hi) / 2.0;
                let e = (hi - lo).max(l.sim.space().extent()) / 2.0;
                let t = Transform::fit(c - e, c + e, self.width, self.height);
                (t, Vec::with_capacity(4))
            }
        };
        faded_trail(&t, &l.history.virt, VIRT_TRAIL, &mut shapes);
        shapes.extend([
            Shape::Dot {
                at: t.px(u.target),
                radius: 6.0,
                color: TARGET,
            },
            Shape::Dot {
                at: t.px(u.virt_pos),
                radius: 5.0,
                color: USER,
            },
            heading_tick(&t, u.virt_pos, u.virt_heading, 14.0),
        ]);
        self.present(t, shapes)
    }

    /// Canvas pixels to world metres `[x, z]` by the last drawing's transform.
    #[wasm_bindgen(js_name = toWorld)]
    pub fn to_world(&self, x: f32, y: f32) -> Vec<f32> {
        let t = self.last.unwrap_or(Transform::fit(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            self.width,
            self.height,
        ));
        let w = t.world(x, y);
        vec![w.x, w.y]
    }

    /// Metres per canvas pixel of the last drawing.
    #[wasm_bindgen(js_name = metresPerPixel)]
    pub fn metres_per_pixel(&self) -> f32 {
        self.last.map(|t| 1.0 / t.scale).unwrap_or(1.0)
    }
}

impl View {
    /// A crowd's physical view: the room of user `user` (the one the virtual view shows),
    /// its fixed obstacles, its moving obstacles where they are, and every user of that room
    /// with its trail in its colour (reset marks or the chosen user's heat map), the chosen
    /// user drawn larger.
    fn draw_crowd(
        &mut self,
        pg: &Playground,
        c: &crate::crowd::CrowdRun,
        user: usize,
        selected: i32,
    ) -> Result<(), JsError> {
        let crowd = &c.journey.crowd;
        let chosen = user.min(crowd.len().saturating_sub(1));
        let room = crowd.room_of(chosen);
        let space = crowd.user(chosen).space();
        let moving = crowd
            .movers()
            .iter()
            .filter(|m| m.spec.space == room)
            .count();
        let fixed = space.obstacles().len().saturating_sub(moving);
        let (lo, hi) = space.bounds();
        let t = Transform::fit(lo, hi, self.width, self.height);
        let mut shapes = space_shapes_moving(&t, space, selected, fixed);
        let here: Vec<usize> = (0..crowd.len())
            .filter(|&i| crowd.room_of(i) == room)
            .collect();
        if self.heat
            && let Some(h) = c.histories.get(chosen)
        {
            heat_shapes(&t, &h.heat, &mut shapes);
        }
        for &i in &here {
            let l = pg.walker(i)?;
            faded_trail(&t, &l.history.phys, lane_trail(i), &mut shapes);
            if !self.heat {
                for p in &l.history.reset_marks {
                    shapes.push(Shape::Dot {
                        at: t.px(*p),
                        radius: 2.5,
                        color: RESET,
                    });
                }
            }
        }
        // The heading ticks under the dots: each dot shows its user's colour at its centre.
        for &i in &here {
            let u = crowd.user(i).user();
            shapes.push(heading_tick(&t, u.phys_pos, u.phys_heading, 12.0));
        }
        for &i in &here {
            let u = crowd.user(i).user();
            let mut colour = lane_trail(i);
            colour[3] = 1.0;
            shapes.push(Shape::Dot {
                at: t.px(u.phys_pos),
                radius: if i == chosen { 6.0 } else { 4.5 },
                color: colour,
            });
        }
        self.present(t, shapes)
    }

    /// Draws `shapes` and keeps `t` for `to_world`.
    fn present(&mut self, t: Transform, shapes: Vec<Shape>) -> Result<(), JsError> {
        self.last = Some(t);
        self.renderer
            .draw(&Scene {
                width: self.width,
                height: self.height,
                background: BG,
                shapes,
            })
            .map_err(|e| JsError::new(&e))
    }
}
