//! The committed header (`include/rdw.h`) is what cbindgen makes of `src/lib.rs` now: this
//! fails when a signature, a struct or a constant changed without the header. `RDW_BLESS=1`
//! writes it anew.

#[test]
fn the_committed_header_is_current() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen reads src/lib.rs");
    let mut made = Vec::new();
    bindings.write(&mut made);
    let made = String::from_utf8(made).expect("UTF-8");
    let path = dir.join("include/rdw.h");
    if std::env::var_os("RDW_BLESS").is_some() {
        std::fs::write(&path, &made).expect("include/rdw.h");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == made,
        "crates/ffi/include/rdw.h is stale: regenerate it with RDW_BLESS=1 cargo test --release -p rdw-ffi --test header"
    );
    for f in [
        "rdw_update",
        "rdw_session_new",
        "rdw_last_error_message",
        "RDW_ERR_BUSY",
    ] {
        assert!(made.contains(f), "the header lacks {f}");
    }
}
