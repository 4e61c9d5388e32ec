//! `rdw session` and `rdw replay-session` on the committed head track: a log replays exactly,
//! a changed gain is found and named by its frame, outputs are never replaced silently.

mod common;
use common::rdw;

const TRACK: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/head-track.csv"
);
const ROOM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../rooms/user-study.toml");

#[test]
fn the_head_track_gives_a_log_that_replays_and_a_changed_gain_is_named() {
    let dir = std::env::temp_dir().join(format!("rdw-session-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for ext in ["json", "csv"] {
        let log = dir.join(format!("log.{ext}"));
        let log_s = log.to_str().unwrap();
        let (code, out, err) = rdw(&[
            "session",
            "--track",
            TRACK,
            "--room-file",
            ROOM,
            "--out",
            log_s,
        ]);
        assert_eq!(code, 0, "{err}");
        // The track was made with this controller and room: its 13 resets come back.
        assert!(
            out.contains("10801 poses") && out.contains("13 resets"),
            "{out}"
        );
        let (code, out, err) = rdw(&["replay-session", log_s]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains("all 10801 frames replay exactly"), "{out}");
        // Never replaced without --overwrite.
        let (code, _, err) = rdw(&[
            "session",
            "--track",
            TRACK,
            "--room-file",
            ROOM,
            "--out",
            log_s,
        ]);
        assert_eq!(code, 2, "{err}");
    }
    // One curvature digit changed in the CSV log: exit 2 naming that frame.
    let text = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let header = lines.iter().position(|l| l.starts_with("event,")).unwrap();
    let (i, line) = lines
        .iter()
        .enumerate()
        .skip(header + 4000)
        .find(|(_, l)| l.split(',').nth(5) == Some("walk"))
        .unwrap();
    let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
    let g: f32 = cells[7].parse().unwrap();
    cells[7] = (g + 1e-4).to_string();
    lines[i] = cells.join(",");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, lines.join("\n")).unwrap();
    let (code, _, err) = rdw(&["replay-session", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    let frame = i - header - 1;
    assert!(
        err.contains(&format!("frame {frame} ")) && err.contains("curvature"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_session_input_is_one_line_naming_the_field() {
    let (code, _, err) = rdw(&["session", "--person", "-3", "--out", "/tmp/never.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("person"), "{err}");
    let (code, _, err) = rdw(&["session", "--out", "/tmp/never.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("track"), "{err}");
    let (code, _, err) = rdw(&["replay-session", ROOM]);
    assert_eq!(code, 2);
    assert!(err.contains("format"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
