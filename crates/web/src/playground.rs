//! The `Playground` handle: one to four lanes walking the same scenario, which it owns.

use crate::assets;
use crate::lane::Lane;
use crate::{from_js, js_err, to_js};
use rdw_core::scenario::FixedObstacle;
use rdw_core::{ControllerSpec, Scenario, Summary};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// What the page shows of one lane each frame.
#[derive(Serialize)]
struct LaneStats {
    label: String,
    controller: ControllerSpec,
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

/// One walk, or two to four walking the same virtual path (race mode). It owns the scenario:
/// the page reads it back (`scenario()`) after every edit and keeps no copy.
#[wasm_bindgen]
pub struct Playground {
    scenario: Scenario,
    /// Each lane's controller; lane 0's is the scenario's.
    controllers: Vec<ControllerSpec>,
    lanes: Vec<Lane>,
    trail: usize,
}

pub(crate) fn lane_controllers(
    lanes: JsValue,
    s: &Scenario,
) -> Result<Vec<ControllerSpec>, JsError> {
    let specs: Vec<ControllerSpec> = if lanes.is_undefined() || lanes.is_null() {
        vec![s.controller.clone()]
    } else {
        from_js(lanes, "controllers")?
    };
    if specs.is_empty() || specs.len() > 4 {
        return Err(JsError::new(&format!(
            "controllers: 1 to 4 expected, got {}",
            specs.len()
        )));
    }
    Ok(specs)
}

pub(crate) fn build_lanes(
    s: &Scenario,
    specs: &[ControllerSpec],
    trail: usize,
) -> Result<Vec<Lane>, JsError> {
    let reg = assets::registry();
    specs
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let s = Scenario {
                controller: c.clone(),
                ..s.clone()
            };
            Lane::new(&reg, &s, trail)
                .map_err(|e| JsError::new(&format!("controller {}: {e}", i + 1)))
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
        if let Err(e) = apply(&mut lanes[i].journey.sim) {
            for l in &mut lanes[..i] {
                let _ = undo(&mut l.journey.sim);
            }
            return Err(js_err(e));
        }
    }
    Ok(())
}

#[wasm_bindgen]
impl Playground {
    /// A walk of the scenario (JSON, checked strictly) for each controller
    /// `[{translation, reset, curvature}, ...]` (default: the scenario's own; the first
    /// replaces the scenario's).
    #[wasm_bindgen(constructor)]
    pub fn new(scenario_json: &str, lanes: JsValue) -> Result<Playground, JsError> {
        let mut scenario: Scenario = serde_json::from_str(scenario_json)
            .map_err(|e| JsError::new(&format!("scenario: {e}")))?;
        scenario.check_format().map_err(js_err)?;
        let controllers = lane_controllers(lanes, &scenario)?;
        scenario.controller = controllers[0].clone();
        let trail = 10_000;
        let lanes = build_lanes(&scenario, &controllers, trail)?;
        Ok(Playground {
            scenario,
            controllers,
            lanes,
            trail,
        })
    }

    /// Walks every lane `n` steps.
    pub fn step(&mut self, n: u32) {
        let trail = self.trail;
        self.lanes.iter_mut().for_each(|l| l.advance(n, trail));
    }

    /// Starts every walk again from the scenario.
    pub fn restart(&mut self) -> Result<(), JsError> {
        self.lanes = build_lanes(&self.scenario, &self.controllers, self.trail)?;
        Ok(())
    }

    #[wasm_bindgen(js_name = laneCount)]
    pub fn lane_count(&self) -> usize {
        self.lanes.len()
    }

    /// Steps the first lane has walked since the walk started (every lane walks as many).
    pub fn steps(&self) -> u64 {
        self.lanes.first().map_or(0, |l| l.sim().summary().steps)
    }

    /// Points kept per trail.
    #[wasm_bindgen(js_name = setTrailLength)]
    pub fn set_trail_length(&mut self, n: usize) {
        self.trail = n.max(2);
    }

    /// Swaps one lane's controller (`{translation, reset, curvature}`); the walk goes on.
    #[wasm_bindgen(js_name = setController)]
    pub fn set_controller(&mut self, lane: usize, controller: JsValue) -> Result<(), JsError> {
        let spec: ControllerSpec = from_js(controller, "controller")?;
        let l = self
            .lanes
            .get_mut(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        l.journey.controller = assets::registry().controller(&spec).map_err(js_err)?;
        if lane == 0 {
            self.scenario.controller = spec.clone();
        }
        self.controllers[lane] = spec;
        Ok(())
    }

    /// Each lane's controller, `[{translation, reset, curvature}, ...]`.
    pub fn controllers(&self) -> Result<JsValue, JsError> {
        to_js(&self.controllers)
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

    /// The index of the fixed obstacle at (x, z), or -1 (the page's mouse hit test, by the
    /// core's size rule).
    #[wasm_bindgen(js_name = obstacleAt)]
    pub fn obstacle_at(&self, x: f32, z: f32) -> i32 {
        let size = self.scenario.obstacles.size;
        self.scenario
            .obstacles
            .fixed
            .iter()
            .position(|o| {
                o.obstacle(size)
                    .is_ok_and(|g| g.contains(rdw_core::Vec2::new(x, z)))
            })
            .map_or(-1, |i| i as i32)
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

    /// The fixed obstacles with `n` squares of side `size` added by the core's random
    /// placement (`RandomLayout::place`), clear of every user and of the start; not applied.
    #[wasm_bindgen(js_name = randomObstacles)]
    pub fn random_obstacles(&self, n: usize, size: f32, seed: u32) -> Result<JsValue, JsError> {
        use rand::SeedableRng;
        let space = self.scenario.space().map_err(js_err)?;
        let start = self
            .scenario
            .start
            .map(|p| rdw_core::Vec2::new(p[0], p[1]))
            .unwrap_or(space.centre());
        let mut keep: Vec<rdw_core::Vec2> =
            self.lanes.iter().map(|l| l.sim().user().phys_pos).collect();
        keep.push(start);
        let layout = rdw_core::sim::layout::RandomLayout {
            count: n,
            size,
            every: 0,
        };
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed as u64);
        let placed = layout
            .place(
                &space,
                space.obstacles(),
                &keep,
                self.scenario.reset_buffer,
                &mut rng,
            )
            .map_err(js_err)?;
        let mut out = self.scenario.obstacles.fixed.clone();
        for o in &placed.obstacles()[space.obstacles().len()..] {
            out.push(FixedObstacle::square(o.centre.x, o.centre.y, size));
        }
        to_js(&out)
    }

    /// The scenario (the page's one copy of it), through JSON so f32 fields read back as
    /// written (0.8, not 0.800000011920929).
    pub fn scenario(&self) -> Result<JsValue, JsError> {
        let text = serde_json::to_string(&self.scenario).map_err(js_err)?;
        js_sys::JSON::parse(&text).map_err(|_| JsError::new("scenario: not JSON"))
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
            .zip(&self.controllers)
            .map(|(l, c)| {
                let m = l.sim().summary();
                let u = l.sim().user();
                let (gt, gc) = l.sim().last_gains();
                LaneStats {
                    label: l.label(),
                    controller: c.clone(),
                    steps: m.steps,
                    resets: m.resets,
                    physical_m: m.physical_m,
                    virtual_m: m.virtual_m,
                    resets_per_100m: m.resets_per_100m,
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
        Ok(js_sys::Float32Array::from(&l.gains_flat()[..]))
    }

    /// Where a lane's resets happened: `{lo: [x, z], cell, nx, nz, counts, max}` (counts row
    /// by row from `lo`, x fastest; every reset since the walk started).
    #[wasm_bindgen(js_name = heatMap)]
    pub fn heat_map(&self, lane: usize) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct H<'a> {
            lo: [f32; 2],
            cell: f32,
            nx: usize,
            nz: usize,
            counts: &'a [u32],
            max: u32,
        }
        let l = self
            .lanes
            .get(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        let h = &l.history.heat;
        to_js(&H {
            lo: [h.lo.x, h.lo.y],
            cell: h.cell,
            nx: h.nx,
            nz: h.nz,
            counts: &h.counts,
            max: h.max,
        })
    }

    /// The share of a lane's steps whose gains were beyond each threshold set
    /// (`rdw_core::sim::thresholds::SETS`): `[{name, steps, translation, curvature}]`.
    pub fn beyond(&self, lane: usize) -> Result<JsValue, JsError> {
        let l = self
            .lanes
            .get(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        to_js(&l.beyond())
    }

    /// The trace of a lane (every 10th step and every reset) as CSV.
    #[wasm_bindgen(js_name = traceCsv)]
    pub fn trace_csv(&self, lane: usize) -> Result<String, JsError> {
        let l = self
            .lanes
            .get(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        let mut s = String::with_capacity(64 * l.history.trace.len() + 80);
        s.push_str(rdw_core::TraceRow::CSV_HEADER);
        s.push('\n');
        for r in &l.history.trace {
            s.push_str(&r.csv());
            s.push('\n');
        }
        Ok(s)
    }

    /// What lane `lane`'s user sees ahead in the virtual world (the first-person view, drawn
    /// by `first-person.js`): the distance (m) to the layout's nearest wall or obstacle along
    /// `columns` rays spread evenly over `fov_deg` degrees, from the left edge to the right
    /// (infinite on the open plane), then the target's bearing (radians, positive to the left)
    /// and distance: `[d_0, ..., d_{columns-1}, bearing, distance]`.
    #[wasm_bindgen(js_name = firstPerson)]
    pub fn first_person(
        &self,
        lane: usize,
        columns: usize,
        fov_deg: f32,
    ) -> Result<js_sys::Float32Array, JsError> {
        if !(1..=4096).contains(&columns) {
            return Err(JsError::new("columns: 1 to 4096"));
        }
        if !(fov_deg > 1.0 && fov_deg < 179.0) {
            return Err(JsError::new("fov_deg: between 1 and 179 degrees"));
        }
        let l = self
            .lanes
            .get(lane)
            .ok_or_else(|| JsError::new(&format!("no lane {lane}")))?;
        let u = l.sim().user();
        let layout = l.sim().world().map(|w| w.space());
        let fov = fov_deg.to_radians();
        let mut out = Vec::with_capacity(columns + 2);
        for i in 0..columns {
            let a = u.virt_heading + fov / 2.0 - fov * (i as f32 + 0.5) / columns as f32;
            out.push(layout.map_or(f32::INFINITY, |s| s.ray(u.virt_pos, a, 1e4)));
        }
        let to = u.target - u.virt_pos;
        out.push(rdw_core::geom::math::wrap_angle(
            to.y.atan2(to.x) - u.virt_heading,
        ));
        out.push(to.length());
        Ok(js_sys::Float32Array::from(&out[..]))
    }

    /// The virtual layout the lanes walk (the scenario's `virtual`), or null for the open
    /// plane: `{boundary: [[x, z], ...], obstacles: [{centre: [x, z], half: [w/2, d/2]}],
    /// start: [x, z], nodes}` (`nodes`: the roadmap's size).
    #[wasm_bindgen(js_name = virtualLayout)]
    pub fn virtual_layout(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct Rect {
            centre: [f32; 2],
            half: [f32; 2],
        }
        #[derive(Serialize)]
        struct Layout {
            boundary: Vec<[f32; 2]>,
            obstacles: Vec<Rect>,
            start: [f32; 2],
            nodes: usize,
        }
        let Some(w) = self.lanes.first().and_then(|l| l.sim().world()) else {
            return Ok(JsValue::NULL);
        };
        let space = w.space();
        to_js(&Layout {
            boundary: space.boundary().iter().map(|p| [p.x, p.y]).collect(),
            obstacles: space
                .obstacles()
                .iter()
                .map(|o| Rect {
                    centre: [o.centre.x, o.centre.y],
                    half: [o.half.x, o.half.y],
                })
                .collect(),
            start: [w.start().x, w.start().y],
            nodes: w.nodes().len(),
        })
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
            .map(|l| (l.label(), l.sim().summary(), l.error.clone()))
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
