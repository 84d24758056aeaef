//! Standard output and error, and the exit codes.
//!
//! Every result line goes through `outln!`, which returns the write error instead of
//! panicking as `println!` does. `main` ends quietly (exit 0) when the reader of standard output
//! has gone (a closed pipe, e.g. `| head -1`), and prints one `error:` line with exit 1 for any
//! other failed write (e.g. a full disk). Diagnostics on standard error ([`warn`]) never fail
//! the command.

use std::io::Write;
use std::process::ExitCode;

/// Exit code: the command did what was asked (`solve`: every target solved).
pub const EXIT_OK: u8 = 0;
/// Exit code: an error (bad input, a file that cannot be read or written).
pub const EXIT_ERROR: u8 = 1;
/// Exit code: a usage error (unknown option, missing argument), as clap reports it.
pub const EXIT_USAGE: u8 = 2;
/// Exit code: `solve` or `track` ran, but not every target was solved (the best effort is
/// printed).
pub const EXIT_NOT_SOLVED: u8 = 3;

/// The exit-code table of `--help`.
pub const EXIT_CODES_HELP: &str = "Exit codes: 0 success; 1 error (bad input, unreadable or \
unwritable file); 2 usage error (unknown option, missing argument); 3 ran, but not every \
target was solved (solve, track).";

/// `ExitCode` of one of the codes above.
pub fn exit(code: u8) -> ExitCode {
    ExitCode::from(code)
}

/// Writes one line to standard output, returning the write error (see the module docs).
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::output::write_line(format_args!($($arg)*))
    };
}

/// The body of `outln!`.
pub fn write_line(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)
        .and_then(|_| out.write_all(b"\n"))
        .map_err(|e| anyhow::Error::new(OutputError(e)))
}

/// Flushes standard output (at the end of `main`).
pub fn flush() -> anyhow::Result<()> {
    std::io::stdout()
        .flush()
        .map_err(|e| anyhow::Error::new(OutputError(e)))
}

/// A failed write to standard output.
#[derive(Debug)]
pub struct OutputError(pub std::io::Error);

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot write to standard output: {}", self.0)
    }
}

impl std::error::Error for OutputError {}

/// Whether `e` says the reader of standard output has gone.
pub fn is_closed_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<OutputError>()
            .is_some_and(|o| o.0.kind() == std::io::ErrorKind::BrokenPipe)
            || c.downcast_ref::<std::io::Error>()
                .is_some_and(|o| o.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// One line on standard error; a failure to write it is ignored (there is nowhere left to
/// report it).
pub fn warn(line: std::fmt::Arguments<'_>) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// The message of `e` and its causes, `: `-separated, each cause left out when the message
/// before it already says it (library errors often print their source themselves).
pub fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for c in e.chain() {
        let m = c.to_string();
        if m.is_empty() || text.contains(&m) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&m);
    }
    text
}

/// Joins names as `a, b, c` for up to ten, then `… and N more`: messages stay short.
pub fn short_list<S: AsRef<str>>(names: &[S]) -> String {
    const MAX: usize = 10;
    let shown = names
        .iter()
        .take(MAX)
        .map(|s| s.as_ref())
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > MAX {
        format!("{shown}, … and {} more", names.len() - MAX)
    } else {
        shown
    }
}
