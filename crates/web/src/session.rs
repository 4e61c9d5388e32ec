//! The `XrSession` handle: the core's driven session (`rdw_core::sim::Session`) for the
//! page's VR mode, built from the page's scenario as the other handles are, each method a
//! one-line forward. "Your controller" runs in a worker, which cannot answer within a
//! frame: in VR its gains apply one decision late ([`LateJs`]: each decision posts its
//! context to the worker and returns the worker's last answer), and the log records the
//! gains applied.

use crate::rooms::Rect;
use crate::user::context_state;
use crate::{js_err, to_js};
use rdw_core::controllers::turns::TurnToFurthest;
use rdw_core::sim::Session;
use rdw_core::sim::driven::{HeadPose, WorldTransform};
use rdw_core::units::{
    MAX_CURVATURE, MAX_ROTATION, MAX_TRANSLATION, MIN_ROTATION, MIN_TRANSLATION,
};
use rdw_core::{Context, Controller, ControllerSpec, Error, Redirector, ResetPolicy, Scenario};
use serde::Serialize;
use std::cell::RefCell;
use std::sync::{Arc, Mutex};
use wasm_bindgen::prelude::*;

thread_local! {
    /// Posts a decision's context to "your controller"'s worker: `post(kind, state)`.
    static POST: RefCell<Option<js_sys::Function>> = const { RefCell::new(None) };
}

/// The worker's last answers (translation, curvature, rotation) and the clamps counted.
#[derive(Clone, Copy, Debug)]
struct Answers {
    gains: [f32; 3],
    clamped: [u64; 3],
}

/// "Your controller" in VR: a decision posts its context and returns the last answer the
/// worker gave for that decision (g_T 1, g_C 0, g_R 1 before the first), clamped to the
/// step's ranges. A reset cannot wait for a worker, so it is T2F's.
pub struct LateJs {
    has: [bool; 4],
    rays: bool,
    answers: Arc<Mutex<Answers>>,
}

impl LateJs {
    fn ask(&self, kind: u32, ctx: &Context) -> f32 {
        if !self.has[kind as usize] {
            return [1.0, 0.0, 1.0][kind as usize];
        }
        let state = context_state(ctx, self.rays);
        // A worker gone is the page's to report; the walk goes on with the last answer.
        POST.with(|p| {
            if let Some(f) = p.borrow().as_ref() {
                let _ = f.call2(&JsValue::NULL, &JsValue::from(kind), &state);
            }
        });
        self.answers
            .lock()
            .map(|a| a.gains[kind as usize])
            .unwrap_or([1.0, 0.0, 1.0][kind as usize])
    }
}

impl Redirector for LateJs {
    fn translation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(self.ask(crate::user::TRANSLATION, ctx))
    }
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(self.ask(crate::user::CURVATURE, ctx))
    }
    fn rotation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(self.ask(crate::user::ROTATION, ctx))
    }
    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        TurnToFurthest.heading(ctx)
    }
}

/// A room or layout for the page's renderer: the outline and the obstacles.
#[derive(Serialize)]
struct Outline {
    polygon: Vec<[f32; 2]>,
    obstacles: Vec<Rect>,
}

fn outline(sp: &rdw_core::Space) -> Outline {
    Outline {
        polygon: sp.boundary().iter().map(|p| [p.x, p.y]).collect(),
        obstacles: sp.obstacles().iter().map(Rect::of).collect(),
    }
}

/// The page's VR session.
#[wasm_bindgen]
pub struct XrSession {
    s: Session,
    /// The scenario's physical start: x, z, heading (the alignment's anchor).
    start: [f32; 3],
    layout: Option<Outline>,
    late: Option<Arc<Mutex<Answers>>>,
}

fn pose(t: f64, x: f32, z: f32, yaw: f32) -> HeadPose {
    HeadPose::new(t, x, z, yaw)
}

#[wasm_bindgen]
impl XrSession {
    /// A session of the scenario (JSON, strict; the page's `scenarioJson`) with its
    /// controller (every registered one, `rl:` models the page loaded). With `post`, "your
    /// controller" instead: `post(kind, state)` is called at each decision the code defines
    /// (`has`, as `UserLane`'s), and `answer` gives the worker's reply.
    #[wasm_bindgen(constructor)]
    pub fn new(
        scenario_json: &str,
        post: Option<js_sys::Function>,
        has: Option<Vec<u8>>,
        rays: Option<bool>,
    ) -> Result<XrSession, JsError> {
        let s: Scenario = serde_json::from_str(scenario_json)
            .map_err(|e| JsError::new(&format!("scenario: {e}")))?;
        s.check_format().map_err(js_err)?;
        let reg = crate::assets::registry();
        let sim = reg.sim(&s).map_err(js_err)?;
        let u = sim.user();
        let start = [u.phys_pos.x, u.phys_pos.y, u.phys_heading];
        let layout = sim.world().map(|w| outline(w.space()));
        let mut session = reg.session(&s).map_err(js_err)?;
        let mut late = None;
        if let Some(post) = post {
            let mut flags = [false; 4];
            for (f, h) in flags.iter_mut().zip(has.unwrap_or_default()) {
                *f = h != 0;
            }
            let answers = Arc::new(Mutex::new(Answers {
                gains: [1.0, 0.0, 1.0],
                clamped: [0; 3],
            }));
            session.controller = Controller::new(
                Box::new(LateJs {
                    has: flags,
                    rays: rays.unwrap_or(false),
                    answers: answers.clone(),
                }),
                ControllerSpec::whole("js"),
            );
            POST.with(|p| *p.borrow_mut() = Some(post));
            late = Some(answers);
        }
        Ok(XrSession {
            s: session,
            start,
            layout,
            late,
        })
    }

    /// One measured head pose in the room's frame (t s, x, z m, yaw rad CCW from +x): the
    /// frame (`rdw_core::sim::driven::Frame`).
    pub fn update(&mut self, t: f64, x: f32, z: f32, yaw: f32) -> Result<JsValue, JsError> {
        to_js(&self.s.update(pose(t, x, z, yaw)).map_err(js_err)?)
    }

    /// Re-anchors at this pose (WebXR's reference-space `reset`, a pause).
    pub fn resync(&mut self, t: f64, x: f32, z: f32, yaw: f32) -> Result<(), JsError> {
        self.s.resync(pose(t, x, z, yaw)).map_err(js_err)
    }

    /// The app's next virtual waypoint, or none (both absent).
    #[wasm_bindgen(js_name = setTarget)]
    pub fn set_target(&mut self, x: Option<f32>, z: Option<f32>) -> Result<(), JsError> {
        let t = x.zip(z).map(|(x, z)| rdw_core::Vec2::new(x, z));
        self.s.set_target(t).map_err(js_err)
    }

    /// The session log as JSON (`Session::log_text`).
    #[wasm_bindgen(js_name = logJson)]
    pub fn log_json(&self) -> Result<String, JsError> {
        self.s.log_text(true).map_err(js_err)
    }

    /// The session log as CSV.
    #[wasm_bindgen(js_name = logCsv)]
    pub fn log_csv(&self) -> Result<String, JsError> {
        self.s.log_text(false).map_err(js_err)
    }

    /// The virtual track in the recorded-walk format (`--path replay:`).
    #[wasm_bindgen(js_name = virtualTrack)]
    pub fn virtual_track(&self) -> String {
        self.s.virtual_track_csv()
    }

    /// The counters (`rdw_core::sim::driven::Counts`), with the resets per 100 m.
    pub fn counts(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct C {
            #[serde(flatten)]
            counts: rdw_core::sim::driven::Counts,
            resets_per_100m: f64,
            clamped: Option<[u64; 3]>,
        }
        let c = *self.s.driven.counts();
        to_js(&C {
            counts: c,
            resets_per_100m: c.resets_per_100m(),
            clamped: self
                .late
                .as_ref()
                .and_then(|a| a.lock().ok().map(|a| a.clamped)),
        })
    }

    /// The world transform's `XRRigidTransform`: `[x, y, z, qx, qy, qz, qw]` for
    /// `getOffsetReferenceSpace` of the room's space (`WorldTransform::webxr_offset`).
    #[wasm_bindgen(js_name = webxrOffset)]
    pub fn webxr_offset(&self) -> Vec<f32> {
        flat(self.s.driven.transform().webxr_offset())
    }

    /// The scenario's physical start `[x, z, heading]`: where the head is placed when the
    /// room is aligned by standing there.
    pub fn start(&self) -> Vec<f32> {
        self.start.to_vec()
    }

    /// The physical room: `{polygon, obstacles}` (the renderer's boundary).
    pub fn room(&self) -> Result<JsValue, JsError> {
        to_js(&outline(self.s.driven.space()))
    }

    /// The virtual layout `{polygon, obstacles}`, or null on the open plane.
    pub fn layout(&self) -> Result<JsValue, JsError> {
        to_js(&self.layout)
    }

    /// The reset buffer (m).
    #[wasm_bindgen(js_name = resetBuffer)]
    pub fn reset_buffer(&self) -> f32 {
        self.s.driven.reset_buffer()
    }

    /// The virtual target now `[x, z]`.
    pub fn target(&self) -> Vec<f32> {
        let t = self.s.driven.user().target;
        vec![t.x, t.y]
    }

    /// Whether the controller is "your controller", one decision late.
    #[wasm_bindgen(js_name = isLate)]
    pub fn is_late(&self) -> bool {
        self.late.is_some()
    }

    /// The worker's answer to decision `kind` (0 translation, 1 curvature, 2 rotation): it
    /// holds from the next decision of that kind, clamped to the step's range and counted.
    pub fn answer(&mut self, kind: u32, value: f64) -> Result<(), JsError> {
        let late = self
            .late
            .as_ref()
            .ok_or_else(|| JsError::new("answer: the session's controller is not yours"))?;
        let (lo, hi) = match kind {
            0 => (MIN_TRANSLATION, MAX_TRANSLATION),
            1 => (-MAX_CURVATURE, MAX_CURVATURE),
            2 => (MIN_ROTATION, MAX_ROTATION),
            _ => return Err(JsError::new(&format!("answer: kind {kind}: 0, 1 or 2"))),
        };
        if !value.is_finite() {
            return Err(JsError::new(&format!(
                "answer: {value} is not a finite number"
            )));
        }
        let g = value as f32;
        let mut a = late.lock().map_err(|_| JsError::new("answer: poisoned"))?;
        if g < lo || g > hi {
            a.clamped[kind as usize] += 1;
        }
        a.gains[kind as usize] = g.clamp(lo, hi);
        Ok(())
    }

    /// `XRRigidTransform` `[x, y, z, qx, qy, qz, qw]` for a space whose poses are those of
    /// its base seen through the transform (`rotation` rad CCW, then `(x, z)` m): the room's
    /// alignment to the headset's floor space.
    #[wasm_bindgen(js_name = offsetOf)]
    pub fn offset_of(rotation: f32, x: f32, z: f32) -> Vec<f32> {
        flat(
            WorldTransform {
                rotation,
                translation: rdw_core::Vec2::new(x, z),
            }
            .webxr_offset(),
        )
    }
}

fn flat((p, q): ([f32; 3], [f32; 4])) -> Vec<f32> {
    p.into_iter().chain(q).collect()
}

impl Drop for XrSession {
    fn drop(&mut self) {
        if self.late.is_some() {
            POST.with(|p| *p.borrow_mut() = None);
        }
    }
}
