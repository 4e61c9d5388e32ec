//! The Canvas2D backend: for a browser without WebGPU and WebGL2.

use super::{Renderer, Rgba, Scene, Shape};
use wasm_bindgen::JsCast;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

pub struct Canvas2d {
    ctx: CanvasRenderingContext2d,
}

fn css(c: Rgba) -> String {
    format!(
        "rgba({},{},{},{})",
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
        c[3]
    )
}

/// Begins a path through `pts` (closed or not); false when there are no points.
fn trace(c: &CanvasRenderingContext2d, pts: &[[f32; 2]], closed: bool) -> bool {
    let Some(first) = pts.first() else {
        return false;
    };
    c.begin_path();
    c.move_to(first[0] as f64, first[1] as f64);
    for p in &pts[1..] {
        c.line_to(p[0] as f64, p[1] as f64);
    }
    if closed {
        c.close_path();
    }
    true
}

impl Canvas2d {
    pub fn new(canvas: &HtmlCanvasElement) -> Result<Self, String> {
        // In memory (`willReadFrequently`): lines on a small canvas rasterise on the CPU
        // without a GPU round trip per frame.
        let options = js_sys::Object::new();
        js_sys::Reflect::set(&options, &"willReadFrequently".into(), &true.into())
            .map_err(|_| "canvas2d: options".to_string())?;
        let ctx = canvas
            .get_context_with_context_options("2d", &options)
            .map_err(|_| "canvas2d: getContext failed".to_string())?
            .ok_or_else(|| "canvas2d: the canvas already has another context".to_string())?
            .dyn_into::<CanvasRenderingContext2d>()
            .map_err(|_| "canvas2d: not a 2d context".to_string())?;
        Ok(Canvas2d { ctx })
    }
}

impl Renderer for Canvas2d {
    fn name(&self) -> &'static str {
        "canvas2d"
    }

    fn draw(&mut self, scene: &Scene) -> Result<(), String> {
        let c = &self.ctx;
        c.set_fill_style_str(&css(scene.background));
        c.fill_rect(0.0, 0.0, scene.width as f64, scene.height as f64);
        c.set_line_join("round");
        for s in &scene.shapes {
            match s {
                Shape::Line {
                    pts,
                    width,
                    color,
                    closed,
                } => {
                    if !trace(c, pts, *closed) {
                        continue;
                    }
                    c.set_line_width(*width as f64);
                    c.set_stroke_style_str(&css(*color));
                    c.stroke();
                }
                Shape::Rect { min, max, color } => {
                    c.set_fill_style_str(&css(*color));
                    c.fill_rect(
                        min[0] as f64,
                        min[1] as f64,
                        (max[0] - min[0]) as f64,
                        (max[1] - min[1]) as f64,
                    );
                }
                Shape::Polygon { outline, color, .. } => {
                    if !trace(c, outline, true) {
                        continue;
                    }
                    c.set_fill_style_str(&css(*color));
                    c.fill();
                }
                Shape::Dot { at, radius, color } => {
                    c.begin_path();
                    c.arc(
                        at[0] as f64,
                        at[1] as f64,
                        *radius as f64,
                        0.0,
                        std::f64::consts::TAU,
                    )
                    .map_err(|_| "canvas2d: arc failed".to_string())?;
                    c.set_fill_style_str(&css(*color));
                    c.fill();
                }
            }
        }
        Ok(())
    }
}
