//! Regression tests of issue 29 for `rdw`: no input is ever overwritten (group 3), a full or
//! closed stdout/stderr is an error or a quiet end, never a panic (group 4), and messages say
//! what the user wrote (group 9). Each spawns the built binary.

use std::fs::OpenOptions;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::rdw;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rdw-io-rules-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// Exit 2, one line on stderr, naming every one of `needles`.
fn refused(r: (i32, String, String), needles: &[&str]) {
    let (code, _, err) = r;
    assert_eq!(code, 2, "{err}");
    for n in needles {
        assert!(err.contains(n), "'{err}' does not name '{n}'");
    }
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
}

/// Runs `rdw` with stdout (`err_too`: and stderr) on /dev/full: (exit code, stderr).
fn to_full(args: &[&str], err_too: bool) -> (i32, String) {
    let full = || OpenOptions::new().write(true).open("/dev/full").unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_rdw"));
    c.args(args).stdout(full());
    if err_too {
        c.stderr(full());
    }
    let out = c.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Runs `rdw` with stdout on a pipe whose reader is closed before it starts (what
/// `rdw list | head -1` becomes): (exit code, stderr).
fn to_closed_pipe(args: &[&str]) -> (i32, String) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_rdw"))
        .args(args)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// A suite of one row and one cell of 15 short seeds (the fewest a suite allows).
fn small_suite(dir: &Path) -> PathBuf {
    let p = dir.join("small.toml");
    std::fs::write(
        &p,
        r#"
version = "test-1"
baseline = "s2c-2to1"
walking_speed_mps = 1.0

[stats]
bootstrap = 100
seed = 1
alpha = 0.05

[[controllers]]
name = "s2c-2to1"
group = "heuristic"
translation = "none"
reset = "2to1"
curvature = "s2c"

[[rooms]]
name = "sq10"
family = "square"
shape = "rect"
width = 10.0
depth = 10.0

[[paths]]
name = "random"
model = "random"
seeds = 15
distance_km = 0.02

[[cells]]
rooms = ["sq10"]
paths = ["random"]
buffers = [0.2]

[quick]
cells = ["sq10/random/b0.2"]
"#,
    )
    .unwrap();
    p
}

/// The small suite run into `dir/r`: its results.json.
fn small_results(dir: &Path) -> (PathBuf, PathBuf) {
    let suite = small_suite(dir);
    let out = dir.join("r");
    let (code, _, err) = rdw(&["suite", "run", "--suite", s(&suite), "--out", s(&out)]);
    assert_eq!(code, 0, "{err}");
    (suite, out.join("results.json"))
}

// Group 3: no input is ever overwritten.

#[test]
fn eval_trace_never_replaces_its_model_or_virtual_layout_even_with_overwrite() {
    let d = scratch("eval-inputs");
    let model = d.join("m.onnx");
    std::fs::copy(repo("models/rl-curvature.onnx"), &model).unwrap();
    let layout = d.join("layout.toml");
    std::fs::write(
        &layout,
        "[room]\nshape = \"rect\"\nwidth = 20.0\ndepth = 20.0\n",
    )
    .unwrap();
    let before = (
        std::fs::read(&model).unwrap(),
        std::fs::read(&layout).unwrap(),
    );
    let curvature = format!("rl:{}", s(&model));
    for trace in [model.clone(), d.join("./m.onnx")] {
        refused(
            rdw(&[
                "eval",
                "--steps",
                "100",
                "--curvature",
                &curvature,
                "--trace",
                s(&trace),
                "--overwrite",
            ]),
            &["trace", "would overwrite the input", "curvature"],
        );
    }
    refused(
        rdw(&[
            "eval",
            "--steps",
            "100",
            "--virtual",
            s(&layout),
            "--trace",
            s(&layout),
            "--overwrite",
        ]),
        &["trace", "would overwrite the input --virtual"],
    );
    refused(
        rdw(&[
            "eval",
            "--steps",
            "100",
            "--controller",
            &curvature,
            "--trace",
            s(&model),
            "--overwrite",
        ]),
        &["would overwrite the input"],
    );
    assert_eq!(
        (
            std::fs::read(&model).unwrap(),
            std::fs::read(&layout).unwrap()
        ),
        before
    );
}

#[cfg(unix)]
#[test]
fn experiment_outputs_never_replace_its_models() {
    let d = scratch("experiment-inputs");
    let models = d.join("models");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::copy(
        repo("models/rl-curvature.onnx"),
        models.join("rl-curvature.onnx"),
    )
    .unwrap();
    let before = std::fs::read(models.join("rl-curvature.onnx")).unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // The table is a link to a model: replacing it would not touch the model, but writing
    // through it would; either way it is an input.
    std::os::unix::fs::symlink(models.join("rl-curvature.onnx"), out.join("sim3.md")).unwrap();
    refused(
        rdw(&[
            "experiment",
            "sim3",
            "--steps",
            "100",
            "--out",
            s(&out),
            "--models",
            s(&models),
            "--overwrite",
        ]),
        &["out", "would overwrite the input --models"],
    );
    assert_eq!(
        std::fs::read(models.join("rl-curvature.onnx")).unwrap(),
        before
    );
}

#[test]
fn suite_run_never_replaces_its_suite_file_even_with_overwrite() {
    let d = scratch("suite-inputs");
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // The suite file where the run writes its results and its journal.
    for name in ["results.json", "journal.jsonl", "LEADERBOARD.md"] {
        let suite = out.join(name);
        std::fs::copy(small_suite(&d), &suite).unwrap();
        let before = std::fs::read(&suite).unwrap();
        refused(
            rdw(&[
                "suite",
                "run",
                "--suite",
                s(&suite),
                "--out",
                s(&out),
                "--overwrite",
            ]),
            &["out", "would overwrite the input --suite"],
        );
        assert_eq!(std::fs::read(&suite).unwrap(), before, "{name}");
        std::fs::remove_file(&suite).unwrap();
    }
}

// Group 4: a full or closed stdout/stderr.

#[test]
fn a_full_stdout_is_exit_2_with_one_line_naming_it_and_the_files_kept() {
    let d = scratch("full");
    for args in [
        vec!["eval", "--steps", "100", "--json"],
        vec!["eval", "--steps", "100"],
        vec!["list"],
        vec!["--help"],
        vec!["--version"],
        vec!["eval", "--help"],
        vec!["suite", "run", "--help"],
    ] {
        let (code, err) = to_full(&args, false);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("stdout"), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
    // The experiment prints its table after writing it: the files stay.
    let out = d.join("exp");
    let (code, err) = to_full(
        &[
            "experiment",
            "preliminary",
            "--steps",
            "200",
            "--out",
            s(&out),
        ],
        false,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("stdout"), "{err}");
    for ext in ["md", "csv", "svg"] {
        assert!(out.join(format!("preliminary.{ext}")).is_file(), "{ext}");
    }
    let (suite, res) = small_results(&d);
    for args in [
        vec!["suite", "compare", s(&res), s(&res)],
        vec!["suite", "verify", s(&res), "--suite", s(&suite)],
    ] {
        let (code, err) = to_full(&args, false);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("stdout"), "{args:?}: {err}");
    }
}

#[test]
fn a_full_stderr_too_is_exit_2_not_a_panic() {
    let d = scratch("full-err");
    let scenario = d.join("s.toml");
    std::fs::write(&scenario, "seed = 3\n").unwrap();
    for args in [
        vec!["eval", "--steps", "100", "--json"],
        // A note on stderr first.
        vec![
            "eval",
            "--scenario",
            s(&scenario),
            "--seed",
            "4",
            "--steps",
            "100",
        ],
        // An error message.
        vec!["eval", "--steps", "100", "--room", "nowhere"],
        // A usage error.
        vec!["eval", "--no-such-flag"],
    ] {
        let (code, _) = to_full(&args, true);
        assert_eq!(code, 2, "{args:?}");
    }
}

#[test]
fn a_closed_stdout_ends_quietly_with_exit_0() {
    for args in [
        vec!["list"],
        vec!["eval", "--steps", "100", "--json"],
        vec!["eval", "--steps", "100"],
        vec!["--help"],
        vec!["--version"],
    ] {
        let (code, err) = to_closed_pipe(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert_eq!(err, "", "{args:?}");
    }
}

// Group 9: messages say what the user wrote.

#[test]
fn notes_show_values_as_written_and_only_for_keys_the_file_gives() {
    let d = scratch("notes");
    let scenario = d.join("s.toml");
    std::fs::write(
        &scenario,
        "turn_speed = 90.0\nvirtual = \"maze\"\nseed = 3\n",
    )
    .unwrap();
    let (code, _, err) = rdw(&[
        "eval",
        "--scenario",
        s(&scenario),
        "--turn-speed",
        "45",
        "--virtual",
        "furnished",
        "--steps",
        "200",
        "--seed",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("note: --turn-speed 45 overrides the file's turn_speed = 90"),
        "{err}"
    );
    assert!(
        err.contains("note: --virtual furnished overrides the file's virtual = maze"),
        "{err}"
    );
    assert!(!err.contains("Some(") && !err.contains("Preset("), "{err}");
    // The file gives no steps, and the seed it gives is the flag's: no note for either.
    assert!(!err.contains("--steps") && !err.contains("--seed"), "{err}");
    // Nor a room: --room replaces none of the file's.
    let (code, _, err) = rdw(&[
        "eval",
        "--scenario",
        s(&scenario),
        "--room",
        "10x10",
        "--steps",
        "200",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("--room"), "{err}");
    let with_room = d.join("room.toml");
    std::fs::write(
        &with_room,
        "steps = 300
[room]
shape = \"L\"
size = 15.0
",
    )
    .unwrap();
    let (code, _, err) = rdw(&[
        "eval",
        "--scenario",
        s(&with_room),
        "--room",
        "user-study",
        "--steps",
        "200",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("note: --room user-study replaces the scenario file's room, steps\n"),
        "{err}"
    );
}

#[test]
fn a_polygon_obstacle_outside_the_room_is_named_by_its_x_and_z() {
    let d = scratch("polygon");
    let room = d.join("room.toml");
    std::fs::write(
        &room,
        "[room]\nshape = \"rect\"\nwidth = 10.0\ndepth = 10.0\n\n[[obstacles.fixed]]\nx = 6.0\nz = 1.0\npolygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]\n",
    )
    .unwrap();
    let (code, _, err) = rdw(&["eval", "--steps", "100", "--room-file", s(&room)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("obstacles.fixed[0]"), "{err}");
    assert!(err.contains("x = 6, z = 1"), "{err}");
    assert!(err.contains("not fully inside the room"), "{err}");
}

#[test]
fn a_negative_number_reaches_the_value_check() {
    let d = scratch("negative");
    for args in [
        vec!["eval", "--trace-stride", "-1"],
        vec!["eval", "--steps", "-1"],
        vec!["experiment", "preliminary", "--out", s(&d), "--seeds", "-1"],
        vec!["suite", "verify", "r.json", "--sample", "-1"],
    ] {
        let (code, _, err) = rdw(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("invalid value '-1'"), "{args:?}: {err}");
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    }
}

#[test]
fn verify_prints_the_differing_values_in_full() {
    let d = scratch("verify");
    let (suite, res) = small_results(&d);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&res).unwrap()).unwrap();
    // virtual_m enters no statistic, so the file passes the recomputation and the re-walk
    // must name it (a metric that enters one is caught there first).
    let m = &mut v["runs"][1]["metrics"];
    let x = m["virtual_m"].as_f64().unwrap();
    let y = f64::from_bits(x.to_bits() + 1);
    m["virtual_m"] = y.into();
    let bad = d.join("tampered.json");
    std::fs::write(&bad, serde_json::to_string(&v).unwrap()).unwrap();
    let (code, _, err) = rdw(&["suite", "verify", s(&bad), "--suite", s(&suite)]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!("virtual_m {x} here, {y} in the result")),
        "{err}"
    );
}
