//! One walk on the page: a journey plus what the views and plots show of its past (trails,
//! reset marks, the gains of the last 100 m, the trace for export), kept by an observer.

use rdw_core::{
    Journey, Observer, Registry, ResetEvent, Scenario, Sim, StepEvent, TraceRecorder, TraceRow,
    Vec2,
};
use std::collections::VecDeque;

/// Metres of walking the gain plots cover.
pub const PLOT_METRES: f32 = 100.0;
/// Trace rows kept for export (the latest ones).
pub const MAX_TRACE: usize = 200_000;
/// Steps between trace rows (plus every reset).
pub const TRACE_STRIDE: u64 = 10;

/// What the page shows of a walk's past; it watches the journey.
pub struct History {
    pub phys: VecDeque<Vec2>,
    pub virt: VecDeque<Vec2>,
    pub reset_marks: VecDeque<Vec2>,
    /// (physical metres walked, translation gain, curvature gain) per step.
    pub gains: VecDeque<[f32; 3]>,
    pub trace: VecDeque<TraceRow>,
    /// The core's trace rule; its rows move to `trace` (capped) after each walk.
    recorder: TraceRecorder,
    /// Points kept per trail (0: no trails, plots or trace: the benchmark).
    trail: usize,
}

impl Observer for History {
    fn on_reset(&mut self, e: &ResetEvent) {
        if self.trail == 0 {
            return;
        }
        self.reset_marks.push_back(e.pos);
        if self.reset_marks.len() > self.trail {
            self.reset_marks.pop_front();
        }
    }
    fn on_step(&mut self, e: &StepEvent) {
        if self.trail == 0 {
            return;
        }
        self.phys.push_back(e.user.phys_pos);
        self.virt.push_back(e.user.virt_pos);
        let d = e.walked_m as f32;
        self.gains
            .push_back([d, e.gains.translation, e.gains.curvature]);
        while self.gains.front().is_some_and(|g| g[0] < d - PLOT_METRES) {
            self.gains.pop_front();
        }
        self.recorder.on_step(e);
    }
}

pub struct Lane {
    pub journey: Journey,
    pub history: History,
    /// Why the walk stopped, if it did.
    pub error: Option<String>,
}

impl Lane {
    /// A walk of `s` (its controller included) built by `reg`; `trail` points kept per trail.
    pub fn new(reg: &Registry, s: &Scenario, trail: usize) -> Result<Lane, rdw_core::Error> {
        let journey = reg.journey(s)?;
        let p = journey.sim.user().phys_pos;
        let v = journey.sim.user().virt_pos;
        Ok(Lane {
            journey,
            history: History {
                phys: [p].into(),
                virt: [v].into(),
                reset_marks: VecDeque::new(),
                gains: VecDeque::new(),
                trace: VecDeque::new(),
                recorder: TraceRecorder::new(TRACE_STRIDE),
                trail,
            },
            error: None,
        })
    }

    pub fn sim(&self) -> &Sim {
        &self.journey.sim
    }

    /// Walks `n` steps (whatever the stop rule: the page walks on); stops at the first error.
    pub fn advance(&mut self, n: u32, trail: usize) {
        self.history.trail = trail.max(2);
        if self.error.is_none()
            && let Err(e) = self.journey.run(n as u64, &mut self.history)
        {
            self.error = Some(e.to_string());
        }
        let h = &mut self.history;
        while h.phys.len() > h.trail {
            h.phys.pop_front();
        }
        while h.virt.len() > h.trail {
            h.virt.pop_front();
        }
        h.trace.extend(h.recorder.take());
        while h.trace.len() > MAX_TRACE {
            h.trace.pop_front();
        }
    }

    /// Walks up to `n` steps toward the journey's stop rule (the benchmark).
    pub fn advance_to_stop(&mut self, n: u32) {
        if self.error.is_none()
            && let Err(e) = self.journey.advance(n as u64, &mut self.history)
        {
            self.error = Some(e.to_string());
        }
    }

    pub fn label(&self) -> String {
        self.journey.label()
    }
}
