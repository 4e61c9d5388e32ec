//! A controller written in JavaScript (the page's editor), run in a Web Worker: a
//! [`JsRedirector`] whose decisions call one JS function of that worker, `decide(kind,
//! state)`, and a [`UserLane`] handle walking one lane with it. The worker's glue
//! (`www/user-worker.js`) turns `state` into the context object the user's functions read and
//! keeps their errors, NaNs and time limits; here the gains are clamped to the step's ranges
//! and the clamps counted.

use crate::lane::Lane;
use crate::rooms::Rect;
use crate::{js_err, to_js};
use rdw_core::ResetPolicy;
use rdw_core::controllers::turns::TurnToFurthest;
use rdw_core::units::{
    MAX_CURVATURE, MAX_ROTATION, MAX_TRANSLATION, MIN_ROTATION, MIN_TRANSLATION,
};
use rdw_core::{Context, Controller, ControllerSpec, Error, RAYS, Redirector, Scenario};
use serde::Serialize;
use std::cell::RefCell;
use wasm_bindgen::prelude::*;

/// The decisions, as `decide`'s first argument.
pub const TRANSLATION: u32 = 0;
pub const CURVATURE: u32 = 1;
pub const ROTATION: u32 = 2;
pub const RESET: u32 = 3;

/// Values of `state` before the rays: phys x, z, heading; virt x, z, heading; target x, z;
/// remaining; step; time (s); last g_T, g_C, g_R; turning (rad, NaN while walking);
/// reset buffer. The 60 ray distances follow when the code reads `rays`.
pub const STATE_LEN: usize = 16;

thread_local! {
    /// The worker's `decide` (one JS function: a worker runs one user controller).
    static DECIDE: RefCell<Option<js_sys::Function>> = const { RefCell::new(None) };
}

/// A decision's context as `decide`'s `state` (see `STATE_LEN`), the rays after it when `rays`.
pub(crate) fn context_state(ctx: &Context, rays: bool) -> js_sys::Float64Array {
    let u = ctx.user();
    let mut s = [0f64; STATE_LEN + RAYS];
    let head = [
        u.phys_pos.x,
        u.phys_pos.y,
        u.phys_heading,
        u.virt_pos.x,
        u.virt_pos.y,
        u.virt_heading,
        u.target.x,
        u.target.y,
        u.remaining,
    ];
    for (d, v) in s.iter_mut().zip(head) {
        *d = v as f64;
    }
    s[9] = ctx.step() as f64;
    s[10] = ctx.time_s();
    s[11] = ctx.last_translation() as f64;
    s[12] = ctx.last_curvature() as f64;
    s[13] = ctx.last_rotation() as f64;
    s[14] = ctx.turning().map_or(f64::NAN, |t| t as f64);
    s[15] = ctx.reset_buffer() as f64;
    let n = if rays {
        for (d, r) in s[STATE_LEN..].iter_mut().zip(ctx.rays()) {
            *d = *r as f64;
        }
        STATE_LEN + RAYS
    } else {
        STATE_LEN
    };
    js_sys::Float64Array::from(&s[..n])
}

/// The user's controller: each decision the code defines calls `decide`; the others are the
/// `Redirector` defaults (g_T 1, g_C 0, g_R 1, T2F).
pub struct JsRedirector {
    /// Which of translation, curvature, rotation, reset the code defines.
    has: [bool; 4],
    rays: bool,
    /// Gains out of the allowed range, clamped: translation, curvature, rotation.
    clamped: std::sync::Arc<std::sync::Mutex<[u64; 3]>>,
}

impl JsRedirector {
    fn call(&self, kind: u32, ctx: &Context) -> Result<f64, Error> {
        let state = context_state(ctx, self.rays);
        let part = |message: String| Error::Part {
            part: "your controller".into(),
            step: ctx.step(),
            message,
        };
        let r = DECIDE.with(|d| match d.borrow().as_ref() {
            None => Err(part("no controller code is loaded".into())),
            Some(f) => f
                .call2(&JsValue::NULL, &JsValue::from(kind), &state)
                .map_err(|e| {
                    part(
                        e.dyn_ref::<js_sys::Error>()
                            .map(|e| String::from(e.message()))
                            .unwrap_or_else(|| format!("{e:?}")),
                    )
                }),
        })?;
        r.as_f64()
            .filter(|v| v.is_finite())
            .ok_or_else(|| part(format!("returned {r:?}, not a finite number")))
    }

    /// `g` clamped to `lo..=hi`, counted when it was outside.
    fn clamp(&self, which: usize, g: f64, lo: f32, hi: f32) -> f32 {
        // Compared in f32, the step's type: 1.26 returned is 1.26, not beyond it.
        let g = g as f32;
        if g < lo || g > hi {
            self.clamped.lock().map(|mut n| n[which] += 1).ok();
        }
        g.clamp(lo, hi)
    }
}

impl Redirector for JsRedirector {
    fn translation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        if !self.has[0] {
            return Ok(1.0);
        }
        let g = self.call(TRANSLATION, ctx)?;
        Ok(self.clamp(0, g, MIN_TRANSLATION, MAX_TRANSLATION))
    }
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        if !self.has[1] {
            return Ok(0.0);
        }
        let g = self.call(CURVATURE, ctx)?;
        Ok(self.clamp(1, g, -MAX_CURVATURE, MAX_CURVATURE))
    }
    fn rotation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        if !self.has[2] {
            return Ok(1.0);
        }
        let g = self.call(ROTATION, ctx)?;
        Ok(self.clamp(2, g, MIN_ROTATION, MAX_ROTATION))
    }
    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        if !self.has[3] {
            return TurnToFurthest.heading(ctx);
        }
        Ok(self.call(RESET, ctx)? as f32)
    }
}

/// One lane walked by the user's controller (in the worker that holds its code).
#[wasm_bindgen]
pub struct UserLane {
    lane: Lane,
    trail: usize,
    clamped: std::sync::Arc<std::sync::Mutex<[u64; 3]>>,
    /// A run of "rank for my room": the suite's own observer of the walk (`runMetrics`).
    run: Option<rdw_suite::SuiteObserver>,
}

#[wasm_bindgen]
impl UserLane {
    /// A walk of the scenario (JSON, strict) by the code's decisions: `decide(kind, state)`
    /// (`kind` 0 translation, 1 curvature, 2 rotation, 3 reset; `state` a Float64Array, see
    /// `STATE_LEN`), `has` which of the four the code defines (`[bool; 4]`), `rays` whether
    /// it reads the ray distances; `trail` points kept (0 for a benchmark); `km`: walk to that
    /// many kilometres (the core's stop rule) instead of on and on; `run`: a run of "rank
    /// for my room" (the scenario is `Rank::jobScenario`'s, walked to its own stop rule by
    /// `advanceToStop` with the suite's observer; `runMetrics` gives its metrics).
    #[wasm_bindgen(constructor)]
    pub fn new(
        scenario_json: &str,
        decide: js_sys::Function,
        has: Vec<u8>,
        rays: bool,
        trail: usize,
        km: Option<f64>,
        run: Option<bool>,
    ) -> Result<UserLane, JsError> {
        let mut s: Scenario = serde_json::from_str(scenario_json)
            .map_err(|e| JsError::new(&format!("scenario: {e}")))?;
        s.check_format().map_err(js_err)?;
        if let Some(km) = km {
            s.distance_km = Some(km);
            s.stop().check().map_err(js_err)?;
        }
        s.controller = ControllerSpec::default();
        let mut lane = Lane::new(&crate::assets::registry(), &s, trail).map_err(js_err)?;
        let clamped = std::sync::Arc::new(std::sync::Mutex::new([0; 3]));
        let mut flags = [false; 4];
        for (f, h) in flags.iter_mut().zip(&has) {
            *f = *h != 0;
        }
        lane.journey.controller = Controller::new(
            Box::new(JsRedirector {
                has: flags,
                rays,
                clamped: clamped.clone(),
            }),
            ControllerSpec::whole("js"),
        );
        DECIDE.with(|d| *d.borrow_mut() = Some(decide));
        Ok(UserLane {
            lane,
            trail,
            clamped,
            run: run.unwrap_or(false).then(rdw_suite::SuiteObserver::default),
        })
    }

    /// The room the code walks in: `{polygon: [[x, z], ...], centre: [x, z], obstacles:
    /// [{x, z, width, depth}], bounds: [[x, z], [x, z]]}` (the context's `room`).
    pub fn room(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct Room {
            polygon: Vec<[f32; 2]>,
            centre: [f32; 2],
            obstacles: Vec<Rect>,
            bounds: [[f32; 2]; 2],
        }
        let sp = self.lane.sim().space();
        let (lo, hi) = sp.bounds();
        to_js(&Room {
            polygon: sp.boundary().iter().map(|p| [p.x, p.y]).collect(),
            centre: [sp.centre().x, sp.centre().y],
            obstacles: sp.obstacles().iter().map(Rect::of).collect(),
            bounds: [[lo.x, lo.y], [hi.x, hi.y]],
        })
    }

    /// Walks `n` steps (the page's pace); stops at the first error.
    pub fn advance(&mut self, n: u32) {
        self.lane.advance(n, self.trail);
    }

    /// Walks up to `n` steps toward the stop rule (a benchmark); the progress in [0, 1].
    #[wasm_bindgen(js_name = advanceToStop)]
    pub fn advance_to_stop(&mut self, n: u32) -> f64 {
        match &mut self.run {
            Some(obs) => self.lane.advance_to_stop_with(n, obs),
            None => self.lane.advance_to_stop(n),
        }
        if self.lane.error.is_some() {
            1.0
        } else {
            self.lane.journey.progress()
        }
    }

    /// The lane's counters (a page lane's, with the gains clamped).
    pub fn stats(&self) -> Result<JsValue, JsError> {
        let clamped = self.clamped.lock().map(|c| *c).unwrap_or([0; 3]);
        to_js(&crate::lane::LaneStats {
            clamped: Some(clamped),
            ..self.lane.stats()
        })
    }

    /// The physical trail, `[x, z, x, z, ...]`, and the reset marks after it: `{trail, resets}`.
    pub fn trail(&self) -> Result<JsValue, JsError> {
        let h = &self.lane.history;
        let flat = |it: &mut dyn Iterator<Item = &rdw_core::Vec2>| -> Vec<f32> {
            it.flat_map(|p| [p.x, p.y]).collect()
        };
        #[derive(Serialize)]
        struct T {
            trail: Vec<f32>,
            resets: Vec<f32>,
        }
        to_js(&T {
            trail: flat(&mut h.phys.iter()),
            resets: flat(&mut h.reset_marks.iter().rev().take(200)),
        })
    }

    /// The gains of the last 100 m: `[metres, g_T, g_C, ...]` (`Playground::gains` of a lane).
    pub fn gains(&self) -> js_sys::Float32Array {
        js_sys::Float32Array::from(&self.lane.gains_flat()[..])
    }

    /// The share of the steps beyond each threshold set (`Playground::beyond` of a lane).
    pub fn beyond(&self) -> Result<JsValue, JsError> {
        to_js(&self.lane.beyond())
    }

    /// A rank run's metrics (`RunRecord`'s `metrics`, the suite's rule), once walked to its stop.
    #[wasm_bindgen(js_name = runMetrics)]
    pub fn run_metrics(&self) -> Result<JsValue, JsError> {
        let obs = self
            .run
            .as_ref()
            .ok_or_else(|| JsError::new("not a rank run"))?;
        to_js(&rdw_suite::RunMetrics::of(obs))
    }

    /// The lane's summary (the benchmark's figures), as the Rust benchmark gives them.
    pub fn summary(&self) -> Result<JsValue, JsError> {
        to_js(&self.lane.sim().summary())
    }
}
