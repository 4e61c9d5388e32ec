//! Fuzzing the parsers a user feeds, from stable Rust with proptest: scenario TOML (room files
//! are scenario files), recorded-walk CSV. Each input is mutated from a real one; whatever it
//! becomes, parsing and building a journey from it must return a value or a one-line error,
//! never panic or hang. `RDW_FUZZ_CASES=N` runs longer than the CI budget (256 each).
//! The page's URL scenario and ONNX bytes are fuzzed in crates/web and crates/policy, the
//! trainer's checkpoints in crates/train.

use proptest::prelude::*;
use rdw_core::Scenario;
use rdw_core::sim::path::{legs_from_positions, parse_positions_csv};

fn cases() -> u32 {
    std::env::var("RDW_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

/// The golden scenario files, the seeds of the mutations.
fn seeds() -> Vec<String> {
    let dir = std::path::Path::new(
        &std::env::var("CARGO_MANIFEST_DIR").expect("cargo test sets CARGO_MANIFEST_DIR"),
    )
    .join("scenarios");
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    v.sort();
    v
}

/// One edit of a text: cut it, insert a token, replace a number, or flip a byte.
#[derive(Clone, Debug)]
enum Edit {
    Truncate(usize),
    Insert(usize, &'static str),
    Number(usize, &'static str),
    Byte(usize, u8),
}

const TOKENS: [&str; 16] = [
    "=",
    "[",
    "]",
    "\"",
    "\n",
    "nan",
    "inf",
    "-1",
    "1e30",
    "[[obstacles.fixed]]\nx = 0\nz = 0\n",
    "[room]\nshape = \"polygon\"\npolygon = [[0,0],[1,1],[0,1],[1,0]]\n",
    "random = 60\n",
    "\u{feff}",
    "start = [1e9, 0, 0]\n",
    "format = 7\n",
    "distance_km = -3\n",
];
const NUMBERS: [&str; 10] = [
    "0",
    "-0.5",
    "1e38",
    "nan",
    "-inf",
    "18446744073709551615",
    "0.0001",
    "99999",
    "3",
    "1e-40",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), prop::sample::select(TOKENS.to_vec()))
            .prop_map(|(i, t)| Edit::Insert(i, t)),
        (any::<usize>(), prop::sample::select(NUMBERS.to_vec()))
            .prop_map(|(i, n)| Edit::Number(i, n)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Byte(i, b)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let at = |i: usize, len: usize| if len == 0 { 0 } else { i % (len + 1) };
        match e {
            Edit::Truncate(i) => b.truncate(at(*i, b.len())),
            Edit::Insert(i, t) => {
                let k = at(*i, b.len());
                b.splice(k..k, t.bytes());
            }
            Edit::Number(i, n) => {
                // Replace the digits run at or after position i.
                let k = at(*i, b.len());
                if let Some(s) = (k..b.len()).find(|&j| b[j].is_ascii_digit()) {
                    let e = (s..b.len())
                        .find(|&j| !(b[j].is_ascii_digit() || b[j] == b'.'))
                        .unwrap_or(b.len());
                    b.splice(s..e, n.bytes());
                }
            }
            Edit::Byte(i, v) => {
                if !b.is_empty() {
                    let k = i % b.len();
                    b[k] = *v;
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn scenario_toml_never_panics(k in 0usize..64, edits in prop::collection::vec(edit(), 1..6)) {
        let all = seeds();
        let text = apply(&all[k % all.len()], &edits);
        if let Ok(mut s) = Scenario::from_toml(&text) {
            s.steps = s.steps.min(300);
            s.distance_km = None;
            match rdw_tests::journey(&s) {
                Ok(mut j) => { let _ = j.run_to_stop(&mut ()); }
                Err(e) => prop_assert!(!e.to_string().contains('\n'), "{e}"),
            }
        }
    }

    #[test]
    fn replay_csv_never_panics(lines in prop::collection::vec(
        (prop::sample::select(NUMBERS.to_vec()), prop::sample::select(vec![",", ";", ", ", ",,", ""]), prop::sample::select(NUMBERS.to_vec())), 0..40),
        bom in any::<bool>()) {
        let mut text = if bom { String::from("\u{feff}") } else { String::new() };
        for (a, sep, b) in &lines {
            text.push_str(&format!("{a}{sep}{b}\n"));
        }
        match parse_positions_csv("walk.csv", &text) {
            Ok(pts) => {
                let legs = legs_from_positions(&pts);
                prop_assert!(legs.iter().all(|l| l.distance.is_finite() && l.turn.is_finite()));
            }
            Err(e) => prop_assert!(e.to_string().starts_with("walk.csv"), "{e}"),
        }
    }
}
