//! Replays a session log (JSON or CSV) through the native core and compares every frame's
//! gains, resets and transform bit for bit: exit 0 when all match, 2 naming the first frame
//! that differs (what `rdw replay-session` does, for `cargo xtask test` until it is on main).
//!
//! `cargo run --release -p rdw-ffi --example replay_log -- LOG`

use rdw_core::sim::session::{SessionLog, replay};
use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: replay_log LOG");
        return ExitCode::from(2);
    };
    let run = || -> Result<Result<usize, String>, String> {
        let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
        let log = SessionLog::parse(&text).map_err(|e| format!("{path}: {e}"))?;
        let reg = rdw_ffi::session::registry(None);
        let mut s = reg.session(&log.scenario).map_err(|e| e.to_string())?;
        Ok(replay(&mut s, &log)
            .map_err(|e| e.to_string())?
            .map_err(|m| m.to_string()))
    };
    match run() {
        Ok(Ok(n)) => {
            println!("replay_log: {path}: {n} frames replayed bit for bit");
            ExitCode::SUCCESS
        }
        Ok(Err(m)) => {
            eprintln!("replay_log: {path}: {m}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("replay_log: {e}");
            ExitCode::from(2)
        }
    }
}
