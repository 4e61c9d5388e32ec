//! The registry's lists for the page's menus, and the models and recorded walks the page
//! hands over.

use crate::assets;
use crate::{js_err, to_js};
use rdw_core::{ControllerSpec, Slot};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// Part names the registry knows, per part, the generated paths, the virtual worlds
/// (`rdw_core::scenario::presets::virtual_presets()`) and the turning speeds a walker may have (degrees/s;
/// null = the paper's instant turn): `{translation: [...], reset: [...], curvature: [...],
/// paths: [...], worlds: [...], turn_speeds: [null, 90], rl}`.
#[wasm_bindgen(js_name = partNames)]
pub fn part_names() -> Result<JsValue, JsError> {
    #[derive(Serialize)]
    struct Names {
        translation: Vec<String>,
        reset: Vec<String>,
        curvature: Vec<String>,
        paths: Vec<String>,
        worlds: Vec<String>,
        turn_speeds: Vec<Option<f32>>,
        rl: bool,
    }
    let reg = assets::registry();
    let names = |slot| reg.parts(slot).map(|i| i.name.clone()).collect();
    let paths = rdw_core::PathModel::GENERATED
        .iter()
        .map(rdw_core::PathModel::name)
        .collect();
    to_js(&Names {
        translation: names(Slot::Translation),
        reset: names(Slot::Reset),
        curvature: names(Slot::Curvature),
        paths,
        worlds: rdw_core::scenario::presets::virtual_presets(),
        turn_speeds: vec![None, Some(rdw_core::units::TURN_SPEED_DEG_S)],
        rl: cfg!(feature = "rl"),
    })
}

/// Everything registered, with descriptions and citations (the page's "about" texts):
/// `{parts: {translation: [Info], ...}, presets: [{info, controller}], redirectors: [Info]}`.
#[wasm_bindgen]
pub fn catalogue() -> Result<JsValue, JsError> {
    let reg = assets::registry();
    let mut parts = serde_json::Map::new();
    for slot in Slot::ALL {
        parts.insert(
            slot.name().into(),
            serde_json::to_value(reg.parts(slot).collect::<Vec<_>>()).map_err(js_err)?,
        );
    }
    let presets: Vec<serde_json::Value> = reg
        .presets()
        .map(|(i, c)| serde_json::json!({ "info": i, "controller": c }))
        .collect();
    to_js(&serde_json::json!({
        "parts": parts,
        "presets": presets,
        "redirectors": reg.redirectors().collect::<Vec<_>>(),
        "prefixes": reg.prefixes().collect::<Vec<_>>(),
    }))
}

/// The controllers a registered model makes: a joint model as itself; a one-action model
/// as the heuristic with its part replaced (`Component::with_heuristic`), for the part its
/// file names, or for every part with a note when the file does not say.
/// `[{name, controller, note}]`.
#[wasm_bindgen(js_name = modelPresets)]
pub fn model_presets() -> Result<JsValue, JsError> {
    #[derive(Serialize)]
    struct P {
        name: String,
        controller: ControllerSpec,
        note: Option<String>,
    }
    let mut out = Vec::new();
    for (name, k, part) in assets::models() {
        let m = format!("rl:{name}");
        if k == 3 {
            out.push(P {
                name: format!("RL joint: {name}"),
                controller: ControllerSpec::whole(&m),
                note: None,
            });
            continue;
        }
        let known = part
            .as_deref()
            .and_then(|p| rdw_core::Component::from_name(p).ok());
        let comps = match known {
            Some(c) => vec![c],
            None => vec![
                rdw_core::Component::Curvature,
                rdw_core::Component::Translation,
                rdw_core::Component::Reset,
            ],
        };
        for c in comps {
            out.push(P {
                name: format!("RL {}: {name}", c.name()),
                controller: c.with_heuristic(&m),
                note: known.is_none().then(|| {
                    format!("{name}: its file does not say which part it was trained for")
                }),
            });
        }
    }
    to_js(&out)
}

/// Checks an ONNX policy and keeps it as `rl:NAME`; returns its number of actions (1 or 3).
#[wasm_bindgen(js_name = addModel)]
pub fn add_model(name: &str, bytes: Vec<u8>) -> Result<usize, JsError> {
    assets::add_model(name, bytes).map_err(|e| JsError::new(&e))
}

/// Gives SRL net `index` (0 = 10 m .. 4 = 50 m, `models/srl/`) its bytes: the module does not
/// carry them, so the page fetches them after its first frame.
#[cfg(feature = "rl")]
#[wasm_bindgen(js_name = addSrlNet)]
pub fn add_srl_net(index: usize, bytes: Vec<u8>) -> Result<(), JsError> {
    rdw_policy::srl::set_net(index, bytes).map_err(js_err)
}

/// The registered models as `[[name, actions, part or null], ...]`.
#[wasm_bindgen]
pub fn models() -> Result<JsValue, JsError> {
    to_js(&assets::models())
}

/// The scenario the decision timings walk: `toml` (a scenario file's text), else the default
/// (the paper's 15 x 15 m room, no obstacles), so a timing can name its room and obstacles.
#[cfg(feature = "rl")]
fn timing_scenario(toml: Option<String>) -> Result<rdw_core::Scenario, JsError> {
    toml.map_or_else(
        || Ok(rdw_core::Scenario::default()),
        |t| rdw_core::Scenario::from_toml(&t).map_err(js_err),
    )
}

/// `n` user poses along a walk of scenario `s` (the decision timings' inputs).
#[cfg(feature = "rl")]
fn timing_walk(
    s: &rdw_core::Scenario,
    n: u32,
) -> Result<(rdw_core::Journey, Vec<rdw_core::User>), JsError> {
    let mut j = rdw_core::Registry::builtin().journey(s).map_err(js_err)?;
    let mut users = Vec::with_capacity(n.max(1) as usize);
    for _ in 0..n.max(1) {
        users.push(*j.sim.user());
        j.step(&mut ()).map_err(js_err)?;
    }
    Ok((j, users))
}

#[cfg(feature = "rl")]
/// The model `name` as `rl:` runs it, or in tract (`tract`: to time the two in one run).
fn timing_policy(name: &str, tract: bool) -> Result<rdw_policy::Policy, JsError> {
    let bytes = assets::model_bytes(name)
        .ok_or_else(|| JsError::new(&format!("no model '{name}' is loaded")))?;
    let engine = if tract {
        rdw_policy::Engine::Tract
    } else {
        rdw_policy::Engine::Auto
    };
    rdw_policy::Policy::from_bytes_with(&bytes, 1, engine).map_err(js_err)
}

/// Microseconds per RL decision (60 rays, the observation and one forward pass) of a
/// registered one-action model, averaged over `n` decisions along a walk of `scenario` (TOML;
/// default: the default scenario); `tract`: the forward pass in tract rather than as `rl:`
/// runs it. Timed as one loop inside wasm.
#[cfg(feature = "rl")]
#[wasm_bindgen(js_name = timeDecision)]
pub fn time_decision(
    name: &str,
    n: u32,
    tract: Option<bool>,
    scenario: Option<String>,
) -> Result<f64, JsError> {
    let policy = timing_policy(name, tract.unwrap_or(false))?;
    let (j, users) = timing_walk(&timing_scenario(scenario)?, n)?;
    let sim = &j.sim;
    let t = js_sys::Date::now();
    let mut acc = 0.0;
    for u in &users {
        let obs = rdw_core::rl::observe(sim.space(), u, 0.0);
        acc += policy.act(&obs).map_err(js_err)?[0];
    }
    let per = (js_sys::Date::now() - t) * 1000.0 / users.len() as f64;
    Ok(if acc.is_finite() { per } else { f64::NAN })
}

/// The decision's two halves timed apart over the same `n` poses, each as one loop inside
/// wasm: `{observe_us, forward_us, engine, observations, room, obstacles}` with the
/// observations (n x 64, flat) so a page can time another runtime (onnxruntime-web) on
/// exactly the same inputs, and the room and obstacles they were walked in; `tract` and
/// `scenario` as for `timeDecision`.
#[cfg(feature = "rl")]
#[wasm_bindgen(js_name = timeDecisionParts)]
pub fn time_decision_parts(
    name: &str,
    n: u32,
    tract: Option<bool>,
    scenario: Option<String>,
) -> Result<JsValue, JsError> {
    let policy = timing_policy(name, tract.unwrap_or(false))?;
    let s = timing_scenario(scenario)?;
    let (j, users) = timing_walk(&s, n)?;
    let sim = &j.sim;
    let t = js_sys::Date::now();
    let obs: Vec<[f32; rdw_core::OBS_SIZE]> = users
        .iter()
        .map(|u| rdw_core::rl::observe(sim.space(), u, 0.0))
        .collect();
    let observe_us = (js_sys::Date::now() - t) * 1000.0 / users.len() as f64;
    let t = js_sys::Date::now();
    let mut acc = 0.0;
    for o in &obs {
        acc += policy.act(o).map_err(js_err)?[0];
    }
    let forward_us = (js_sys::Date::now() - t) * 1000.0 / users.len() as f64;
    let flat: Vec<f32> = obs.iter().flatten().copied().collect();
    let out = js_sys::Object::new();
    let set = |k: &str, v: JsValue| js_sys::Reflect::set(&out, &k.into(), &v).map(|_| ());
    set("observe_us", observe_us.into()).map_err(|_| JsError::new("timing: set"))?;
    set("engine", policy.engine().into()).map_err(|_| JsError::new("timing: set"))?;
    set(
        "forward_us",
        if acc.is_finite() {
            forward_us
        } else {
            f64::NAN
        }
        .into(),
    )
    .map_err(|_| JsError::new("timing: set"))?;
    set("observations", js_sys::Float32Array::from(&flat[..]).into())
        .map_err(|_| JsError::new("timing: set"))?;
    set("room", to_js(&s.room)?).map_err(|_| JsError::new("timing: set"))?;
    set("obstacles", to_js(&s.obstacles)?).map_err(|_| JsError::new("timing: set"))?;
    Ok(out.into())
}

/// A registered model's forward pass called once per observation from JavaScript (batch 1),
/// as `rl:` runs it: loaded once, like an onnxruntime-web session, so a page can time the
/// two the same way (per call, the copies in and out included).
#[cfg(feature = "rl")]
#[wasm_bindgen]
pub struct ForwardPass(rdw_policy::Policy);

#[cfg(feature = "rl")]
#[wasm_bindgen]
impl ForwardPass {
    /// Loads registered model `name`; `tract` as for `timeDecision`.
    #[wasm_bindgen(constructor)]
    pub fn new(name: &str, tract: Option<bool>) -> Result<ForwardPass, JsError> {
        timing_policy(name, tract.unwrap_or(false)).map(ForwardPass)
    }

    /// What runs the forward pass: "mlp" (ours) or "tract".
    #[wasm_bindgen(getter)]
    pub fn engine(&self) -> String {
        self.0.engine().into()
    }

    /// The deterministic action values for one observation of 64 values.
    pub fn run(&self, obs: &[f32]) -> Result<Vec<f32>, JsError> {
        let obs: &[f32; rdw_core::OBS_SIZE] = obs.try_into().map_err(|_| {
            JsError::new(&format!(
                "obs: {} values, {} expected",
                obs.len(),
                rdw_core::OBS_SIZE
            ))
        })?;
        self.0.act(obs).map_err(js_err)
    }
}

/// Keeps a recorded walk (`x, z` lines) as the path `replay:NAME`; returns its length in metres.
#[wasm_bindgen(js_name = addWalk)]
pub fn add_walk(name: &str, csv: &str) -> Result<f32, JsError> {
    assets::add_walk(name, csv).map_err(js_err)
}

/// The perceptual threshold sets (`rdw_core::sim::thresholds::SETS`), the first the default:
/// `[{name, citation, translation: [lo, hi] | null, rotation: [lo, hi] | null,
/// curvature_radius_m}]`. Through JSON, so the f32 figures read as written (0.67, not
/// 0.6700000166893005).
#[wasm_bindgen(js_name = thresholdSets)]
pub fn threshold_sets() -> Result<JsValue, JsError> {
    let text = serde_json::to_string(&rdw_core::sim::thresholds::SETS).map_err(js_err)?;
    js_sys::JSON::parse(&text).map_err(|_| JsError::new("thresholds: not JSON"))
}
