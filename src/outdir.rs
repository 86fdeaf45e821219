//! Output directories that are complete or absent, never a mix.
//!
//! **Key design decision:** a command writes every file into a fresh staging directory
//! beside the target (`.NAME.pgk-partial-PID`), writes `manifest.json` (every file with
//! its size and SHA-256) last, and only then moves the staging directory into place: a
//! directory rename is atomic, so a reader of the target sees the previous complete
//! result or the new complete one. An interrupted or failed run leaves the target as it
//! was (a killed one also leaves its clearly named staging directory, which the next run
//! removes; killed between its two renames, it leaves the previous result beside the
//! target, which the next run puts back). Because the staging directory is new, nothing
//! planted in the target (a symlink, say) is ever followed.
//!
//! The target is replaced only when it is absent, empty or pgk's own (it has a
//! `manifest.json`). A directory of the user's is refused unless `--force`, and then pgk
//! writes into it file by file, each by rename (which replaces a symlink instead of
//! following it), and never over an input file.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::error::{Error, Result};

/// The manifest's file name.
pub const MANIFEST: &str = "manifest.json";

/// How the staged files reach the target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    /// The target is absent, empty or pgk's: the staging directory replaces it.
    Replace,
    /// `--force` into a directory pgk did not write: file by file.
    Into,
}

/// An output directory being written. Files go into [`OutputDir::staging`]; nothing
/// reaches the target before [`OutputDir::commit`]; dropping it uncommitted removes the
/// staging directory, unless it is resumable.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    mode: Mode,
    inputs: Vec<PathBuf>,
    committed: bool,
    resumable: bool,
}

/// The resumable staging directory of `target`: `.NAME.pgk-resumable` beside it, kept
/// when a run stops so that the next run can continue it.
pub fn resumable_staging(target: &Path) -> Option<PathBuf> {
    let name = target.file_name()?.to_string_lossy().into_owned();
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    Some(parent.join(format!(".{name}.pgk-resumable")))
}

fn refuse(message: String) -> Error {
    Error::Input(message)
}

/// `path` made absolute and, where it exists, canonical (symlinks resolved).
fn resolved(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| {
        std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_owned())
    })
}

/// Whether process `pid` is running: it has a `/proc` entry and is not a zombie (a
/// killed process stays one until its parent reaps it).
pub fn is_alive(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // `pid (comm) S …`: the state follows the last `)`.
        Ok(stat) => stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.trim_start().chars().next())
            .is_some_and(|state| !matches!(state, 'Z' | 'X')),
        Err(_) => false,
    }
}

impl OutputDir {
    /// Prepares to write `target`, refusing what would lose a file: a target that is a
    /// file, a directory of the user's (without `force`), an input inside a directory that
    /// would be replaced.
    pub fn create(target: &Path, inputs: &[&Path], force: bool) -> Result<OutputDir> {
        OutputDir::create_with(target, inputs, force, false)
    }

    /// [`OutputDir::create`] with the staging directory [`resumable_staging`]: kept as it
    /// is if it exists (the caller decides whether to continue it or empty it), and kept
    /// when the run stops uncommitted.
    pub fn create_resumable(target: &Path, inputs: &[&Path], force: bool) -> Result<OutputDir> {
        OutputDir::create_with(target, inputs, force, true)
    }

    fn create_with(
        target: &Path,
        inputs: &[&Path],
        force: bool,
        resumable: bool,
    ) -> Result<OutputDir> {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .filter(|n| n != "." && n != "..")
            .ok_or_else(|| {
                refuse(format!(
                    "--out {}: name a directory (not `.`, `..` or a root)",
                    target.display()
                ))
            })?;
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        restore_previous(&parent, &name, target);
        let meta = std::fs::symlink_metadata(target);
        let mode = match &meta {
            Err(_) => Mode::Replace,
            Ok(m) if m.file_type().is_symlink() => {
                return Err(refuse(format!(
                    "--out {} is a symbolic link; pgk does not follow it: name the directory itself",
                    target.display()
                )));
            }
            Ok(m) if !m.is_dir() => {
                return Err(refuse(format!(
                    "--out {} is a file, not a directory; pgk does not overwrite it",
                    target.display()
                )));
            }
            Ok(_) => {
                let empty = std::fs::read_dir(target)
                    .map_err(|e| Error::io(target, e))?
                    .next()
                    .is_none();
                if empty || target.join(MANIFEST).is_file() {
                    Mode::Replace
                } else if force {
                    Mode::Into
                } else {
                    return Err(refuse(format!(
                        "--out {} holds files pgk did not write (it has no {MANIFEST}); \
                         choose a new directory, or pass --force to write into it",
                        target.display()
                    )));
                }
            }
        };
        let inputs: Vec<PathBuf> = inputs.iter().map(|p| resolved(p)).collect();
        let abs_target = resolved(target);
        if mode == Mode::Replace
            && meta.is_ok()
            && let Some(i) = inputs.iter().find(|i| i.starts_with(&abs_target))
        {
            return Err(refuse(format!(
                "the input {} is inside --out {}, which pgk would replace; \
                     write to another directory",
                i.display(),
                target.display()
            )));
        }
        // Staging directories of runs that were killed.
        let prefix = format!(".{name}.pgk-partial-");
        for stale in left_by_dead_runs(&parent, &prefix) {
            let _ = std::fs::remove_dir_all(stale);
        }
        let staging = if resumable {
            parent.join(format!(".{name}.pgk-resumable"))
        } else {
            let s = parent.join(format!("{prefix}{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&s);
            s
        };
        if std::fs::symlink_metadata(&staging).is_ok_and(|m| !m.is_dir()) {
            return Err(refuse(format!(
                "{} is not a directory pgk wrote; remove it",
                staging.display()
            )));
        }
        std::fs::create_dir_all(&staging).map_err(|e| Error::io(&staging, e))?;
        Ok(OutputDir {
            target: target.to_owned(),
            staging,
            mode,
            inputs,
            committed: false,
            resumable,
        })
    }

    /// The directory files are written into until [`OutputDir::commit`].
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// Writes the manifest and moves the files into place.
    pub fn commit(mut self) -> Result<()> {
        let files = list(&self.staging, &self.staging)?;
        let manifest = manifest(&self.staging, &files)?;
        crate::output::write(&self.staging.join(MANIFEST), &manifest)?;
        match self.mode {
            Mode::Replace => self.replace()?,
            Mode::Into => self.write_into_existing(&files)?,
        }
        self.committed = true;
        Ok(())
    }

    /// The staging directory becomes the target; the previous target, if any, is moved
    /// aside first and removed after.
    fn replace(&self) -> Result<()> {
        let old = self.staging.with_file_name(
            self.staging
                .file_name()
                .map(|n| {
                    n.to_string_lossy()
                        .replace("pgk-partial", "pgk-old")
                        .replace("pgk-resumable", &format!("pgk-old-{}", std::process::id()))
                })
                .unwrap_or_default(),
        );
        let existed = self.target.exists();
        if existed {
            std::fs::rename(&self.target, &old).map_err(|e| Error::io(&self.target, e))?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if existed {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(Error::io(&self.target, e));
        }
        if existed {
            let _ = std::fs::remove_dir_all(&old);
        }
        Ok(())
    }

    /// File by file into a directory of the user's (`--force`), never over an input, the
    /// manifest last.
    fn write_into_existing(&self, files: &[String]) -> Result<()> {
        let abs_target = resolved(&self.target);
        for f in files {
            if self.inputs.contains(&abs_target.join(f)) {
                return Err(refuse(format!(
                    "{} is an input of this command; pgk does not write over it",
                    self.target.join(f).display()
                )));
            }
        }
        for f in files.iter().map(String::as_str).chain([MANIFEST]) {
            let (from, to) = (self.staging.join(f), self.target.join(f));
            if let Some(dir) = to.parent() {
                std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            }
            std::fs::rename(&from, &to).map_err(|e| Error::io(&to, e))?;
        }
        let _ = std::fs::remove_dir_all(&self.staging);
        Ok(())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed && !self.resumable {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// A run killed between moving the previous result aside (`.NAME.pgk-old-PID`) and moving
/// its own into place left the target absent: the previous result goes back in place.
/// Once the target exists, such directories of dead processes are superseded and removed.
fn restore_previous(parent: &Path, name: &str, target: &Path) {
    for old in left_by_dead_runs(parent, &format!(".{name}.pgk-old-")) {
        if std::fs::symlink_metadata(target).is_ok() {
            let _ = std::fs::remove_dir_all(&old);
        } else if verify(&old).is_ok() {
            let _ = std::fs::rename(&old, target);
        }
    }
}

/// The entries of `parent` named `PREFIXPID` whose process `PID` is no longer running,
/// sorted by name.
fn left_by_dead_runs(parent: &Path, prefix: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    let mut dead: Vec<PathBuf> = entries
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .strip_prefix(prefix)
                .and_then(|pid| pid.parse::<u32>().ok())
                .is_some_and(|pid| !is_alive(pid))
        })
        .map(|e| e.path())
        .collect();
    dead.sort();
    dead
}

/// Every file below `dir`, as paths relative to `root` with `/`, sorted.
fn list(root: &Path, dir: &Path) -> Result<Vec<String>> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let e = e.map_err(|e| Error::io(dir, e))?;
        let path = e.path();
        if path.is_dir() {
            out.extend(list(root, &path)?);
        } else if let Ok(rel) = path.strip_prefix(root) {
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            out.push(parts.join("/"));
        }
    }
    out.sort();
    Ok(out)
}

/// The size and SHA-256 (hex) of the file at `path`, read in blocks (a CSV of a million
/// samples is a gigabyte).
fn sha256(path: &Path) -> std::io::Result<(u64, String)> {
    let mut hasher = Sha256::new();
    let mut file = std::fs::File::open(path)?;
    let bytes = std::io::copy(&mut file, &mut hasher)?;
    let hex: String = hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    Ok((bytes, hex))
}

/// `manifest.json`: the version and every file with its size and SHA-256, sorted by name.
fn manifest(root: &Path, files: &[String]) -> Result<String> {
    let mut entries = Vec::with_capacity(files.len());
    for f in files {
        let path = root.join(f);
        let (bytes, hex) = sha256(&path).map_err(|e| Error::io(&path, e))?;
        entries.push(serde_json::json!({ "name": f, "bytes": bytes, "sha256": hex }));
    }
    let v = serde_json::json!({
        "written_by": format!("pgk {}", env!("CARGO_PKG_VERSION")),
        "files": entries,
    });
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}

/// Checks that `dir` is a complete pgk result: its manifest lists exactly its files, with
/// their sizes and hashes. `Err` says what differs.
pub fn verify(dir: &Path) -> std::result::Result<(), String> {
    let text =
        std::fs::read_to_string(dir.join(MANIFEST)).map_err(|e| format!("{MANIFEST}: {e}"))?;
    let m: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{MANIFEST}: {e}"))?;
    let listed = m["files"].as_array().ok_or("manifest without files")?;
    let mut names = Vec::new();
    for f in listed {
        let name = f["name"].as_str().ok_or("a file without a name")?;
        let (bytes, hex) = sha256(&dir.join(name)).map_err(|e| format!("{name}: {e}"))?;
        if f["bytes"].as_u64() != Some(bytes) {
            return Err(format!("{name}: size differs"));
        }
        if f["sha256"].as_str() != Some(hex.as_str()) {
            return Err(format!("{name}: content differs"));
        }
        names.push(name.to_owned());
    }
    let mut present = list(dir, dir).map_err(|e| e.to_string())?;
    present.retain(|n| n != MANIFEST);
    names.sort();
    if present != names {
        return Err(format!(
            "files {present:?} but the manifest lists {names:?}"
        ));
    }
    Ok(())
}
