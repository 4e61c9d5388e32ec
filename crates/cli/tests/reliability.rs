//! Regression tests of the issue "Nothing lost, nothing hangs, nothing panics" for `rdw`:
//! each reported case, named after what it checks.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod common;
use common::rdw;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rdw-rel-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Exit 2, one line, naming `needle`.
fn refused(r: (i32, String, String), needle: &str) {
    let (code, _, err) = r;
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(needle), "'{err}' does not name '{needle}'");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
}

fn walk(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let f = dir.join("user_virtual_positions.csv");
    std::fs::write(&f, "0,0\n1,0\n2,0\n3,1\n3,3\n").unwrap();
    f
}

#[test]
fn trace_to_a_full_device_is_refused_before_the_walk() {
    refused(
        rdw(&["eval", "--steps", "1000", "--trace", "/dev/full"]),
        "trace",
    );
}

#[test]
fn trace_naming_the_replay_input_is_refused_and_the_recording_kept() {
    let d = scratch("trace-input");
    let f = walk(&d.join("a"));
    let before = std::fs::read(&f).unwrap();
    let path = format!("replay:{}", s(&f));
    refused(
        rdw(&["eval", "--steps", "100", "--path", &path, "--trace", s(&f)]),
        "would overwrite the input",
    );
    let path = format!("replay:{}", s(&d));
    refused(
        rdw(&["eval", "--steps", "100", "--path", &path, "--trace", s(&f)]),
        "would overwrite the input",
    );
    assert_eq!(std::fs::read(&f).unwrap(), before);
}

#[test]
fn existing_trace_is_not_replaced_without_overwrite() {
    let d = scratch("trace-exists");
    let t = d.join("t.csv");
    std::fs::write(&t, "keep me").unwrap();
    refused(
        rdw(&["eval", "--steps", "100", "--trace", s(&t)]),
        "--overwrite",
    );
    assert_eq!(std::fs::read_to_string(&t).unwrap(), "keep me");
    let (code, _, err) = rdw(&["eval", "--steps", "100", "--trace", s(&t), "--overwrite"]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&t).unwrap().starts_with("step,"));
}

#[test]
fn replay_folder_with_links_to_itself_ends() {
    let d = scratch("loop");
    walk(&d.join("a"));
    std::os::unix::fs::symlink(&d, d.join("a/loop1")).unwrap();
    std::os::unix::fs::symlink(&d, d.join("a/loop2")).unwrap();
    let t0 = Instant::now();
    let path = format!("replay:{}", s(&d));
    let (code, _, err) = rdw(&["eval", "--steps", "200", "--path", &path]);
    assert_eq!(code, 0, "{err}");
    assert!(t0.elapsed() < Duration::from_secs(10));
}

#[test]
fn sizes_are_bounded_and_refused_at_once() {
    let t0 = Instant::now();
    refused(
        rdw(&["eval", "--obstacles", "1000000000"]),
        "obstacles.random",
    );
    refused(rdw(&["eval", "--obstacles", "1000"]), "obstacles.random");
    assert!(t0.elapsed() < Duration::from_secs(2), "{:?}", t0.elapsed());
    for room in ["1e8x1e8", "1e20x1e20", "1e15x1e15"] {
        refused(rdw(&["eval", "--room", room, "--steps", "10"]), "room:");
    }
    refused(rdw(&["eval", "--steps", "1000000000000"]), "steps");
    // The most obstacles allowed, in a room they cannot fit: refused in bounded time.
    let t0 = Instant::now();
    refused(
        rdw(&[
            "eval",
            "--obstacles",
            "64",
            "--obstacle-size",
            "6",
            "--steps",
            "10",
        ]),
        "could not place",
    );
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
}

#[test]
fn room_file_keys_are_honoured_and_strays_refused() {
    let d = scratch("roomfile");
    let f = d.join("room.toml");
    std::fs::write(
        &f,
        "reset_buffer = 0.4\nsteps = 500\n[room]\nshape = \"rect\"\nwidth = 9\ndepth = 9\n[obstacles]\nrandom = 1\nsize = 1.0\n",
    )
    .unwrap();
    let (code, out, err) = rdw(&["eval", "--json", "--room-file", s(&f)]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["steps"], 500);
    assert_eq!(v["obstacles"], 1);
    std::fs::write(&f, "[room]\nwidth = 9\ncolour = \"red\"\n").unwrap();
    refused(rdw(&["eval", "--room-file", s(&f)]), "colour");
}

#[test]
fn closed_ring_and_repeated_corner_polygons_load() {
    let d = scratch("ring");
    let f = d.join("room.toml");
    for poly in [
        "[[0,0],[8,0],[8,8],[0,8],[0,0]]",
        "[[0,0],[8,0],[8,0],[8,8],[0,8]]",
    ] {
        std::fs::write(
            &f,
            format!("[room]\nshape = \"polygon\"\npolygon = {poly}\n"),
        )
        .unwrap();
        let (code, _, err) = rdw(&["eval", "--steps", "500", "--room-file", s(&f)]);
        assert_eq!(code, 0, "{poly}: {err}");
    }
}

#[test]
fn a_flag_over_a_file_setting_says_so() {
    let d = scratch("override");
    let f = d.join("s.toml");
    std::fs::write(&f, "steps = 2000\nreset_buffer = 0.2\n").unwrap();
    let (code, _, err) = rdw(&[
        "eval",
        "--scenario",
        s(&f),
        "--room",
        "user-study",
        "--steps",
        "300",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("--room user-study replaces"), "{err}");
    assert!(err.contains("--steps 300 overrides"), "{err}");
}

#[test]
fn experiment_outputs_are_one_set_and_not_replaced_without_overwrite() {
    let d = scratch("exp");
    let args = [
        "experiment",
        "preliminary",
        "--out",
        s(&d),
        "--steps",
        "500",
    ];
    let (code, _, err) = rdw(&args);
    assert_eq!(code, 0, "{err}");
    for ext in ["md", "csv", "svg"] {
        assert!(d.join(format!("preliminary.{ext}")).is_file());
    }
    let md = std::fs::read(d.join("preliminary.md")).unwrap();
    refused(rdw(&args), "--overwrite");
    assert_eq!(std::fs::read(d.join("preliminary.md")).unwrap(), md);
    let mut again = args.to_vec();
    again.push("--overwrite");
    assert_eq!(rdw(&again).0, 0);
    // No temporary file left behind.
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
}

#[test]
fn seed_range_past_the_largest_seed_is_refused() {
    let d = scratch("seed");
    refused(
        rdw(&[
            "experiment",
            "preliminary",
            "--out",
            s(&d),
            "--steps",
            "100",
            "--seed",
            "18446744073709551615",
            "--seeds",
            "2",
        ]),
        "seed",
    );
}

#[test]
fn negative_numbers_name_the_field() {
    let (code, _, err) = rdw(&["eval", "--obstacles", "-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("--obstacles"), "{err}");
    refused(
        rdw(&["eval", "--reset-buffer", "-1", "--steps", "10"]),
        "reset_buffer",
    );
}

#[test]
fn byte_order_mark_in_a_replay_csv_is_read() {
    let d = scratch("bom");
    let f = d.join("walk.csv");
    std::fs::write(&f, b"\xef\xbb\xbf0,0\n1,0\n2,0\n3,1\n").unwrap();
    let path = format!("replay:{}", s(&f));
    let (code, _, err) = rdw(&["eval", "--steps", "100", "--path", &path]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_policy_trained_for_another_part_is_refused() {
    let m = &format!(
        "{}/../../models/rl-translation.onnx",
        std::env::var("CARGO_MANIFEST_DIR").expect("cargo test sets CARGO_MANIFEST_DIR")
    );
    let reset = format!("rl:{m}");
    refused(
        rdw(&["eval", "--steps", "100", "--reset", &reset]),
        "trained for the translation part, not reset",
    );
}
