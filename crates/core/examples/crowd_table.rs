//! Resets per user per 100 virtual metres by cause, and fairness, for 1, 2 and 4 users in
//! 10 x 10 and 15 x 15 m rooms (issue 25), with the paper's heuristic and OpenRDW's user rule.
//! `cargo run --release -p rdw-core --example crowd_table [CYCLES] [SEEDS]`

use rdw_core::{Registry, Scenario};

fn main() -> Result<(), rdw_core::Error> {
    let mut args = std::env::args().skip(1);
    let cycles: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000);
    let seeds: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let reg = Registry::builtin();
    println!(
        "| room | users | controller | resets / user / 100 virtual m | wall | obstacle | user | CV of users' resets | max/min |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for side in [10.0, 15.0] {
        for users in [1, 2, 4] {
            for controller in ["heuristic", "messinger-apf"] {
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
                println!(
                    "| {side} x {side} | {users} | {controller} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.2} |",
                    mean(&|r| r.resets_per_100m_virtual),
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
