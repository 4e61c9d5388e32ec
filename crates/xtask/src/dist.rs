//! `cargo xtask dist [--out DIR] [--overwrite] [--wasm-opt]`: the playground as a folder any
//! static host serves (no server logic: every file is fetched by a relative path), so a lab
//! can put it on its own web page. Default `out/dist`.

use crate::web::{build_web, copy_dir};
use std::path::{Path, PathBuf};

/// Parses the flags, checks the destination up front, builds the page and places it.
pub(crate) fn dist(args: &[String]) -> Result<(), String> {
    let mut out = crate::root().join("out/dist");
    let (mut overwrite, mut wasm_opt) = (false, false);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => {
                out = PathBuf::from(it.next().ok_or("--out: needs a folder")?);
            }
            "--overwrite" => overwrite = true,
            "--wasm-opt" => wasm_opt = true,
            other => {
                return Err(format!(
                    "dist: unknown flag {other} (--out DIR, --overwrite, --wasm-opt)"
                ));
            }
        }
    }
    // Refused before the build, not after it.
    check_dest(&out, overwrite)?;
    let www = build_web(wasm_opt)?;
    place(&www, &out, overwrite)?;
    eprintln!(
        "xtask: static build in {} (serve the folder as it is, e.g. `python3 -m http.server` in it; .wasm as application/wasm)",
        out.display()
    );
    Ok(())
}

/// An existing destination is replaced only with `--overwrite`.
fn check_dest(out: &Path, overwrite: bool) -> Result<(), String> {
    if out.exists() && !overwrite {
        return Err(format!(
            "{} exists (--overwrite replaces it)",
            out.display()
        ));
    }
    Ok(())
}

/// Copies `from` into a temporary sibling of `out`, then swaps it in: an interrupted copy
/// never leaves half a folder where the old one was.
fn place(from: &Path, out: &Path, overwrite: bool) -> Result<(), String> {
    check_dest(out, overwrite)?;
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    let name = out
        .file_name()
        .ok_or("--out: needs a folder name")?
        .to_string_lossy()
        .to_string();
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    }
    copy_dir(from, &tmp)?;
    if out.exists() {
        std::fs::remove_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    }
    std::fs::rename(&tmp, out).map_err(|e| format!("{} -> {}: {e}", tmp.display(), out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn places_a_copy_and_replaces_only_with_overwrite() {
        let base = std::env::temp_dir().join(format!("rdw-dist-test-{}", std::process::id()));
        let (src, out) = (base.join("www"), base.join("site"));
        std::fs::create_dir_all(src.join("pkg")).unwrap();
        std::fs::write(src.join("index.html"), "page").unwrap();
        std::fs::write(src.join("pkg/a.wasm"), "wasm").unwrap();
        place(&src, &out, false).unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("pkg/a.wasm")).unwrap(),
            "wasm"
        );
        // Again without --overwrite: refused, the folder as it was.
        std::fs::write(src.join("index.html"), "new page").unwrap();
        let err = place(&src, &out, false).unwrap_err();
        assert!(err.contains("--overwrite"), "{err}");
        assert_eq!(
            std::fs::read_to_string(out.join("index.html")).unwrap(),
            "page"
        );
        place(&src, &out, true).unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("index.html")).unwrap(),
            "new page"
        );
        // No temporary folder left beside it.
        let left: Vec<_> = std::fs::read_dir(&base)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(left.len(), 2, "{left:?}");
        std::fs::remove_dir_all(&base).unwrap();
    }
}
