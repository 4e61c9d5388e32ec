//! Scenarios for the page: defaults, presets, the lenient reader of links, room outlines.

use crate::{from_js, js_err, to_js};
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

/// The room presets: `scenario` (JSON) with the room `name` (`square`, `L`, `T`, `cross`,
/// `user-study`, or `WxH`) and, for square/L/T/cross, side `size` (m); the new scenario.
#[wasm_bindgen(js_name = applyRoom)]
pub fn apply_room(scenario_json: &str, name: &str, size: f32) -> Result<JsValue, JsError> {
    let mut s: Scenario = serde_json::from_str(scenario_json).map_err(js_err)?;
    s.set_room(name).map_err(js_err)?;
    if name != "user-study" {
        s.room.size = size;
        s.room.width = size;
        s.room.depth = size;
    }
    to_js(&s)
}

/// The room preset of a scenario (JSON): `user-study`, `square`, `L`, `T`, `cross` or null.
#[wasm_bindgen(js_name = roomPreset)]
pub fn room_preset(scenario_json: &str) -> Result<Option<String>, JsError> {
    let s: Scenario = serde_json::from_str(scenario_json).map_err(js_err)?;
    Ok(s.room_preset().map(str::to_string))
}

/// Reads a scenario from outside (JSON): `{scenario, problems}`, each broken part replaced by
/// its default and named in `problems`.
#[wasm_bindgen(js_name = readScenario)]
pub fn read_scenario(json: &str) -> Result<JsValue, JsError> {
    let (scenario, problems) = crate::scenario::lenient(json);
    #[derive(Serialize)]
    struct Read {
        scenario: Scenario,
        problems: Vec<String>,
    }
    to_js(&Read { scenario, problems })
}

/// The paper's user-study scenario.
#[wasm_bindgen(js_name = userStudyScenario)]
pub fn user_study_scenario() -> Result<JsValue, JsError> {
    to_js(&Scenario::user_study())
}

/// The default scenario (the paper's 15 x 15 m room, random path).
#[wasm_bindgen(js_name = defaultScenario)]
pub fn default_scenario() -> Result<JsValue, JsError> {
    to_js(&Scenario::default())
}

/// The boundary of a room spec, `[[x, z], ...]`, or an error naming the broken field.
#[wasm_bindgen(js_name = roomBoundary)]
pub fn room_boundary(room: JsValue) -> Result<JsValue, JsError> {
    let room: rdw_core::scenario::RoomSpec = from_js(room, "room")?;
    let v: Vec<[f32; 2]> = room
        .shape()
        .map_err(js_err)?
        .vertices()
        .iter()
        .map(|p| [p.x, p.y])
        .collect();
    to_js(&v)
}

/// Parses a scenario strictly (unknown keys and bad values are errors, as in files).
fn strict(scenario_json: &str) -> Result<Scenario, rdw_core::Error> {
    let s: Scenario = serde_json::from_str(scenario_json)
        .map_err(|e| rdw_core::Error::invalid("scenario", e.to_string()))?;
    s.check_format()?;
    Ok(s)
}

/// Why a walk cannot start from the scenario (JSON), or null when it can: the core's rules
/// (a self-intersecting room, an obstacle outside it, a room too small to walk, a start
/// covered), which the room editor asks before it applies a shape.
#[wasm_bindgen(js_name = scenarioProblem)]
pub fn scenario_problem(scenario_json: &str) -> Option<String> {
    strict(scenario_json)
        .and_then(|s| crate::scenario::check(&s))
        .err()
        .map(|e| e.to_string())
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

/// The scenario's room as the room file `rdw eval --room-file` reads (`Scenario::room_file`).
#[wasm_bindgen(js_name = roomFile)]
pub fn room_file(scenario_json: &str) -> Result<String, JsError> {
    strict(scenario_json)
        .and_then(|s| s.room_file())
        .map_err(js_err)
}

/// The scenario (JSON) with a room file's keys (`Scenario::with_room_file`); not checked
/// further (ask `scenarioProblem`).
#[wasm_bindgen(js_name = readRoomFile)]
pub fn read_room_file(scenario_json: &str, text: &str) -> Result<JsValue, JsError> {
    let s = strict(scenario_json).and_then(|s| s.with_room_file(text));
    to_js(&s.map_err(js_err)?)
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
