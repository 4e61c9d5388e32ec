//! The driven core fed the simulated walker's poses against the simulation itself, on the
//! paper's preset (or `--controller NAME`): prints the resets of each, how many steps'
//! gains agree bit for bit, and the distances' relative difference (docs/RESULTS.md).
//!
//! `cargo run --release -p rdw-core --example driven_vs_sim [STEPS] [CONTROLLER]`

use rdw_core::sim::{Observer, ResetEvent, StepEvent};
use rdw_core::{Registry, Scenario};

#[derive(Default)]
struct Record {
    resets: Vec<(u64, u32)>,
    gains: Vec<(u32, u32)>,
}

impl Observer for Record {
    fn on_reset(&mut self, e: &ResetEvent) {
        self.resets.push((e.step, e.angle_deg.to_bits()));
    }
    fn on_step(&mut self, e: &StepEvent) {
        self.gains
            .push((e.gains.translation.to_bits(), e.gains.curvature.to_bits()));
    }
}

fn main() -> Result<(), rdw_core::Error> {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args
        .next()
        .and_then(|a| a.parse().ok())
        .unwrap_or(1_000_000);
    let name = args.next().unwrap_or_else(|| "heuristic".into());
    let reg = Registry::builtin();
    let s = Scenario {
        controller: reg.controller_spec(&name)?,
        ..Scenario::default()
    };
    let t0 = std::time::Instant::now();
    let mut j = reg.journey(&s)?;
    let mut sim = Record::default();
    j.run(steps, &mut sim)?;
    let sim_s = t0.elapsed().as_secs_f64();

    let t0 = std::time::Instant::now();
    let (mut session, mut walker) = reg.walked_session(&s)?;
    session.set_logging(false);
    let mut resets = Vec::new();
    let mut gains = Vec::new();
    for _ in 0..steps {
        let k = walker.steps();
        let w = walker.step(&mut session)?;
        if let Some(a) = w.reset_angle_deg {
            resets.push((k, a.to_bits()));
        }
        gains.push((w.translation.to_bits(), w.curvature.to_bits()));
    }
    session.update(walker.pose())?;
    let driven_s = t0.elapsed().as_secs_f64();
    let same_gains = gains.iter().zip(&sim.gains).filter(|(a, b)| a == b).count();
    let first_diff = resets.iter().zip(&sim.resets).position(|(a, b)| a != b);
    let m = j.sim.metrics();
    let c = session.driven.counts();
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    println!("{name}, the paper's preset, {steps} steps");
    println!(
        "simulation: {} resets, {:.3} km physical, {:.3} km virtual, {sim_s:.2} s",
        sim.resets.len(),
        m.physical_m / 1e3,
        m.virtual_m / 1e3
    );
    println!(
        "driven:     {} resets, {:.3} km physical, {:.3} km virtual, {driven_s:.2} s",
        c.resets,
        c.physical_m / 1e3,
        c.virtual_m / 1e3
    );
    println!(
        "resets at the same steps with the same angles: {}; gains bit for bit at {same_gains} of {steps} steps",
        match first_diff {
            None if resets.len() == sim.resets.len() => "all".to_string(),
            None => format!(
                "the first {} (counts differ)",
                resets.len().min(sim.resets.len())
            ),
            Some(i) => format!("the first {i}"),
        }
    );
    println!(
        "distances: physical {:.2e}, virtual {:.2e} relative",
        rel(c.physical_m, m.physical_m),
        rel(c.virtual_m, m.virtual_m)
    );
    Ok(())
}
