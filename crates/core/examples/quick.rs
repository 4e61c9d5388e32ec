//! A quick 100 km walk: `cargo run --release -p rdw-core --example quick [OBSTACLES] [RESET] [TRANSLATION]`.
use rdw_core::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let obstacles: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(0);
    let reset = args.get(2).cloned().unwrap_or("t2f".into());
    let t = args.get(3).cloned().unwrap_or("actg".into());
    let mut s = Scenario::default();
    s.obstacles.random = obstacles;
    s.controller.reset = reset;
    s.controller.translation = t;
    let mut j = Registry::builtin().journey(&s).unwrap();
    let t0 = std::time::Instant::now();
    j.run_to_stop(&mut ()).unwrap();
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "{:?}\n{:.3}s {:.2} Msteps/s",
        j.summary(),
        dt,
        s.steps as f64 / dt / 1e6
    );
}
