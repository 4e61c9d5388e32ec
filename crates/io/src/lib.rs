//! `rdw-io`: the rules every output file of the project follows, in one place, and the
//! reading of recorded walks from files (`walks`).
//!
//! - a file is never half-written: [`write_atomic`] writes a temporary file in the same
//!   folder, syncs it and renames it over the target;
//! - an existing file is never replaced unless the user said so: [`check_writable`];
//! - files that belong together appear together: [`OutputSet`] writes them all to temporary
//!   files first and renames them into place with a marker file last;
//! - two runs never write the same outputs: [`RunLock`], an advisory OS lock that a crash
//!   cannot leave behind;
//! - no output is ever one of the command's inputs, `--overwrite` or not: [`Inputs`] and
//!   [`check_output`];
//! - every error is one line naming the path: [`IoError`];
//! - a full or closed stdout or stderr is an error, not a panic: [`console`].

pub mod console;
pub mod walks;

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An input/output error with the path it concerns. Displays as one line, `PATH: WHAT`, so a
/// command can print it as it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IoError {
    pub path: PathBuf,
    pub what: String,
}

impl IoError {
    pub fn new(path: &Path, what: impl std::fmt::Display) -> Self {
        IoError {
            path: path.to_path_buf(),
            // One line whatever the OS or the caller said.
            what: what.to_string().replace(['\n', '\r'], " "),
        }
    }
}

impl std::fmt::Display for IoError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.what)
    }
}

impl std::error::Error for IoError {}

/// The folder a path's file lives in (`.` for a bare file name).
fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A name no other writer uses: the process id and a per-process counter, hidden, in the
/// target's own folder (so the final rename never crosses file systems).
fn temp_beside(path: &Path, kind: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    folder(path).join(format!(".{name}.{}.{n}.{kind}", std::process::id()))
}

/// Syncs a folder so that renames in it survive a power cut (best effort: not every system
/// can open a folder).
fn sync_folder(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Writes `bytes` to a new temporary file beside `path` and syncs it; removes it on error.
/// Why sync: a write to a full disk or a failing device reports its error at `write_all`,
/// `flush` or `sync_all`, and only then; without them the rename would publish a short file.
fn write_temp(path: &Path, bytes: &[u8]) -> Result<PathBuf, IoError> {
    let tmp = temp_beside(path, "tmp");
    let result = (|| {
        let mut f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        f.write_all(bytes)?;
        f.flush()?;
        f.sync_all()
    })();
    match result {
        Ok(()) => Ok(tmp),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(IoError::new(path, format!("cannot write: {e}")))
        }
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder (unique name: pid and
/// counter), `write_all`, `flush`, `sync_all` and a rename. Why: an interrupted or failed
/// write (Ctrl-C, a full disk) never leaves a half file under `path`; either the old file or
/// the whole new one is there. The folder must exist (see [`create_parent`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let tmp = write_temp(path, bytes)?;
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(IoError::new(path, format!("cannot write: {e}")));
    }
    sync_folder(folder(path));
    Ok(())
}

/// Creates the folder `path` will live in, if missing. Why a separate step: writing never
/// creates folders by itself, so a mistyped path fails before anything is written.
pub fn create_parent(path: &Path) -> Result<(), IoError> {
    let dir = folder(path);
    std::fs::create_dir_all(dir).map_err(|e| IoError::new(dir, format!("cannot create: {e}")))
}

/// Checks, before any work, that `path` can be written: an existing file is refused unless
/// `overwrite` (the message says to pass `--overwrite`), a folder or any other non-regular
/// file (a device, a socket) is refused always, and the folder must accept a new file (a
/// probe file is created and removed). Why: a long run must not end in a failure to save,
/// nor replace a file the user did not mean to give up.
pub fn check_writable(path: &Path, overwrite: bool) -> Result<(), IoError> {
    if path.file_name().is_none() {
        return Err(IoError::new(path, "not a file name"));
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => return Err(IoError::new(path, "is a folder, not a file")),
        Ok(m) if !m.is_file() => return Err(IoError::new(path, "not a regular file")),
        Ok(_) if !overwrite => {
            return Err(IoError::new(path, "exists: pass --overwrite to replace it"));
        }
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(IoError::new(path, e)),
    }
    let dir = folder(path);
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(IoError::new(dir, "not a folder")),
        Err(e) => return Err(IoError::new(dir, format!("folder: {e}"))),
    }
    let probe = temp_beside(path, "probe");
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| IoError::new(path, format!("folder does not accept a new file: {e}")))?;
    std::fs::remove_file(&probe).map_err(|e| IoError::new(&probe, format!("cannot remove: {e}")))
}

/// A key under which two spellings of one path compare equal: the folder resolved (symbolic
/// links, `.`, `..`) where it exists, then the file name.
fn path_key(path: &Path) -> PathBuf {
    let dir = folder(path);
    let dir = std::fs::canonicalize(dir)
        .unwrap_or_else(|_| std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf()));
    match path.file_name() {
        Some(n) => dir.join(n),
        None => dir,
    }
}

/// Whether `a` and `b` name the same file (`out/m.json` and `out/./m.json` do). Why: one
/// output given twice would be written twice and the first one lost.
pub fn same_path(a: &Path, b: &Path) -> bool {
    a == b || path_key(a) == path_key(b)
}

/// The files (and folders) a command reads, each with what named it (`--scenario s.toml`,
/// `the curvature part rl:m.onnx`). Why: `--overwrite` replaces earlier outputs, never an
/// input; a command checks every output against all of them ([`check_output`]) before
/// anything runs.
#[derive(Debug, Default, Clone)]
pub struct Inputs {
    /// What named it, the path as given, its [`path_key`], the path resolved (when it
    /// exists); resolved once, here: a suite reads thousands of walks.
    files: Vec<(String, PathBuf, PathBuf, Option<PathBuf>)>,
}

impl Inputs {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an input: `what` names it in messages (the flag and the path as given). A path
    /// given again is kept once.
    pub fn add(&mut self, what: impl Into<String>, path: impl Into<PathBuf>) -> &mut Self {
        let path = path.into();
        if !self.files.iter().any(|(_, p, _, _)| *p == path) {
            let (key, real) = (path_key(&path), std::fs::canonicalize(&path).ok());
            self.files.push((what.into(), path, key, real));
        }
        self
    }

    /// Refuses `output` if it is one of the inputs (the same file however spelled, through
    /// symbolic links too) or lies inside an input folder.
    pub fn check(&self, output: &Path) -> Result<(), IoError> {
        let out_key = path_key(output);
        let out_real = std::fs::canonicalize(output).ok();
        for (what, _, key, real) in &self.files {
            let same = out_key == *key
                || (out_real.is_some() && out_real == *real)
                || real
                    .as_ref()
                    .is_some_and(|r| out_key.starts_with(r) && r.is_dir());
            if same {
                return Err(IoError::new(
                    output,
                    format!("would overwrite the input {what}"),
                ));
            }
        }
        Ok(())
    }
}

/// The check every output of a command passes before anything runs: it is none of the
/// command's `inputs` (whatever `overwrite` says), then [`check_writable`].
pub fn check_output(path: &Path, overwrite: bool, inputs: &Inputs) -> Result<(), IoError> {
    inputs.check(path)?;
    check_writable(path, overwrite)
}

/// Files that belong together (a model, its card, its curve): [`OutputSet::stage`] them,
/// then [`OutputSet::commit`]. Why: a reader that finds the marker (the file staged with
/// [`OutputSet::marker`], renamed last) knows the whole set is there and of one run. All
/// files are written to temporary files first, so a failure before the renames (a full disk,
/// a bad path) replaces nothing; temporary files never outlive the set.
#[derive(Debug, Default)]
pub struct OutputSet {
    staged: Vec<(PathBuf, Vec<u8>)>,
    marker: Option<(PathBuf, Vec<u8>)>,
    temps: Vec<PathBuf>,
}

impl OutputSet {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a file; files are renamed in the order staged.
    pub fn stage(&mut self, path: impl Into<PathBuf>, bytes: impl Into<Vec<u8>>) -> &mut Self {
        self.staged.push((path.into(), bytes.into()));
        self
    }

    /// Sets the file renamed last, after all others succeeded (replaces an earlier marker).
    pub fn marker(&mut self, path: impl Into<PathBuf>, bytes: impl Into<Vec<u8>>) -> &mut Self {
        self.marker = Some((path.into(), bytes.into()));
        self
    }

    /// The paths in the order they will be renamed (the marker last).
    pub fn paths(&self) -> Vec<&Path> {
        self.staged
            .iter()
            .chain(self.marker.iter())
            .map(|(p, _)| p.as_path())
            .collect()
    }

    /// Writes every file to a temporary file beside it, then renames them into place in order,
    /// the marker last. Refuses a path given twice before writing anything. On an error before
    /// the renames nothing is replaced; on a failed rename the marker is not renamed (the
    /// earlier files of the set may already be new).
    pub fn commit(mut self) -> Result<(), IoError> {
        let items: Vec<(PathBuf, Vec<u8>)> = std::mem::take(&mut self.staged)
            .into_iter()
            .chain(self.marker.take())
            .collect();
        let mut seen = HashSet::new();
        for (p, _) in &items {
            if !seen.insert(path_key(p)) {
                return Err(IoError::new(p, "given twice in one set of outputs"));
            }
        }
        for (p, bytes) in &items {
            let tmp = write_temp(p, bytes)?;
            self.temps.push(tmp);
        }
        let temps = std::mem::take(&mut self.temps);
        let mut folders = Vec::new();
        for (i, ((p, _), tmp)) in items.iter().zip(&temps).enumerate() {
            if let Err(e) = std::fs::rename(tmp, p) {
                // Drop removes what is left, this one included.
                self.temps = temps[i..].to_vec();
                return Err(IoError::new(p, format!("cannot write: {e}")));
            }
            let dir = folder(p).to_path_buf();
            if !folders.contains(&dir) {
                folders.push(dir);
            }
        }
        folders.iter().for_each(|d| sync_folder(d));
        Ok(())
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        for t in &self.temps {
            let _ = std::fs::remove_file(t);
        }
    }
}

/// An advisory OS lock on a lock file (e.g. `NAME.onnx.lock` beside a run's `--out`), holding
/// the process id. Why: two runs writing the same outputs would each report success while
/// one's files silently replace the other's; the second is refused up front, with the first
/// one's pid. The OS releases the lock when the process ends however it ends, so a crash never
/// leaves a stale lock (a leftover file is just reused). The file is removed on drop.
#[derive(Debug)]
pub struct RunLock {
    file: File,
    path: PathBuf,
}

impl RunLock {
    /// Takes the lock or says who holds it. Never waits.
    pub fn acquire(path: &Path) -> Result<RunLock, IoError> {
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(path)
                .map_err(|e| IoError::new(path, format!("cannot create the lock file: {e}")))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let mut text = String::new();
                    let _ = file.read_to_string(&mut text);
                    let holder = match text.trim().parse::<u32>() {
                        Ok(pid) => format!("another run (pid {pid})"),
                        Err(_) => "another run".to_string(),
                    };
                    return Err(IoError::new(
                        path,
                        format!(
                            "held by {holder}, which is writing the same outputs; wait for it to end or write elsewhere"
                        ),
                    ));
                }
                Err(std::fs::TryLockError::Error(e)) => {
                    return Err(IoError::new(path, format!("cannot lock: {e}")));
                }
            }
            // The holder removes the file before it lets go, so a lock taken on a file that is
            // no longer (or not the one) at `path` is not a lock on `path`: try again.
            if !Self::still_at(&file, path) {
                continue;
            }
            let write = (|| {
                file.set_len(0)?;
                file.seek(SeekFrom::Start(0))?;
                writeln!(file, "{}", std::process::id())?;
                file.flush()
            })();
            write.map_err(|e| IoError::new(path, format!("cannot write the lock file: {e}")))?;
            return Ok(RunLock {
                file,
                path: path.to_path_buf(),
            });
        }
    }

    #[cfg(unix)]
    fn still_at(file: &File, path: &Path) -> bool {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }

    #[cfg(not(unix))]
    fn still_at(_file: &File, _path: &Path) -> bool {
        true
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Removed while still held (see `acquire`); elsewhere than on unix the file stays,
        // which is harmless.
        #[cfg(unix)]
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rdw-io-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn leftovers(d: &Path) -> Vec<String> {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect()
    }

    #[test]
    fn write_atomic_replaces_the_whole_file_and_leaves_no_temporary() {
        let d = dir("atomic");
        let p = d.join("a.txt");
        write_atomic(&p, b"first, longer content").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
    }

    #[test]
    fn write_atomic_into_a_missing_or_unwritable_folder_fails_naming_the_path() {
        let d = dir("atomic-fail");
        let missing = d.join("no/such/folder/a.txt");
        let e = write_atomic(&missing, b"x").unwrap_err();
        assert_eq!(e.path, missing);
        assert!(
            e.to_string().starts_with(&missing.display().to_string()),
            "{e}"
        );
        assert!(!e.to_string().contains('\n'));
        // A file where a folder should be.
        std::fs::write(d.join("file"), b"x").unwrap();
        let under_file = d.join("file/a.txt");
        let e = write_atomic(&under_file, b"x").unwrap_err();
        assert!(e.to_string().contains("file/a.txt"), "{e}");
        // No file can be created in /proc, even by root.
        let e = write_atomic(Path::new("/proc/rdw-io-test.txt"), b"x").unwrap_err();
        assert!(e.to_string().contains("/proc/rdw-io-test.txt"), "{e}");
        assert!(!Path::new("/proc/rdw-io-test.txt").exists());
    }

    #[test]
    fn check_writable_refuses_existing_files_without_overwrite_folders_and_devices() {
        let d = dir("check");
        let p = d.join("m.onnx");
        check_writable(&p, false).unwrap();
        std::fs::write(&p, b"old").unwrap();
        let e = check_writable(&p, false).unwrap_err();
        assert!(e.to_string().contains("--overwrite"), "{e}");
        assert!(e.to_string().contains("m.onnx"), "{e}");
        check_writable(&p, true).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        let e = check_writable(&d, true).unwrap_err();
        assert!(e.to_string().contains("folder"), "{e}");
        // /dev/full accepts opens but a rename would replace the device node itself.
        let e = check_writable(Path::new("/dev/full"), true).unwrap_err();
        assert!(e.to_string().contains("/dev/full"), "{e}");
        let e = check_writable(Path::new("/proc/x.onnx"), true).unwrap_err();
        assert!(e.to_string().contains("/proc/x.onnx"), "{e}");
        let e = check_writable(&d.join("missing/x.onnx"), false).unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
        assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
    }

    #[test]
    fn same_path_sees_through_dot_segments() {
        let d = dir("same");
        assert!(same_path(&d.join("m.json"), &d.join("./m.json")));
        std::fs::create_dir_all(d.join("x")).unwrap();
        assert!(same_path(&d.join("m.json"), &d.join("x/../m.json")));
        assert!(!same_path(&d.join("m.json"), &d.join("m.csv")));
    }

    #[test]
    fn an_output_that_is_an_input_is_refused_however_spelled_and_with_overwrite() {
        let d = dir("inputs");
        let cfg = d.join("run.json");
        std::fs::write(&cfg, b"input").unwrap();
        std::fs::create_dir_all(d.join("walks/a")).unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink(&cfg, d.join("link.json")).unwrap();
        let mut inputs = Inputs::new();
        inputs
            .add(format!("--config {}", cfg.display()), &cfg)
            .add("--path replay:walks", d.join("walks"));
        for out in [
            cfg.clone(),
            d.join("./run.json"),
            d.join("walks/../run.json"),
        ] {
            let e = check_output(&out, true, &inputs).unwrap_err();
            let m = e.to_string();
            assert!(m.contains("would overwrite the input --config"), "{m}");
            assert!(!m.contains('\n'));
        }
        #[cfg(unix)]
        check_output(&d.join("link.json"), true, &inputs).unwrap_err();
        let e = check_output(&d.join("walks/a/t.csv"), true, &inputs).unwrap_err();
        assert!(e.to_string().contains("--path replay:walks"), "{e}");
        check_output(&d.join("run.csv"), false, &inputs).unwrap();
        assert_eq!(std::fs::read(&cfg).unwrap(), b"input");
    }

    #[test]
    fn output_set_renames_all_with_the_marker_last() {
        let d = dir("set");
        let (a, b, m) = (d.join("m.onnx"), d.join("m.csv"), d.join("m.json"));
        std::fs::write(&a, b"old model").unwrap();
        let mut set = OutputSet::new();
        set.marker(&m, "card").stage(&a, "model").stage(&b, "curve");
        assert_eq!(set.paths(), vec![a.as_path(), b.as_path(), m.as_path()]);
        set.commit().unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"model");
        assert_eq!(std::fs::read(&b).unwrap(), b"curve");
        assert_eq!(std::fs::read(&m).unwrap(), b"card");
        // Renamed in order: the marker is not older than the others.
        let t = |p: &Path| std::fs::metadata(p).unwrap().modified().unwrap();
        assert!(t(&m) >= t(&a) && t(&m) >= t(&b));
        assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
    }

    #[test]
    fn output_set_refuses_duplicates_and_replaces_nothing() {
        let d = dir("dup");
        let a = d.join("m.onnx");
        std::fs::write(&a, b"old").unwrap();
        let mut set = OutputSet::new();
        set.stage(&a, "new").marker(d.join("./m.onnx"), "card");
        let e = set.commit().unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
        assert_eq!(std::fs::read(&a).unwrap(), b"old");
        assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
    }

    #[test]
    fn output_set_failing_before_the_renames_replaces_nothing_and_cleans_up() {
        let d = dir("fail");
        let (a, m) = (d.join("m.onnx"), d.join("m.json"));
        std::fs::write(&a, b"old model").unwrap();
        std::fs::write(&m, b"old card").unwrap();
        let mut set = OutputSet::new();
        set.stage(&a, "new model")
            .stage(d.join("missing/m.csv"), "curve")
            .marker(&m, "new card");
        let e = set.commit().unwrap_err();
        assert!(e.to_string().contains("missing/m.csv"), "{e}");
        assert_eq!(std::fs::read(&a).unwrap(), b"old model");
        assert_eq!(std::fs::read(&m).unwrap(), b"old card");
        assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
    }

    #[test]
    fn output_set_failing_rename_leaves_the_marker_alone() {
        let d = dir("rename");
        let (a, m) = (d.join("m.onnx"), d.join("m.json"));
        std::fs::write(&m, b"old card").unwrap();
        // A folder where the second file should go: writing its temporary works, the rename
        // onto a non-empty folder does not.
        let b = d.join("m.csv");
        std::fs::create_dir_all(b.join("inside")).unwrap();
        let mut set = OutputSet::new();
        set.stage(&a, "model").stage(&b, "curve").marker(&m, "card");
        let e = set.commit().unwrap_err();
        assert!(e.to_string().contains("m.csv"), "{e}");
        assert_eq!(std::fs::read(&m).unwrap(), b"old card");
        assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
    }

    #[test]
    fn second_lock_is_refused_naming_the_pid_and_released_on_drop() {
        let d = dir("lock");
        let p = d.join("m.onnx.lock");
        let first = RunLock::acquire(&p).unwrap();
        assert_eq!(
            std::fs::read_to_string(&p).unwrap().trim(),
            std::process::id().to_string()
        );
        let e = RunLock::acquire(&p).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains(&format!("pid {}", std::process::id())),
            "{msg}"
        );
        assert!(msg.contains("m.onnx.lock"), "{msg}");
        drop(first);
        assert!(!p.exists());
        let again = RunLock::acquire(&p).unwrap();
        assert_eq!(again.path(), p);
    }

    #[test]
    fn a_leftover_lock_file_without_a_holder_is_not_a_lock() {
        // What a crash leaves: the file with a dead run's pid, but no lock (the OS released it).
        let d = dir("stale");
        let p = d.join("m.onnx.lock");
        std::fs::write(&p, "999999999\n").unwrap();
        let lock = RunLock::acquire(&p).unwrap();
        assert_eq!(
            std::fs::read_to_string(&p).unwrap().trim(),
            std::process::id().to_string()
        );
        drop(lock);
    }

    #[test]
    fn lock_in_an_unwritable_folder_fails_naming_the_path() {
        let e = RunLock::acquire(Path::new("/proc/m.onnx.lock")).unwrap_err();
        assert!(e.to_string().contains("/proc/m.onnx.lock"), "{e}");
    }
}
