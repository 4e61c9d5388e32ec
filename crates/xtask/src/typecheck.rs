//! The page's JavaScript type-checked: `tsc --noEmit -p tools/typecheck` (npm `typescript`,
//! pinned in its package-lock.json) over `www/*.js` (`// @ts-check`, JSDoc types), with the
//! wasm modules' declarations that wasm-bindgen writes into `out/www`.

use crate::root;
use crate::tools::{need, run};
use crate::web::{build_web, www_out};
use std::process::Command;

pub(crate) fn typecheck() -> Result<(), String> {
    need("node", "apt-get install -y nodejs npm")?;
    // The wasm handles' types come from the built page (`pkg/rdw_web.d.ts`).
    if !www_out().join("pkg/rdw_web.d.ts").exists() {
        build_web(false)?;
    }
    let dir = root().join("tools/typecheck");
    if !dir.join("node_modules/typescript").exists() {
        run(Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund", "--prefix"])
            .arg(&dir))?;
    }
    run(Command::new("node")
        .arg(dir.join("node_modules/typescript/bin/tsc"))
        .args(["--noEmit", "-p"])
        .arg(dir.join("tsconfig.json")))
}
