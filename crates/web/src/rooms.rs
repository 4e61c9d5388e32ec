//! Scenarios for the page: the default, room outlines as the editor draws them.

use crate::{js_err, to_js};
use rdw_core::Scenario;
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// An obstacle as the page's editor and controllers see it: its place and full size (m; a
/// polygon's bounding box), and a polygon's corners relative to (x, z).
#[derive(Serialize)]
pub(crate) struct Rect {
    x: f32,
    z: f32,
    width: f32,
    depth: f32,
    #[serde(skip_serializing_if = "Option::is_none")]
    polygon: Option<Vec<[f32; 2]>>,
}

impl Rect {
    /// A scenario's fixed obstacle, sized by the core's rule (`FixedObstacle::dims`).
    fn fixed(f: &rdw_core::scenario::FixedObstacle, default_size: f32) -> Self {
        let (width, depth) = f.dims(default_size);
        Rect {
            x: f.x,
            z: f.z,
            width,
            depth,
            polygon: f.polygon.clone(),
        }
    }
    /// An obstacle of a built space (a polygon's corners relative to its box's centre).
    pub(crate) fn of(o: &rdw_core::Obstacle) -> Self {
        let c = o.centre;
        Rect {
            x: c.x,
            z: c.y,
            width: o.half.x * 2.0,
            depth: o.half.y * 2.0,
            polygon: o
                .polygon
                .as_ref()
                .map(|p| p.iter().map(|v| [v.x - c.x, v.y - c.y]).collect()),
        }
    }
}

/// A room (or virtual layout) as the editor draws it.
#[derive(Serialize)]
struct Outline {
    polygon: Vec<[f32; 2]>,
    obstacles: Vec<Rect>,
}

/// The default scenario (the paper's 15 x 15 m room, random path).
#[wasm_bindgen(js_name = defaultScenario)]
pub fn default_scenario() -> Result<JsValue, JsError> {
    to_js(&Scenario::default())
}

/// Parses a scenario strictly (unknown keys and bad values are errors, as in files).
fn strict(scenario_json: &str) -> Result<Scenario, rdw_core::Error> {
    let s: Scenario = serde_json::from_str(scenario_json)
        .map_err(|e| rdw_core::Error::invalid("scenario", e.to_string()))?;
    s.check_format()?;
    Ok(s)
}

/// The room of a scenario (JSON) as the editor draws it: `{polygon: [[x, z], ...],
/// obstacles: [{x, z, width, depth}, ...]}` (each obstacle's size by the core's rule).
#[wasm_bindgen(js_name = roomOutline)]
pub fn room_outline(scenario_json: &str) -> Result<JsValue, JsError> {
    let s = strict(scenario_json).map_err(js_err)?;
    let polygon = s.room.shape().map_err(js_err)?.vertices();
    let size = s.obstacles.size;
    to_js(&Outline {
        polygon: polygon.iter().map(|p| [p.x, p.y]).collect(),
        obstacles: s
            .obstacles
            .fixed
            .iter()
            .map(|f| Rect::fixed(f, size))
            .collect(),
    })
}

/// The virtual layout of a scenario (JSON) as the editor draws it, `{polygon, obstacles}` as
/// in `roomOutline` (a written-out layout as written, a preset's geometry), or null for the
/// open plane.
#[wasm_bindgen(js_name = virtualOutline)]
pub fn virtual_outline(scenario_json: &str) -> Result<JsValue, JsError> {
    use rdw_core::scenario::VirtualSpec;
    let s = strict(scenario_json).map_err(js_err)?;
    let outline = match &s.virtual_world {
        VirtualSpec::Layout(l) => Outline {
            polygon: l
                .room
                .shape()
                .map_err(js_err)?
                .vertices()
                .iter()
                .map(|p| [p.x, p.y])
                .collect(),
            obstacles: l
                .obstacles
                .iter()
                .map(|f| Rect::fixed(f, rdw_core::scenario::VIRTUAL_OBSTACLE_SIZE))
                .collect(),
        },
        v => match v.space().map_err(js_err)? {
            None => return Ok(JsValue::NULL),
            Some(sp) => Outline {
                polygon: sp.boundary().iter().map(|p| [p.x, p.y]).collect(),
                obstacles: sp.obstacles().iter().map(Rect::of).collect(),
            },
        },
    };
    to_js(&outline)
}
