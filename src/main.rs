//! The `pgk` command (see `pgk --help`). Every failure ends as one line on stderr,
//! `error: …`, and a non-zero exit status: 2 for a malformed command line, 1 otherwise.

use std::process::ExitCode;

use clap::Parser as _;
use clap::error::ErrorKind;
use cli::{Cli, run};

mod cli;

fn main() -> ExitCode {
    // A last resort: a bug must still end as one line, not a panic message and backtrace.
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".to_owned());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!(
            "error: internal error (a bug in pgk): {}{at}",
            msg.replace('\n', " ")
        );
    }));
    // SIGINT and SIGTERM remove the staging directories of the run (`pgk::cleanup`).
    if let Err(e) = pgk::cleanup::install() {
        eprintln!(
            "warning: cannot handle SIGINT and SIGTERM ({e}); a stopped run may leave .NAME.pgk-partial-PID"
        );
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let message = pgk::outdir::as_given(&e.to_string());
            eprintln!("error: {}", message.replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}

/// Help and version go to stdout as clap renders them; anything else becomes one line:
/// the first paragraph of clap's message, joined.
fn usage_error(e: &clap::Error) -> ExitCode {
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            ExitCode::from(2)
        }
        _ => {
            let text = e.render().to_string();
            let first: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let mut line = first.join(" ");
            if !line.starts_with("error:") {
                line = format!("error: {line}");
            }
            eprintln!("{line} (see `pgk --help`)");
            ExitCode::from(2)
        }
    }
}
