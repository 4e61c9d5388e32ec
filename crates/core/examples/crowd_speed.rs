//! Rough crowd speed (the criterion bench is `benches/crowd.rs`).
use rdw_core::{Registry, Scenario};
fn main() -> Result<(), rdw_core::Error> {
    let reg = Registry::builtin();
    let only = std::env::args().nth(1);
    for c in ["none/t2f/s2c", "none/apf/apf-messinger"] {
        if only.as_deref().is_some_and(|o| !c.contains(o)) {
            continue;
        }
        let p: Vec<&str> = c.split('/').collect();
        let ub = std::env::var("UB").unwrap_or("0.5".into());
        let mut s = Scenario::from_toml(&format!(
            "steps = 200000\n[room]\nwidth = 10.0\ndepth = 10.0\n[crowd]\ncount = 4\nuser_buffer = {ub}\n"
        ))?;
        s.controller = rdw_core::ControllerSpec::parts(p[0], p[1], p[2]);
        let mut j = reg.crowd(&s)?;
        let t = std::time::Instant::now();
        j.run_to_stop(&mut ())?;
        let dt = t.elapsed().as_secs_f64();
        println!("{c}: {:.0} user-steps/s (4 users)", 4.0 * 200000.0 / dt);
        if only.is_some() {
            continue;
        }
        let mut one = s.clone();
        one.crowd.count = 1;
        one.steps = 800_000;
        let mut j = reg.journey(&one)?;
        let t = std::time::Instant::now();
        j.run_to_stop(&mut ())?;
        println!(
            "{c}: {:.0} steps/s (one user, journey)",
            800000.0 / t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
