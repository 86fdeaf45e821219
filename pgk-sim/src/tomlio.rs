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

/// The 1-based line of a dotted key with array indices (`axis[2].key`, `task[1]`,
/// `rank.constraint[1].metric`, `samples`) in the TOML `text`: the key's own line, or its
/// table's header line when the key is a table. `None` when it is not written there.
pub(crate) fn line_of(text: &str, key: &str) -> Option<usize> {
    // The key as (name, index) segments; the last one, without an index, is the key
    // inside its table.
    let mut segs: Vec<(String, Option<usize>)> = Vec::new();
    for part in key.split('.') {
        match part.split_once('[') {
            Some((name, rest)) => {
                let idx = rest.trim_end_matches(']').parse().ok()?;
                segs.push((name.to_owned(), Some(idx)));
            }
            None => segs.push((part.to_owned(), None)),
        }
    }
    let (table, leaf) = match segs.last() {
        Some((name, None)) => (&segs[..segs.len() - 1], Some(name.clone())),
        _ => (&segs[..], None),
    };
    let table_name: Vec<&str> = table.iter().map(|s| s.0.as_str()).collect();
    let table_name = table_name.join(".");
    // How many elements each array of tables has had so far.
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let mut current = String::new();
    let mut header_line = if table.is_empty() { Some(0) } else { None };
    for (n, line) in text.lines().enumerate() {
        let t = line.trim();
        let header = t
            .strip_prefix("[[")
            .and_then(|h| h.strip_suffix("]]"))
            .map(|h| (h.trim(), true))
            .or_else(|| {
                t.strip_prefix('[')
                    .and_then(|h| h.strip_suffix(']'))
                    .map(|h| (h.trim(), false))
            });
        if let Some((h, array)) = header {
            if array {
                *counts.entry(h.to_owned()).or_default() += 1;
            }
            current = h.to_owned();
            // In the wanted table, at the wanted element of every array on its path?
            let here = current == table_name
                && table.iter().enumerate().all(|(k, (_, idx))| {
                    idx.is_none_or(|i| {
                        let prefix: Vec<&str> = table[..=k].iter().map(|s| s.0.as_str()).collect();
                        counts.get(&prefix.join(".")) == Some(&i)
                    })
                });
            if here {
                header_line = Some(n + 1);
            } else if header_line.is_some() {
                // Past the wanted table: the key is not written in it.
                if leaf.is_some() {
                    return None;
                }
            }
            continue;
        }
        if let (Some(h), Some(k)) = (header_line, &leaf) {
            let written = t
                .strip_prefix(k.as_str())
                .is_some_and(|rest| rest.trim_start().starts_with('='));
            if written && (h > 0 || current.is_empty()) {
                return Some(n + 1);
            }
        }
    }
    match leaf {
        None => header_line.filter(|&h| h > 0),
        Some(_) => None,
    }
}

/// Deserialises `text` (the contents of `file`). `per_leg` lists the dotted keys whose
/// array index is a leg (so `base.angles_deg[2]` is reported as leg 3). A control
/// character in any key or string is refused first ([`printable`]).
pub(crate) fn parse<T: DeserializeOwned>(text: &str, file: &str, per_leg: &[&str]) -> Result<T> {
    let doc = toml::de::DeTable::parse(text).map_err(|e| syntax(text, file, &e))?;
    printable(doc.get_ref(), text, file)?;
    let de = toml::Deserializer::from(doc);
    serde_path_to_error::deserialize(de).map_err(|e| key_error(e, Some(text), file, per_leg))
}

/// `key` with its control characters written as `\u{…}`: a key as it may be shown.
fn shown(key: &str) -> String {
    key.chars()
        .map(|c| {
            if c.is_control() {
                format!("\\u{{{:04x}}}", u32::from(c))
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// The first control character of `s` (`char::is_control`: `\n`, `\r`, tab, NUL, ESC, …).
fn control(s: &str) -> Option<char> {
    s.chars().find(|c| c.is_control())
}

/// Refuses a control character in any key or string of a document: every name, label and
/// path written in a file goes into a CSV cell, a JSON string, a plot title or a one-line
/// message, where a newline, a carriage return or an escape sequence would break the line
/// or the terminal. The error names the dotted key (an element of an array of tables as
/// `task[2]`) and its line.
fn printable(root: &toml::de::DeTable<'_>, text: &str, file: &str) -> Result<()> {
    use toml::de::DeValue;
    let refuse = |key: String, at: usize, what: String| Error::Key {
        file: file.to_owned(),
        line: Some(line_column(text, at).0),
        key,
        leg: None,
        message: what,
    };
    let says = |c: char| {
        format!(
            "contains a control character (U+{:04X}); names, labels and paths go into CSV \
             cells, JSON, plot titles and one-line messages",
            u32::from(c)
        )
    };
    // (table, its dotted key); arrays are walked in place, their tables pushed.
    let mut tables: Vec<(&toml::de::DeTable<'_>, String)> = vec![(root, String::new())];
    while let Some((table, path)) = tables.pop() {
        for (k, v) in table.iter() {
            let key = if path.is_empty() {
                shown(k.get_ref())
            } else {
                format!("{path}.{}", shown(k.get_ref()))
            };
            if let Some(c) = control(k.get_ref()) {
                return Err(refuse(key, k.span().start, format!("the key {}", says(c))));
            }
            // (value, element index within the key's arrays, if any)
            let mut values = vec![(v, None::<usize>)];
            while let Some((v, element)) = values.pop() {
                match v.get_ref() {
                    DeValue::String(s) => {
                        if let Some(c) = control(s) {
                            let what = match element {
                                Some(i) => format!("element {}: {}", i + 1, says(c)),
                                None => says(c),
                            };
                            return Err(refuse(key, v.span().start, what));
                        }
                    }
                    DeValue::Table(t) => match element {
                        Some(i) => tables.push((t, format!("{key}[{}]", i + 1))),
                        None => tables.push((t, key.clone())),
                    },
                    DeValue::Array(items) => {
                        values.extend(items.iter().enumerate().map(|(i, x)| (x, Some(i))));
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(())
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
    // The dotted key, an element of an array of tables inline (`axis[2].range`); the
    // indices after the last key are a leg or an element of its value.
    let mut key: Vec<String> = Vec::new();
    let mut indices: Vec<usize> = Vec::new();
    for seg in e.path().iter() {
        let name = match seg {
            Segment::Map { key: k } => k,
            Segment::Enum { variant } => variant,
            Segment::Seq { index } => {
                indices.push(*index);
                continue;
            }
            Segment::Unknown => continue,
        };
        if let Some(last) = key.last_mut() {
            for i in indices.drain(..) {
                last.push_str(&format!("[{}]", i + 1));
            }
        }
        indices.clear();
        key.push(name.clone());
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

/// Largest robot, motion or study file read (bytes): [`crate::input::MAX_FILE_BYTES`].
pub use crate::input::MAX_FILE_BYTES;

/// Reads a robot, motion or study file ([`crate::input::read_text`]): a regular file of
/// at most [`MAX_FILE_BYTES`] of UTF-8, anything else refused naming the file.
pub(crate) fn read(path: &std::path::Path) -> Result<String> {
    crate::input::read_text(path).map_err(|e| Error::io(path, e))
}
