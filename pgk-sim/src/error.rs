//! The one error type of pgk-sim: every failure of a robot file, a motion or a simulation,
//! each rendered as one readable line.

use std::fmt;

/// Why a robot file, a motion or a simulation was refused. `Display` gives one
/// line naming the cause (the file and key, the sample and leg, …); legs are numbered 1–6.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A key of a robot or motion file is missing, unknown, of the wrong type or shape, or
    /// holds an invalid value (docs/model.md section 8).
    #[error("{file}: {}key `{key}`: {}{message}", line_prefix(*.line), leg_prefix(*.leg))]
    Key {
        /// The file (as given on the command line), or `<robot>` / `<motion>`.
        file: String,
        /// The 1-based line of the file, when known.
        line: Option<usize>,
        /// The dotted key, e.g. `guide.stroke`.
        key: String,
        /// The leg (1–6) for per-leg values.
        leg: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A file is not valid TOML.
    #[error("{file}: line {line}, column {column}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A cell, a row or the header of a trajectory's CSV file is refused (docs/model.md
    /// section 6.1): `traj.csv: line 7, column 3 (`x2`): `abc` is not a number`.
    #[error("{file}: line {line}{}: {message}", column_suffix(.column.as_ref()))]
    Csv {
        /// The file, as given.
        file: String,
        /// The 1-based line.
        line: usize,
        /// The 1-based column and its name in the header, when one cell is at fault.
        column: Option<(usize, String)>,
        /// What is wrong.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A motion parameter is invalid (named as its command-line flag / file key).
    #[error("motion parameter `{key}`: {message}")]
    Motion {
        /// The parameter.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The model refused a sample of a motion: the first failing sample in time order.
    #[error("{label}: sample {index} of 0..{last} (t = {t:.6} s): {source}")]
    Sample {
        /// The motion's label.
        label: String,
        /// 0-based sample index (the CSV's `sample` column).
        index: usize,
        /// Index of the last sample.
        last: usize,
        /// The sample's time (s).
        t: f64,
        /// The model's reason (it names the leg where one is at fault).
        #[source]
        source: pgk_generated::Error,
    },
    /// The model refused a pose of a static pose grid: the first failing pose in grid
    /// order.
    #[error("{label}: pose {index} of 0..{last} (X, Y, Z = {:.4}, {:.4}, {:.4} m; α, β, γ = {:.2}°, {:.2}°, {:.2}°): {source}", .x[0], .x[1], .x[2], .x[3].to_degrees(), .x[4].to_degrees(), .x[5].to_degrees())]
    Pose {
        /// The task's label.
        label: String,
        /// 0-based pose index in grid order.
        index: usize,
        /// Index of the last pose.
        last: usize,
        /// The pose `(X, Y, Z, α, β, γ)` (m, rad), `rpy` convention (boxed: errors stay
        /// small).
        x: Box<[f64; 6]>,
        /// The model's reason (it names the leg where one is at fault).
        #[source]
        source: pgk_generated::Error,
    },
    /// The model refused a single evaluation (`pgk eval`) or a robot.
    #[error("{context}: {source}")]
    Model {
        /// What was being computed.
        context: String,
        /// The model's reason.
        #[source]
        source: pgk_generated::Error,
    },
    /// A run's geometry (docs/model.md section 11): its parts collide or a joint leaves
    /// its limit (`interference: rods 2 and 3, clearance -0.004 m at t = 0.41 s`), or
    /// the joints' home pose is out of reach.
    #[error("{0}")]
    Geometry(String),
    /// A run's deflection of P exceeds the task's tolerance `max_deflection_m`
    /// (docs/model.md section 12): `deflection: 12.3 µm > 10 µm (max_deflection_m =
    /// 1e-5) at t = 0.41 s`.
    #[error("{0}")]
    Deflection(String),
    /// An input of a workspace is refused (docs/model.md section 13), named as its caller
    /// names it: a flag of `pgk workspace` (`--step`) or a study key
    /// (`study.toml: task[2].workspace.step`).
    #[error("{field}: {message}")]
    Workspace {
        /// The flag or key.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Identification refused its data (docs/model.md section 15): too few samples,
    /// parameters the motion does not excite (named), a sample the model refuses (its
    /// line named).
    #[error("{0}")]
    Identify(String),
    /// An excitation was refused (docs/identification.md, "Excitation"): an option (its
    /// flag named), a centre pose out of reach or at a limit, limits that leave no motion.
    #[error("{0}")]
    Excite(String),
}

/// `, column 3 (`x2`)` or nothing.
fn column_suffix(column: Option<&(usize, String)>) -> String {
    match column {
        Some((k, name)) if name.is_empty() => format!(", column {k}"),
        Some((k, name)) => format!(", column {k} (`{name}`)"),
        None => String::new(),
    }
}

fn line_prefix(line: Option<usize>) -> Prefix {
    Prefix(line.map(|l| ("line ", l)))
}

fn leg_prefix(leg: Option<usize>) -> Prefix {
    Prefix(leg.map(|l| ("leg ", l)))
}

/// `"line 4: "`, `"leg 3: "` or nothing.
struct Prefix(Option<(&'static str, usize)>);

impl fmt::Display for Prefix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some((what, n)) => write!(f, "{what}{n}: "),
            None => Ok(()),
        }
    }
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }

    /// The model refused `context`.
    pub fn model(context: impl Into<String>, source: pgk_generated::Error) -> Error {
        Error::Model {
            context: context.into(),
            source,
        }
    }
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
