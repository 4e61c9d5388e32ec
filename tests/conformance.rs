//! Conformance with the paper's qualitative results (kept apart from unit tests, as tract
//! keeps its conformance suites): 100 km journeys on the paper's preset, fixed seeds.

use rdw_core::Scenario;
use rdw_tests::journey;

fn resets(translation: &str, reset: &str, obstacles: usize, seed: u64) -> u64 {
    let mut s = Scenario {
        seed,
        ..Scenario::default()
    };
    s.obstacles.random = obstacles;
    s.controller.translation = translation.into();
    s.controller.reset = reset.into();
    let mut j = journey(&s).unwrap();
    j.run_to_stop(&mut ()).unwrap();
    j.summary().resets
}

#[test]
fn heuristic_no_obstacles_is_near_the_papers_3994() {
    let r = resets("actg", "t2f", 0, 1) as f64;
    assert!((r / 3994.0 - 1.0).abs() < 0.25, "{r} resets per 100 km");
}

#[test]
fn resets_grow_with_obstacles() {
    let r: Vec<u64> = (0..=3).map(|n| resets("actg", "t2f", n, 2)).collect();
    assert!(r.windows(2).all(|w| w[1] > w[0]), "{r:?}");
    assert!(
        r[3] as f64 > 1.6 * r[0] as f64,
        "{r:?}: the paper roughly doubles"
    );
}

#[test]
fn t2f_beats_t2c_with_three_obstacles() {
    for t in ["ctg", "actg"] {
        let (t2c, t2f) = (resets(t, "t2c", 3, 3), resets(t, "t2f", 3, 3));
        assert!(t2f < t2c, "{t}: T2F {t2f} vs T2C {t2c}");
    }
}
