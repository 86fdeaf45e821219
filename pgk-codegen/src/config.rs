//! The build-script entry point, in the style of prost-build: one [`Config`] that
//! pgk-generated's own build script and a user's build script both use.

use std::path::{Path, PathBuf};

use crate::{
    Error, LaneOptions, Math, Model, Options, Result, Scalar, generate, generate_each,
    generate_with_lanes,
};

/// Where and how to write generated code.
///
/// A build script builds a [`Model`] (pgk-models has the 6-PGK, a pendulum and a
/// two-link arm; any graph with functions will do), then compiles it into a file:
///
/// ```
/// use pgk_codegen::{Config, Function, Input, Model};
/// use pgk_symbolic::Graph;
///
/// // A model: the gravity torque of a pendulum, τ = m·g·l·sin θ.
/// let mut g = Graph::new();
/// let vars = ["theta", "m", "g", "l"].map(|n| g.symbol(n));
/// let tau = g.parse("m*g*l*sin(theta)").unwrap();
/// let f = Function::new("gravity_torque", "Gravity torque (N·m).")
///     .input(Input::array("v", &vars))
///     .output("tau", vec![tau], "τ (N·m)");
/// let model = Model { graph: g, functions: vec![f] };
///
/// // In build.rs, `Config::new()` writes to `$OUT_DIR`; here a directory of our own.
/// let dir = std::env::temp_dir().join(format!("pgk-codegen-doc-{}", std::process::id()));
/// let path = Config::new()
///     .out_dir(&dir)
///     .header_line("A pendulum.")
///     .compile(&model, "pendulum.rs")
///     .unwrap();
/// let text = std::fs::read_to_string(&path).unwrap();
/// assert!(text.contains("pub fn gravity_torque(v: &[f64; 4], tau: &mut [f64; 1])"));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
///
/// The generated file is then `include!`d by the crate that owns the build script
/// (pgk-generated's `src/lib.rs` shows the wrapper module and its attributes).
#[derive(Clone, Debug, Default)]
pub struct Config {
    out_dir: Option<PathBuf>,
    mirror_dir: Option<PathBuf>,
    options: Options,
}

impl Config {
    /// Defaults: output to `$OUT_DIR`, math functions by the `std` feature, no mirror.
    pub fn new() -> Config {
        Config::default()
    }

    /// Writes into `dir` instead of `$OUT_DIR`.
    pub fn out_dir(&mut self, dir: impl Into<PathBuf>) -> &mut Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Also writes a copy of every file into `dir`, for people to read.
    pub fn mirror_dir(&mut self, dir: impl Into<PathBuf>) -> &mut Self {
        self.mirror_dir = Some(dir.into());
        self
    }

    /// Mirrors into the directory named by the environment variable `var`, when it is
    /// set, and tells Cargo to rerun the build script when it changes (so call this from
    /// a build script only).
    pub fn mirror_dir_from_env(&mut self, var: &str) -> &mut Self {
        println!("cargo:rerun-if-env-changed={var}");
        if let Some(dir) = std::env::var_os(var) {
            self.mirror_dir = Some(PathBuf::from(dir));
        }
        self
    }

    /// Chooses the math functions of the generated code.
    pub fn math(&mut self, math: Math) -> &mut Self {
        self.options.math = math;
        self
    }

    /// Chooses the scalar type of the generated functions (`f64` by default).
    pub fn scalar(&mut self, scalar: Scalar) -> &mut Self {
        self.options.scalar = scalar;
        self
    }

    /// Adds a line to the generated file's header.
    pub fn header_line(&mut self, line: impl Into<String>) -> &mut Self {
        self.options.header.push(line.into());
        self
    }

    /// The emitter options this configuration passes to [`generate`].
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// Generates `model`'s functions into `file_name` in the output directory (and the
    /// mirror, if any), writing only when the content changed, so that dependants do not
    /// rebuild needlessly. Returns the path in the output directory.
    pub fn compile(&self, model: &Model, file_name: &str) -> Result<PathBuf> {
        let dir = self.dir()?;
        let text = generate(&model.graph, &model.functions, &self.options)?;
        self.write(&dir, file_name, &text)
    }

    /// [`Config::compile`] once per `(scalar, file name)` of `files`, from one check and
    /// lowering of each function, so that every file prints the same program (an `f64`
    /// file and its `f32` twin). Returns the paths in the output directory, in order.
    pub fn compile_scalars(&self, model: &Model, files: &[(Scalar, &str)]) -> Result<Vec<PathBuf>> {
        let dir = self.dir()?;
        let texts = generate_each(&model.graph, &model.functions, &self.scalar_options(files))?;
        self.write_all(&dir, files.iter().map(|&(_, name)| name).zip(&texts))
    }

    /// [`Config::compile_scalars`], and the functions named by `lanes` printed over the
    /// type `Lane` into `lanes_file` ([`LaneOptions`], with this configuration's header
    /// lines before its own), all from one check and lowering of each function. Returns
    /// the paths in the output directory: the scalar files in order, then the batched one.
    pub fn compile_with_lanes(
        &self,
        model: &Model,
        files: &[(Scalar, &str)],
        lanes: &LaneOptions,
        lanes_file: &str,
    ) -> Result<Vec<PathBuf>> {
        let dir = self.dir()?;
        let lanes = LaneOptions {
            header: self
                .options
                .header
                .iter()
                .chain(&lanes.header)
                .cloned()
                .collect(),
            ..lanes.clone()
        };
        let (texts, batched) = generate_with_lanes(
            &model.graph,
            &model.functions,
            &self.scalar_options(files),
            &lanes,
        )?;
        let names = files.iter().map(|&(_, name)| name).chain([lanes_file]);
        self.write_all(&dir, names.zip(texts.iter().chain([&batched])))
    }

    /// This configuration's options once per scalar of `files`.
    fn scalar_options(&self, files: &[(Scalar, &str)]) -> Vec<Options> {
        files
            .iter()
            .map(|&(scalar, _)| Options {
                scalar,
                ..self.options.clone()
            })
            .collect()
    }

    /// Writes each `(file name, text)` into `dir` (and the mirror); the paths in `dir`.
    fn write_all<'t>(
        &self,
        dir: &Path,
        files: impl Iterator<Item = (&'t str, &'t String)>,
    ) -> Result<Vec<PathBuf>> {
        files
            .map(|(name, text)| self.write(dir, name, text))
            .collect()
    }

    /// Writes `text` as `file_name` into `dir` and the mirror, each only if it changed.
    fn write(&self, dir: &Path, file_name: &str, text: &str) -> Result<PathBuf> {
        let path = dir.join(file_name);
        write_if_changed(&path, text)?;
        if let Some(mirror) = &self.mirror_dir {
            write_if_changed(&mirror.join(file_name), text)?;
        }
        Ok(path)
    }
}

impl Config {
    /// Generates `model`'s functions as C99 into `<name>.h` and `<name>.c` in the output
    /// directory (and the mirror), with `prefix` before every function and type name
    /// (`pgk_`), the header lines and the scalar (`double` or `float`) of this
    /// configuration, writing only what changed. A name or prefix the C could not use
    /// ([`crate::emit_c::check_header_name`], [`crate::emit_c::check_prefix`]: not an
    /// identifier, a keyword, reserved, a standard header's name) is refused before
    /// anything is written. Returns the paths of the header and the source.
    pub fn compile_c(&self, model: &Model, name: &str, prefix: &str) -> Result<(PathBuf, PathBuf)> {
        let dir = self.dir()?;
        let files = crate::generate_c(
            &model.graph,
            &model.functions,
            &crate::COptions {
                prefix: prefix.to_owned(),
                header_name: name.to_owned(),
                header: self.options.header.clone(),
                scalar: self.options.scalar,
            },
        )?;
        let (h, c) = (format!("{name}.h"), format!("{name}.c"));
        for d in std::iter::once(&dir).chain(self.mirror_dir.as_ref()) {
            write_if_changed(&d.join(&h), &files.header)?;
            write_if_changed(&d.join(&c), &files.source)?;
        }
        Ok((dir.join(h), dir.join(c)))
    }

    fn dir(&self) -> Result<PathBuf> {
        match &self.out_dir {
            Some(d) => Ok(d.clone()),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or_else(|| Error::Model("OUT_DIR is not set and no out_dir was given".into())),
        }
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
