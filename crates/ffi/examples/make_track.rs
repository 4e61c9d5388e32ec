//! A development head track for the C, C# and Python checks until the committed 90 Hz track
//! (`tests/data/head-track.csv`) is there: the simulated person of `rdw_ffi::person` in the
//! paper's room with the heuristic. Writes `t,x,z,yaw` rows (f64 t, f32 x z yaw, each the
//! shortest decimal that reads back to the same bits).
//!
//! `cargo run --release -p rdw-ffi --example make_track -- OUT.csv [SECONDS]`

use rdw_core::sim::driven::{HeadPose, ResetPhase};
use rdw_ffi::person::{HZ, Person};
use rdw_ffi::session::{Build, build};
use std::fmt::Write;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args.first().expect("usage: make_track OUT.csv [SECONDS]");
    let seconds: f64 = args.get(1).map_or(120.0, |s| s.parse().expect("SECONDS"));
    let Ok(mut s) = build(&Build {
        room: "",
        controller: "heuristic",
        policy: None,
        policy_name: "policy.onnx",
        reset_buffer: None,
        thresholds: None,
        seed: None,
    }) else {
        panic!("the paper's room builds")
    };
    let mut p = Person::default();
    let mut text = String::from("t,x,z,yaw\n");
    let n = (seconds * HZ) as u64;
    for _ in 0..n {
        let (t, x, z, yaw) = p.pose();
        writeln!(text, "{t},{x},{z},{yaw}").unwrap();
        let f = s
            .update(HeadPose::new(t, x, z, yaw))
            .unwrap_or_else(|e| panic!("t = {t}: {e}"));
        let resetting = matches!(f.reset, ResetPhase::Due | ResetPhase::Turning);
        p.react(resetting, f.reset_turn.unwrap_or(0.0), f.transform.rotation);
    }
    std::fs::write(out, text).unwrap_or_else(|e| panic!("{out}: {e}"));
    let c = s.driven.counts();
    eprintln!(
        "make_track: {n} poses, {:.1} m, {} resets, {} turn ticks -> {out}",
        c.physical_m, c.resets, c.turn_ticks
    );
}
