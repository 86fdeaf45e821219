//! How pgk touches the files it writes and the files it reads back: never through a
//! link, never into an inode it did not create, never blocking.
//!
//! **Key design decision:** every file pgk writes is created new (`O_CREAT | O_EXCL`,
//! which fails on any existing entry, a symbolic link included). Whatever held the name
//! before (a file of an earlier run, a link planted by someone else, a FIFO, a device
//! node) is removed as a directory entry first, never opened, so the target of a link and
//! the other names of a hard-linked inode are never written. The one file pgk reopens to
//! continue writing, a partial study's `results.csv`, is opened with `O_NOFOLLOW` and
//! kept only if it is a regular file with a single link. Files pgk reads back are opened
//! with `O_NOFOLLOW | O_NONBLOCK` and must be regular files, so a FIFO never hangs a run
//! and a device node is never read.

use std::fs::{File, OpenOptions};
use std::io;
use std::os::unix::fs::{MetadataExt as _, OpenOptionsExt as _};
use std::path::Path;

/// The longest name `--out` may have (bytes): the staging name beside it,
/// `.NAME.pgk-resumable` or `.NAME.pgk-partial-PID`, must fit the file system's 255.
pub const MAX_NAME_BYTES: usize = 200;

pub use pgk_sim::input::kind;

/// The error for an entry pgk does not write through or read: names what it is.
fn not_regular(what: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("{what}, not a regular file pgk wrote; pgk neither follows nor opens it"),
    )
}

/// The error of opening `path` with `O_NOFOLLOW`, said plainly where the entry is of a
/// kind pgk refuses (`ELOOP` for a link, `ENXIO` for a FIFO without a reader).
fn opening_error(path: &Path, e: io::Error) -> io::Error {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !m.is_file() => not_regular(kind(m.file_type())),
        _ => e,
    }
}

/// Creates `path` as a new, empty regular file to write. An entry already there (a file
/// of an earlier run, a link, a FIFO, a device node) is removed first, as a name: what a
/// link points to and an inode's other names are never touched. A directory is refused.
pub fn create_new(path: &Path) -> io::Result<File> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => return Err(not_regular("a directory")),
        Ok(_) => std::fs::remove_file(path)?,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o644)
        .open(path)
}

/// Writes `contents` to `path` as a new file ([`create_new`]).
pub fn write_new(path: &Path, contents: &[u8]) -> io::Result<()> {
    use io::Write as _;
    let mut f = create_new(path)?;
    f.write_all(contents)?;
    f.flush()
}

/// Opens `path`, a file pgk wrote, to read it: refused (never opened, never blocking) if
/// it is a symbolic link, a FIFO, a device node, a socket or a directory.
pub fn open_own(path: &Path) -> io::Result<File> {
    open_regular(path, OpenOptions::new().read(true))
}

/// `path` opened with `options`, `O_NOFOLLOW` and `O_NONBLOCK`, and kept only if it is a
/// regular file.
fn open_regular(path: &Path, options: &mut OpenOptions) -> io::Result<File> {
    let f = options
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| opening_error(path, e))?;
    let m = f.metadata()?;
    if !m.is_file() {
        return Err(not_regular(kind(m.file_type())));
    }
    Ok(f)
}

/// Reads `path`, a file pgk wrote, as text ([`open_own`]).
pub fn read_own(path: &Path) -> io::Result<String> {
    use io::Read as _;
    let mut text = String::new();
    open_own(path)?.read_to_string(&mut text)?;
    Ok(text)
}

/// Opens `path`, a file pgk wrote and now continues, to write: as [`open_own`], and
/// only if the file has no other name (a hard link's other names are never written).
pub fn open_own_to_continue(path: &Path) -> io::Result<File> {
    let f = open_regular(path, OpenOptions::new().write(true))?;
    if f.metadata()?.nlink() != 1 {
        return Err(not_regular("a file with other names (a hard link)"));
    }
    Ok(f)
}

/// Creates directory `dir` (and its parents) and checks that it is a directory itself,
/// not a link to one.
pub fn create_dir(dir: &Path) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let m = std::fs::symlink_metadata(dir)?;
    if !m.is_dir() {
        return Err(not_regular(kind(m.file_type())));
    }
    Ok(())
}

/// Removes the entry `path` as a name: a directory with its contents (links inside it
/// are removed, not followed), anything else by unlinking. Absent is fine.
pub fn remove_entry(path: &Path) -> io::Result<()> {
    let r = match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => std::fs::remove_dir_all(path),
        Ok(_) => std::fs::remove_file(path),
        Err(e) => Err(e),
    };
    match r {
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("pgk-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("scratch");
        d
    }

    #[test]
    fn writing_replaces_a_link_and_leaves_its_target() {
        let d = scratch("link");
        let target = d.join("target");
        std::fs::write(&target, "theirs").expect("write");
        std::os::unix::fs::symlink(&target, d.join("out")).expect("symlink");
        write_new(&d.join("out"), b"ours").expect("write_new");
        assert_eq!(std::fs::read_to_string(&target).expect("read"), "theirs");
        assert_eq!(
            std::fs::read_to_string(d.join("out")).expect("read"),
            "ours"
        );
        assert!(
            !std::fs::symlink_metadata(d.join("out"))
                .expect("meta")
                .file_type()
                .is_symlink()
        );
    }

    #[test]
    fn writing_replaces_a_hard_link_and_leaves_the_other_name() {
        let d = scratch("hard");
        std::fs::write(d.join("theirs"), "theirs").expect("write");
        std::fs::hard_link(d.join("theirs"), d.join("out")).expect("link");
        write_new(&d.join("out"), b"ours").expect("write_new");
        assert_eq!(
            std::fs::read_to_string(d.join("theirs")).expect("read"),
            "theirs"
        );
        assert!(open_own_to_continue(&d.join("out")).is_ok());
        std::fs::hard_link(d.join("out"), d.join("again")).expect("link");
        let e = open_own_to_continue(&d.join("out")).expect_err("a second name");
        assert!(e.to_string().contains("hard link"), "{e}");
    }

    #[test]
    fn reading_refuses_links_and_fifos_without_blocking() {
        let d = scratch("read");
        std::fs::write(d.join("file"), "x").expect("write");
        std::os::unix::fs::symlink(d.join("file"), d.join("link")).expect("symlink");
        let e = read_own(&d.join("link")).expect_err("a link");
        assert!(e.to_string().starts_with("a symbolic link"), "{e}");
        let fifo = d.join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = read_own(&fifo).expect_err("a FIFO");
            assert!(e.to_string().starts_with("a FIFO"), "{e}");
            let e = open_own_to_continue(&fifo).expect_err("a FIFO");
            assert!(e.to_string().starts_with("a FIFO"), "{e}");
        }
        let e = read_own(Path::new("/dev/zero")).expect_err("a device");
        assert!(e.to_string().starts_with("a device node"), "{e}");
        assert_eq!(read_own(&d.join("file")).expect("a file"), "x");
    }
}
