//! Time per step in the largest room the input caps allow (`presets::largest_room`: 10,000
//! wall corners, 1,000 ten-corner pillars), with T2F resets (the heuristic: ACTG, T2F, S2C)
//! and with Vis-Poly (issue 29; goal: at most 1 ms a step):
//! `cargo run --release -p rdw-core --example worst_room [STEPS] [CONTROLLER...]`
//! (`CORNERS=n PILLARS=m` in the environment: a smaller `presets::star_room`; `SQUARE=w`: a
//! w x w m square room, for APF, whose work grows with the walls' length).
//! Prints the journey's build time, then per controller the mean and the slowest step, and
//! the mean of the steps with a reset and of those without.
use rdw_core::scenario::presets::{largest_room, star_room};
use rdw_core::*;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(2000);
    let named: Vec<&str> = args.iter().skip(2).map(String::as_str).collect();
    // The first two run by default; the others when named.
    let all = [
        ("t2f", ControllerSpec::parts("actg", "t2f", "s2c")),
        ("vis-poly", ControllerSpec::whole("vis-poly")),
        ("apf", ControllerSpec::parts("none", "apf", "apf-messinger")),
        ("arc", ControllerSpec::whole("arc")),
        ("r2g", ControllerSpec::parts("none", "r2g", "s2c")),
    ];
    for (k, (name, spec)) in all.into_iter().enumerate() {
        if (named.is_empty() && k >= 2) || (!named.is_empty() && !named.contains(&name)) {
            continue;
        }
        let t0 = Instant::now();
        let env = |k: &str| std::env::var(k).ok().map(|v| v.parse::<usize>().unwrap());
        let room = match (env("CORNERS"), env("PILLARS"), env("SQUARE")) {
            // A square room of SQUARE m (APF's pieces grow with the walls' length).
            (_, _, Some(w)) => {
                let mut s = Scenario {
                    controller: spec,
                    ..Scenario::default()
                };
                s.set_room(&format!("{w}x{w}")).unwrap();
                s
            }
            (None, None, None) => largest_room(spec),
            (c, p, None) => star_room(c.unwrap_or(10_000), p.unwrap_or(1_000), spec),
        };
        let mut j = Registry::builtin().journey(&room).unwrap();
        let build = t0.elapsed().as_secs_f64();
        let (mut reset, mut plain) = ((0u64, 0.0f64), (0u64, 0.0f64));
        let mut slowest = 0.0f64;
        for _ in 0..steps {
            let t = Instant::now();
            let info = match j.step(&mut ()) {
                Ok(info) => info,
                Err(e) => {
                    println!("{name}: refused: {e}");
                    break;
                }
            };
            let dt = t.elapsed().as_secs_f64();
            slowest = slowest.max(dt);
            let bucket = if info.reset_angle_deg.is_some() {
                &mut reset
            } else {
                &mut plain
            };
            bucket.0 += 1;
            bucket.1 += dt;
        }
        if reset.0 + plain.0 < steps {
            continue;
        }
        let ms = |(n, s): (u64, f64)| if n == 0 { 0.0 } else { s / n as f64 * 1e3 };
        println!(
            "{name}: build {build:.2} s; {steps} steps: mean {:.4} ms, slowest {:.3} ms; \
             {} resets {:.3} ms each, other steps {:.4} ms",
            (reset.1 + plain.1) / steps as f64 * 1e3,
            slowest * 1e3,
            reset.0,
            ms(reset),
            ms(plain),
        );
    }
}
