//! Exposes `rdw_tests::determinism_report` to a plain WebAssembly host (Node's
//! `WebAssembly.instantiate`, no wasm-bindgen): call `report()`, then read `report_len()`
//! bytes of UTF-8 JSON at `report_ptr()`.

use std::sync::Mutex;

static REPORT: Mutex<Vec<u8>> = Mutex::new(Vec::new());

/// Runs the determinism cases; returns 0 on success, 1 if a case failed (the error text is
/// the report then).
#[unsafe(no_mangle)]
pub extern "C" fn report() -> u32 {
    let (text, code) = match rdw_tests::determinism_report() {
        Ok(t) => (t, 0),
        Err(e) => (format!("error: {e}"), 1),
    };
    *REPORT.lock().unwrap() = text.into_bytes();
    code
}

/// Address of the report in linear memory.
#[unsafe(no_mangle)]
pub extern "C" fn report_ptr() -> *const u8 {
    REPORT.lock().unwrap().as_ptr()
}

/// Length of the report in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn report_len() -> u32 {
    REPORT.lock().unwrap().len() as u32
}
