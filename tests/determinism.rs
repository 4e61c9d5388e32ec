//! The native half of the determinism check: the report must equal the committed golden
//! file, which the wasm32 half (`cargo xtask test`, under Node) compares against too.
//! Regenerate with `RDW_BLESS=1 cargo test --release -p rdw-tests --test determinism`.

#[test]
fn native_matches_golden() {
    let report = rdw_tests::determinism_report().unwrap();
    let path = &format!(
        "{}/golden/determinism.json",
        std::env::var("CARGO_MANIFEST_DIR").expect("cargo test sets CARGO_MANIFEST_DIR")
    );
    if std::env::var_os("RDW_BLESS").is_some() {
        std::fs::write(path, &report).unwrap();
    }
    let golden = std::fs::read_to_string(path).expect("golden file; bless with RDW_BLESS=1");
    assert_eq!(
        report.trim(),
        golden.trim(),
        "native run differs from {path}"
    );
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let (_, s) = rdw_tests::determinism_cases().remove(1);
    let s = rdw_core::Scenario { steps: 20_000, ..s };
    let run = |s: &rdw_core::Scenario| {
        let mut j = rdw_tests::journey(s).unwrap();
        rdw_tests::fingerprint_sim(&mut j, s.steps).unwrap()
    };
    assert_eq!(run(&s), run(&s));
    assert_ne!(
        run(&s)["trajectory_fnv"],
        run(&rdw_core::Scenario {
            seed: s.seed + 1,
            ..s.clone()
        })["trajectory_fnv"]
    );
}
