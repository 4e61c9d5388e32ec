//! The cost of `rdw_update` natively (issue 27's goal: at most 20 us with the heuristic and
//! 40 us with an RL model): the simulated person (`rdw_ffi::person`) walking the paper's room
//! at 90 Hz, one call timed at a time, so the median is an ordinary frame and the 95th
//! percentile includes the decision frames (one in nine). Criterion's own figure is the mean
//! of a call over the same walk.
//!
//! `cargo bench -p rdw-ffi --bench update` (docs/RESULTS.md, "C ABI cost")

use criterion::{Criterion, criterion_group};
use rdw_ffi::person::Person;
use rdw_ffi::*;
use std::ffi::CString;
use std::time::{Duration, Instant};

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Walk {
    h: RdwSession,
    p: Person,
}

impl Walk {
    fn new(controller: &str, model: Option<&str>) -> Walk {
        let onnx = model.map(|m| std::fs::read(root().join(m)).expect("model"));
        let (ptr, len) = onnx
            .as_ref()
            .map_or((std::ptr::null(), 0), |b| (b.as_ptr(), b.len()));
        let (room, c) = (CString::new("").unwrap(), CString::new(controller).unwrap());
        let mut h = 0;
        // SAFETY: valid strings, bytes and out pointer.
        let rc = unsafe {
            rdw_session_new(
                room.as_ptr(),
                c.as_ptr(),
                ptr,
                len,
                std::ptr::null(),
                &mut h,
            )
        };
        assert_eq!(rc, RDW_OK);
        rdw_set_logging(h, 0);
        Walk {
            h,
            p: Person::default(),
        }
    }
    /// One call, timed.
    fn frame(&mut self) -> Duration {
        self.timed().0
    }
    /// One call, timed, and whether it made a decision.
    fn timed(&mut self) -> (Duration, bool) {
        let (t, x, z, yaw) = self.p.pose();
        let mut f = RdwFrame::default();
        let t0 = Instant::now();
        // SAFETY: a valid out pointer.
        let rc = unsafe { rdw_update(self.h, t, x, z, yaw, &mut f) };
        let d = t0.elapsed();
        assert_eq!(rc, RDW_OK);
        let resetting = f.reset == RDW_RESET_DUE || f.reset == RDW_RESET_TURNING;
        self.p.react(resetting, f.reset_turn, f.world.rotation);
        (d, f.decision != RDW_DECISION_NONE)
    }
}

/// (label, controller spec, ONNX bytes' file): the heuristic, a curvature model in its slot
/// and a joint model given as bytes (our MLP loops), and the curvature model in tract.
const CASES: [(&str, &str, Option<&str>); 4] = [
    ("heuristic", "heuristic", None),
    (
        "rl-curvature (MLP, in the heuristic)",
        "",
        Some("models/rl-curvature.onnx"),
    ),
    ("rl-joint (MLP)", "", Some("models/rl-joint.onnx")),
    (
        "rl-curvature (tract)",
        "actg,t2f,rl-tract:../../models/rl-curvature.onnx",
        None,
    ),
];

/// Median, 95th percentile and max of single calls over 10 minutes of walking (54,000 frames).
fn percentiles() {
    for (name, controller, model) in CASES {
        let mut w = Walk::new(controller, model);
        for _ in 0..900 {
            w.frame();
        }
        let calls: Vec<(f64, bool)> = (0..54_000)
            .map(|_| {
                let (d, decided) = w.timed();
                (d.as_secs_f64() * 1e6, decided)
            })
            .collect();
        let mut d: Vec<f64> = calls.iter().map(|c| c.0).collect();
        d.sort_by(f64::total_cmp);
        let q = |p: f64| d[((d.len() - 1) as f64 * p) as usize];
        let mut dd: Vec<f64> = calls.iter().filter(|c| c.1).map(|c| c.0).collect();
        dd.sort_by(f64::total_cmp);
        let decision_median = dd[dd.len() / 2];
        let mut c = RdwCounts::default();
        // SAFETY: a valid out pointer.
        unsafe { rdw_counts(w.h, &mut c) };
        println!(
            "rdw_update {name}: median {:.2} us, p95 {:.2} us, p99 {:.2} us, max {:.1} us over {} calls ({} decisions, median {:.2} us; {} resets)",
            q(0.5),
            q(0.95),
            q(0.99),
            d[d.len() - 1],
            d.len(),
            c.walks,
            decision_median,
            c.resets
        );
    }
}

fn bench(c: &mut Criterion) {
    for (name, controller, model) in CASES {
        let mut w = Walk::new(controller, model);
        c.bench_function(&format!("rdw_update {name}"), |b| {
            b.iter_custom(|n| (0..n).map(|_| w.frame()).sum())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    targets = bench
}

fn main() {
    percentiles();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
