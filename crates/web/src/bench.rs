//! The `Bench` handle: the page's "run 100 km" worker walks each controller to the
//! core's stop rule.

use crate::lane::Lane;
use crate::playground::{build_lanes, lane_controllers};
use crate::{js_err, to_js};
use rdw_core::{Scenario, Summary};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// The benchmark: each controller walks the scenario to `km` kilometres (physical), the
/// core's stop rule (`Stop::Distance`).
#[wasm_bindgen]
pub struct Bench {
    lanes: Vec<Lane>,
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
        let mut scenario: Scenario = serde_json::from_str(scenario_json)
            .map_err(|e| JsError::new(&format!("scenario: {e}")))?;
        scenario.distance_km = Some(km);
        scenario.stop().check().map_err(js_err)?;
        let specs = lane_controllers(lanes, &scenario)?;
        Ok(Bench {
            lanes: build_lanes(&scenario, &specs, 0)?,
        })
    }

    /// Walks up to `steps` more steps per unfinished controller; returns the progress in [0, 1].
    pub fn run(&mut self, steps: u32) -> f64 {
        self.lanes.iter_mut().for_each(|l| l.advance_to_stop(steps));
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
                    l.journey.progress()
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
                summary: l.sim().summary(),
                error: l.error.clone(),
            })
            .collect();
        to_js(&v)
    }
}
