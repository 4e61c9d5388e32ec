//! The native side of the trainer's throughput comparison (`tests/e2e/measure-train.mjs`):
//! `throughput CONFIG.json UPDATES` runs UPDATES PPO updates of the configuration (JSON, the
//! page's worker's format) through the same `train::session::Session` the worker runs, and
//! prints each update's row as one JSON line. Run with `RAYON_NUM_THREADS=1` for one thread
//! (rayon's rollouts and candle's matrix products both read it).

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: throughput CONFIG.json UPDATES";
    let (Some(path), Some(n)) = (args.get(1), args.get(2).and_then(|s| s.parse::<u64>().ok()))
    else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let fail = |m: String| -> ! {
        eprintln!("error: {m}");
        std::process::exit(2);
    };
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(format!("{path}: {e}")));
    let mut s = train::session::from_config_json(&text).unwrap_or_else(|e| fail(e.to_string()));
    eprintln!("threads: {}", rayon::current_num_threads());
    for _ in 0..n {
        let row = s.iterate().unwrap_or_else(|e| fail(e.to_string()));
        println!(
            "{}",
            train::session::row_json(&row).unwrap_or_else(|e| fail(e))
        );
    }
}
