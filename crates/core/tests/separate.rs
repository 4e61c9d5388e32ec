//! The separate-space redirector (Xu et al. 2023; OpenRDW2 `SeparateSpace_Redirector.cs`)
//! walking OpenRDW2's three 5 x 5 rooms (tests/data/openrdw2/3_squares.txt), against S2C with
//! T2F resets, and alone.

use rdw_core::sim::crowd::CrowdSummary;
use rdw_core::{ControllerSpec, Registry, Scenario};

const SQUARES: &str = include_str!("../../../tests/data/openrdw2/3_squares.txt");

/// Resets per user per 100 virtual m over `seeds` seeds of `steps` cycles (all resets over all
/// users' virtual metres), and every seed's summary.
fn walk(c: &ControllerSpec, seeds: u64, steps: u64) -> (f64, Vec<CrowdSummary>) {
    let reg = Registry::builtin();
    let (mut resets, mut virt) = (0u64, 0.0f64);
    let mut all = Vec::new();
    for seed in 0..seeds {
        let mut s = Scenario::from_openrdw2(SQUARES).unwrap();
        s.seed = seed;
        s.steps = steps;
        s.controller = c.clone();
        let mut j = reg.crowd(&s).unwrap();
        j.run_to_stop(&mut ()).unwrap();
        let sum = j.crowd.summary();
        resets += sum.resets;
        virt += sum.virtual_m;
        all.push(sum);
    }
    (100.0 * resets as f64 / virt, all)
}

/// 10 seeds x 10,000 cycles, three users in three rooms: separate-space resets less often per
/// user per 100 virtual m than S2C with T2F resets (the figures are printed either way; with
/// `--nocapture` they show).
#[test]
fn separate_space_beats_s2c_in_three_rooms() {
    let (sep, sums) = walk(&ControllerSpec::whole("separate-space"), 10, 10_000);
    let (s2c, base) = walk(&ControllerSpec::parts("none", "t2f", "s2c"), 10, 10_000);
    let sync: u64 = sums.iter().map(|s| s.by_cause.sync).sum();
    let all: u64 = sums.iter().map(|s| s.resets).sum();
    let base_all: u64 = base.iter().map(|s| s.resets).sum();
    let vm: f64 = sums.iter().map(|s| s.virtual_m).sum();
    let base_vm: f64 = base.iter().map(|s| s.virtual_m).sum();
    println!(
        "separate-space {sep:.3} resets/user/100 virtual m ({all} resets, {sync} sync, {vm:.0} virtual m); s2c+t2f {s2c:.3} ({base_all} resets, {base_vm:.0} virtual m)"
    );
    assert!(sep.is_finite() && s2c.is_finite());
    assert!(sync > 0, "separate rooms reset together");
    assert!(sep < s2c, "separate-space {sep} vs s2c {s2c}");
}

/// Alone in a 5 x 5 room (no peers): it walks without error, resets, and every reset is a
/// wall's; the same seed gives the same figures.
#[test]
fn alone_it_walks_and_is_deterministic() {
    let reg = Registry::builtin();
    let run = || {
        let mut s =
            Scenario::from_toml("steps = 5000\n[room]\nwidth = 5.0\ndepth = 5.0\n").unwrap();
        s.controller = ControllerSpec::whole("separate-space");
        let mut j = reg.journey(&s).unwrap();
        j.run(5000, &mut ()).unwrap();
        j.summary()
    };
    let a = run();
    assert!(a.resets > 0 && a.resets == a.resets_wall, "{a:?}");
    assert_eq!(a, run());
    println!("alone: {} resets in {:.0} virtual m", a.resets, a.virtual_m);
}

/// The figures of the notes (`--ignored --nocapture`): per user per 100 virtual and per 100
/// physical m, for separate-space, S2C+T2F and CTG+S2C+T2F (a translation gain of 1.26 away
/// from the centre, to see how much of a difference the translation gain alone makes).
#[test]
#[ignore]
fn figures() {
    for c in [
        ControllerSpec::whole("separate-space"),
        ControllerSpec::parts("none", "t2f", "s2c"),
        ControllerSpec::parts("ctg", "t2f", "s2c"),
    ] {
        let (per_v, sums) = walk(&c, 10, 10_000);
        let resets: u64 = sums.iter().map(|s| s.resets).sum();
        let sync: u64 = sums.iter().map(|s| s.by_cause.sync).sum();
        let pm: f64 = sums.iter().map(|s| s.physical_m).sum();
        let vm: f64 = sums.iter().map(|s| s.virtual_m).sum();
        println!(
            "{c:?}: {per_v:.3} /100 virtual m, {:.3} /100 physical m; {resets} resets ({sync} sync), {vm:.0} virtual m, {pm:.0} physical m",
            100.0 * resets as f64 / pm
        );
    }
    // Alone in a 5 x 5 room, 5000 steps.
    let reg = Registry::builtin();
    for c in [
        ControllerSpec::whole("separate-space"),
        ControllerSpec::parts("none", "t2f", "s2c"),
    ] {
        let mut s =
            Scenario::from_toml("steps = 5000\n[room]\nwidth = 5.0\ndepth = 5.0\n").unwrap();
        s.controller = c.clone();
        let mut j = reg.journey(&s).unwrap();
        j.run(5000, &mut ()).unwrap();
        let a = j.summary();
        println!(
            "alone {c:?}: {} resets, {:.0} virtual m, {:.0} physical m",
            a.resets, a.virtual_m, a.physical_m
        );
    }
}
