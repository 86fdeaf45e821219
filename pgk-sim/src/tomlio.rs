//! Reading TOML files into serde structs with errors that name the file, the line and the
//! dotted key (through `serde_path_to_error`).

use serde::de::DeserializeOwned;
use serde_path_to_error::Segment;

use crate::error::{Error, Result};

/// 1-based line and column of byte offset `at` in `text`.
pub(crate) fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = text.get(..at.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Deserialises `text` (the contents of `file`). `per_leg` lists the dotted keys whose
/// array index is a leg (so `base.angles_deg[2]` is reported as leg 3).
pub(crate) fn parse<T: DeserializeOwned>(text: &str, file: &str, per_leg: &[&str]) -> Result<T> {
    let de = toml::Deserializer::parse(text).map_err(|e| syntax(text, file, &e))?;
    serde_path_to_error::deserialize(de).map_err(|e| key_error(e, Some(text), file, per_leg))
}

/// Deserialises an already parsed TOML table (no line numbers in its errors): what a
/// study builds for each design, without printing and parsing the text again.
pub(crate) fn from_table<T: DeserializeOwned>(
    table: toml::Table,
    file: &str,
    per_leg: &[&str],
) -> Result<T> {
    serde_path_to_error::deserialize(toml::Value::Table(table))
        .map_err(|e| key_error(e, None, file, per_leg))
}

/// The error of a key: its dotted path, its leg for a per-leg key, and its line when the
/// text is known.
fn key_error(
    e: serde_path_to_error::Error<toml::de::Error>,
    text: Option<&str>,
    file: &str,
    per_leg: &[&str],
) -> Error {
    let mut key = Vec::new();
    let mut indices = Vec::new();
    for seg in e.path().iter() {
        match seg {
            Segment::Map { key: k } => key.push(k.clone()),
            Segment::Enum { variant } => key.push(variant.clone()),
            Segment::Seq { index } => indices.push(*index),
            Segment::Unknown => {}
        }
    }
    let key = key.join(".");
    let inner = e.into_inner();
    let line = match (inner.span(), text) {
        (Some(s), Some(text)) => Some(line_column(text, s.start).0),
        _ => None,
    };
    let message = inner
        .message()
        .trim()
        .replace("unknown field", "unknown key")
        .replace("expected one of", "expected one of the keys")
        .replace("invalid type: ", "got ");
    let (leg, message) = match (indices.first(), per_leg.contains(&key.as_str())) {
        (Some(&i), true) => (Some(i + 1), message),
        (Some(&i), false) => (None, format!("element {}: {message}", i + 1)),
        (None, _) => (None, message),
    };
    if key.is_empty() {
        Error::Syntax {
            file: file.to_owned(),
            line: line.unwrap_or(1),
            column: 1,
            message,
        }
    } else {
        Error::Key {
            file: file.to_owned(),
            line,
            key,
            leg,
            message,
        }
    }
}

fn syntax(text: &str, file: &str, e: &toml::de::Error) -> Error {
    let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
    Error::Syntax {
        file: file.to_owned(),
        line,
        column,
        message: e.message().trim().replace('\n', " "),
    }
}

/// Reads a file to a string.
/// Largest robot or motion file read (bytes): a real one is a few hundred bytes, and the
/// limit keeps `/dev/zero` or a mistyped path to a large file from taking the machine's
/// memory and minutes before an error.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Reads a robot or motion file, refusing one larger than [`MAX_FILE_BYTES`] (without
/// reading more than that) and one that is not UTF-8.
pub(crate) fn read(path: &std::path::Path) -> Result<String> {
    use std::io::Read as _;
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    let file_name = path.display().to_string();
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Error::Key {
            file: file_name,
            line: None,
            key: "(file)".into(),
            leg: None,
            message: format!(
                "larger than {} bytes, the limit for robot and motion files",
                MAX_FILE_BYTES
            ),
        });
    }
    String::from_utf8(bytes).map_err(|_| Error::Key {
        file: file_name,
        line: None,
        key: "(file)".into(),
        leg: None,
        message: "not UTF-8 text".into(),
    })
}
