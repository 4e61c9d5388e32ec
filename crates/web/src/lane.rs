//! One walk on the page: a journey plus what the views and plots show of its past (trails,
//! reset marks, the gains of the last 100 m, the trace for export), kept by an observer.

use rdw_core::sim::thresholds::SETS;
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

/// Cells along the longer side of the room in the reset heat map.
pub const HEAT_CELLS: f32 = 40.0;

/// Where the resets happened: counts on a grid over the room's bounding box.
pub struct Heat {
    pub lo: Vec2,
    /// A cell's side (m).
    pub cell: f32,
    pub nx: usize,
    pub nz: usize,
    /// Row by row from `lo` (x fastest).
    pub counts: Vec<u32>,
    pub max: u32,
}

impl Heat {
    fn new(lo: Vec2, hi: Vec2) -> Heat {
        let e = (hi - lo).max(Vec2::splat(0.05));
        let cell = (e.x.max(e.y) / HEAT_CELLS).max(0.05);
        let nx = (e.x / cell).ceil().max(1.0) as usize;
        let nz = (e.y / cell).ceil().max(1.0) as usize;
        Heat {
            lo,
            cell,
            nx,
            nz,
            counts: vec![0; nx * nz],
            max: 0,
        }
    }
    fn add(&mut self, p: Vec2) {
        let i = (((p.x - self.lo.x) / self.cell) as usize).min(self.nx - 1);
        let j = (((p.y - self.lo.y) / self.cell) as usize).min(self.nz - 1);
        let c = &mut self.counts[j * self.nx + i];
        *c += 1;
        self.max = self.max.max(*c);
    }
}

/// A lane's share of steps beyond one threshold set (`rdw_core::sim::thresholds::SETS`).
#[derive(serde::Serialize)]
pub struct Beyond {
    pub name: &'static str,
    pub steps: u64,
    pub translation: f64,
    pub curvature: f64,
}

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
    /// Every reset of the walk on a grid (the heat map).
    pub heat: Heat,
    /// Steps walked, and per threshold set (`rdw_core::sim::thresholds::SETS`) the steps whose
    /// translation and curvature gains were beyond it.
    pub steps: u64,
    pub beyond: [[u64; 2]; SETS.len()],
    /// Points kept per trail (0: no trails, plots or trace: the benchmark).
    trail: usize,
}

impl History {
    /// A history of `sim`'s walk from where it stands; `trail` points kept per trail.
    pub(crate) fn new(sim: &Sim, trail: usize) -> History {
        let (p, v) = (sim.user().phys_pos, sim.user().virt_pos);
        let (lo, hi) = sim.space().bounds();
        History {
            phys: [p].into(),
            virt: [v].into(),
            reset_marks: VecDeque::new(),
            gains: VecDeque::new(),
            trace: VecDeque::new(),
            recorder: TraceRecorder::new(TRACE_STRIDE),
            heat: Heat::new(lo, hi),
            steps: 0,
            beyond: [[0; 2]; SETS.len()],
            trail,
        }
    }

    /// Before a walk of `trail` points per trail: the length to keep.
    pub(crate) fn set_trail(&mut self, trail: usize) {
        self.trail = trail.max(2);
    }

    /// After a walk: the trails cut to their length, the trace rows moved in (capped).
    pub(crate) fn trim(&mut self) {
        while self.phys.len() > self.trail {
            self.phys.pop_front();
        }
        while self.virt.len() > self.trail {
            self.virt.pop_front();
        }
        self.trace.extend(self.recorder.take());
        while self.trace.len() > MAX_TRACE {
            self.trace.pop_front();
        }
    }

    /// The share of the steps walked whose gains were beyond each threshold set.
    pub fn beyond(&self) -> Vec<Beyond> {
        let share = |n: u64| {
            if self.steps == 0 {
                0.0
            } else {
                n as f64 / self.steps as f64
            }
        };
        SETS.iter()
            .zip(&self.beyond)
            .map(|(t, b)| Beyond {
                name: t.name,
                steps: self.steps,
                translation: share(b[0]),
                curvature: share(b[1]),
            })
            .collect()
    }

    /// The gains of the last 100 m, flat: `[metres, g_T, g_C, ...]` (the gain plots' series).
    pub fn gains_flat(&self) -> Vec<f32> {
        self.gains.iter().flatten().copied().collect()
    }
}

/// What the page reads of one walker, a lane's or a crowd's user's alike: its simulation,
/// its history, why it stopped, its label and how far it is toward the stop rule.
pub struct LaneView<'a> {
    pub sim: &'a Sim,
    pub history: &'a History,
    pub error: Option<&'a String>,
    pub label: String,
    pub progress: f64,
}

impl LaneView<'_> {
    /// The walker's counters and poses.
    pub fn stats(&self) -> LaneStats {
        let m = self.sim.summary();
        let u = self.sim.user();
        let (gt, gc) = self.sim.last_gains();
        LaneStats {
            label: self.label.clone(),
            controller: None,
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
            clamped: None,
            progress: self.progress,
            error: self.error.cloned(),
        }
    }
}

impl Observer for History {
    fn on_reset(&mut self, e: &ResetEvent) {
        if self.trail == 0 {
            return;
        }
        self.heat.add(e.pos);
        self.reset_marks.push_back(e.pos);
        if self.reset_marks.len() > self.trail {
            self.reset_marks.pop_front();
        }
    }
    fn on_step(&mut self, e: &StepEvent) {
        if self.trail == 0 {
            return;
        }
        self.steps += 1;
        for (b, t) in self.beyond.iter_mut().zip(SETS) {
            b[0] += t.translation_beyond(e.gains.translation) as u64;
            b[1] += t.curvature_beyond(e.gains.curvature) as u64;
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

/// Walks up to `n` steps toward the stop rule unless the walk already stopped; keeps the
/// first error (the lane stops there).
fn advance_keeping_error(
    journey: &mut Journey,
    error: &mut Option<String>,
    n: u32,
    obs: &mut impl Observer,
) {
    if error.is_none()
        && let Err(e) = journey.advance(n as u64, obs)
    {
        *error = Some(e.to_string());
    }
}

/// What the page shows of a lane each frame: a page lane's and "your controller"'s alike
/// (`clamped` and `controller` only where there are such).
#[derive(serde::Serialize)]
pub struct LaneStats {
    pub label: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller: Option<rdw_core::ControllerSpec>,
    pub steps: u64,
    pub resets: u64,
    pub physical_m: f64,
    pub virtual_m: f64,
    pub resets_per_100m: f64,
    pub pos: [f32; 2],
    pub heading_deg: f32,
    pub virt_pos: [f32; 2],
    pub target: [f32; 2],
    /// The last step's translation and curvature gains.
    pub gains: [f32; 2],
    /// Gains clamped to the allowed range: translation, curvature, rotation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clamped: Option<[u64; 3]>,
    /// How far the journey is toward its stop rule, in [0, 1].
    pub progress: f64,
    pub error: Option<String>,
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
        let history = History::new(&journey.sim, trail);
        Ok(Lane {
            journey,
            history,
            error: None,
        })
    }

    pub fn sim(&self) -> &Sim {
        &self.journey.sim
    }

    /// Walks `n` steps (whatever the stop rule: the page walks on); stops at the first error.
    pub fn advance(&mut self, n: u32, trail: usize) {
        self.history.set_trail(trail);
        if self.error.is_none()
            && let Err(e) = self.journey.run(n as u64, &mut self.history)
        {
            self.error = Some(e.to_string());
        }
        self.history.trim();
    }

    /// Walks up to `n` steps toward the journey's stop rule (the benchmark).
    pub fn advance_to_stop(&mut self, n: u32) {
        let Lane {
            journey,
            history,
            error,
        } = self;
        advance_keeping_error(journey, error, n, history);
    }

    /// The same with another observer of the walk (a rank run's `SuiteObserver`).
    pub fn advance_to_stop_with(&mut self, n: u32, obs: &mut impl Observer) {
        advance_keeping_error(&mut self.journey, &mut self.error, n, obs);
    }

    pub fn label(&self) -> String {
        self.journey.label()
    }

    /// What the page reads of the lane.
    pub fn view(&self) -> LaneView<'_> {
        LaneView {
            sim: self.sim(),
            history: &self.history,
            error: self.error.as_ref(),
            label: self.label(),
            progress: self.journey.progress(),
        }
    }

    /// The lane's counters and poses.
    pub fn stats(&self) -> LaneStats {
        self.view().stats()
    }

    /// The share of the steps walked whose gains were beyond each threshold set.
    pub fn beyond(&self) -> Vec<Beyond> {
        self.history.beyond()
    }

    /// The gains of the last 100 m, flat: `[metres, g_T, g_C, ...]` (the gain plots' series).
    pub fn gains_flat(&self) -> Vec<f32> {
        self.history.gains_flat()
    }
}
