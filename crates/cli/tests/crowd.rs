//! `rdw eval` on crowds (issue 25): several users in a room file, `--users N`, separate rooms
//! and moving obstacles through `Registry::crowd`; the JSON's shape and its sums; the trace; errors
//! exit 2 with one line naming the field.

mod common;
use common::rdw;

/// A scratch folder of this test process.
fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("rdw-crowd-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Four users listed in a room file, an 8 x 8 m room with a fixed and a moving obstacle.
const FOUR: &str = r#"reset_buffer = 0.2
[room]
width = 8.0
depth = 8.0
[[obstacles.fixed]]
x = 2.0
z = 2.0
size = 1.0
[[users]]
x = -2.0
z = -2.0
heading = 45.0
[[users]]
x = 2.0
z = -2.0
heading = 135.0
[[users]]
x = -2.0
z = 1.0
heading = -45.0
[[users]]
x = 0.5
z = 0.5
heading = 180.0
[[obstacles.moving]]
path = [[-3.0, 3.0], [3.0, 3.0]]
speed = 0.28
radius = 0.3
"#;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = rdw(args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

fn u(v: &serde_json::Value, k: &str) -> u64 {
    v[k].as_u64()
        .unwrap_or_else(|| panic!("{k} missing in {v}"))
}

/// The 4-user room file: `{"crowd": .., "users": [..]}` with four users; every user's causes
/// sum to its resets, the crowd's causes to the crowd's total, and the crowd's total is the
/// users' sum; users reset at each other and at the moving obstacle.
#[test]
fn four_users_from_a_room_file_causes_sum_to_the_total() {
    let d = dir("four");
    let f = d.join("four.toml");
    std::fs::write(&f, FOUR).unwrap();
    let v = json(&[
        "eval",
        "--json",
        "--room-file",
        f.to_str().unwrap(),
        "--steps",
        "3000",
    ]);
    std::fs::remove_dir_all(&d).unwrap();
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["crowd", "users"], "{v}");
    let users = v["users"].as_array().unwrap();
    assert_eq!(users.len(), 4);
    let mut total = 0;
    for s in users {
        assert_eq!(u(s, "steps"), 3000);
        let causes = [
            "resets_wall",
            "resets_obstacle",
            "resets_user",
            "resets_sync",
        ];
        let sum: u64 = causes.iter().map(|k| u(s, k)).sum();
        assert_eq!(sum, u(s, "resets"), "{s}");
        total += u(s, "resets");
    }
    let c = &v["crowd"];
    assert_eq!(u(c, "users"), 4);
    assert_eq!(u(c, "resets"), total);
    let b = &c["by_cause"];
    let sum: u64 = ["wall", "obstacle", "user", "sync", "inside"]
        .iter()
        .map(|k| u(b, k))
        .sum();
    assert_eq!(sum, total, "{c}");
    assert!(
        u(b, "user") > 0 && u(b, "obstacle") > 0 && u(b, "wall") > 0,
        "{c}"
    );
    assert_eq!(u(b, "sync"), 0, "one room: no synchronised resets");
    // Per user per 100 virtual m: all resets over all users' virtual metres.
    let per = c["resets_per_100m_virtual"].as_f64().unwrap();
    let vm = c["virtual_m"].as_f64().unwrap();
    assert!((per - 100.0 * total as f64 / vm).abs() < 1e-9, "{per}");
    assert!(c["resets_cv"].as_f64().unwrap() >= 0.0);
}

/// `--users 3`: three users on the default room's circle; the table has a row per user and
/// the crowd's lines, and the JSON agrees with it on the totals.
#[test]
fn users_flag_walks_a_crowd_and_prints_its_rows() {
    let args = ["eval", "--users", "3", "--steps", "2000", "--seed", "2"];
    let (code, out, err) = rdw(&args);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("3 user(s) in one room"), "{out}");
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            w.len() == 10 && w[0].parse::<usize>().is_ok()
        })
        .collect();
    assert_eq!(rows.len(), 3, "{out}");
    let v = json(&[&args[..], &["--json"]].concat());
    let c = &v["crowd"];
    let line = format!(
        "crowd: {} resets (wall {}, obstacle {}, user {}, sync {})",
        u(c, "resets"),
        u(&c["by_cause"], "wall"),
        u(&c["by_cause"], "obstacle"),
        u(&c["by_cause"], "user"),
        u(&c["by_cause"], "sync")
    );
    assert!(out.contains(&line), "{line} not in {out}");
    assert!(out.contains("fairness") && out.contains("max/min"), "{out}");
    // One user is the single-user eval (no crowd): its own JSON object.
    let one = json(&["eval", "--json", "--users", "1", "--steps", "2000"]);
    assert!(
        one.get("crowd").is_none() && one.get("resets").is_some(),
        "{one}"
    );
}

/// Two separate rooms (`[[spaces]]`): one user each, every reset of one is a reset of the
/// other, so the synchronised resets are the other user's wall resets.
#[test]
fn separate_rooms_reset_together() {
    let d = dir("spaces");
    let f = d.join("two.toml");
    std::fs::write(
        &f,
        "[room]\nwidth = 5.0\ndepth = 5.0\n[[spaces]]\n[spaces.room]\nwidth = 6.0\ndepth = 4.0\n",
    )
    .unwrap();
    let (code, out, err) = rdw(&[
        "eval",
        "--room-file",
        f.to_str().unwrap(),
        "--steps",
        "2000",
    ]);
    let v = json(&[
        "eval",
        "--json",
        "--room-file",
        f.to_str().unwrap(),
        "--steps",
        "2000",
    ]);
    std::fs::remove_dir_all(&d).unwrap();
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("2 separate rooms"), "{out}");
    let users = v["users"].as_array().unwrap();
    assert_eq!(users.len(), 2);
    assert!(u(&v["crowd"]["by_cause"], "sync") > 0, "{v}");
    // Every cycle with a reset resets both: equal counts.
    assert_eq!(u(&users[0], "resets"), u(&users[1], "resets"), "{v}");
}

/// Bad crowd input exits 2 with one line naming the field.
#[test]
fn crowd_errors_name_the_field() {
    let d = dir("errors");
    let bad_speed = d.join("speed.toml");
    std::fs::write(
        &bad_speed,
        "[[obstacles.moving]]\npath = [[-3.0, 3.0], [3.0, 3.0]]\nspeed = -1.0\nradius = 0.3\n",
    )
    .unwrap();
    let four = d.join("four.toml");
    std::fs::write(&four, FOUR).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--users".into(), "9".into()], "users"),
        (vec!["--users".into(), "0".into()], "users"),
        (
            vec![
                "--users".into(),
                "3".into(),
                "--room-file".into(),
                four.display().to_string(),
            ],
            "users",
        ),
        (
            vec!["--room-file".into(), bad_speed.display().to_string()],
            "obstacles.moving[0]",
        ),
        (
            vec![
                "--users".into(),
                "2".into(),
                "--obstacles".into(),
                "2".into(),
            ],
            "obstacles.random",
        ),
    ];
    for (extra, field) in cases {
        let mut args = vec!["eval".to_string(), "--steps".into(), "100".into()];
        args.extend(extra);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = rdw(&a);
        assert_eq!(code, 2, "{args:?}: {out} {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(field), "{args:?}: expected {field} in {err}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// `--trace` on a crowd: the single-user trace's columns after a `user` column; every user's
/// rows, a row per reset (the JSON's resets of that user) and every 100th step; an existing
/// file is not replaced without --overwrite.
#[test]
fn a_crowd_trace_has_a_user_column_and_every_reset() {
    let d = dir("trace");
    let f = d.join("four.toml");
    std::fs::write(&f, FOUR).unwrap();
    let t = d.join("t.csv");
    let common = [
        "eval",
        "--room-file",
        f.to_str().unwrap(),
        "--steps",
        "1500",
    ];
    let (code, _, err) = rdw(&[
        &common[..],
        &["--trace", t.to_str().unwrap(), "--trace-stride", "100"],
    ]
    .concat());
    assert_eq!(code, 0, "{err}");
    let v = json(&[&common[..], &["--json"]].concat());
    let csv = std::fs::read_to_string(&t).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("user,step,phys_x,phys_z,phys_heading_deg,virt_x,virt_z,translation,curvature,reset")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for (i, s) in v["users"].as_array().unwrap().iter().enumerate() {
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == i.to_string()).collect();
        let resets = mine.iter().filter(|r| r[9] == "1").count() as u64;
        assert_eq!(resets, u(s, "resets"), "user {i}");
        let strided = mine
            .iter()
            .filter(|r| r[1].parse::<u64>().unwrap() % 100 == 0)
            .count();
        assert!(strided >= 15, "user {i}: {strided} strided rows");
    }
    let (code, _, err) = rdw(&[&common[..], &["--trace", t.to_str().unwrap()]].concat());
    assert_eq!(code, 2, "an existing trace is kept: {err}");
    assert!(err.contains("trace"), "{err}");
    assert_eq!(std::fs::read_to_string(&t).unwrap(), csv);
    std::fs::remove_dir_all(&d).unwrap();
}

/// `--openrdw2 FILE` walks OpenRDW2's three separate squares as a crowd: three users, one per
/// room, their resets synchronised; a broken file exits 2 naming the flag, file and line.
#[test]
fn openrdw2_files_walk_as_crowds() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/openrdw2");
    let f = root.join("3_squares.txt");
    let v = json(&[
        "eval",
        "--openrdw2",
        f.to_str().unwrap(),
        "--steps",
        "3000",
        "--json",
    ]);
    let users = v["users"].as_array().unwrap();
    assert_eq!(users.len(), 3);
    assert!(u(&v["crowd"]["by_cause"], "sync") > 0, "{v}");
    let resets: Vec<u64> = users.iter().map(|x| u(x, "resets")).collect();
    assert!(resets.iter().all(|r| *r == resets[0]), "{resets:?}");
    let d = dir("openrdw2");
    let bad = d.join("bad.txt");
    std::fs::write(&bad, "1\n\n0,0\n1,0\n\n//\n").unwrap();
    let (code, _, err) = rdw(&["eval", "--openrdw2", bad.to_str().unwrap(), "--steps", "10"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("openrdw2") && err.contains("line"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    std::fs::remove_dir_all(&d).unwrap();
}
