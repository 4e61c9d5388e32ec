//! Helpers of the core's unit tests: the paper's room, a walk asserting free space each step,
//! and a speed measure (the walk of every registered name is `tests/properties.rs`).

use crate::registry::Registry;
use crate::scenario::{ControllerSpec, Scenario};
use crate::sim::Journey;

/// The paper's 15 x 15 m room with 3 random 2.5 m obstacles (placed anew every 1,000 steps),
/// the open plane, `spec` deciding, `steps` long.
pub(crate) fn paper_room(spec: &ControllerSpec, steps: u64) -> Scenario {
    let mut s = Scenario {
        steps,
        controller: spec.clone(),
        ..Scenario::default()
    };
    s.obstacles.random = 3;
    s
}

/// Walks `s` step by step, asserting after each that the user stands in free space (inside
/// the room, outside every obstacle); returns the journey at its end.
pub(crate) fn walk_in_free_space(s: &Scenario) -> Journey {
    let mut j = Registry::builtin().journey(s).unwrap();
    let label = s.controller.label();
    for step in 0..s.steps {
        j.step(&mut ())
            .unwrap_or_else(|e| panic!("{label} step {step}: {e}"));
        let p = j.sim.user().phys_pos;
        let space = j.sim.space();
        assert!(space.is_free(p), "{label} step {step}: {p} not free");
        assert!(
            !space.obstacles().iter().any(|o| o.contains(p)),
            "{label} step {step}: {p} in an obstacle"
        );
    }
    assert_eq!(j.sim.steps(), s.steps);
    j
}

/// Steps per second of `s` over `n` steps after `warm_up` steps, and the journey.
pub(crate) fn steps_per_second(s: &Scenario, warm_up: u64, n: u64) -> (f64, Journey) {
    let mut j = Registry::builtin().journey(s).unwrap();
    j.run(warm_up, &mut ()).unwrap();
    let t0 = std::time::Instant::now();
    j.run(n, &mut ()).unwrap();
    (n as f64 / t0.elapsed().as_secs_f64(), j)
}

/// A `w` x `d` rectangular room centred on the origin.
pub(crate) fn rect_room(w: f32, d: f32) -> crate::geom::Space {
    crate::geom::Space::new(&crate::geom::RoomShape::Rect { width: w, depth: d }).unwrap()
}

/// Two points within 1 mm.
pub(crate) fn near(a: glam::Vec2, b: glam::Vec2) -> bool {
    (a - b).length() < 1e-3
}
