//! What the binaries (`rdw`, `train`) say on stdout and stderr, through one door: [`out`] and
//! [`err`] (or the [`outln!`](crate::outln) and [`errln!`](crate::errln) macros) write the
//! whole text and flush it, and return a [`ConsoleError`] instead of panicking as `println!`
//! does. Why: a full device (`> /dev/full`) must be an error naming the stream (exit 2, the
//! files already written kept), and a reader that went away (`rdw list | head -1`) must end
//! the command quietly with exit 0, as Unix tools do ([`closed`]).
//!
//! With the feature `clap`, [`parse`] runs clap through the same door: `--help` and
//! `--version` into a full device fail too, and every numeric flag takes `-1` as a value
//! (clap's range message instead of "unexpected argument").

use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// One of the two streams.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    Out,
    Err,
}

impl Stream {
    /// "stdout" or "stderr", as messages name it.
    pub fn name(self) -> &'static str {
        match self {
            Stream::Out => "stdout",
            Stream::Err => "stderr",
        }
    }
}

/// A write to stdout or stderr that failed: which stream, and the OS's reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConsoleError {
    pub stream: Stream,
    pub kind: io::ErrorKind,
    pub what: String,
}

impl ConsoleError {
    fn new(stream: Stream, e: &io::Error) -> Self {
        if e.kind() == io::ErrorKind::BrokenPipe {
            CLOSED.store(true, Ordering::Relaxed);
        }
        ConsoleError {
            stream,
            kind: e.kind(),
            what: e.to_string().replace(['\n', '\r'], " "),
        }
    }

    /// Whether the reader went away (a broken pipe): the command should end quietly, exit 0.
    pub fn is_closed(&self) -> bool {
        self.kind == io::ErrorKind::BrokenPipe
    }
}

impl std::fmt::Display for ConsoleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: cannot write: {}", self.stream.name(), self.what)
    }
}

impl std::error::Error for ConsoleError {}

/// The CLI's errors are `rdw_core::Error`s: a console error is an invalid-input error of the
/// field `stdout` or `stderr` (exit 2).
impl From<ConsoleError> for rdw_core::Error {
    fn from(e: ConsoleError) -> Self {
        rdw_core::Error::invalid(e.stream.name(), format!("cannot write: {}", e.what))
    }
}

/// Set at the first broken pipe on either stream.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// Whether a write met a broken pipe (the reader went away). A command that fails after that
/// ends quietly with exit 0: its reader asked for no more.
pub fn closed() -> bool {
    CLOSED.load(Ordering::Relaxed)
}

/// Maps the result of writing to `stream` (by anyone, e.g. clap) and flushes the stream.
pub fn finish(stream: Stream, written: io::Result<()>) -> Result<(), ConsoleError> {
    let flushed = written.and_then(|()| match stream {
        Stream::Out => io::stdout().lock().flush(),
        Stream::Err => io::stderr().lock().flush(),
    });
    flushed.map_err(|e| ConsoleError::new(stream, &e))
}

/// Writes all of `text` to `stream` and flushes it.
pub fn write(stream: Stream, text: &str) -> Result<(), ConsoleError> {
    let written = match stream {
        Stream::Out => io::stdout().lock().write_all(text.as_bytes()),
        Stream::Err => io::stderr().lock().write_all(text.as_bytes()),
    };
    finish(stream, written)
}

/// Writes `text` to stdout (flushed).
pub fn out(text: &str) -> Result<(), ConsoleError> {
    write(Stream::Out, text)
}

/// Writes `text` to stderr (flushed).
pub fn err(text: &str) -> Result<(), ConsoleError> {
    write(Stream::Err, text)
}

/// `println!` that returns a `Result<(), ConsoleError>` ([`out`]).
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::console::out(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that returns a `Result<(), ConsoleError>` ([`err`]).
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::console::err(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// The last words of a binary that failed with `message`: `error: MESSAGE` on stderr and
/// exit code `code`, or nothing and 0 when the reader went away ([`closed`]). Why: nothing
/// is left to tell a reader who left; and a stderr that fails too cannot be told either.
pub fn fail(message: &dyn std::fmt::Display, code: u8) -> u8 {
    if closed() {
        return 0;
    }
    let _ = errln!("error: {message}");
    code
}

/// Parses the process's arguments with `cmd`, every argument that takes a value allowing
/// negative numbers (so `--steps -1` reaches the value's own check). `Err` holds the exit
/// code to end with ([`clap_exit`]).
#[cfg(feature = "clap")]
pub fn parse(cmd: clap::Command) -> Result<clap::ArgMatches, u8> {
    negative_numbers(cmd).try_get_matches().map_err(clap_exit)
}

/// Writes clap's help, version or usage error through [`finish`]; the exit code: 0 after
/// help or version (or a broken pipe), 2 after a usage error or a failed write (the message
/// on stderr).
#[cfg(feature = "clap")]
pub fn clap_exit(e: clap::Error) -> u8 {
    let (stream, code) = if e.use_stderr() {
        (Stream::Err, 2)
    } else {
        (Stream::Out, 0)
    };
    match finish(stream, e.print()) {
        Ok(()) => code,
        Err(w) => fail(&w, 2),
    }
}

/// `cmd` and its subcommands with `allow_negative_numbers` on every argument that takes a
/// value: one rule for every numeric flag.
#[cfg(feature = "clap")]
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    let mut cmd = cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    });
    for n in names {
        cmd = cmd.mut_subcommand(n, negative_numbers);
    }
    cmd
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn console_errors_are_one_line_naming_the_stream() {
        let e = ConsoleError::new(
            Stream::Out,
            &io::Error::from_raw_os_error(28), // ENOSPC
        );
        let m = e.to_string();
        assert!(m.starts_with("stdout: cannot write: "), "{m}");
        assert!(!m.contains('\n'));
        assert!(!e.is_closed());
        let core: rdw_core::Error = e.into();
        assert!(core.to_string().starts_with("stdout: "), "{core}");
    }

    #[cfg(feature = "clap")]
    #[test]
    fn every_argument_with_a_value_takes_negative_numbers() {
        let cmd = clap::Command::new("t")
            .arg(
                clap::Arg::new("n")
                    .long("n")
                    .value_parser(clap::value_parser!(u64)),
            )
            .subcommand(
                clap::Command::new("s").arg(
                    clap::Arg::new("x")
                        .long("x")
                        .value_parser(clap::value_parser!(f64)),
                ),
            );
        let cmd = negative_numbers(cmd);
        let e = cmd
            .clone()
            .try_get_matches_from(["t", "--n", "-1"])
            .unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation, "{e}");
        let m = cmd.try_get_matches_from(["t", "s", "--x", "-1.5"]).unwrap();
        let s = m.subcommand_matches("s").unwrap();
        assert_eq!(s.get_one::<f64>("x"), Some(&-1.5));
    }
}
