//! Data-driven golden tests: each `scenarios/NAME.toml` is run and its summary compared with
//! `scenarios/NAME.expected.json`. Regenerate with `RDW_BLESS=1` after a deliberate change.

use std::path::Path;

#[test]
fn scenarios_match_expected() {
    let dir = Path::new(
        &std::env::var("CARGO_MANIFEST_DIR").expect("cargo test sets CARGO_MANIFEST_DIR"),
    )
    .join("scenarios");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    names.sort();
    assert!(
        names.len() >= 4,
        "expected scenario files in {}",
        dir.display()
    );
    let bless = std::env::var_os("RDW_BLESS").is_some();
    let mut failures = Vec::new();
    for p in names {
        let text = std::fs::read_to_string(&p).unwrap();
        let s =
            rdw_core::Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let mut j = rdw_tests::journey(&s).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        j.run_to_stop(&mut ()).unwrap();
        let got = serde_json::to_string_pretty(&j.summary()).unwrap();
        let exp_path = p.with_extension("expected.json");
        if bless {
            std::fs::write(&exp_path, &got).unwrap();
        }
        let want = std::fs::read_to_string(&exp_path).unwrap_or_default();
        if want.trim() != got.trim() {
            failures.push(format!(
                "{}:\n--- expected\n{want}\n--- got\n{got}",
                p.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn bad_scenarios_are_clear_errors() {
    let cases = [
        ("reset_bufer = 0.5", "reset_bufer"),
        ("[controller]\nreset = \"t2x\"", "allowed"),
        ("path = \"spiral\"", "unknown path"),
        (
            "[room]\nshape = \"polygon\"\npolygon = [[0,0],[4,4],[4,0],[0,4]]",
            "self-intersecting",
        ),
        ("[[obstacles.fixed]]\nx = 0.0\nz = 0.0\nsize = 2.0", "start"),
        ("[obstacles]\nrandom = 3\nsize = 14.9", "could not place"),
        ("turn_speed = 0.0001", "turn_speed"),
        ("virtual = \"castle\"", "virtual: unknown layout"),
        ("virtual = \"maze\"\npath = \"office\"", "path:"),
        (
            "[virtual.room]\nwidth = 0.4\ndepth = 0.4",
            "virtual: no point of the layout",
        ),
        ("[virtual.room]\nwidth = -3", "virtual.room.width"),
        (
            "[virtual.room]\nwidth = 2000\ndepth = 2000",
            "virtual: a layout of",
        ),
    ];
    for (text, needle) in cases {
        let err = rdw_core::Scenario::from_toml(text)
            .and_then(|s| rdw_tests::journey(&s).map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(needle),
            "'{text}' gave '{err}', expected it to mention '{needle}'"
        );
        assert!(!err.contains('\n'), "one-line errors: {err}");
    }
}
