//! Scenarios for the page: defaults, presets, the lenient reader of links, room outlines.

use crate::{from_js, js_err, to_js};
use rdw_core::Scenario;
use serde::Serialize;
use wasm_bindgen::prelude::*;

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
