//! The `pgk` command: argument definitions (clap derive) and the subcommands. This module
//! belongs to the binary: the libraries (pgk-sim, pgk-generated) take plain values, and
//! the flags are turned into them here. `src/main.rs` parses the arguments and turns
//! every error into one line on stderr.

use std::io::Write as _;
use std::path::PathBuf;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand};
use nalgebra::{Matrix6, Vector3, Vector6};
use pgk::error::{Error, Result};
use pgk::outdir::OutputDir;
use pgk::output;
use pgk_generated::{Convention, Robot};
use pgk_sim::motion::{LawKind, MAX_EXTENT, MotionConfig, PathKind, TiltPattern, compact};
use pgk_sim::robot_file;

/// The 6-PGK parallel robot: inverse dynamics of the paper's test motions, single-state
/// evaluation and code generation. Units are SI (m, kg, s, N, rad) unless a flag's name
/// says otherwise; legs and actuators are numbered 1–6.
#[derive(Debug, Parser)]
#[command(name = "pgk", version, propagate_version = true)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the paper's six test sets (Fig. 3–8, three variants each) and the two tilt sets
    /// with mirrored guides, and write, for each
    /// figure, plots of the actuator forces (N) and the actuator force index (%) against
    /// time (SVG and PNG), a CSV of every sample and DIR/summary.json; print the summary.
    Paper(PaperArgs),
    /// Simulate one test motion (every parameter of docs/model.md section 6 as a flag or a
    /// motion TOML file), or a trajectory CSV file (--trajectory, section 6.1), and write
    /// its CSV, plots and summary.json.
    Simulate(SimulateArgs),
    /// Evaluate the model at one state and print one JSON object: q (m), qd (m/s),
    /// qdd (m/s²), inverse_jacobian, mass_matrix, coriolis_matrix, coriolis_vector,
    /// gravity, generalized_forces, actuator_forces (N, the drives' friction included),
    /// friction (N, c_v·q̇ + F_c·sign(q̇) of the robot's [drive]), actuator_forces_rigid
    /// (N, without it), afi (%, of actuator_forces), angular_velocity
    /// (rad/s), angular_acceleration (rad/s²), and the stiffness at P (docs/model.md
    /// section 12): stiffness_matrix (for the twist at P), deflection under the wrench
    /// (m, rad; null where the legs do not hold P), min_translational_stiffness_N_per_m.
    /// Matrices are lists of rows; row i of the inverse Jacobian is leg i.
    Eval(EvalArgs),
    /// Write the model with one robot's numbers folded in, as a standalone no_std Rust
    /// source (`--lang rust`, the default: math from the `libm` crate) or a C99 header and
    /// source (`--lang c`); functions without a parameters argument. The C also holds the
    /// controller's kit: PREFIXactuator_forces (checked, the drive's friction included, as
    /// pgk eval reports it), PREFIXforward_kinematics, PREFIXcheck_state, PREFIXfriction,
    /// the robot's limits, the derivatives of inverse and forward dynamics and
    /// PREFIXregressor, the regressor of the standard parameters (docs/codegen.md).
    Generate(GenerateArgs),
    /// Forward kinematics: the pose (m, rad) whose actuator positions are Q1..Q6 (m), by
    /// Newton–Raphson on the leg closures; prints JSON {"pose": [...], "iterations": n,
    /// "residual": r} with the residual max_i |q_i(pose) − Q_i| in m. Refused as singular
    /// where the positions do not determine the pose: wherever `pgk eval` calls the pose
    /// singular, and where the angles' Jacobian has a condition estimate above 1e8.
    Fk(FkArgs),
    /// Run a design study (STUDY.toml: a base robot, axes over robot-file keys, tasks):
    /// every design × task simulated, one row of DIR/results.csv each with its sizing
    /// metrics or the reason it failed, the designs ranked in DIR/ranking.csv and
    /// DIR/summary.json.
    // STUDY.toml and --out are required unless `merge` follows, so that a missing one is
    // a usage error (status 2) as everywhere else.
    #[command(
        mut_arg("study", |a| a.required(true)),
        mut_arg("out", |a| a.required(true)),
        subcommand_negates_reqs = true
    )]
    Study(StudyArgs),
    /// Compare two or more robots (the first is the reference) through the paper's six
    /// test sets, or a study file's tasks: curves overlaid per task in DIR, the
    /// differences per task, actuator and metric in DIR/differences.csv.
    Compare(CompareArgs),
    /// The constant-orientation workspace (docs/model.md section 13): every point of a box
    /// grid of P positions (cell centres) checked for reach, stroke, joint angles,
    /// clearances and conditioning; DIR/workspace.csv and DIR/workspace.parquet (one row
    /// per point), DIR/summary.json (volume, counts per reason, the inside's bounds, the
    /// largest ball on the box's axis) and pictures (slices, a section, a 3-D view).
    Workspace(WorkspaceArgs),
    /// Identify a built robot's dynamic parameters (docs/model.md section 15,
    /// docs/identification.md): with --base, print its base parameters as expressions in
    /// the standard ones; with --data, estimate them from measured poses and forces
    /// (weighted least squares) and write DIR/summary.json, DIR/identified.toml and the
    /// pictures.
    #[command(group(clap::ArgGroup::new("what").required(true).args(["base", "data"])))]
    Identify(IdentifyArgs),
    /// An exciting trajectory for identification (docs/identification.md, "Excitation"):
    /// a periodic Fourier motion of the pose about a centre, at rest there at both ends,
    /// whose coefficients minimise cond(W) of the stacked base regressor within the
    /// strokes, speed limit, drive capacity, joint limits and clearances; writes
    /// DIR/trajectory.csv (for `pgk simulate --trajectory`), DIR/excitation.json and
    /// DIR/pose.svg/.png.
    Excite(ExciteArgs),
}

/// `pgk excite`.
#[derive(Debug, Args)]
pub struct ExciteArgs {
    /// Robot file (TOML, docs/model.md section 8): the geometry, masses and limits.
    #[arg(long, value_name = "ROBOT.toml")]
    pub robot: PathBuf,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Write into an existing directory that pgk did not write [default: refuse].
    #[arg(long)]
    pub force: bool,
    /// Harmonics per pose coordinate, at least 2 [default: 5].
    #[arg(long, value_name = "L")]
    pub harmonics: Option<usize>,
    /// Base frequency (Hz); the period is its inverse [default: 0.2].
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub frequency: Option<f64>,
    /// The centre pose: X, Y, Z (m), roll, pitch, yaw (rad, `rpy`) [default: the robot's
    /// joints.home].
    #[arg(long, value_name = "X,Y,Z,A1,A2,A3", value_parser = parse_pose, allow_hyphen_values = true)]
    pub center: Option<[f64; 6]>,
    /// Intervals the period is sampled in; the trajectory has one row more [default: 200].
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Largest actuator speed (m/s), every leg [default: the last speed of the drive's
    /// capacity curve; none without one].
    #[arg(long, value_name = "M/S", allow_hyphen_values = true)]
    pub max_speed: Option<f64>,
    /// Fraction of each limit's range kept free [default: 0.05].
    #[arg(long, value_name = "FRACTION", allow_hyphen_values = true)]
    pub margin: Option<f64>,
    /// BFGS iterations per start [default: 40].
    #[arg(long, value_name = "N")]
    pub iterations: Option<usize>,
    /// Random starts [default: 3].
    #[arg(long, value_name = "N")]
    pub restarts: Option<usize>,
    /// Seed of the random starts [default: 1].
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
}

/// `pgk identify`.
#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Robot file (TOML, docs/model.md section 8): the geometry, and the starting point of
    /// identified.toml.
    #[arg(long, value_name = "ROBOT.toml")]
    pub robot: PathBuf,
    /// Print the base parameters and stop.
    #[arg(long, conflicts_with_all = ["data", "out", "validate"])]
    pub base: bool,
    /// Measurements: a CSV with columns t, x1..x6, optionally xd1..xd6 and xdd1..xdd6,
    /// and tau1..tau6 (N).
    #[arg(long, value_name = "RUN.csv", requires = "out")]
    pub data: Option<PathBuf>,
    /// Held-back measurements (the same columns) to validate the identified model on.
    #[arg(long, value_name = "OTHER.csv", requires = "data")]
    pub validate: Option<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write into an existing directory that pgk did not write [default: refuse].
    #[arg(long)]
    pub force: bool,
    /// Orientation convention of the data's angles.
    #[arg(long, value_parser = convention(), default_value_t = Convention::Rpy)]
    pub convention: Convention,
}

/// `pgk workspace`.
#[derive(Debug, Args)]
pub struct WorkspaceArgs {
    /// Robot file (TOML, docs/model.md section 8).
    #[arg(value_name = "ROBOT.toml")]
    pub robot: PathBuf,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Write into an existing directory that pgk did not write [default: refuse].
    #[arg(long)]
    pub force: bool,
    /// Orientation convention of the angles.
    #[arg(long, value_parser = convention(), default_value_t = Convention::Rpy)]
    pub convention: Convention,
    /// The platform's orientation, the same at every point (degrees).
    #[arg(long, value_name = "A1,A2,A3", value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,0,0")]
    pub orientation: [f64; 3],
    /// The box of P positions (m, OXYZ), each side a whole number of steps [default: the
    /// box that holds every position the legs can reach at the orientation, its sides
    /// moved out to multiples of the step].
    #[arg(long = "box", value_name = "X0,X1,Y0,Y1,Z0,Z1", value_parser = parse_vec6, allow_hyphen_values = true)]
    pub bounds: Option<[f64; 6]>,
    /// The cells' side (m); the points are the cells' centres.
    #[arg(long, value_name = "M", default_value_t = pgk_sim::workspace::DEFAULT_STEP, allow_hyphen_values = true)]
    pub step: f64,
    /// Count a point as outside where 1/cond₂(J) of the rods' Jacobian is below this
    /// (0 to 1; 0: no conditioning check).
    #[arg(
        long,
        value_name = "V",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub min_inverse_condition: f64,
}

/// `pgk compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Robot files (2 to 6); differences are to the first.
    #[arg(value_name = "ROBOT.toml", required = true, num_args = 2..)]
    pub robots: Vec<PathBuf>,
    /// Run this study file's tasks instead of the paper's test sets (its axes are not
    /// used).
    #[arg(long, value_name = "STUDY.toml")]
    pub study: Option<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Write into an existing directory that pgk did not write [default: refuse].
    #[arg(long)]
    pub force: bool,
    /// Exit with an error (status 1) when a robot's parts collide or a joint exceeds its
    /// limit on some task (docs/model.md section 11), after writing the outputs [default:
    /// a warning on stderr, status 0].
    #[arg(long)]
    pub fail_on_interference: bool,
}

/// `pgk study`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct StudyArgs {
    /// `pgk study merge` (join shards) or `pgk study export` (a design as a robot file).
    #[command(subcommand)]
    pub command: Option<StudyCommand>,
    /// The study file (TOML; see studies/ and docs/studies.md).
    #[arg(value_name = "STUDY.toml")]
    pub study: Option<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write into an existing directory that pgk did not write [default: refuse].
    #[arg(long)]
    pub force: bool,
    /// Run only the K-th of N equal blocks of designs (K from 1), for a job array;
    /// `pgk study merge` joins the N outputs into exactly the single-machine result.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(u64, u64)>,
    /// Finish a run that was interrupted (Ctrl-C, killed, a full disk): keep its complete
    /// designs and run the rest; the results are those of an uninterrupted run.
    #[arg(long, conflicts_with = "restart")]
    pub resume: bool,
    /// Discard what an interrupted run left and start afresh.
    #[arg(long)]
    pub restart: bool,
}

/// `pgk study merge` and `pgk study export`.
#[derive(Debug, Subcommand)]
pub enum StudyCommand {
    /// Join the outputs of `pgk study --shard K/N` (all N of them, any order) into the
    /// result of the whole study.
    Merge {
        /// The study file the shards ran.
        #[arg(value_name = "STUDY.toml")]
        study: PathBuf,
        /// The shards' output directories.
        #[arg(value_name = "SHARD_DIR", required = true)]
        shards: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Write into an existing directory that pgk did not write [default: refuse].
        #[arg(long)]
        force: bool,
    },
    /// Write design N of the study whose output is DIR as a complete robot file: every
    /// key explicit, comments naming the study file (its SHA-256), the design and its
    /// axis values; `pgk simulate --robot FILE` then gives the study's numbers to the bit.
    Export {
        /// The study's output directory (complete, not a shard's).
        #[arg(value_name = "DIR")]
        dir: PathBuf,
        /// The design, numbered from 0 as in DIR/results.csv.
        #[arg(long, value_name = "N")]
        design: u64,
        /// The robot file to write.
        #[arg(long, value_name = "FILE.toml")]
        out: PathBuf,
        /// The study file [default: the one DIR/run.json records]; it must be the text the
        /// study ran.
        #[arg(long, value_name = "STUDY.toml")]
        study: Option<PathBuf>,
        /// Replace an existing FILE.toml [default: refuse].
        #[arg(long)]
        force: bool,
    },
}

fn parse_shard(s: &str) -> std::result::Result<(u64, u64), String> {
    // clap quotes the value itself; the message says what is wrong with it.
    let (k, n) = s.split_once('/').ok_or("expected K/N, e.g. 3/8")?;
    let whole = |what: &str, v: &str| {
        v.trim().parse::<u64>().map_err(|e| match e.kind() {
            std::num::IntErrorKind::PosOverflow => format!("{what} is too large"),
            _ => format!("{what} is not a whole number"),
        })
    };
    let (k, n) = (whole("K", k)?, whole("N", n)?);
    if n == 0 || k == 0 || k > n {
        return Err(format!("need 1 ≤ K ≤ N, got K = {k}, N = {n}"));
    }
    Ok((k, n))
}

/// `pgk fk`.
#[derive(Debug, Args)]
pub struct FkArgs {
    /// Robot file (TOML, docs/model.md section 8) [default: the built-in default robot].
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Orientation convention of the pose angles.
    #[arg(long, value_parser = convention(), default_value_t = Convention::Rpy)]
    pub convention: Convention,
    /// Actuator positions q (m), legs 1–6, each within ±1e6 m.
    #[arg(long, value_name = "Q1,Q2,Q3,Q4,Q5,Q6", value_parser = parse_positions, allow_hyphen_values = true)]
    pub q: [f64; 6],
    /// Initial guess of the pose (m, rad) [default: the home pose above the base centre].
    #[arg(long, value_name = "X,Y,Z,A1,A2,A3", value_parser = parse_pose, allow_hyphen_values = true)]
    pub guess: Option<[f64; 6]>,
}

/// A value parser for a closed set of named values (`ALL` and `name` of one of the
/// libraries' enums): clap lists the names in the help and refuses any other.
fn choice<T: Copy + Send + Sync + 'static, const N: usize>(
    all: [T; N],
    name: fn(T) -> &'static str,
) -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(all.map(name)).try_map(move |s: String| {
        all.into_iter()
            .find(|&v| name(v) == s)
            .ok_or("not one of the possible values")
    })
}

/// The orientation convention flag's parser: `rpy` (roll α, pitch β, yaw γ:
/// R = Rz(γ)·Ry(β)·Rx(α), singular only at β = ±90°) or `zxz` (the paper's eq. 3,
/// (ψ, φ, θ): R = Rz(ψ)·Rx(θ)·Rz(φ), singular at sin θ = 0, including the zero
/// orientation).
fn convention() -> impl TypedValueParser<Value = Convention> {
    choice(Convention::ALL, Convention::name)
}

/// `pgk paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Robot file (TOML, docs/model.md section 8) [default: the built-in default robot,
    /// robots/default.toml].
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Exit with an error (status 1) when an actuator exceeds its capacity in any run,
    /// after writing the outputs [default: a warning on stderr, status 0].
    #[arg(long)]
    pub fail_on_saturation: bool,
    /// Exit with an error (status 1) when the parts of a run collide or a joint exceeds
    /// its limit (docs/model.md section 11), after writing the outputs [default: a
    /// warning on stderr, status 0].
    #[arg(long)]
    pub fail_on_interference: bool,
    /// Write into an existing directory that pgk did not write (file by file, never over
    /// an input) [default: refuse].
    #[arg(long)]
    pub force: bool,
}

/// `pgk simulate`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct SimulateArgs {
    /// Robot file (TOML, docs/model.md section 8) [default: the built-in default robot].
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Motion file (TOML with the keys of the motion flags below, `_` for `-`); flags
    /// given as well override it.
    #[arg(long, value_name = "FILE")]
    pub motion: Option<PathBuf>,
    /// Trajectory file to simulate instead of a test motion (docs/model.md section 6.1):
    /// CSV with a header row naming the columns t (s), x1..x6 (X, Y, Z in m, roll, pitch,
    /// yaw in rad, `rpy`), optionally xd1..xd6 with xdd1..xdd6 (the rates, used as given;
    /// else from the not-a-knot cubic spline) and any of w1..w6 (the external wrench at P,
    /// N and N·m, OXYZ; absent = 0). Not with --motion or the motion flags (--label
    /// titles it).
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = [
        "motion", "path", "law", "ramp", "period", "samples", "cutting_force", "height",
        "alpha_deg", "length", "start", "radius", "rise", "tilt_deg", "tilt_pattern",
    ])]
    pub trajectory: Option<PathBuf>,
    /// The motion's parameters.
    #[command(flatten)]
    pub config: MotionArgs,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Exit with an error (status 1) when an actuator exceeds its capacity, after writing
    /// the outputs [default: a warning on stderr, status 0].
    #[arg(long)]
    pub fail_on_saturation: bool,
    /// Exit with an error (status 1) when the run's parts collide or a joint exceeds its
    /// limit (docs/model.md section 11), after writing the outputs [default: a warning on
    /// stderr, status 0].
    #[arg(long)]
    pub fail_on_interference: bool,
    /// Write into an existing directory that pgk did not write (file by file, never over
    /// an input) [default: refuse].
    #[arg(long)]
    pub force: bool,
}

/// The motion flags of `pgk simulate`: every parameter of docs/model.md section 6, each
/// optional (unset means the motion file's value, else the default). They become a
/// [`MotionConfig`], whose keys are the same names with `_` for `-`. A flag that would do
/// nothing in the motion (a rectilinear flag on the curvilinear path, `--ramp` with
/// another law, …) is refused, naming it ([`MotionConfig::check_combination`]). Positions
/// and lengths lie within ±1e6 m, angles within ±360°.
#[derive(Clone, Debug, Default, Args)]
pub struct MotionArgs {
    /// A label for the outputs [default: `PATH, LAW, T = PERIOD s`].
    #[arg(long)]
    pub label: Option<String>,
    /// Path of P: a straight line or half a turn about OZ [default: rectilinear].
    #[arg(long, value_parser = choice(PathKind::ALL, PathKind::name))]
    pub path: Option<PathKind>,
    /// Motion law s(t) [default: quintic].
    #[arg(long, value_parser = choice(LawKind::ALL, LawKind::name))]
    pub law: Option<LawKind>,
    /// Trapezoidal law only: fraction of T spent accelerating, and again decelerating,
    /// in [1e-6, 0.5] [default: 0.3333…].
    #[arg(long)]
    pub ramp: Option<f64>,
    /// Duration T of the motion (s), in [1e-3, 1e6] [default: 20].
    #[arg(long)]
    pub period: Option<f64>,
    /// Number of equally spaced samples from t = 0 to t = T, both ends included
    /// [default: 401].
    #[arg(long)]
    pub samples: Option<usize>,
    /// Cutting force F_c (N), applied at P against the direction of travel, in [0, 1e9]
    /// [default: 50].
    #[arg(long)]
    pub cutting_force: Option<f64>,
    /// Height Z_p of the path (m): the rectilinear path's Z and the curvilinear path's
    /// Z_start; not with `--start`, whose Z is then the height [default: 0.3].
    #[arg(long)]
    pub height: Option<f64>,
    /// Rectilinear: angle α of the direction w to the X axis (degrees) [default: 30].
    #[arg(long)]
    pub alpha_deg: Option<f64>,
    /// Rectilinear: travel ΔS (m) [default: 0.2].
    #[arg(long)]
    pub length: Option<f64>,
    /// Rectilinear: start point X,Y,Z of P (m) [default: centred on OZ,
    /// (−ΔS/2·cos α, −ΔS/2·sin α, Z_p)].
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub start: Option<[f64; 3]>,
    /// Curvilinear: radius r of the half turn about OZ (m) [default: 0.1].
    #[arg(long)]
    pub radius: Option<f64>,
    /// Curvilinear: rise Z_stop − Z_start over the half turn (m) [default: 0.05].
    #[arg(long)]
    pub rise: Option<f64>,
    /// Guide tilt λ of every leg (degrees), replacing the robot file's `guide.tilt_deg`
    /// [default: the robot's].
    #[arg(long)]
    pub tilt_deg: Option<f64>,
    /// How `--tilt-deg` is laid on the legs (only with `--tilt-deg`): `uniform` (λ on every
    /// leg, the paper's) or `mirrored` (+λ, −λ on each pair of neighbouring legs)
    /// [default: uniform].
    #[arg(long, value_parser = choice(TiltPattern::ALL, TiltPattern::name))]
    pub tilt_pattern: Option<TiltPattern>,
    /// The tolerance on the deflection of P under the cutting force (m; docs/model.md
    /// section 12; with --trajectory too): a run whose largest deflection exceeds it is
    /// written, then fails (status 1) naming the deflection and its time [default: none].
    #[arg(long, value_name = "M")]
    pub max_deflection_m: Option<f64>,
}

impl MotionArgs {
    /// The motion parameters the flags give (unset flags stay unset).
    pub fn config(&self) -> MotionConfig {
        MotionConfig {
            label: self.label.clone(),
            path: self.path,
            law: self.law,
            ramp: self.ramp,
            period: self.period,
            samples: self.samples,
            cutting_force: self.cutting_force,
            height: self.height,
            alpha_deg: self.alpha_deg,
            length: self.length,
            start: self.start,
            radius: self.radius,
            rise: self.rise,
            tilt_deg: self.tilt_deg,
            tilt_pattern: self.tilt_pattern,
            max_deflection_m: self.max_deflection_m,
        }
    }
}

/// `pgk eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Robot file (TOML, docs/model.md section 8) [default: the built-in default robot].
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Orientation convention of the pose angles.
    #[arg(long, value_parser = convention(), default_value_t = Convention::Rpy)]
    pub convention: Convention,
    /// Pose x: position of P in OXYZ (m, each within ±1e6 m) and the three angles (rad).
    #[arg(long, value_name = "X,Y,Z,A1,A2,A3", value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: [f64; 6],
    /// Pose rates ẋ: velocity of P (m/s) and the angle rates (rad/s) [default: 0].
    #[arg(long, value_name = "VX,VY,VZ,W1,W2,W3", value_parser = parse_vec6, allow_hyphen_values = true)]
    pub vel: Option<[f64; 6]>,
    /// Pose accelerations ẍ (m/s², rad/s²) [default: 0].
    #[arg(long, value_name = "AX,AY,AZ,E1,E2,E3", value_parser = parse_vec6, allow_hyphen_values = true)]
    pub acc: Option<[f64; 6]>,
    /// External wrench at P in OXYZ: force (N) and moment (N·m) [default: 0].
    #[arg(long, value_name = "FX,FY,FZ,NX,NY,NZ", value_parser = parse_vec6, allow_hyphen_values = true)]
    pub wrench: Option<[f64; 6]>,
    /// Also print the derivatives of the actuator forces in x, ẋ, ẍ and of the forward
    /// dynamics' ẍ in x, ẋ, τ, the drive's friction included (docs/model.md section 14):
    /// d_actuator_forces_d_pose, …, d_acc_d_force, each 6×6 as rows.
    #[arg(long)]
    pub derivatives: bool,
}

/// `pgk generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Robot file (TOML, docs/model.md section 8) whose numbers are folded in.
    #[arg(long, value_name = "FILE")]
    pub robot: PathBuf,
    /// Orientation convention of the generated functions' pose angles.
    #[arg(long, value_parser = convention(), default_value_t = Convention::Rpy)]
    pub convention: Convention,
    /// With `--lang rust`, the source file to write; with `--lang c`, the directory to
    /// write `NAME.h` and `NAME.c` into.
    #[arg(long, value_name = "FILE.rs | DIR")]
    pub out: PathBuf,
    /// Replace a file pgk did not write [default: refuse].
    #[arg(long)]
    pub force: bool,
    /// The language of the generated code: `rust` (one no_std source) or `c` (a C99 header
    /// and source, which C++ includes too).
    #[arg(long, value_parser = choice(Lang::ALL, Lang::name), default_value_t = Lang::Rust)]
    pub lang: Lang,
    /// With `--lang c`: the files' name (`NAME.h`, `NAME.c`): an identifier, neither a
    /// keyword of C or C++ nor the name of a standard or system header [default: pgk_robot].
    #[arg(long)]
    pub name: Option<String>,
    /// With `--lang c`: the prefix of every function and type [default: pgk_].
    #[arg(long)]
    pub prefix: Option<String>,
    /// The scalar type: `f64` (`double` in C) or `f32` (`float`, for single-precision
    /// FPUs; every constant the nearest f32; accuracy in docs/codegen.md, "Single precision").
    #[arg(long, value_parser = choice(pgk_codegen::Scalar::ALL, pgk_codegen::Scalar::name), default_value_t = pgk_codegen::Scalar::F64)]
    pub scalar: pgk_codegen::Scalar,
}

/// The language `pgk generate` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lang {
    /// Rust.
    Rust,
    /// C99.
    C,
}

impl Lang {
    /// Both languages.
    pub const ALL: [Lang; 2] = [Lang::Rust, Lang::C];

    /// The flag's spelling.
    pub const fn name(self) -> &'static str {
        match self {
            Lang::Rust => "rust",
            Lang::C => "c",
        }
    }
}

impl std::fmt::Display for Lang {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Parses `n` comma-separated finite numbers.
pub fn parse_numbers(s: &str, n: usize) -> std::result::Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != n {
        return Err(format!(
            "expected {n} comma-separated numbers, got {}",
            parts.len()
        ));
    }
    parts
        .iter()
        .enumerate()
        .map(|(k, p)| match p.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(v) => Err(format!("value {} must be finite, got {v}", k + 1)),
            Err(_) => Err(format!("value {} is not a number: `{p}`", k + 1)),
        })
        .collect()
}

fn parse_vec3(s: &str) -> std::result::Result<[f64; 3], String> {
    let v = parse_numbers(s, 3)?;
    Ok([v[0], v[1], v[2]])
}

fn parse_vec6(s: &str) -> std::result::Result<[f64; 6], String> {
    let v = parse_numbers(s, 6)?;
    Ok([v[0], v[1], v[2], v[3], v[4], v[5]])
}

/// Six numbers whose first `positions` are positions (m) within ±[`MAX_EXTENT`], the
/// bound of a motion's: beyond it no robot reaches, and the model's squares of such a
/// position overflow, or the stroke it leaves is printed with hundreds of digits.
fn parse_bounded(s: &str, positions: usize) -> std::result::Result<[f64; 6], String> {
    let v = parse_vec6(s)?;
    match v[..positions].iter().position(|x| x.abs() > MAX_EXTENT) {
        Some(k) => Err(format!(
            "value {} must be within ±{} m, got {}",
            k + 1,
            compact(MAX_EXTENT),
            compact(v[k])
        )),
        None => Ok(v),
    }
}

/// A pose: X, Y, Z (m, within ±[`MAX_EXTENT`]) and three angles (rad).
fn parse_pose(s: &str) -> std::result::Result<[f64; 6], String> {
    parse_bounded(s, 3)
}

/// Six actuator positions (m, within ±[`MAX_EXTENT`]).
fn parse_positions(s: &str) -> std::result::Result<[f64; 6], String> {
    parse_bounded(s, 6)
}

/// Prints to stdout; a closed pipe (`pgk … | head`) is not an error.
fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::io("<stdout>", e)),
        _ => Ok(()),
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Paper(a) => run_paper(&a),
        Command::Simulate(a) => run_simulate(&a),
        Command::Eval(a) => run_eval(&a),
        Command::Generate(a) => run_generate(&a),
        Command::Fk(a) => run_fk(&a),
        Command::Study(a) => run_study(&a),
        Command::Workspace(a) => run_workspace(&a),
        Command::Identify(a) => run_identify(&a),
        Command::Excite(a) => run_excite(&a),
        Command::Compare(a) => {
            let compared = pgk::compare::run(
                &pgk::compare::CompareOptions {
                    robots: a.robots.clone(),
                    study: a.study.clone(),
                    force: a.force,
                },
                &a.out,
            )?;
            print(&compared.table)?;
            warn(
                &compared.warnings,
                a.fail_on_interference,
                Error::Interference,
            )
        }
    }
}

/// `pgk identify`: the work is [`pgk::identify`]'s; prints the base parameters, or the
/// estimate's headline numbers.
fn run_identify(a: &IdentifyArgs) -> Result<()> {
    let opts = pgk::identify::IdentifyOptions {
        robot: a.robot.clone(),
        convention: a.convention,
        data: a.data.clone(),
        validate: a.validate.clone(),
        force: a.force,
    };
    let (Some(data), Some(out)) = (&a.data, &a.out) else {
        let robot = pgk_sim::robot_file::load(&a.robot)?;
        let (_, base) = pgk::identify::base_of(&robot, a.convention)?;
        return print(&pgk::identify::base_table(&base));
    };
    let done = pgk::identify::run(&opts, data, out)?;
    let r = &done.result;
    let mut text = format!(
        "identify: {} base parameters from {} samples, cond(W) {:.3e}, residual RMS per actuator (N) {}\n",
        r.base.len(),
        r.samples,
        r.condition,
        r.wls.residual_rms.map(|v| format!("{v:.4}")).join(" ")
    );
    if let Some(v) = done.validation_rms {
        text.push_str(&format!(
            "validation RMS per actuator (N) {}\n",
            v.map(|v| format!("{v:.4}")).join(" ")
        ));
    }
    print(&text)
}

/// `pgk excite`: the work is [`pgk::excite::run`]'s; prints cond(W) and the path
/// written.
fn run_excite(a: &ExciteArgs) -> Result<()> {
    let req = pgk::excite::ExciteRequest {
        robot: a.robot.clone(),
        harmonics: a.harmonics,
        frequency: a.frequency,
        center: a.center,
        samples: a.samples,
        max_speed: a.max_speed,
        margin: a.margin,
        iterations: a.iterations,
        restarts: a.restarts,
        seed: a.seed,
        force: a.force,
    };
    let done = pgk::excite::run(&req, &a.out)?;
    let e = &done.excitation;
    let (slack, what) = e.assessment.tightest();
    print(&format!(
        "excite: cond(W) {:.3e} -> {:.3e} ({} base parameters, {} samples over {} s); \
         tightest limit: {what}, {:.1} % of its range left\nwrote {}\n",
        e.initial_condition,
        e.condition,
        e.base_parameters,
        e.options.samples + 1,
        output::decimal(e.fourier.period()),
        100.0 * slack,
        done.trajectory.display()
    ))
}

/// `pgk workspace`: the work is [`pgk::workspace::run`]'s; prints the headline numbers.
fn run_workspace(a: &WorkspaceArgs) -> Result<()> {
    let opts = pgk::workspace::WorkspaceOptions {
        robot: Some(a.robot.clone()),
        convention: a.convention,
        orientation_deg: a.orientation,
        bounds: a.bounds,
        step: Some(a.step),
        min_inverse_condition: a.min_inverse_condition,
        force: a.force,
        progress: true,
    };
    let s = pgk::workspace::run(&opts, &a.out)?;
    let o = &s.outside;
    print(&format!(
        "workspace: {} of {} points inside, volume {} m³ ({:.2} % of the box); outside: reach {}, stroke {}, joint angle {}, clearance {}, conditioning {}\n",
        s.inside,
        s.points,
        output::decimal(s.volume_m3),
        100.0 * s.inside_fraction,
        o.reach,
        o.stroke,
        o.joint_angle,
        o.clearance,
        o.conditioning
    ))
}

/// `pgk paper`: the work is [`pgk::run::paper`]'s; prints its summary and warnings.
fn run_paper(a: &PaperArgs) -> Result<()> {
    let opts = pgk::run::PaperOptions {
        robot: a.robot.clone(),
        force: a.force,
        command: None,
    };
    let report = pgk::run::paper(&opts, &a.out)?;
    print(&report.text)?;
    verdicts(&report, a.fail_on_saturation, a.fail_on_interference)
}

/// The warnings of every run that saturates and of every run whose parts collide or
/// whose joints exceed their limit, then the first failure asked for.
fn verdicts(
    report: &pgk::run::Report,
    fail_on_saturation: bool,
    fail_on_interference: bool,
) -> Result<()> {
    let saturated = warn(&report.saturation, fail_on_saturation, Error::Saturated);
    let interfering = warn(
        &report.interference,
        fail_on_interference,
        Error::Interference,
    );
    // A tolerance the task gives is always a failure when exceeded (like a stroke
    // violation), after the outputs are written.
    let deflecting = warn(&report.deflection, true, Error::Deflection);
    saturated.and(interfering).and(deflecting)
}

/// Prints each of `warnings` as a `warning:` line on stderr; with `fail`, any warning
/// is the error `failure` of their count.
fn warn(warnings: &[String], fail: bool, failure: fn(usize) -> Error) -> Result<()> {
    for w in warnings {
        eprintln!("warning: {w}");
    }
    match warnings.len() {
        0 => Ok(()),
        n if fail => Err(failure(n)),
        _ => Ok(()),
    }
}

/// `pgk simulate`: the work is [`pgk::run::simulate`]'s; prints its summary and warnings.
fn run_simulate(a: &SimulateArgs) -> Result<()> {
    let opts = pgk::run::SimulateOptions {
        robot: a.robot.clone(),
        motion: a.motion.clone(),
        trajectory: a.trajectory.clone(),
        config: a.config.config(),
        force: a.force,
        command: None,
    };
    let report = pgk::run::simulate(&opts, &a.out)?;
    print(&report.text)?;
    verdicts(&report, a.fail_on_saturation, a.fail_on_interference)
}

fn v6(v: &Vector6<f64>) -> Vec<f64> {
    v.iter().copied().collect()
}
fn v3(v: &Vector3<f64>) -> Vec<f64> {
    v.iter().copied().collect()
}
fn rows6(m: &Matrix6<f64>) -> Vec<Vec<f64>> {
    (0..6)
        .map(|i| (0..6).map(|j| m[(i, j)]).collect())
        .collect()
}

fn run_eval(a: &EvalArgs) -> Result<()> {
    let desc = pgk::run::load_robot(a.robot.as_deref())?;
    let robot =
        Robot::new(desc.design.params(), a.convention).map_err(|e| Error::model("the robot", e))?;
    let x = Vector6::from(a.pose);
    let xd = Vector6::from(a.vel.unwrap_or([0.0; 6]));
    let xdd = Vector6::from(a.acc.unwrap_or([0.0; 6]));
    let w = Vector6::from(a.wrench.unwrap_or([0.0; 6]));
    // An overflow from finite inputs names the flags the quantity is computed from.
    let m = |what: &str| {
        let flags = match what {
            "actuator velocities" | "Coriolis matrix" | "Coriolis vector" | "angular velocity" => {
                "--vel"
            }
            "actuator accelerations" | "angular acceleration" => "--vel and --acc",
            "generalized forces" | "actuator forces" => "--vel, --acc and --wrench",
            _ => "",
        };
        let what = what.to_owned();
        move |e| match e {
            pgk_generated::Error::NonFiniteResult if !flags.is_empty() => {
                Error::Input(format!("{what}: {e}: {flags} too large for this pose"))
            }
            e => Error::model(what, e),
        }
    };
    let q = robot
        .actuator_positions(&x)
        .map_err(m("actuator positions"))?;
    let qd = robot
        .actuator_velocities(&x, &xd)
        .map_err(m("actuator velocities"))?;
    let qdd = robot
        .actuator_accelerations(&x, &xd, &xdd)
        .map_err(m("actuator accelerations"))?;
    let l = robot.inverse_jacobian(&x).map_err(m("inverse Jacobian"))?;
    let mass = robot.mass_matrix(&x).map_err(m("mass matrix"))?;
    let c = robot
        .coriolis_matrix(&x, &xd)
        .map_err(m("Coriolis matrix"))?;
    let cv = robot
        .coriolis_vector(&x, &xd)
        .map_err(m("Coriolis vector"))?;
    let g = robot.gravity(&x).map_err(m("gravity"))?;
    let gf = robot
        .generalized_forces(&x, &xd, &xdd, &w)
        .map_err(m("generalized forces"))?;
    let forces = robot
        .actuator_forces_split(&x, &xd, &xdd, &w)
        .map_err(m("actuator forces"))?;
    let afi = robot.afi(&forces.total);
    let omega = robot
        .angular_velocity(&x, &xd)
        .map_err(m("angular velocity"))?;
    let eps = robot
        .angular_acceleration(&x, &xd, &xdd)
        .map_err(m("angular acceleration"))?;
    // Stiffness at the pose (docs/model.md section 12); the deflection under --wrench.
    let geometry = pgk_sim::clearance::PoseGeometry::new(
        robot.params(),
        robot.convention(),
        &q.into(),
        &a.pose,
    );
    let k = pgk_sim::stiffness::PoseStiffness::new(
        robot.params(),
        &desc.envelopes.rod_diameter,
        &desc.stiffness,
        &geometry,
        &Vector3::new(a.pose[0], a.pose[1], a.pose[2]),
    );
    let deflection = k.deflection(&w).map(|d| v6(&d));
    let mut json = serde_json::json!({
        "stiffness_matrix": rows6(&k.matrix),
        "deflection": deflection,
        "min_translational_stiffness_N_per_m": k.min_translational(),
        "q": v6(&q),
        "qd": v6(&qd),
        "qdd": v6(&qdd),
        "inverse_jacobian": rows6(&l),
        "mass_matrix": rows6(&mass),
        "coriolis_matrix": rows6(&c),
        "coriolis_vector": v6(&cv),
        "gravity": v6(&g),
        "generalized_forces": v6(&gf),
        "actuator_forces": v6(&forces.total),
        "friction": v6(&forces.friction),
        "actuator_forces_rigid": v6(&forces.rigid),
        "afi": v6(&afi),
        "angular_velocity": v3(&omega),
        "angular_acceleration": v3(&eps),
    });
    if a.derivatives {
        derivative_keys(&robot, [&x, &xd, &xdd, &w], &mut json)?;
    }
    print(&output::json_line(&json)?)
}

/// `pgk eval --derivatives` (docs/model.md section 14): the derivatives of the actuator
/// forces with the drive's friction (`Robot::inverse_dynamics_derivatives`), and of the
/// forward dynamics that inverts them at those forces
/// (`Robot::forward_dynamics_derivatives_with_friction`), each 6×6 as rows.
fn derivative_keys(
    robot: &Robot,
    [x, xd, xdd, w]: [&Vector6<f64>; 4],
    json: &mut serde_json::Value,
) -> Result<()> {
    let inv = robot
        .inverse_dynamics_derivatives(x, xd, xdd, w)
        .map_err(|e| Error::model("the actuator forces' derivatives", e))?;
    let state = pgk_generated::State { x: *x, xd: *xd };
    let fwd = robot
        .forward_dynamics_derivatives_with_friction(&state, &inv.tau, w)
        .map_err(|e| Error::model("the forward dynamics' derivatives", e))?;
    let keys = [
        ("d_actuator_forces_d_pose", inv.d_pose),
        ("d_actuator_forces_d_vel", inv.d_vel),
        ("d_actuator_forces_d_acc", inv.d_acc),
        ("d_acc_d_pose", fwd.d_pose),
        ("d_acc_d_vel", fwd.d_vel),
        ("d_acc_d_force", fwd.d_force),
    ];
    for (key, m) in keys {
        json[key] = serde_json::json!(rows6(&m));
    }
    Ok(())
}

fn run_fk(a: &FkArgs) -> Result<()> {
    let desc = pgk::run::load_robot(a.robot.as_deref())?;
    let robot =
        Robot::new(desc.design.params(), a.convention).map_err(|e| Error::model("the robot", e))?;
    let guess = a
        .guess
        .map(Vector6::from)
        .unwrap_or_else(|| robot.home_pose());
    let sol = robot
        .forward_kinematics(
            &Vector6::from(a.q),
            &guess,
            &pgk_generated::FkOptions::default(),
        )
        .map_err(|e| fk_error(e, a.guess.is_some()))?;
    let json = serde_json::json!({
        "pose": v6(&sol.pose),
        "iterations": sol.iterations,
        "residual": sol.residual,
    });
    print(&output::json_line(&json)?)
}

/// Forward kinematics' refusal, naming the flag at fault (`guess_given`: whether
/// `--guess` was).
fn fk_error(e: pgk_generated::Error, guess_given: bool) -> Error {
    use pgk_generated::Error as E;
    let no_unique = "where the forward kinematics has no unique solution";
    let why = match e {
        E::Singular { condition } => format!(
            "--q: singular: the pose with these actuator positions is at or near a \
             singularity (condition estimate {condition:.1e}, above {:.0e}), {no_unique}",
            pgk_generated::MAX_CONDITION
        ),
        E::OrientationSingular { convention } => format!(
            "--q: singular: the pose with these actuator positions has its orientation on \
             the `{convention}` convention's singularity, {no_unique} (its angles are not \
             unique; --convention {} may give it)",
            if convention == "zxz" { "rpy" } else { "zxz" }
        ),
        E::Stroke { leg, q, min, max } => format!(
            "--q: actuator {leg}'s position {} m is outside its stroke [{}, {}] m",
            compact(q),
            compact(min),
            compact(max)
        ),
        E::GuessUnreachable { leg } if guess_given => format!(
            "--guess: actuator {leg} cannot reach it, so it gives no assembly mode to start \
             from"
        ),
        E::GuessUnreachable { leg } => format!(
            "actuator {leg} cannot reach the home pose, the default guess; give a reachable \
             one with --guess"
        ),
        e => return Error::model("forward kinematics", e),
    };
    Error::Input(format!("forward kinematics: {why}"))
}

fn run_generate(a: &GenerateArgs) -> Result<()> {
    // The C files' name and prefix, checked before anything is read or derived.
    let name = a.name.as_deref().unwrap_or("pgk_robot");
    let prefix = a.prefix.as_deref().unwrap_or("pgk_");
    if a.lang == Lang::C {
        // One line naming the flag; the value as typed when it is an identifier, else
        // quoted and escaped.
        let refuse = |flag: &str, v: &str, why: String| {
            let shown = if pgk_codegen::check::is_identifier(v) {
                v.to_owned()
            } else {
                format!("{v:?}")
            };
            Error::Input(format!("{flag} {shown}: {why}"))
        };
        pgk_codegen::emit_c::check_header_name(name).map_err(|w| refuse("--name", name, w))?;
        pgk_codegen::emit_c::check_prefix(prefix).map_err(|w| refuse("--prefix", prefix, w))?;
    } else {
        // Flags that would do nothing with Rust output.
        for (flag, given, why) in [
            ("--name", &a.name, "the Rust source is the file --out names"),
            ("--prefix", &a.prefix, "a module scopes the Rust names"),
        ] {
            if given.is_some() {
                return Err(Error::Input(format!("{flag} is for --lang c only ({why})")));
            }
        }
    }
    let desc = robot_file::load(&a.robot)?;
    let params = desc.design.params();
    Robot::new(params, a.convention).map_err(|e| Error::model("the robot", e))?;
    let conv = a.convention;
    let m =
        pgk_models::pgk::model(conv, Some(&params)).map_err(|e| Error::Codegen(e.to_string()))?;
    let robot_line = format!(
        "6-PGK dynamics, `{}` convention, robot {:?} ({}) folded in.",
        conv.name(),
        desc.name,
        a.robot.display()
    );
    if a.lang == Lang::C {
        let dir = OutputDir::create(&a.out, &[a.robot.as_path()], a.force)?;
        let mut files = pgk_codegen::generate_c(
            &m.graph,
            &m.functions,
            &pgk_codegen::COptions {
                prefix: prefix.to_owned(),
                header_name: name.to_owned(),
                header: vec![
                    robot_line,
                    "C99, no allocation, math.h only; C++ includes the header as well. Poses x = (X, Y, Z, a1, a2, a3) (m, rad), rates and accelerations likewise; wrench (F, N) at P in OXYZ (N, N·m); matrices row-major.".into(),
                    "Written by `pgk generate --lang c`; each function is the Rust function of the same name without the prefix, with the same arguments in the same order.".into(),
                    format!("At the end, the controller's kit: {prefix}actuator_forces (the drives' friction included, as pgk eval and pgk simulate report it), {prefix}forward_kinematics, {prefix}check_state, {prefix}friction, the limits, {prefix}inverse_dynamics_derivatives, {prefix}forward_dynamics_derivatives and {prefix}regressor (with {prefix}standard_names), with the checks of the Rust API (docs/codegen.md, docs/control.md)."),
                ],
                scalar: a.scalar,
            },
        )
        .map_err(|e| Error::Codegen(e.to_string()))?;
        pgk::c_kit::add(&mut files, &params, conv, prefix, a.scalar).map_err(Error::Codegen)?;
        let out = dir.staging().to_owned();
        output::write(&out.join(format!("{name}.h")), &files.header)?;
        output::write(&out.join(format!("{name}.c")), &files.source)?;
        dir.commit()?;
        return print(&format!(
            "wrote {}/{name}.h and {name}.c ({} functions)\n",
            a.out.display(),
            m.functions.len()
        ));
    }
    let header = vec![
        robot_line,
        "Standalone and no_std: no parameters argument, no allocation; math from the `libm` crate.".into(),
        "Poses x = (X, Y, Z, a1, a2, a3) (m, rad), rates and accelerations likewise; wrench (F, N) at P in OXYZ (N, N·m).".into(),
        "Written by `pgk generate`; the actuator forces are τ = J⁻ᵀ·w + fs from `inverse_dynamics`.".into(),
    ];
    let text = pgk_codegen::generate(
        &m.graph,
        &m.functions,
        &pgk_codegen::Options {
            math: pgk_codegen::Math::Libm,
            scalar: a.scalar,
            header,
        },
    )
    .map_err(|e| Error::Codegen(e.to_string()))?;
    output::write_owned_file(
        &a.out,
        &text,
        "// @generated by pgk-codegen",
        &[a.robot.as_path()],
        a.force,
    )?;
    print(&format!(
        "wrote {} ({} functions, {} lines)\n",
        a.out.display(),
        m.functions.len(),
        text.lines().count()
    ))
}

fn run_study(a: &StudyArgs) -> Result<()> {
    if let Some(StudyCommand::Export {
        dir,
        design,
        out,
        study,
        force,
    }) = &a.command
    {
        let done = pgk::export::export(&pgk::export::ExportOptions {
            dir: dir.clone(),
            design: *design,
            out: out.clone(),
            study: study.clone(),
            force: *force,
        })?;
        let note = done.infeasible.map_or(String::new(), |why| {
            format!("; infeasible in the study: {why}")
        });
        return print(&format!(
            "wrote {}: design {design} of {}{note}\n",
            out.display(),
            done.study.display()
        ));
    }
    if let Some(StudyCommand::Merge {
        study,
        shards,
        out,
        force,
    }) = &a.command
    {
        pgk::study::merge(study, shards, out, *force)?;
        return print(&format!(
            "merged {} shards into {}\n",
            shards.len(),
            out.display()
        ));
    }
    let (Some(study_path), Some(out_dir)) = (&a.study, &a.out) else {
        return Err(Error::Input(
            "pgk study needs STUDY.toml and --out DIR".into(),
        ));
    };
    let options = pgk::study::RunOptions {
        shard: a.shard,
        force: a.force,
        partial: match (a.resume, a.restart) {
            (true, _) => pgk::study::Partial::Resume,
            (false, true) => pgk::study::Partial::Restart,
            (false, false) => pgk::study::Partial::Refuse,
        },
        progress: true,
        command: None,
    };
    let pgk::study::Outcome {
        designs: n,
        feasible,
        already_complete,
    } = pgk::study::run(study_path, out_dir, &options)?;
    if already_complete {
        return print(&format!(
            "{} is already complete ({n} designs, {feasible} feasible); nothing to resume\n",
            out_dir.display()
        ));
    }
    if feasible == 0 {
        eprintln!(
            "warning: no design is feasible; summary.json counts the failures per task and constraint"
        );
    }
    print(&format!(
        "wrote {} ({n} designs, {feasible} feasible)\n",
        out_dir.display()
    ))
}

#[cfg(test)]
mod tests {
    use clap::Parser as _;
    use proptest::prelude::*;

    use super::Cli;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

        #[test]
        fn command_lines(args in proptest::collection::vec(
            prop_oneof![
                Just("paper".to_owned()), Just("eval".to_owned()), Just("fk".to_owned()),
                Just("simulate".to_owned()), Just("generate".to_owned()), Just("--pose".to_owned()),
                Just("--q".to_owned()), Just("--robot".to_owned()), Just("--convention".to_owned()),
                Just("zxz".to_owned()), Just("--period".to_owned()), Just("1,2,3,4,5,6".to_owned()),
                Just("nan,1,1,1,1,1".to_owned()), Just("-1e400".to_owned()), Just("--".to_owned()),
                Just("excite".to_owned()), Just("--center".to_owned()), Just("--frequency".to_owned()),
                "[ -~]{0,12}",
            ], 0..6)) {
            // Parsing never panics; what it accepts is checked by the subcommands themselves.
            let mut argv = vec!["pgk".to_owned()];
            argv.extend(args);
            let _ = Cli::try_parse_from(argv);
        }
    }
}
