//! The build-script entry point, in the style of prost-build.

use std::path::{Path, PathBuf};

use pgk_symbolic::Graph;

use crate::{Error, Function, Math, Options, Result, generate};

/// Where and how to write generated code.
///
/// ```no_run
/// let m = pgk_codegen::models::pendulum::model().unwrap();
/// pgk_codegen::Config::new()
///     .out_dir("target/generated")
///     .compile(&m.graph, &m.functions, "pendulum.rs")
///     .unwrap();
/// ```
#[derive(Clone, Debug, Default)]
pub struct Config {
    out_dir: Option<PathBuf>,
    options: Options,
}

impl Config {
    /// Defaults: output to `$OUT_DIR`, math functions by the `std` feature.
    pub fn new() -> Config {
        Config::default()
    }

    /// Writes into `dir` instead of `$OUT_DIR`.
    pub fn out_dir(&mut self, dir: impl Into<PathBuf>) -> &mut Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Chooses the math functions of the generated code.
    pub fn math(&mut self, math: Math) -> &mut Self {
        self.options.math = math;
        self
    }

    /// Adds a line to the generated file's header.
    pub fn header_line(&mut self, line: impl Into<String>) -> &mut Self {
        self.options.header.push(line.into());
        self
    }

    /// Generates `functions` into `file_name` in the output directory, writing only when
    /// the content changed (so dependants do not rebuild needlessly). Returns the path.
    pub fn compile(&self, g: &Graph, functions: &[Function], file_name: &str) -> Result<PathBuf> {
        let dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or_else(|| {
                    Error::Model("OUT_DIR is not set and no out_dir was given".into())
                })?,
        };
        let text = generate(g, functions, &self.options)?;
        let path = dir.join(file_name);
        write_if_changed(&path, &text)?;
        Ok(path)
    }
}

/// Writes `text` to `path` unless the file already holds exactly that.
pub fn write_if_changed(path: &Path, text: &str) -> Result<()> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return Ok(());
    }
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|source| Error::Io {
            path: parent.to_owned(),
            source,
        })?;
    }
    std::fs::write(path, text).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })
}
