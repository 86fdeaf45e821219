//! What a run stopped by SIGINT (Ctrl-C) or SIGTERM leaves behind: nothing but what it
//! was asked to keep.
//!
//! **Key design decision:** every staging directory and temporary file a command writes
//! is registered here while it exists ([`Pending`]). A thread waits for SIGINT and
//! SIGTERM ([`install`]); on either it removes every registered path and exits with
//! status 128 + the signal's number, as the shell reports a process killed by it. A
//! commit holds the registry ([`hold`]) while it renames files into place, so a signal
//! waits for the renames to end and never leaves a half-moved result. A study's
//! resumable staging directory is not registered: `--resume` continues it.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The paths to remove when the process is stopped.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> MutexGuard<'static, Vec<PathBuf>> {
    PENDING
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Starts the thread that, on SIGINT or SIGTERM, removes the registered paths, prints
/// one line on stderr and exits. Call once, first thing in `main`.
pub fn install() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("pgk-signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                let paths = pending();
                for p in paths.iter() {
                    let _ = crate::files::remove_entry(p);
                }
                let name = if signal == SIGINT {
                    "SIGINT"
                } else {
                    "SIGTERM"
                };
                eprintln!("error: stopped by {name}; nothing was written");
                std::process::exit(128 + signal);
            }
        })?;
    Ok(())
}

/// A path removed if the process is stopped while this value lives.
#[derive(Debug)]
pub struct Pending {
    path: PathBuf,
    registered: bool,
}

impl Pending {
    /// Registers `path`.
    pub fn new(path: &Path) -> Pending {
        pending().push(path.to_owned());
        Pending {
            path: path.to_owned(),
            registered: true,
        }
    }

    /// Unregisters the path in the registry `held` (from [`hold`]): it is no longer
    /// removed on a signal.
    pub fn done(mut self, held: &mut Vec<PathBuf>) {
        unregister(held, &self.path);
        self.registered = false;
    }
}

fn unregister(paths: &mut Vec<PathBuf>, path: &Path) {
    if let Some(i) = paths.iter().rposition(|p| p == path) {
        paths.remove(i);
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if self.registered {
            unregister(&mut pending(), &self.path);
        }
    }
}

/// The registry held: a signal arriving meanwhile is handled once the guard is dropped.
/// Held by a commit while it moves files into place.
pub fn hold() -> MutexGuard<'static, Vec<PathBuf>> {
    pending()
}
