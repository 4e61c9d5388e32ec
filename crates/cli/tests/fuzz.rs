//! Bounded, seeded fuzzing of what a hostile file can reach (issue 29): the suite-file reader
//! and `verify` over mutated results files. Each case must end in one of two ways: a one-line
//! error naming a field (the CLI's exit 2), or a suite that builds and walks / a result that
//! verifies and says exactly what the original said. Never a panic. A fixed seed and count keep
//! it deterministic and under a minute in release (`cargo xtask test` runs it); a longer run:
//! `RDW_FUZZ_CASES=20000 cargo test --release -p rdw --test fuzz`.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rdw_core::{Error, Registry};
use rdw_suite::{Plan, Results, RunRecord, Suite};
use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

fn cases(default: usize) -> usize {
    std::env::var("RDW_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rdw-fuzz-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// An error as the CLI prints it must be one line naming a field.
fn assert_one_line(e: &Error, what: &str) {
    let text = e.to_string();
    assert!(
        !text.contains('\n') && !text.trim().is_empty(),
        "{what}: not one line: {text:?}"
    );
    if let Error::Invalid { field, .. } = e {
        assert!(!field.is_empty(), "{what}: no field: {text}");
    }
}

const HOSTILE: [&str; 14] = [
    "-1",
    "0",
    "1e30",
    "-1e30",
    "nan",
    "inf",
    "1e-30",
    "99999999999999999999",
    "\"\"",
    "\"x\"",
    "[]",
    "[[0, 0]]",
    "true",
    "0.5",
];

/// `text` with one byte replaced by a printable one.
fn flip_byte(text: &str, rng: &mut Pcg64Mcg) -> String {
    let mut b = text.as_bytes().to_vec();
    let i = rng.random_range(0..b.len());
    b[i] = rng.random_range(0x20..0x7f);
    String::from_utf8_lossy(&b).into_owned()
}

/// `text` cut at a random byte (where that is a character boundary; whole otherwise).
fn cut(text: &str, rng: &mut Pcg64Mcg) -> String {
    let at = rng.random_range(0..text.len());
    text.get(..at).unwrap_or(text).to_string()
}

/// One text mutation: drop, repeat or swap lines, replace a value, flip a byte, truncate.
fn mutate_text(text: &str, rng: &mut Pcg64Mcg) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    if lines.is_empty() {
        return "version = 1".into();
    }
    let n = lines.len();
    match rng.random_range(0..6) {
        0 => {
            lines.remove(rng.random_range(0..n));
        }
        1 => {
            let i = rng.random_range(0..n);
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        2 => {
            let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
            lines.swap(a, b);
        }
        3 => {
            // A value after '=' replaced with a hostile one.
            let with: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].contains(" = "))
                .collect();
            if let Some(&i) = with.get(rng.random_range(0..with.len().max(1))) {
                let key = lines[i].split(" = ").next().unwrap().to_string();
                lines[i] = format!("{key} = {}", HOSTILE[rng.random_range(0..HOSTILE.len())]);
            }
        }
        4 => return flip_byte(text, rng),
        _ => return cut(text, rng),
    }
    lines.join("\n")
}

/// The suite-file reader over mutated copies of the shipped suite and a small one: each
/// either fails with one line naming a field, or loads and its quick plan builds, and one of
/// its runs takes a short walk.
#[test]
fn fuzz_the_suite_file_reader() {
    let reg = rdw::default_registry();
    let d = tmp("suite");
    let abs = |t: String| {
        let r = repo().display().to_string().replace('\\', "/");
        t.replace("\"../data/", &format!("\"{r}/data/"))
            .replace("rl:../models/", &format!("rl:{r}/models/"))
    };
    let shipped = abs(std::fs::read_to_string(repo().join("suites/rdw-2027.2.toml")).unwrap());
    let small = abs(SMALL.to_string());
    let mut rng = Pcg64Mcg::seed_from_u64(29);
    let (mut loaded, mut refused) = (0, 0);
    let t0 = std::time::Instant::now();
    for case in 0..cases(1500) {
        let base = if case % 4 == 0 { &shipped } else { &small };
        let mut text = mutate_text(base, &mut rng);
        if rng.random_bool(0.3) {
            text = mutate_text(&text, &mut rng);
        }
        let p = d.join("s.toml");
        std::fs::write(&p, &text).unwrap();
        let what = format!("case {case}");
        let outcome = catch_unwind(AssertUnwindSafe(|| -> Result<(), Error> {
            let suite = Suite::load(&p, &reg)?;
            let plan = Plan::new(&reg, &suite, None, true, None)?;
            let &(r, c, k) = plan.jobs.first().expect("a plan is never empty");
            let mut s = suite.scenario(r, c, k);
            s.distance_km = Some(0.01);
            reg.journey(&s)?.run_to_stop(&mut ())?;
            Ok(())
        }));
        match outcome {
            Err(_) => panic!("{what} panicked on:\n{text}"),
            Ok(Err(e)) => {
                assert_one_line(&e, &what);
                refused += 1;
            }
            Ok(Ok(())) => loaded += 1,
        }
    }
    eprintln!(
        "suite files: {loaded} loaded, {refused} refused in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(loaded > 0 && refused > 0, "the mutations test both ways");
    let _ = std::fs::remove_dir_all(&d);
}

/// A suite of two rows over two small cells, 15 seeds: the results file the verify fuzz
/// mutates.
const SMALL: &str = r#"version = "fuzz-1"
baseline = "s2c-2to1"
walking_speed_mps = 1.0

[stats]
bootstrap = 100
seed = 3
alpha = 0.05

[[controllers]]
name = "s2c-2to1"
group = "heuristic"
translation = "none"
reset = "2to1"
curvature = "s2c"

[[controllers]]
name = "apf"
group = "field"
redirector = "apf"

[[rooms]]
name = "sq8"
family = "square"
shape = "rect"
width = 8.0
depth = 8.0

[[rooms]]
name = "L"
family = "shape"
shape = "L"
size = 12.0
obstacles = 1

[[paths]]
name = "random"
model = "random"
seeds = 15
distance_km = 0.03

[[cells]]
rooms = ["sq8", "L"]
paths = ["random"]
buffers = [0.2]

[quick]
cells = ["sq8/random/b0.2"]
"#;

/// The JSON paths of every leaf of `v`.
fn leaves(v: &serde_json::Value, at: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                at.push(k.clone());
                leaves(x, at, out);
                at.pop();
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(i.to_string());
                leaves(x, at, out);
                at.pop();
            }
        }
        _ => out.push(at.clone()),
    }
}

fn at_mut<'a>(v: &'a mut serde_json::Value, path: &[String]) -> &'a mut serde_json::Value {
    path.iter().fold(v, |v, k| match v {
        serde_json::Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
        other => &mut other[k.as_str()],
    })
}

/// One mutation of a results file: a leaf changed (slightly, grossly, to null or another
/// type), a key removed, a run dropped, repeated or moved, or the text cut or flipped.
fn mutate_results(good: &serde_json::Value, text: &str, rng: &mut Pcg64Mcg) -> String {
    let mut v = good.clone();
    let mut all = Vec::new();
    leaves(&v, &mut Vec::new(), &mut all);
    match rng.random_range(0..8) {
        0..=2 => {
            let path = &all[rng.random_range(0..all.len())];
            let leaf = at_mut(&mut v, path);
            *leaf = match (&*leaf, rng.random_range(0..5)) {
                (serde_json::Value::Number(n), 0) => {
                    let x = n.as_f64().unwrap();
                    serde_json::json!(f64::from_bits(x.to_bits() ^ 1))
                }
                (serde_json::Value::Number(n), 1) => serde_json::json!(n.as_f64().unwrap() + 1.0),
                (serde_json::Value::String(s), 0 | 1) => serde_json::json!(format!("{s}x")),
                (serde_json::Value::Bool(b), _) => serde_json::json!(!b),
                (_, 2) => serde_json::Value::Null,
                (_, 3) => serde_json::json!(-1),
                _ => serde_json::json!("0"),
            };
        }
        3 => {
            let path = &all[rng.random_range(0..all.len())];
            let (last, parent) = path.split_last().unwrap();
            if let serde_json::Value::Object(m) = at_mut(&mut v, parent) {
                m.remove(last);
            }
        }
        4..=5 => {
            let runs = v["runs"].as_array_mut().unwrap();
            let i = rng.random_range(0..runs.len());
            match rng.random_range(0..3) {
                0 => {
                    runs.remove(i);
                }
                1 => {
                    let r = runs[i].clone();
                    runs.insert(rng.random_range(0..runs.len()), r);
                }
                _ => {
                    let j = rng.random_range(0..runs.len());
                    runs.swap(i, j);
                }
            }
        }
        6 => return flip_byte(text, rng),
        _ => return cut(text, rng),
    }
    serde_json::to_string(&v).unwrap()
}

/// What `rdw suite verify` concludes of a results file's text, with the re-walk looked up
/// in `walked` (every run of the plan walked once up front; the walk is deterministic).
fn verify(
    text: &str,
    suite: &Suite,
    now: &std::collections::BTreeMap<String, String>,
    walked: &HashMap<(usize, usize, usize), RunRecord>,
) -> Result<Results, Error> {
    let r: Results =
        serde_json::from_str(text).map_err(|e| Error::invalid("results", e.to_string()))?;
    let plan = Plan::of_results(suite, &r)?;
    plan.check_results(suite, &r)?;
    plan.check_inputs(&r, now)?;
    for (k, j) in plan.jobs.iter().enumerate() {
        if walked[j] != r.runs[k] {
            return Err(Error::invalid(
                "results",
                format!("run {k} does not reproduce"),
            ));
        }
    }
    Ok(r)
}

/// The fields `verify` does not vouch for: how and when the runs were made.
fn vouched(r: &Results) -> String {
    let mut r = r.clone();
    let p = &mut r.provenance;
    p.command.clear();
    p.wall_seconds = 0.0;
    p.binary_sha256.clear();
    p.suite_file.clear();
    p.rdw_version.clear();
    serde_json::to_string(&r).unwrap()
}

/// `verify` over mutated results files: each is refused with one line, or verifies and
/// then says what the original says in every field verify vouches for.
#[test]
fn fuzz_verify_over_mutated_results() {
    let reg: Registry = rdw::default_registry();
    let d = tmp("verify");
    let p = d.join("small.toml");
    std::fs::write(&p, SMALL).unwrap();
    let suite = Suite::load(&p, &reg).unwrap();
    let plan = Plan::new(&reg, &suite, None, false, None).unwrap();
    let walked: HashMap<_, _> = plan
        .jobs
        .iter()
        .map(|&j| (j, Plan::walk(&reg, &suite, j).unwrap()))
        .collect();
    let runs: Vec<RunRecord> = plan.jobs.iter().map(|j| walked[j].clone()).collect();
    let now = suite.input_hashes(&reg, &plan.rows, &plan.cells).unwrap();
    let original = plan.results(&suite, runs, "b".into(), "c".into(), 1.0);
    let text = serde_json::to_string(&original).unwrap();
    let good: serde_json::Value = serde_json::from_str(&text).unwrap();
    // The untouched file verifies.
    assert_eq!(
        vouched(&verify(&text, &suite, &now, &walked).unwrap()),
        vouched(&original)
    );
    let mut rng = Pcg64Mcg::seed_from_u64(2029);
    let (mut passed, mut refused) = (0, 0);
    let t0 = std::time::Instant::now();
    for case in 0..cases(3000) {
        let mutated = mutate_results(&good, &text, &mut rng);
        let what = format!("case {case}");
        match catch_unwind(AssertUnwindSafe(|| verify(&mutated, &suite, &now, &walked))) {
            Err(_) => panic!("{what} panicked"),
            Ok(Err(e)) => {
                assert_one_line(&e, &what);
                refused += 1;
            }
            Ok(Ok(r)) => {
                assert_eq!(
                    vouched(&r),
                    vouched(&original),
                    "{what}: a changed result verifies"
                );
                passed += 1;
            }
        }
    }
    eprintln!(
        "results files: {refused} refused, {passed} verified (only changes verify does not vouch for) in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(
        refused > passed,
        "most mutations change what verify vouches for"
    );
    let _ = std::fs::remove_dir_all(&d);
}
