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
//! The target is replaced only when it is absent, empty or wholly pgk's own: its
//! `manifest.json` lists every file in it, with its size, and nothing else is there. A
//! directory holding anything else is refused unless `--force`, and then pgk writes into
//! it file by file, each by rename (which replaces a symlink instead of following it),
//! never into a linked subdirectory and never over an input file; its manifest then
//! lists pgk's files alone, so the directory never becomes wholly pgk's and no later
//! run deletes a file pgk did not write.
//!
//! While a staging directory exists it is registered with [`crate::cleanup`], so SIGINT
//! and SIGTERM remove it (a resumable one is kept for `--resume`).

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::cleanup::Pending;
use crate::error::{Error, Result};
use crate::files;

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
    /// Removes the staging directory on SIGINT and SIGTERM (absent when resumable).
    pending: Option<Pending>,
}

pub use crate::files::MAX_NAME_BYTES;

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

/// `path` made absolute and, where it exists, canonical (symlinks resolved); where it
/// does not, its parent canonical and its name joined.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    let absolute = std::env::current_dir()
        .map(|d| d.join(path))
        .unwrap_or_else(|_| path.to_owned());
    match (absolute.parent(), absolute.file_name()) {
        (Some(parent), Some(name)) => resolved(parent).join(name),
        _ => absolute,
    }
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
        given_inputs: &[&Path],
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
        if name.len() > MAX_NAME_BYTES {
            return Err(refuse(format!(
                "--out {}: its last part is {} bytes long; pgk needs at most {MAX_NAME_BYTES} \
                 (it writes beside it into .NAME.pgk-partial-PID first)",
                target.display(),
                name.len()
            )));
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        let inputs: Vec<PathBuf> = given_inputs.iter().map(|p| resolved(p)).collect();
        let abs_target = resolved(target);
        for (given, input) in given_inputs.iter().zip(&inputs) {
            let relation = if abs_target == *input {
                "is"
            } else if abs_target.starts_with(input) {
                "lies inside"
            } else if input.starts_with(&abs_target) && input.is_dir() {
                "contains"
            } else {
                continue;
            };
            return Err(refuse(format!(
                "--out {} {relation} the input {}; write to another directory",
                target.display(),
                given.display()
            )));
        }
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
                let what = match files::kind(m.file_type()) {
                    "a regular file" => "a file",
                    other => other,
                };
                return Err(refuse(format!(
                    "--out {} is {what}, not a directory; pgk does not overwrite it",
                    target.display()
                )));
            }
            Ok(_) => {
                let empty = std::fs::read_dir(target)
                    .map_err(|e| Error::io(target, e))?
                    .next()
                    .is_none();
                match (empty, wholly_pgks(target)) {
                    (true, _) | (_, Ok(())) => Mode::Replace,
                    (false, Err(_)) if force => Mode::Into,
                    (false, Err(why)) => {
                        return Err(refuse(format!(
                            "--out {} holds files pgk did not write ({why}); \
                             choose a new directory, or pass --force to write into it",
                            target.display()
                        )));
                    }
                }
            }
        };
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
        std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
        let (staging, pending) = if resumable {
            let s = parent.join(format!(".{name}.pgk-resumable"));
            match std::fs::symlink_metadata(&s) {
                Ok(m) if m.is_dir() => {}
                Ok(m) => {
                    return Err(refuse(format!(
                        "{} is {}, not the directory pgk wrote; remove it",
                        s.display(),
                        files::kind(m.file_type())
                    )));
                }
                Err(_) => std::fs::create_dir(&s).map_err(|e| Error::io(&s, e))?,
            }
            (s, None)
        } else {
            let s = parent.join(format!("{prefix}{}", std::process::id()));
            let pending = Pending::new(&s);
            files::remove_entry(&s).map_err(|e| Error::io(&s, e))?;
            std::fs::create_dir(&s).map_err(|e| Error::io(&s, e))?;
            (s, Some(pending))
        };
        staged_as(&staging, target);
        Ok(OutputDir {
            target: target.to_owned(),
            staging,
            mode,
            inputs,
            committed: false,
            resumable,
            pending,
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
        // A signal now waits until the files are in place.
        let mut held = crate::cleanup::hold();
        match self.mode {
            Mode::Replace => self.replace()?,
            Mode::Into => self.write_into_existing(&files)?,
        }
        self.committed = true;
        if let Some(p) = self.pending.take() {
            p.done(&mut held);
        }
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
        let names: Vec<&str> = files.iter().map(String::as_str).chain([MANIFEST]).collect();
        // Everything checked before the first file moves, so a refusal leaves the
        // directory as it was.
        for f in &names {
            let to = self.target.join(f);
            if self.inputs.contains(&abs_target.join(f)) {
                return Err(refuse(format!(
                    "{} is an input of this command; pgk does not write over it",
                    to.display()
                )));
            }
            // Each directory on the way must be a directory itself, not a link to one.
            let mut dir = self.target.clone();
            let parts: Vec<&str> = f.split('/').collect();
            for part in &parts[..parts.len() - 1] {
                dir.push(part);
                match std::fs::symlink_metadata(&dir) {
                    Ok(m) if !m.is_dir() => {
                        return Err(refuse(format!(
                            "{} is {}; pgk does not write into it",
                            dir.display(),
                            files::kind(m.file_type())
                        )));
                    }
                    _ => {}
                }
            }
            // A file or a link is replaced (the link itself, never what it points to);
            // anything else is not pgk's to remove.
            if let Ok(m) = std::fs::symlink_metadata(&to)
                && !m.is_file()
                && !m.file_type().is_symlink()
            {
                return Err(refuse(format!(
                    "{} is {}; pgk does not replace it",
                    to.display(),
                    files::kind(m.file_type())
                )));
            }
        }
        for f in names {
            let (from, to) = (self.staging.join(f), self.target.join(f));
            if let Some(dir) = to.parent() {
                files::create_dir(dir).map_err(|e| Error::io(dir, e))?;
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

/// The staging directories of this process and the targets they stand for, as text:
/// what [`as_given`] rewrites.
static STAGED: std::sync::Mutex<Vec<(String, String)>> = std::sync::Mutex::new(Vec::new());

fn staged_as(staging: &Path, target: &Path) {
    let mut staged = STAGED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    staged.push((
        format!("{}/", staging.display()),
        format!("{}/", target.display()),
    ));
}

/// `message` with the paths of files inside this process's staging directories written
/// as the paths they will have in `--out`: an error writing
/// `out/.run.pgk-partial-77/summary.json` names `out/run/summary.json`, the file the user
/// asked for. A staging directory named on its own (an interrupted study's) is kept.
pub fn as_given(message: &str) -> String {
    let staged = STAGED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    staged
        .iter()
        .fold(message.to_owned(), |m, (staging, target)| {
            m.replace(staging, target)
        })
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
        let t = e.file_type().map_err(|e| Error::io(&path, e))?;
        if t.is_dir() {
            out.extend(list(root, &path)?);
        } else if !t.is_file() {
            return Err(Error::io(
                &path,
                std::io::Error::other(format!(
                    "{}, not a file pgk wrote; pgk does not follow or open it",
                    files::kind(t)
                )),
            ));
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
    let mut file = files::open_own(path)?;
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
    matches_manifest(dir, Depth::Contents)
}

/// The `files` of `dir`'s manifest.
fn listed_files(dir: &Path) -> std::result::Result<Vec<serde_json::Value>, String> {
    let text = files::read_own(&dir.join(MANIFEST)).map_err(|e| format!("{MANIFEST}: {e}"))?;
    let mut m: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{MANIFEST}: {e}"))?;
    match m["files"].take() {
        serde_json::Value::Array(files) => Ok(files),
        _ => Err(format!("{MANIFEST} without files")),
    }
}

/// Checks that everything in `dir` is pgk's: its manifest lists exactly the files there,
/// each a regular file of the listed size (no hashing: this is asked of every target
/// before it is replaced). `Err` names the first file that is not.
pub fn wholly_pgks(dir: &Path) -> std::result::Result<(), String> {
    matches_manifest(dir, Depth::Sizes).map_err(|e| {
        match std::fs::symlink_metadata(dir.join(MANIFEST)) {
            Err(_) => format!("it has no {MANIFEST}"),
            Ok(_) => e,
        }
    })
}

/// How closely [`matches_manifest`] compares each listed file.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Depth {
    /// Its kind (a regular file) and size.
    Sizes,
    /// Its kind, size and SHA-256.
    Contents,
}

/// Checks `dir` against its manifest: every listed file is there, a regular file of the
/// listed size (and, at [`Depth::Contents`], hash), and nothing else is. `Err` names the
/// first file that differs.
fn matches_manifest(dir: &Path, depth: Depth) -> std::result::Result<(), String> {
    let listed = listed_files(dir)?;
    let mut names = Vec::with_capacity(listed.len());
    for f in &listed {
        let name = f["name"].as_str().ok_or("a file without a name")?;
        let path = dir.join(name);
        let m = std::fs::symlink_metadata(&path)
            .map_err(|_| format!("{name} is listed in {MANIFEST} but absent"))?;
        if !m.is_file() {
            return Err(format!("{name} is {}", files::kind(m.file_type())));
        }
        if f["bytes"].as_u64() != Some(m.len()) {
            return Err(format!("{name} is not the size {MANIFEST} lists"));
        }
        if depth == Depth::Contents {
            let (_, hex) = sha256(&path).map_err(|e| format!("{name}: {e}"))?;
            if f["sha256"].as_str() != Some(hex.as_str()) {
                return Err(format!("{name}: content differs"));
            }
        }
        names.push(name.to_owned());
    }
    names.sort();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!("{} is listed twice in {MANIFEST}", w[0]));
    }
    let present = list(dir, dir).map_err(|e| e.to_string())?;
    match present
        .iter()
        .find(|n| *n != MANIFEST && names.binary_search(n).is_err())
    {
        Some(other) => Err(format!("{other} is not in its {MANIFEST}")),
        None => Ok(()),
    }
}
