//! The benchmark suite's rules, once: the suite file and its cells (`file`), one run and the
//! field's metrics of it (`run`), the statistics (`stats`) and results.json (`results`). It
//! knows nothing of terminals, threads or the web, and builds for wasm32: the CLI (`rdw
//! suite`), the page's "rank for my room" workers and the Python package call the same code.

pub mod file;
pub mod plan;
pub mod results;
pub mod rules;
pub mod run;
pub mod stats;

pub use file::{
    Cell, CellGroup, GROUPS, HELD_OUT, MIN_LEGS, MIN_SEEDS, MY_ROOM, PathDef, Quick, Replicate,
    RoomDef, Row, StatsSettings, Suite, SuiteFile, WALKING_SPEED_MPS, buffer_label, sha256_hex,
};
pub use plan::{Job, Plan};
pub use results::{CellInfo, CellStat, MeanCi, Overall, Provenance, Results};
pub use rules::Rules;
pub use run::{
    BEYOND_THRESHOLDS, CrowdMetrics, CrowdSuiteObserver, METRICS, METRICS_CROWD, METRICS_V3,
    METRICS_V4_CROWD, Metric, RunMetrics, RunRecord, SuiteObserver, walk, walk_crowd,
};
