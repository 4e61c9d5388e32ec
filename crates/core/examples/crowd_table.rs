//! Resets per user per 100 virtual metres by cause, and fairness, for 1, 2 and 4 users in
//! 10 x 10 and 15 x 15 m rooms (issue 25) under OpenRDW's user rule: the paper's heuristic, the
//! APF methods alone and their user-aware versions.
//! `cargo run --release -p rdw-core --example crowd_table [CYCLES] [SEEDS]`

use rdw_core::{Registry, Scenario};

fn main() -> Result<(), rdw_core::Error> {
    let mut args = std::env::args().skip(1);
    let cycles: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000);
    let seeds: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let reg = Registry::builtin();
    println!(
        "| room | users | controller | resets / user / 100 virtual m [95 % CI over seeds] | wall | obstacle | user | CV of users' resets | max/min |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for side in [10.0, 15.0] {
        for users in [1, 2, 4] {
            for controller in [
                "heuristic",
                "messinger-apf",
                "messinger-apf-users",
                "thomas-apf",
                "thomas-apf-users",
                "dynamic-apf",
            ] {
                let mut rows = Vec::new();
                for seed in 1..=seeds {
                    let mut s = Scenario::from_toml(&format!(
                        "steps = {cycles}\nseed = {seed}\n[room]\nwidth = {side}\ndepth = {side}\n[crowd]\ncount = {users}\n"
                    ))?;
                    s.controller = reg.controller_spec(controller)?;
                    let mut c = reg.crowd(&s)?;
                    c.run_to_stop(&mut ())?;
                    rows.push(c.crowd.summary());
                }
                let mean = |f: &dyn Fn(&rdw_core::sim::crowd::CrowdSummary) -> f64| {
                    rows.iter().map(f).sum::<f64>() / rows.len() as f64
                };
                // A 95 % interval of the mean over seeds (normal approximation).
                let m = mean(&|r| r.resets_per_100m_virtual);
                let var = rows
                    .iter()
                    .map(|r| (r.resets_per_100m_virtual - m) * (r.resets_per_100m_virtual - m))
                    .sum::<f64>()
                    / (rows.len().max(2) - 1) as f64;
                let half = 1.96 * (var / rows.len() as f64).sqrt();
                println!(
                    "| {side} x {side} | {users} | {controller} | {:.2} [{:.2}, {:.2}] | {:.2} | {:.2} | {:.2} | {:.3} | {:.2} |",
                    m,
                    m - half,
                    m + half,
                    mean(&|r| r.wall_per_100m_virtual),
                    mean(&|r| r.obstacle_per_100m_virtual),
                    mean(&|r| r.user_per_100m_virtual),
                    mean(&|r| r.resets_cv),
                    mean(&|r| r.resets_max_over_min.unwrap_or(f64::NAN)),
                );
            }
        }
    }
    Ok(())
}
