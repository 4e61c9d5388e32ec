//! A bounded mutation test of the room-file reader (`Scenario::with_room_file`: the CLI's
//! `--room-file`, the trainer's, the page's room import), deterministic and on stable Rust
//! (cargo-fuzz needs nightly). The repository's room files (`rooms/*.toml`) and the rooms of
//! the golden scenarios, as `Scenario::room_file` writes them, are mutated by a seeded
//! generator: byte flips, truncation, duplicated, dropped and swapped lines, huge and tiny
//! numbers, NaN and infinities, extra fields. Each mutant is refused with a one-line error
//! naming a field, or is a room that passes `Scenario::checked` and walks 100 steps without
//! a panic. A fixed seed and count: the same mutants every run, a few seconds in release.
//! `RDW_ROOM_FUZZ_CASES=N` runs N instead, `RDW_ROOM_FUZZ_SEED=S` other mutants.

use rand::{RngExt, SeedableRng};
use rdw_core::scenario::Problem;
use rdw_core::{Error, Registry, Scenario};
use std::path::Path;

const SEED: u64 = 0x29_0708;
const CASES: usize = 10_000;

/// Numbers a mutation writes over a number of the file.
const NUMBERS: [&str; 18] = [
    "1e30",
    "-1e30",
    "3.4e38",
    "1e300",
    "18446744073709551615",
    "99999999",
    "8193",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "1e-30",
    "1e-45",
    "0",
    "-0.0",
    "-3",
    "0.1",
    "0.5",
];

/// Lines a mutation inserts: unknown keys, keys of the scenario a room file may hold, keys
/// out of their table, corners with a third number, degenerate starts and layouts.
const EXTRA: [&str; 22] = [
    "colour = 1",
    "height = 2.5",
    "steps = 5",
    "seed = 3",
    "size = 2",
    "width = nan",
    "z = 1e30",
    "format = 2",
    "reset_buffer = 7",
    "turn_speed = 1",
    "start = [0, 0, 1e30]",
    "start = [0.5, 0.5, 90, 1]",
    "polygon = [[0, 0], [1, 0], [0, 1]]",
    "polygon = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]",
    "polygon = [[0, 0], [1, 1], [1, 0], [0, 1]]",
    "[room]\nshape = \"polygon\"\npolygon = [[-3, -3], [3, -3], [3, 3, 1], [-3, 3]]",
    "[room]\nshape = \"cross\"",
    "[[obstacles.fixed]]\nx = 0\nz = 0",
    "[[obstacles.fixed]]\nx = 1\nz = 1\npolygon = [[0, 0], [0.5, 0], [0, 0.5]]",
    "[obstacles]\nrandom = 3\nreplace_every = 1",
    "virtual = \"maze\"",
    "[virtual.room]\nwidth = 1.5\ndepth = 1.5",
];

/// The seed files: the repository's room files, then the golden scenarios' rooms as room
/// files (polygon rooms, a buffer, fixed obstacles).
fn seeds() -> Vec<String> {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let toml_files = |dir: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        v.sort();
        v
    };
    let rooms = toml_files(&here.join("../rooms"));
    assert!(rooms.len() >= 2, "the repository's room files");
    let mut out: Vec<String> = rooms
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    for p in toml_files(&here.join("scenarios")) {
        let s = Scenario::from_toml(&std::fs::read_to_string(&p).unwrap()).unwrap();
        out.push(s.room_file().unwrap());
    }
    // A polygon room with a polygon obstacle, written by hand (corners on their own lines).
    out.push(
        "reset_buffer = 0.3\n[room]\nshape = \"polygon\"\npolygon = [\n  [-5.0, -5.0],\n  [5.0, -5.0],\n  [5.0, 0.35],\n  [0.0, 5.0],\n  [-5.0, 5.0],\n]\n\n[[obstacles.fixed]]\nx = -2.0\nz = 1.0\npolygon = [[0.6, 0.0], [0.19, 0.57], [-0.49, 0.35], [-0.49, -0.35]]\n".into(),
    );
    out
}

/// One mutant: one to three mutations of a seed.
fn mutate(seed: &str, rng: &mut impl rand::Rng) -> String {
    let mut text = seed.to_string();
    // Mostly one mutation (a mutant should often get past the TOML reader), up to three.
    let count = [1, 1, 1, 1, 1, 2, 2, 3][rng.random_range(0..8usize)];
    for _ in 0..count {
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let n = lines.len() as u32;
        let line = |rng: &mut dyn FnMut(u32) -> u32| (rng(n.max(1)) as usize).min(lines.len());
        let mut pick = |k: u32| rng.random_range(0..k.max(1));
        // Weighted: numbers and extra lines reach the checks, bytes and lines mostly the
        // TOML reader.
        match [0, 1, 2, 3, 4, 5, 5, 5, 5, 7, 7, 7][pick(12) as usize] {
            0 => {
                // A byte flipped (a bit, or a whole byte), kept valid UTF-8 by lossy reading.
                let mut b = text.into_bytes();
                if !b.is_empty() {
                    let k = pick(b.len() as u32) as usize;
                    b[k] = if pick(2) == 0 {
                        b[k] ^ (1 << pick(8))
                    } else {
                        pick(256) as u8
                    };
                }
                text = String::from_utf8_lossy(&b).into_owned();
                continue;
            }
            1 => {
                let k = pick(text.len() as u32 + 1) as usize;
                let k = (0..=k)
                    .rev()
                    .find(|&k| text.is_char_boundary(k))
                    .unwrap_or(0);
                text.truncate(k);
                continue;
            }
            2 if !lines.is_empty() => {
                let k = line(&mut pick).min(lines.len() - 1);
                lines.insert(k, lines[k].clone());
            }
            3 if !lines.is_empty() => {
                let k = line(&mut pick).min(lines.len() - 1);
                lines.remove(k);
            }
            4 if lines.len() > 1 => {
                let (a, b) = (line(&mut pick), line(&mut pick));
                let (a, b) = (a.min(lines.len() - 1), b.min(lines.len() - 1));
                lines.swap(a, b);
            }
            5 => {
                // A number of the file (the first at or after a place) replaced.
                let v = NUMBERS[pick(NUMBERS.len() as u32) as usize];
                let b = text.as_bytes();
                let from = pick(b.len() as u32 + 1) as usize;
                if let Some(s) = (from..b.len()).find(|&j| b[j].is_ascii_digit()) {
                    let e = (s..b.len())
                        .find(|&j| !(b[j].is_ascii_digit() || b[j] == b'.'))
                        .unwrap_or(b.len());
                    text.replace_range(s..e, v);
                }
                continue;
            }
            _ => {
                let k = line(&mut pick);
                lines.insert(k, EXTRA[pick(EXTRA.len() as u32) as usize].to_string());
            }
        }
        text = lines.join("\n") + "\n";
    }
    text
}

/// A refusal as it must be: one line, naming its field first, showing no Rust debug values.
fn assert_refusal(e: &Error, text: &str, stage: &str) {
    let msg = e.to_string();
    let p = Problem::from(e.clone());
    let named = match e {
        Error::Invalid { field, .. } => msg.starts_with(&format!("{field}: ")),
        _ => !p.field.is_empty(),
    };
    assert!(
        named && !p.field.is_empty() && !msg.contains('\n') && !msg.contains("Some("),
        "{stage}: '{msg}' for the room file\n{text}"
    );
}

#[test]
fn mutated_room_files_are_refused_or_walk() {
    let cases = std::env::var("RDW_ROOM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES);
    let seeds = seeds();
    let reg = Registry::builtin();
    let seed = std::env::var("RDW_ROOM_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(SEED);
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut stages = std::collections::BTreeMap::<String, usize>::new();
    let (mut refused, mut walked) = (0, 0);
    for case in 0..cases {
        let text = mutate(&seeds[case % seeds.len()], &mut rng);
        let mut s = match Scenario::default().with_room_file(&text) {
            Ok(s) => s,
            Err(e) => {
                assert_refusal(&e, &text, "read");
                *stages
                    .entry(format!("read {}", Problem::from(e).field))
                    .or_default() += 1;
                refused += 1;
                continue;
            }
        };
        // 100 steps, whatever length the file asked for.
        s.steps = 100;
        s.distance_km = None;
        if let Err(e) = s.checked() {
            assert_refusal(&e, &text, "checked");
            *stages
                .entry(format!("checked {}", Problem::from(e).field))
                .or_default() += 1;
            refused += 1;
            continue;
        }
        // Past the scenario's checks: the registry's (path and controller names), a layout's
        // roadmap and the first random obstacles can still refuse, by the same rule.
        let mut j = match reg.journey(&s) {
            Ok(j) => j,
            Err(e) => {
                assert_refusal(&e, &text, "journey");
                *stages
                    .entry(format!("journey {}", Problem::from(e).field))
                    .or_default() += 1;
                refused += 1;
                continue;
            }
        };
        for k in 0..100 {
            if let Err(e) = j.step(&mut ()) {
                panic!("step {k}: '{e}' for the room file, which passed its checks\n{text}");
            }
        }
        walked += 1;
    }
    eprintln!("{cases} mutants: {refused} refused, {walked} walked 100 steps; refusals {stages:?}");
    // The mutants reach both ends: not all refused at the first byte, not all harmless.
    assert!(
        refused > cases / 10 && walked > cases / 10,
        "{refused} refused, {walked} walked"
    );
}
