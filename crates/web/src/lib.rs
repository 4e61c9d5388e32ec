//! `rdw-web`: the browser playground's wasm layer. Thin handles over `rdw-core`: a
//! [`Playground`] (one walk, or two to four racing on the same path), a [`Bench`] (the
//! "run 100 km" worker's runner) and a [`View`] (a canvas drawn by a [`render::Renderer`]).
//! State crosses to JS with serde-wasm-bindgen; every fallible call returns a JS error.

pub mod assets;
pub mod lane;
pub mod render;
pub mod scenario;

use lane::Lane;
use rdw_core::scenario::FixedObstacle;
use rdw_core::{Scenario, Summary};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// Installs the panic hook, so a bug that slips through is readable in the console.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsError> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(js_err)
}

fn from_js<T: serde::de::DeserializeOwned>(v: JsValue, what: &str) -> Result<T, JsError> {
    serde_wasm_bindgen::from_value(v).map_err(|e| JsError::new(&format!("{what}: {e}")))
}

/// Part names the core knows, per part: `{translation: [...], reset: [...], curvature: [...]}`.
#[wasm_bindgen(js_name = partNames)]
pub fn part_names() -> Result<JsValue, JsError> {
    let split = |s: &str| s.split(", ").map(str::to_string).collect::<Vec<_>>();
    #[derive(Serialize)]
    struct Names {
        translation: Vec<String>,
        reset: Vec<String>,
        curvature: Vec<String>,
        paths: Vec<String>,
        rl: bool,
    }
    let paths = split(rdw_core::path::PATH_NAMES)
        .into_iter()
        .filter(|p| !p.starts_with("replay"))
        .collect();
    to_js(&Names {
        translation: split(rdw_core::parts::TRANSLATION_NAMES),
        reset: split(rdw_core::parts::RESET_NAMES),
        curvature: split(rdw_core::parts::CURVATURE_NAMES),
        paths,
        rl: cfg!(feature = "rl"),
    })
}

/// Checks an ONNX policy and keeps it as `rl:NAME`; returns its number of actions (1 or 3).
#[wasm_bindgen(js_name = addModel)]
pub fn add_model(name: &str, bytes: Vec<u8>) -> Result<usize, JsError> {
    assets::add_model(name, bytes).map_err(|e| JsError::new(&e))
}

/// The registered models as `[[name, actions], ...]`.
#[wasm_bindgen]
pub fn models() -> Result<JsValue, JsError> {
    to_js(&assets::models())
}

/// Microseconds per RL decision (60 rays, the observation and one forward pass) of a
/// registered one-action model, averaged over `n` decisions along a walk of the default scenario.
#[cfg(feature = "rl")]
#[wasm_bindgen(js_name = timeDecision)]
pub fn time_decision(name: &str, n: u32) -> Result<f64, JsError> {
    let bytes = assets::model_bytes(name)
        .ok_or_else(|| JsError::new(&format!("no model '{name}' is loaded")))?;
    let policy = rdw_policy::Policy::from_bytes(&bytes, 1).map_err(js_err)?;
    let s = Scenario::default();
    let mut sim = rdw_core::sim_from_scenario(&s).map_err(js_err)?;
    let mut users = Vec::with_capacity(n.max(1) as usize);
    for _ in 0..n.max(1) {
        users.push(*sim.user());
        sim.step().map_err(js_err)?;
    }
    let t = js_sys::Date::now();
    let mut acc = 0.0;
    for u in &users {
        let obs = rdw_core::rl::observe(sim.space(), u, 0.0);
        acc += policy.act(&obs).map_err(js_err)?[0];
    }
    let per = (js_sys::Date::now() - t) * 1000.0 / n.max(1) as f64;
    Ok(if acc.is_finite() { per } else { f64::NAN })
}

/// Keeps a recorded walk (`x, z` lines) as the path `replay:NAME`; returns its length in metres.
#[wasm_bindgen(js_name = addWalk)]
pub fn add_walk(name: &str, csv: &str) -> Result<f32, JsError> {
    assets::add_walk(name, csv).map_err(js_err)
}

/// Reads a scenario from outside (JSON): `{scenario, problems}`, each broken part replaced by
/// its default and named in `problems`.
#[wasm_bindgen(js_name = readScenario)]
pub fn read_scenario(json: &str) -> Result<JsValue, JsError> {
    let (scenario, problems) = scenario::lenient(json);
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

/// What the page shows of one lane each frame.
#[derive(Serialize)]
struct LaneStats {
    label: String,
    names: [String; 3],
    steps: u64,
    resets: u64,
    physical_m: f64,
    virtual_m: f64,
    resets_per_100m: f64,
    pos: [f32; 2],
    heading_deg: f32,
    virt_pos: [f32; 2],
    target: [f32; 2],
    gains: [f32; 2],
    error: Option<String>,
}

/// One walk, or two to four walking the same virtual path (race mode).
#[wasm_bindgen]
pub struct Playground {
    scenario: Scenario,
    names: Vec<[String; 3]>,
    lanes: Vec<Lane>,
    trail: usize,
}

fn lane_names(lanes: JsValue, s: &Scenario) -> Result<Vec<[String; 3]>, JsError> {
    let c = &s.controller;
    let names: Vec<[String; 3]> = if lanes.is_undefined() || lanes.is_null() {
        vec![[c.translation.clone(), c.reset.clone(), c.curvature.clone()]]
    } else {
        from_js(lanes, "controllers")?
    };
    if names.is_empty() || names.len() > 4 {
        return Err(JsError::new(&format!(
            "controllers: 1 to 4 expected, got {}",
            names.len()
        )));
    }
    Ok(names)
}

fn build_lanes(s: &Scenario, names: &[[String; 3]]) -> Result<Vec<Lane>, JsError> {
    names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            Lane::new(s, n).map_err(|e| JsError::new(&format!("controller {}: {e}", i + 1)))
        })
        .collect()
}

/// Applies a change to every lane's simulation; if one refuses it, the lanes already changed
/// get `undo` (the old value, accepted before) so that nothing changes.
fn on_every_lane(
    lanes: &mut [Lane],
    apply: impl Fn(&mut rdw_core::Sim) -> Result<(), rdw_core::Error>,
    undo: impl Fn(&mut rdw_core::Sim) -> Result<(), rdw_core::Error>,
) -> Result<(), JsError> {
    for i in 0..lanes.len() {
        if let Err(e) = apply(&mut lanes[i].sim) {
            for l in &mut lanes[..i] {
                let _ = undo(&mut l.sim);
            }
            return Err(js_err(e));
        }
    }
    Ok(())
}

#[wasm_bindgen]
impl Playground {
    /// A walk of the scenario (JSON, checked strictly) for each controller `[[t, r, c], ...]`
    /// (default: the scenario's own).
    #[wasm_bindgen(constructor)]
    pub fn new(scenario_json: &str, lanes: JsValue) -> Result<Playground, JsError> {
        let scenario: Scenario = serde_json::from_str(scenario_json)
            .map_err(|e| JsError::new(&format!("scenario: {e}")))?;
        let names = lane_names(lanes, &scenario)?;
        let lanes = build_lanes(&scenario, &names)?;
        Ok(Playground {
            scenario,
            names,
            lanes,
            trail: 10_000,
        })
    }

    /// Walks every lane `n` steps.
    pub fn step(&mut self, n: u32) {
        let trail = self.trail;
        self.lanes.iter_mut().for_each(|l| l.advance(n, trail));
    }

    /// Starts every walk again from the scenario.
    pub fn restart(&mut self) -> Result<(), JsError> {
        self.lanes = build_lanes(&self.scenario, &self.names)?;
        Ok(())
    }

    #[wasm_bindgen(js_name = laneCount)]
    pub fn lane_count(&self) -> usize {
        self.lanes.len()
    }

    /// Points kept per trail.
    #[wasm_bindgen(js_name = setTrailLength)]
    pub fn set_trail_length(&mut self, n: usize) {
        self.trail = n.max(2);
    }

    /// Swaps one lane's controller; the walk goes on.
    #[wasm_bindgen(js_name = setController)]
    pub fn set_controller(
        &mut self,
        lane: usize,
        t: &str,
        r: &str,
        c: &str,
    ) -> Result<(), JsError> {
        let l = self
            .lanes
            .get_mut(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        l.sim
            .set_controller(assets::controller(t, r, c).map_err(js_err)?);
        self.names[lane] = [t.into(), r.into(), c.into()];
        if lane == 0 {
            self.scenario.controller = rdw_core::scenario::ControllerSpec {
                translation: t.into(),
                reset: r.into(),
                curvature: c.into(),
            };
        }
        Ok(())
    }

    /// Replaces the fixed obstacles (`[{x, z, size | width, depth}, ...]`) in every lane; on
    /// an error nothing changes.
    #[wasm_bindgen(js_name = setObstacles)]
    pub fn set_obstacles(&mut self, fixed: JsValue) -> Result<(), JsError> {
        let fixed: Vec<FixedObstacle> = from_js(fixed, "obstacles")?;
        let mut s = self.scenario.clone();
        s.obstacles.fixed = fixed;
        let geometry = s.fixed_obstacles().map_err(js_err)?;
        let old = self.scenario.fixed_obstacles().map_err(js_err)?;
        on_every_lane(
            &mut self.lanes,
            |sim| sim.set_fixed_obstacles(geometry.clone()),
            |sim| sim.set_fixed_obstacles(old.clone()),
        )?;
        self.scenario = s;
        Ok(())
    }

    /// Changes the reset buffer of every lane; the walks go on. On an error (a user already
    /// that close to a wall, a room too small for it) nothing changes.
    #[wasm_bindgen(js_name = setResetBuffer)]
    pub fn set_reset_buffer(&mut self, buffer: f32) -> Result<(), JsError> {
        let old = self.scenario.reset_buffer;
        on_every_lane(
            &mut self.lanes,
            |sim| sim.set_reset_buffer(buffer),
            |sim| sim.set_reset_buffer(old),
        )?;
        self.scenario.reset_buffer = buffer;
        Ok(())
    }

    /// `n` obstacles of side `size` at random places that fit the room and leave every
    /// user clear (the existing fixed obstacles kept first); not applied.
    #[wasm_bindgen(js_name = randomObstacles)]
    pub fn random_obstacles(&self, n: usize, size: f32, seed: u32) -> Result<JsValue, JsError> {
        let space = self.scenario.space().map_err(js_err)?;
        let (lo, hi) = space.bounds();
        let mut rng = seed as u64 | 1;
        let mut unit = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f32 / (1u64 << 53) as f32
        };
        let mut out = self.scenario.obstacles.fixed.clone();
        let mut placed = 0;
        let clear = self.scenario.reset_buffer + size * 0.75 + 0.3;
        for _ in 0..2000 {
            if placed == n {
                break;
            }
            let c =
                rdw_core::Vec2::new(lo.x + (hi.x - lo.x) * unit(), lo.y + (hi.y - lo.y) * unit());
            let o = rdw_core::Obstacle::square(c, size);
            // Clear of every user and of the start (so that a restart can begin there).
            let start = self
                .scenario
                .start
                .map(|p| rdw_core::Vec2::new(p[0], p[1]))
                .unwrap_or(space.centre());
            if space.obstacle_fits(&o)
                && (start - c).length() > clear
                && self
                    .lanes
                    .iter()
                    .all(|l| (l.sim.user().phys_pos - c).length() > clear)
            {
                out.push(FixedObstacle {
                    x: c.x,
                    z: c.y,
                    size: Some(size),
                    width: None,
                    depth: None,
                });
                placed += 1;
            }
        }
        to_js(&out)
    }

    /// The scenario as JSON (for the URL and the results).
    #[wasm_bindgen(js_name = scenarioJson)]
    pub fn scenario_json(&self) -> Result<String, JsError> {
        serde_json::to_string(&self.scenario).map_err(js_err)
    }

    /// Counters and poses of every lane.
    pub fn stats(&self) -> Result<JsValue, JsError> {
        let v: Vec<LaneStats> = self
            .lanes
            .iter()
            .zip(&self.names)
            .map(|(l, n)| {
                let m = l.sim.metrics();
                let u = l.sim.user();
                let (gt, gc) = l.sim.last_gains();
                LaneStats {
                    label: l.label(),
                    names: n.clone(),
                    steps: l.sim.steps(),
                    resets: m.resets,
                    physical_m: m.physical_m,
                    virtual_m: m.virtual_m,
                    resets_per_100m: if m.physical_m > 0.0 {
                        m.resets as f64 * 100.0 / m.physical_m
                    } else {
                        0.0
                    },
                    pos: [u.phys_pos.x, u.phys_pos.y],
                    heading_deg: u.phys_heading.to_degrees(),
                    virt_pos: [u.virt_pos.x, u.virt_pos.y],
                    target: [u.target.x, u.target.y],
                    gains: [gt, gc],
                    error: l.error.clone(),
                }
            })
            .collect();
        to_js(&v)
    }

    /// The gains of the last 100 m of a lane: `[metres, g_T, g_C, ...]`.
    pub fn gains(&self, lane: usize) -> Result<js_sys::Float32Array, JsError> {
        let l = self
            .lanes
            .get(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        let flat: Vec<f32> = l.gains.iter().flatten().copied().collect();
        Ok(js_sys::Float32Array::from(&flat[..]))
    }

    /// The trace of a lane (every 10th step and every reset) as CSV.
    #[wasm_bindgen(js_name = traceCsv)]
    pub fn trace_csv(&self, lane: usize) -> Result<String, JsError> {
        let l = self
            .lanes
            .get(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        let mut s = String::with_capacity(64 * l.trace.len() + 80);
        s.push_str(rdw_core::TraceRow::CSV_HEADER);
        s.push('\n');
        for r in &l.trace {
            s.push_str(&r.csv());
            s.push('\n');
        }
        Ok(s)
    }

    /// Scenario and each lane's summary, as JSON.
    #[wasm_bindgen(js_name = resultsJson)]
    pub fn results_json(&self) -> Result<String, JsError> {
        #[derive(Serialize)]
        struct R<'a> {
            scenario: &'a Scenario,
            lanes: Vec<(String, Summary, Option<String>)>,
        }
        let lanes = self
            .lanes
            .iter()
            .map(|l| (l.label(), l.sim.summary(), l.error.clone()))
            .collect();
        serde_json::to_string_pretty(&R {
            scenario: &self.scenario,
            lanes,
        })
        .map_err(js_err)
    }
}

impl Playground {
    pub fn lane(&self, i: usize) -> Option<&Lane> {
        self.lanes.get(i)
    }
}

/// The benchmark: each controller walks `km` kilometres (physical) of the scenario.
#[wasm_bindgen]
pub struct Bench {
    lanes: Vec<Lane>,
    target_m: f64,
}

/// One controller's benchmark result.
#[derive(Serialize)]
struct BenchResult {
    label: String,
    summary: Summary,
    error: Option<String>,
}

#[wasm_bindgen]
impl Bench {
    #[wasm_bindgen(constructor)]
    pub fn new(scenario_json: &str, lanes: JsValue, km: f64) -> Result<Bench, JsError> {
        let scenario: Scenario = serde_json::from_str(scenario_json)
            .map_err(|e| JsError::new(&format!("scenario: {e}")))?;
        let names = lane_names(lanes, &scenario)?;
        let mut lanes = build_lanes(&scenario, &names)?;
        lanes.iter_mut().for_each(|l| l.sim.set_trace_stride(0));
        if !(km.is_finite() && km > 0.0) {
            return Err(JsError::new(&format!(
                "distance: must be a positive number of km, got {km}"
            )));
        }
        Ok(Bench {
            lanes,
            target_m: km * 1000.0,
        })
    }

    /// Walks up to `steps` more steps per unfinished controller; returns the progress in [0, 1].
    pub fn run(&mut self, steps: u32) -> f64 {
        for l in &mut self.lanes {
            for _ in 0..steps {
                if l.error.is_some() || l.sim.metrics().physical_m >= self.target_m {
                    break;
                }
                if let Err(e) = l.sim.step() {
                    l.error = Some(e.to_string());
                }
            }
        }
        self.progress()
    }

    pub fn progress(&self) -> f64 {
        let done: f64 = self
            .lanes
            .iter()
            .map(|l| {
                if l.error.is_some() {
                    1.0
                } else {
                    (l.sim.metrics().physical_m / self.target_m).min(1.0)
                }
            })
            .sum();
        done / self.lanes.len() as f64
    }

    pub fn done(&self) -> bool {
        self.progress() >= 1.0
    }

    /// `[{label, summary, error}, ...]`.
    pub fn results(&self) -> Result<JsValue, JsError> {
        let v: Vec<BenchResult> = self
            .lanes
            .iter()
            .map(|l| BenchResult {
                label: l.label(),
                summary: l.sim.summary(),
                error: l.error.clone(),
            })
            .collect();
        to_js(&v)
    }
}

pub use render::View;
