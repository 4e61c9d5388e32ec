//! Observers: what watches a journey subscribes to its step and reset events, so the
//! simulation walks and nothing else. The metrics, the CLI's trace, the page's trails and
//! plots are observers.

use crate::sim::User;
use crate::sim::redirector::Gains;
use glam::Vec2;

/// A reset, as it happens (before the step's move).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResetEvent {
    /// Steps walked before the reset.
    pub step: u64,
    pub pos: Vec2,
    /// The turn, degrees in [0, 360).
    pub angle_deg: f32,
    /// Whether the chosen heading was blocked, so T2F's was used.
    pub fallback: bool,
    /// What called for it.
    pub cause: ResetCause,
}

/// Why a reset was called for: the split OSP's `ResultData` keeps (total = wall + shutter +
/// user; Jeon et al. 2022), with the driven core's and separate spaces' own causes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResetCause {
    /// A step ahead would enter the buffer of a wall.
    Wall,
    /// ... of an obstacle, fixed or moving (a moving one also by touch, whatever the heading).
    Obstacle,
    /// Another user in the same room (`sim::crowd::UserRule`).
    User,
    /// The head was already within the buffer (or outside the room): the driven core only.
    Inside,
    /// Another user in another room reset, and all reset with them (OpenRDW2's separate
    /// spaces, Xu et al. 2023).
    Sync,
}

/// One step, after its move.
#[derive(Clone, Copy, Debug)]
pub struct StepEvent<'a> {
    /// Steps walked, this one included.
    pub step: u64,
    pub user: &'a User,
    /// The gains applied (after clamping).
    pub gains: Gains,
    /// Their change since the previous step.
    pub delta: Gains,
    /// Metres walked in this step, physically and virtually.
    pub physical_m: f32,
    pub virtual_m: f32,
    /// Physical metres walked so far, this step included (the metrics' total).
    pub walked_m: f64,
    /// Simulated seconds at the end of this step (turns in place included).
    pub time_s: f64,
    /// Rotation (radians) the rotation gain injected in the turn in place before this step:
    /// |virtual turn - physical turn|.
    pub rotation_injected: f32,
    /// The reset done before this step's move, if any.
    pub reset: Option<ResetEvent>,
    /// Whether the random obstacles were placed anew after this step.
    pub relayout: bool,
}

/// Something that watches a journey. Both methods default to nothing.
pub trait Observer {
    fn on_reset(&mut self, _event: &ResetEvent) {}
    fn on_step(&mut self, _event: &StepEvent) {}
}

/// No observer.
impl Observer for () {}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_reset(&mut self, e: &ResetEvent) {
        (**self).on_reset(e)
    }
    fn on_step(&mut self, e: &StepEvent) {
        (**self).on_step(e)
    }
}

/// An observer that may be absent (a trace only when one is asked for).
impl<O: Observer> Observer for Option<O> {
    fn on_reset(&mut self, e: &ResetEvent) {
        if let Some(o) = self {
            o.on_reset(e)
        }
    }
    fn on_step(&mut self, e: &StepEvent) {
        if let Some(o) = self {
            o.on_step(e)
        }
    }
}

/// One trace row: the pose and gains after a step.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TraceRow {
    pub step: u64,
    pub phys_x: f32,
    pub phys_z: f32,
    pub phys_heading_deg: f32,
    pub virt_x: f32,
    pub virt_z: f32,
    pub translation: f32,
    pub curvature: f32,
    pub reset: bool,
}

impl TraceRow {
    pub const CSV_HEADER: &'static str =
        "step,phys_x,phys_z,phys_heading_deg,virt_x,virt_z,translation,curvature,reset";

    /// The row of a step.
    pub fn of(e: &StepEvent) -> Self {
        let u = e.user;
        TraceRow {
            step: e.step,
            phys_x: u.phys_pos.x,
            phys_z: u.phys_pos.y,
            phys_heading_deg: u.phys_heading.to_degrees(),
            virt_x: u.virt_pos.x,
            virt_z: u.virt_pos.y,
            translation: e.gains.translation,
            curvature: e.gains.curvature,
            reset: e.reset.is_some(),
        }
    }

    pub fn csv(&self) -> String {
        format!(
            "{},{:.4},{:.4},{:.3},{:.4},{:.4},{:.5},{:.6},{}",
            self.step,
            self.phys_x,
            self.phys_z,
            self.phys_heading_deg,
            self.virt_x,
            self.virt_z,
            self.translation,
            self.curvature,
            self.reset as u8
        )
    }
}

/// Whether a step belongs in a trace taken every `stride` steps and at every reset (the one
/// rule of the CLI's trace file, the page's trace export and `TraceRecorder`).
pub fn traced(e: &StepEvent, stride: u64) -> bool {
    e.step.is_multiple_of(stride.max(1)) || e.reset.is_some()
}

/// Records a trace row every `stride` steps and at every reset.
#[derive(Clone, Debug, Default)]
pub struct TraceRecorder {
    stride: u64,
    rows: Vec<TraceRow>,
}

impl TraceRecorder {
    /// A recorder of every `stride`-th step (at least 1) and every reset.
    pub fn new(stride: u64) -> Self {
        TraceRecorder {
            stride: stride.max(1),
            rows: Vec::new(),
        }
    }
    /// Takes the rows recorded so far.
    pub fn take(&mut self) -> Vec<TraceRow> {
        std::mem::take(&mut self.rows)
    }
}

impl Observer for TraceRecorder {
    fn on_step(&mut self, e: &StepEvent) {
        if traced(e, self.stride) {
            self.rows.push(TraceRow::of(e));
        }
    }
}
