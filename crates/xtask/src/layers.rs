//! The import check of `cargo xtask test`: every `crate::` path in rdw-core outside test code
//! points to its own layer or one below it (ARCHITECTURE.md's layer order), and in every crate
//! no two top-level modules import each other (no loop). Paths are read from the source text,
//! not only `use` lines: `crate::sim::Sim::new(..)` inside a function counts too. Hand-written
//! because no crate checks module layering (cargo-modules draws graphs, it does not judge them).

use crate::root;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// rdw-core's layers, lowest first: a file may name `crate::X` only for X in its own layer
/// or below. `lib.rs` (the re-exports) and `testing.rs` (test helpers) stand above all.
pub(crate) const CORE_LAYERS: [&[&str]; 7] = [
    &["units", "error", "hash"],
    &["geom"],
    &["scenario"],
    &["sim"],
    &["registry"],
    &["controllers"],
    &["rl"],
];

fn layer_of(module: &str) -> Option<usize> {
    CORE_LAYERS.iter().position(|l| l.contains(&module))
}

/// The source with comments, string and char literals blanked and every `#[cfg(test)]` item
/// (a test module, a test-only function) removed.
pub(crate) fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if b[i] == b'r' && i + 1 < b.len() && (b[i + 1] == b'"' || b[i + 1] == b'#') {
            // A raw string r"..", r#".."#: skip to its closing quote and hashes.
            let mut j = i + 1;
            let mut hashes = 0;
            while j < b.len() && b[j] == b'#' {
                hashes += 1;
                j += 1;
            }
            if j < b.len() && b[j] == b'"' {
                let close: Vec<u8> = std::iter::once(b'"')
                    .chain(std::iter::repeat_n(b'#', hashes))
                    .collect();
                j += 1;
                while j < b.len() && !b[j..].starts_with(&close) {
                    j += 1;
                }
                i = (j + close.len()).min(b.len());
                out.push_str("\"\"");
            } else {
                out.push('r');
                i += 1;
            }
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // A char literal ('x', '\n'); a lifetime ('a) is left as it is.
            i += 1;
            while i < b.len() && b[i] != b'\'' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("' '");
        } else {
            let c = src[i..].chars().next().unwrap_or(' ');
            out.push(c);
            i += c.len_utf8();
        }
    }
    drop_test_items(&out)
}

/// Removes each item marked `#[cfg(test)]` (up to its matching `}` or its `;`).
fn drop_test_items(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(k) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..k]);
        let item = &rest[k..];
        let (mut depth, mut end) = (0i32, item.len());
        for (j, c) in item.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = j + 1;
                        break;
                    }
                }
                ';' if depth == 0 => {
                    end = j + 1;
                    break;
                }
                _ => {}
            }
        }
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

/// The first segments of every `crate::` path in `code`, `crate::{a::.., b}` groups included.
pub(crate) fn crate_modules(code: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        let before = rest[..k].chars().next_back();
        rest = &rest[k + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue; // `rdw_core::` or `$crate::`-like tails are not this crate's paths
        }
        let t = rest.trim_start();
        if let Some(group) = t.strip_prefix('{') {
            // Top-level names of the group: split at depth-0 commas.
            let mut depth = 0;
            let mut start = 0;
            for (j, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => {
                        found.insert(ident(group[start..j].trim()));
                        break;
                    }
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        found.insert(ident(group[start..j].trim()));
                        start = j + 1;
                    }
                    _ => {}
                }
            }
        } else {
            found.insert(ident(t));
        }
    }
    found.remove("");
    found
}

/// A file's top-level module in its crate (`src/sim/step.rs` -> `sim`); `None` for the root.
fn top_module(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel
        .components()
        .next()?
        .as_os_str()
        .to_string_lossy()
        .to_string();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (!matches!(name.as_str(), "lib" | "main")).then_some(name)
}

/// The problems of one crate's `src`: upward imports (when `layers` is given) and loops
/// between top-level modules.
pub(crate) fn problems(src: &Path, layers: bool) -> Vec<String> {
    let mut files = Vec::new();
    crate::tools::tree_files(src, &mut files);
    files.retain(|f| f.extension().is_some_and(|x| x == "rs"));
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut out = Vec::new();
    for f in &files {
        let Some(module) = top_module(src, f) else {
            continue;
        };
        if module == "testing" {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap_or_default();
        let used = crate_modules(&code_only(&text));
        let shown = f.strip_prefix(root()).unwrap_or(f).display().to_string();
        if layers {
            let Some(own) = layer_of(&module) else {
                out.push(format!(
                    "{shown}: module `{module}` is in no layer (xtask layers.rs)"
                ));
                continue;
            };
            for m in &used {
                match layer_of(m) {
                    Some(l) if l > own => out.push(format!(
                        "{shown}: imports crate::{m}, a layer above `{module}`"
                    )),
                    None if m != "testing" => {
                        out.push(format!("{shown}: imports crate::{m}, which is in no layer"))
                    }
                    _ => {}
                }
            }
        }
        for m in used {
            if m != module {
                edges.entry(module.clone()).or_default().insert(m);
            }
        }
    }
    // A loop is a pair or ring of modules reaching each other: report each module on one.
    for start in edges.keys() {
        let mut seen = BTreeSet::new();
        let mut stack: Vec<&String> = edges[start].iter().collect();
        while let Some(m) = stack.pop() {
            if m == start {
                out.push(format!(
                    "{}: module `{start}` imports a module that imports it back (a loop)",
                    src.strip_prefix(root()).unwrap_or(src).display()
                ));
                break;
            }
            if seen.insert(m.clone()) {
                stack.extend(edges.get(m).into_iter().flatten());
            }
        }
    }
    out
}

/// `cargo xtask test`'s first step: the core's layers and every crate's module loops.
pub(crate) fn check() -> Result<(), String> {
    let mut all = problems(&root().join("crates/core/src"), true);
    let crates = root().join("crates");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&crates)
        .map_err(|e| format!("{}: {e}", crates.display()))?
        .flatten()
        .map(|e| e.path().join("src"))
        .filter(|p| p.is_dir() && !p.ends_with("core/src"))
        .collect();
    dirs.sort();
    for d in dirs {
        all.extend(problems(&d, false));
    }
    if all.is_empty() {
        eprintln!("xtask: imports point one way (core layers and every crate's modules)");
        Ok(())
    } else {
        Err(format!("import check failed:\n  {}", all.join("\n  ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_paths_in_code_not_in_comments_strings_or_tests() {
        let src = r#"
            use crate::geom::Space;
            use crate::{units::STEP, sim::{Sim, User}};
            // crate::rl in a comment
            fn f() { let _ = "crate::registry"; crate::scenario::Scenario::default(); }
            fn g() -> rdw_core::rl::Env { todo!() }
            #[cfg(test)]
            mod tests { use crate::controllers::apf; }
        "#;
        let m = crate_modules(&code_only(src));
        let want: BTreeSet<String> = ["geom", "units", "sim", "scenario"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(m, want);
    }

    #[test]
    fn an_upward_import_and_a_loop_are_found() {
        let d = std::env::temp_dir().join(format!("rdw-layers-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("geom")).unwrap();
        std::fs::write(d.join("lib.rs"), "pub mod geom; pub mod sim;").unwrap();
        std::fs::write(d.join("geom/mod.rs"), "fn f() { crate::sim::step(); }").unwrap();
        std::fs::write(d.join("sim.rs"), "use crate::geom::Space;").unwrap();
        let p = problems(&d, true);
        assert!(
            p.iter()
                .any(|l| l.contains("imports crate::sim, a layer above `geom`")),
            "{p:?}"
        );
        assert_eq!(
            p.iter().filter(|l| l.contains("a loop")).count(),
            2,
            "{p:?}"
        );
        std::fs::write(d.join("geom/mod.rs"), "pub struct Space;").unwrap();
        assert!(problems(&d, true).is_empty());
        let _ = std::fs::remove_dir_all(&d);
    }
}
