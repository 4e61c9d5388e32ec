//! One walk on the page: a `Sim` plus what the views and plots show of its past (trails,
//! reset marks, the gains of the last 100 m, the trace for export).

use crate::assets;
use rdw_core::{Scenario, Sim, TraceRow, Vec2};
use std::collections::VecDeque;

/// Metres of walking the gain plots cover.
pub const PLOT_METRES: f32 = 100.0;
/// Trace rows kept for export (the latest ones).
pub const MAX_TRACE: usize = 200_000;
/// Steps between trace rows (plus every reset).
pub const TRACE_STRIDE: u64 = 10;

pub struct Lane {
    pub sim: Sim,
    pub phys: VecDeque<Vec2>,
    pub virt: VecDeque<Vec2>,
    pub reset_marks: VecDeque<Vec2>,
    /// (physical metres walked, translation gain, curvature gain) per step.
    pub gains: VecDeque<[f32; 3]>,
    pub trace: VecDeque<TraceRow>,
    /// Why the walk stopped, if it did.
    pub error: Option<String>,
}

impl Lane {
    pub fn new(s: &Scenario, names: &[String; 3]) -> Result<Lane, rdw_core::Error> {
        let mut sim = Sim::new(
            s,
            assets::path(&s.path)?,
            assets::controller(&names[0], &names[1], &names[2])?,
        )?;
        sim.set_trace_stride(TRACE_STRIDE);
        let p = sim.user().phys_pos;
        let v = sim.user().virt_pos;
        Ok(Lane {
            sim,
            phys: [p].into(),
            virt: [v].into(),
            reset_marks: VecDeque::new(),
            gains: VecDeque::new(),
            trace: VecDeque::new(),
            error: None,
        })
    }

    /// Walks `n` steps, keeping at most `trail` points per trail; stops at the first error.
    pub fn advance(&mut self, n: u32, trail: usize) {
        for _ in 0..n {
            if self.error.is_some() {
                break;
            }
            match self.sim.step() {
                Ok(info) => {
                    let u = *self.sim.user();
                    if info.reset_angle_deg.is_some() {
                        self.reset_marks.push_back(u.phys_pos);
                        if self.reset_marks.len() > trail {
                            self.reset_marks.pop_front();
                        }
                    }
                    self.phys.push_back(u.phys_pos);
                    self.virt.push_back(u.virt_pos);
                    let d = self.sim.metrics().physical_m as f32;
                    self.gains.push_back([d, info.translation, info.curvature]);
                    while self.gains.front().is_some_and(|g| g[0] < d - PLOT_METRES) {
                        self.gains.pop_front();
                    }
                }
                Err(e) => self.error = Some(e.to_string()),
            }
        }
        while self.phys.len() > trail.max(2) {
            self.phys.pop_front();
        }
        while self.virt.len() > trail.max(2) {
            self.virt.pop_front();
        }
        self.trace.extend(self.sim.take_trace());
        while self.trace.len() > MAX_TRACE {
            self.trace.pop_front();
        }
    }

    pub fn label(&self) -> String {
        self.sim.controller().label()
    }
}
