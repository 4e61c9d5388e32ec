//! A journey: a simulation, its controller and its stop rule; what the CLI, the page and the
//! tests run. `Registry::journey` builds one from a scenario.

use crate::error::Error;
use crate::scenario::Stop;
use crate::sim::{Controller, Metrics, Observer, Sim, StepInfo, Summary};

/// A simulation with its controller and stop rule: what the CLI, the page and the tests run.
pub struct Journey {
    pub sim: Sim,
    pub controller: Controller,
    pub stop: Stop,
}

impl Journey {
    /// One step.
    pub fn step<O: Observer + ?Sized>(&mut self, obs: &mut O) -> Result<StepInfo, Error> {
        self.sim.step(self.controller.redirector(), obs)
    }
    /// `n` steps, whatever the stop rule.
    pub fn run<O: Observer + ?Sized>(&mut self, n: u64, obs: &mut O) -> Result<(), Error> {
        self.sim.run(n, self.controller.redirector(), obs)
    }
    /// Steps until the stop rule says so, at most `max` of them; returns the steps walked.
    pub fn advance<O: Observer + ?Sized>(&mut self, max: u64, obs: &mut O) -> Result<u64, Error> {
        let mut n = 0;
        while n < max && !self.done() {
            self.sim.step(self.controller.redirector(), obs)?;
            n += 1;
        }
        Ok(n)
    }
    /// Walks to the end of the journey.
    pub fn run_to_stop<O: Observer + ?Sized>(&mut self, obs: &mut O) -> Result<(), Error> {
        self.advance(u64::MAX, obs).map(|_| ())
    }
    /// Whether the stop rule is met.
    pub fn done(&self) -> bool {
        self.stop.done(self.sim.metrics())
    }
    /// How far the journey is, in [0, 1].
    pub fn progress(&self) -> f64 {
        self.stop.progress(self.sim.metrics())
    }
    pub fn summary(&self) -> Summary {
        self.sim.summary()
    }
    pub fn label(&self) -> String {
        self.controller.label()
    }
}

/// The stop rule read against a journey's metrics (the rule is plain scenario data).
impl Stop {
    /// Whether a journey with these metrics is over.
    pub fn done(&self, m: &Metrics) -> bool {
        match *self {
            Stop::Steps(n) => m.steps >= n,
            Stop::Distance { metres } => m.physical_m >= metres,
        }
    }
    /// How far the journey is, in [0, 1].
    pub fn progress(&self, m: &Metrics) -> f64 {
        let f = match *self {
            Stop::Steps(0) => 1.0,
            Stop::Steps(n) => m.steps as f64 / n as f64,
            Stop::Distance { metres } if metres <= 0.0 => 1.0,
            Stop::Distance { metres } => m.physical_m / metres,
        };
        f.clamp(0.0, 1.0)
    }
}
