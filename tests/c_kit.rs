//! The controller's kit of `pgk generate --lang c` against the Rust API it stands for:
//! for random robots (pgk-testkit's, with and without a drive's friction and rotors, both
//! conventions) the generated C, compiled with `cc -std=c99 -Wall -Wextra -Werror
//! -pedantic` (`-O0`; the ball-screw robot's kit at `-O2`) with the driver
//! `tests/c_kit/driver.c`, computes `pgk_actuator_forces`,
//! `pgk_actuator_forces_rigid`, `pgk_forward_kinematics`, `pgk_check_state`,
//! `pgk_friction`, `pgk_inverse_dynamics_derivatives` (`_rigid`),
//! `pgk_forward_dynamics_derivatives` (`_rigid`) and `pgk_regressor` on random and hostile
//! states; every result equals the Rust call's (`Robot::actuator_forces`, `…_rigid`,
//! `forward_kinematics`, `actuator_positions` then `actuator_velocities`, `friction`,
//! `inverse_dynamics_derivatives` (`_rigid`), `forward_dynamics_derivatives_with_friction`,
//! `forward_dynamics_derivatives` and `regressor`, whose `Y·π` is also the kit's forces
//! and whose refusals are theirs): the same status with the same leg and argument,
//! values within 1e-12 of the result's largest magnitude (a forward kinematics pose
//! where its inverse amplifies the rounding more: a solution of the Rust model within
//! the tolerance; a derivative, per vector and matrix, where its solve's forward error
//! is larger: within that), and every kind of refusal met but forward kinematics' other
//! assembly mode. At a convention's singularity, where the mass matrix's Cholesky
//! factorisation succeeds or fails by rounding, forward dynamics is only checked to
//! answer finitely or refuse, each side meeting both.
//! The ball-screw robot's C is generated and compiled once for the tests that use it.
//! The C of a robot is the robot's numbers folded in, the Rust the parametric functions,
//! so the two round differently and are compared to that tolerance, not to the bit.
//! Also: the `float` kit compiles as well and agrees to single precision, and a
//! simulation's CSV rows, recomputed by the checked API, give its forces to the bit, and
//! the kit's names of the standard parameters are the Rust API's.

use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

use nalgebra::Vector6;
use pgk_generated::standard::{self, STANDARD};
use pgk_generated::{Convention, Error, FkOptions, Robot};
use pgk_sim::robot_file::{self, Drive, RobotDescription};
use pgk_testkit::{COpt, Rng};

const DRIVER: &str = include_str!("c_kit/driver.c");

/// Relative agreement of the C kit and the Rust API: both compute the same operations
/// on the same model, the C with the robot's numbers folded into the constants.
const TOL: f64 = 1e-12;

fn pgk(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .output()
        .expect("the pgk binary runs")
}

/// A random robot near the default one; with `friction`, a `[drive]` table with a
/// rotor, viscous and Coulomb friction on legs 1–5 (none on leg 6).
fn random_robot(rng: &mut Rng, friction: bool) -> RobotDescription {
    let mut r = RobotDescription::default_robot();
    r.name = "c kit test robot".into();
    r.design = pgk_testkit::robot_near_default(rng);
    if friction {
        let lead = 0.02;
        let reflected = (2.0 * std::f64::consts::PI / lead).powi(2);
        let leg = |i: usize, v: f64| if i < 5 { v } else { 0.0 };
        r.drive = Some(Drive {
            lead: Some([lead; 6]),
            rotor_inertia: Some(core::array::from_fn(|i| r.design.rotor_mass[i] / reflected)),
            viscous: Some(core::array::from_fn(|i| leg(i, rng.range(5.0, 40.0)))),
            coulomb: Some(core::array::from_fn(|i| leg(i, rng.range(2.0, 20.0)))),
            capacity: None,
        });
    } else {
        r.design.rotor_mass = [0.0; 6];
    }
    r
}

/// The robot file of `r` in `dir`, and the robot as `pgk generate` reads it back.
fn write_robot(dir: &Path, r: &RobotDescription) -> (PathBuf, RobotDescription) {
    let path = dir.join("robot.toml");
    std::fs::write(&path, robot_file::to_toml(r)).expect("robot file");
    let back = robot_file::load(&path).expect("the written robot file reads back");
    (path, back)
}

/// How every C file of the test is compiled: strictly, at an optimisation level of its
/// own ([`COpt`]: the random robots' kits quickly, the ball-screw robot's kit, compiled once
/// for the examples and the simulation's CSV, as a controller builds it).
const CFLAGS: [&str; 5] = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"];

/// The generated C of a robot, compiled once: its directory (for `-I`), the object of its
/// source, its scalar type and how it was optimised.
struct Kit {
    dir: PathBuf,
    object: PathBuf,
    real: &'static str,
    opt: COpt,
}

fn cc(opt: COpt, args: &[&str]) {
    let o = Command::new("cc")
        .args(CFLAGS)
        .arg(opt.flag())
        .args(args)
        .output()
        .expect("cc runs");
    assert!(
        o.status.success(),
        "cc: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Generates the C of `robot` (`--scalar scalar`) into `dir/gen_<scalar>` and compiles
/// its source to an object at `opt`.
fn compile_kit(dir: &Path, robot: &Path, conv: Convention, scalar: &str, opt: COpt) -> Kit {
    let gen_dir = dir.join(format!("gen_{scalar}"));
    let o = pgk(&[
        "generate",
        "--lang",
        "c",
        "--robot",
        robot.to_str().expect("UTF-8"),
        "--convention",
        conv.name(),
        "--scalar",
        scalar,
        "--out",
        gen_dir.to_str().expect("UTF-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let object = gen_dir.join("pgk_robot.o");
    cc(
        opt,
        &[
            "-c",
            gen_dir.join("pgk_robot.c").to_str().expect("UTF-8"),
            "-o",
            object.to_str().expect("UTF-8"),
        ],
    );
    let real = if scalar == "f32" { "float" } else { "double" };
    Kit {
        dir: gen_dir,
        object,
        real,
        opt,
    }
}

/// `main` (a C file) compiled against `kit` and linked with its object into `exe`.
fn link(kit: &Kit, main: &Path, exe: &Path) -> PathBuf {
    cc(
        kit.opt,
        &[
            &format!("-DREAL={}", kit.real),
            &format!("-I{}", kit.dir.display()),
            main.to_str().expect("UTF-8"),
            kit.object.to_str().expect("UTF-8"),
            "-lm",
            "-o",
            exe.to_str().expect("UTF-8"),
        ],
    );
    exe.to_owned()
}

/// The driver compiled against `kit` into `dir`; the executable's path.
fn driver(dir: &Path, kit: &Kit) -> PathBuf {
    let main = dir.join("driver.c");
    std::fs::write(&main, DRIVER).expect("driver");
    link(kit, &main, &dir.join(format!("driver_{}", kit.real)))
}

/// Generates and compiles (quickly) the C of `robot` and the driver in `dir`; the driver's
/// path.
fn build(dir: &Path, robot: &Path, conv: Convention, scalar: &str) -> PathBuf {
    driver(dir, &compile_kit(dir, robot, conv, scalar, COpt::Quick))
}

/// The ball-screw robot (a drive with friction and rotors), the robot of the C examples
/// and of the simulation's CSV.
const BALLSCREW: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/ballscrew.toml");

/// The ball-screw robot's C (`rpy`, `double`), generated and compiled once for every test
/// of this binary that uses it, in cargo's directory for integration tests' files.
fn ballscrew_kit() -> &'static Kit {
    static KIT: OnceLock<Kit> = OnceLock::new();
    KIT.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("c_kit_ballscrew");
        if dir.exists() {
            std::fs::remove_dir_all(&dir).expect("the last run's files removed");
        }
        std::fs::create_dir_all(&dir).expect("the directory");
        compile_kit(
            &dir,
            Path::new(BALLSCREW),
            Convention::Rpy,
            "f64",
            COpt::Release,
        )
    })
}

/// One result line of the driver: the status, the error's fields, the numbers after.
#[derive(Clone, Debug)]
struct Line {
    status: i32,
    leg: usize,
    argument: String,
    index: usize,
    value: f64,
    min: f64,
    max: f64,
    iterations: usize,
    values: Vec<f64>,
}

fn number(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("a number: {s:?}"))
}

/// Runs the driver on `input` (one call a line); its lines.
fn run(exe: &Path, input: &str) -> Vec<Line> {
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("the driver runs");
    // Written from another thread, so that neither pipe fills while the other waits.
    let mut stdin = child.stdin.take().expect("stdin");
    let text = input.to_owned();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let o = child.wait_with_output().expect("the driver ends");
    writer.join().expect("the writer").expect("input");
    assert!(o.status.success(), "the driver exited with {:?}", o.status);
    String::from_utf8(o.stdout)
        .expect("UTF-8")
        .lines()
        .map(|l| {
            let t: Vec<&str> = l.split_whitespace().collect();
            Line {
                status: t[0].parse().expect("status"),
                leg: t[1].parse().expect("leg"),
                argument: t[2].to_owned(),
                index: t[3].parse().expect("index"),
                value: number(t[4]),
                min: number(t[5]),
                max: number(t[6]),
                iterations: t[7].parse().expect("iterations"),
                values: t[8..].iter().map(|s| number(s)).collect(),
            }
        })
        .collect()
}

/// The C status of a Rust error (`enum pgk_status`).
fn status(e: &Error) -> i32 {
    match e {
        Error::NonFinite { .. } => 1,
        Error::Unreachable { .. } => 2,
        Error::Stroke { .. } => 3,
        Error::Singular { .. } => 4,
        Error::OrientationSingular { .. } => 5,
        Error::NonFiniteResult => 6,
        Error::NoConvergence { .. } => 7,
        Error::GuessUnreachable { .. } => 8,
        Error::AssemblyMode { .. } => 9,
        Error::MassNotPositiveDefinite => 10,
        other => panic!("no C status for {other:?}"),
    }
}

/// `a` and `b` within `tol` of `b`'s magnitude (both non-finite alike).
fn close(a: f64, b: f64, tol: f64) -> bool {
    if !b.is_finite() {
        return a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    }
    (a - b).abs() <= tol * b.abs().max(f64::MIN_POSITIVE)
}

/// The C line `c` says what the Rust result `r` says: its status and error's fields, or
/// the values within [`TOL`] of their largest magnitude. `what` names the case.
fn agree(what: &str, c: &Line, r: &Result<Vec<f64>, Error>, worst: &mut f64) {
    match r {
        Ok(v) => {
            assert_eq!(c.status, 0, "{what}: C refused: {c:?}, Rust gave {v:?}");
            let scale = v.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
            for (k, (a, b)) in c.values.iter().zip(v).enumerate() {
                let d = (a - b).abs() / scale;
                *worst = worst.max(d);
                assert!(d <= TOL, "{what}: value {k}: C {a:e}, Rust {b:e} ({d:e})");
            }
        }
        Err(e) => {
            assert_eq!(c.status, status(e), "{what}: C {c:?}, Rust {e:?}");
            assert!(
                c.values.iter().take(6).all(|v| v.is_nan()),
                "{what}: a refused call's output is NaN: {c:?}"
            );
            let fields_ok = match *e {
                Error::NonFinite { argument, index } => c.argument == argument && c.index == index,
                Error::Unreachable { leg, discriminant } => {
                    c.leg == leg && close(c.value, discriminant, 1e-9)
                }
                Error::Stroke { leg, q, min, max } => {
                    c.leg == leg && close(c.value, q, 1e-9) && c.min == min && c.max == max
                }
                // The estimate of a matrix this ill-conditioned, whose entries the two
                // models round differently, is itself uncertain (1e-3 relative at 1e9
                // at the edge of the reach): both above the threshold, or both infinite.
                Error::Singular { condition } => {
                    let limit = pgk_generated::MAX_CONDITION;
                    (c.value > limit && condition > limit)
                        || (c.value.is_infinite() && condition.is_infinite())
                }
                Error::NoConvergence {
                    iterations,
                    residual,
                } => {
                    c.iterations == iterations && (residual.is_infinite() == c.value.is_infinite())
                }
                Error::GuessUnreachable { leg } => c.leg == leg,
                Error::AssemblyMode { distance } => close(c.value, distance, 1e-9),
                _ => true,
            };
            assert!(fields_ok, "{what}: C {c:?}, Rust {e:?}");
        }
    }
}

fn line(tag: char, parts: &[&[f64]]) -> String {
    let mut s = String::from(tag);
    for p in parts {
        for v in *p {
            s.push_str(&format!(" {v:?}"));
        }
    }
    s.push('\n');
    s
}

/// A random state of `conv` near the home pose (the zxz tilt θ away from zero).
fn state(rng: &mut Rng, conv: Convention) -> [[f64; 6]; 4] {
    let mut s = pgk_testkit::state_near_home(rng);
    if conv == Convention::Zxz {
        s[0][5] = rng.signed(0.15, 0.4);
    }
    s
}

/// States that meet every refusal of the forces: non-finite inputs, unreachable and
/// out-of-stroke poses, the orientation singularity, a scan of the roll towards the
/// parallel singularity, overflowing accelerations.
fn hostile_states(rng: &mut Rng, conv: Convention) -> Vec<[[f64; 6]; 4]> {
    let mut out = Vec::new();
    for arg in 0..4 {
        let mut s = state(rng, conv);
        s[arg][(rng.unit() * 6.0) as usize] = [f64::NAN, f64::INFINITY, -f64::INFINITY][arg % 3];
        out.push(s);
    }
    for z in [-2.0, -0.5, 0.0, 0.05, 1.0, 1.4, 2.0, 5.0] {
        let mut s = state(rng, conv);
        s[0][2] = z;
        out.push(s);
    }
    for x in [0.6, 1.0, -3.0] {
        let mut s = state(rng, conv);
        s[0][0] = x;
        out.push(s);
    }
    let mut s = state(rng, conv);
    match conv {
        Convention::Rpy => s[0][4] = std::f64::consts::FRAC_PI_2,
        Convention::Zxz => s[0][5] = 0.0,
    }
    out.push(s);
    // Near it, where the forces are given but Lᵀ = blockdiag(I, H)ᵀ·Jᵀ of their
    // derivatives is too ill-conditioned (|cos a2| or |sin a3| = 1e-10).
    let mut s = state(rng, conv);
    match conv {
        Convention::Rpy => s[0][4] = std::f64::consts::FRAC_PI_2 - 1e-10,
        Convention::Zxz => s[0][5] = 1e-10,
    }
    out.push(s);
    // Onto it, where the mass matrix's Cholesky factorisation succeeds or fails by
    // rounding (forward dynamics checks no orientation).
    for k in -10..=10 {
        let mut s = state(rng, conv);
        match conv {
            Convention::Rpy => s[0][4] = std::f64::consts::FRAC_PI_2 + f64::from(k) * 2e-16,
            Convention::Zxz => s[0][5] = f64::from(k) * 1e-20,
        }
        out.push(s);
    }
    for k in 0..=150 {
        let mut s = state(rng, conv);
        s[0][..3].copy_from_slice(&[0.0, 0.0, 0.3]);
        s[0][3] = 1.0 + 0.004 * f64::from(k);
        s[0][4] = 0.0;
        if conv == Convention::Zxz {
            s[0][5] = 0.2;
        }
        out.push(s);
    }
    for big in [1e300, -1.7e308, f64::MAX] {
        let mut s = state(rng, conv);
        s[2] = [big; 6];
        out.push(s);
    }
    out
}

/// The last pose of a yaw twist before a leg loses the pose (by bisection on the Rust
/// API's answer): its rod nearly perpendicular to its guide, so `Jᵀ` is singular or
/// nearly so.
fn edge_of_reach(robot: &Robot, conv: Convention) -> [f64; 6] {
    let at = |yaw: f64| {
        let mut x = [0.0, 0.0, 0.35, 0.0, 0.0, 0.0];
        match conv {
            Convention::Rpy => x[5] = yaw,
            Convention::Zxz => {
                x[3] = yaw;
                x[5] = 0.2;
            }
        }
        x
    };
    let unreachable = |yaw: f64| {
        matches!(
            robot.actuator_positions(&Vector6::from(at(yaw))),
            Err(Error::Unreachable { .. })
        )
    };
    let (mut lo, mut hi) = (0.0, 3.0);
    assert!(
        !unreachable(lo) && unreachable(hi),
        "a twist loses the pose"
    );
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if unreachable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // Back from the edge, where the C's reach margin, rounded differently, could already
    // be negative: the farthest pose of 1e-15·2ᵏ back whose Jᵀ has a condition estimate
    // still well above the threshold (1e9), so that both refuse it as singular.
    let zero = Vector6::zeros();
    let mut best = at(lo);
    for k in 0..60 {
        let x = at(lo - 1e-15 * 2f64.powi(k));
        match robot.actuator_forces(&Vector6::from(x), &zero, &zero, &zero) {
            Err(Error::Singular { condition }) if condition >= 1e9 => best = x,
            _ => break,
        }
    }
    best
}

/// Per kind of result (by C status), how often it was met.
type Kinds = BTreeMap<i32, usize>;

fn forces_cases(
    robot: &Robot,
    exe: &Path,
    states: &[[[f64; 6]; 4]],
    kinds: &mut Kinds,
    worst: &mut f64,
) {
    let mut input = String::new();
    for s in states {
        input.push_str(&line('F', &[&s[0], &s[1], &s[2], &s[3]]));
        input.push_str(&line('R', &[&s[0], &s[1], &s[2], &s[3]]));
        input.push_str(&line('S', &[&s[0], &s[1]]));
        input.push_str(&line('D', &[&s[1]]));
    }
    let lines = run(exe, &input);
    assert_eq!(lines.len(), 4 * states.len());
    for (s, c) in states.iter().zip(lines.chunks(4)) {
        let v = s.map(Vector6::from);
        let what = format!("state {s:?}");
        let tau = robot.actuator_forces(&v[0], &v[1], &v[2], &v[3]);
        *kinds
            .entry(tau.as_ref().map_or_else(status, |_| 0))
            .or_default() += 1;
        let vec = |r: Result<Vector6<f64>, Error>| r.map(|t| t.iter().copied().collect::<Vec<_>>());
        agree(&format!("forces at {what}"), &c[0], &vec(tau), worst);
        let rigid = robot.actuator_forces_rigid(&v[0], &v[1], &v[2], &v[3]);
        agree(
            &format!("rigid forces at {what}"),
            &c[1],
            &vec(rigid),
            worst,
        );
        let checked: Result<Vec<f64>, Error> = robot.actuator_positions(&v[0]).and_then(|q| {
            let qd = robot.actuator_velocities(&v[0], &v[1])?;
            Ok(q.iter().chain(qd.iter()).copied().collect())
        });
        agree(&format!("state check at {what}"), &c[2], &checked, worst);
        let f = robot.friction(&v[1]);
        for i in 0..6 {
            assert_eq!(
                c[3].values[i].to_bits(),
                f[i].to_bits(),
                "friction at {what}"
            );
        }
    }
}

/// A Rust result of derivatives as the driver prints it: the vector, then the three 6×6
/// matrices row-major.
type Blocks = Result<[Vec<f64>; 4], Error>;

fn blocks(v: &Vector6<f64>, m: [&nalgebra::Matrix6<f64>; 3]) -> [Vec<f64>; 4] {
    let rows = |a: &nalgebra::Matrix6<f64>| (0..36).map(|n| a[(n / 6, n % 6)]).collect();
    [
        v.iter().copied().collect(),
        rows(m[0]),
        rows(m[1]),
        rows(m[2]),
    ]
}

/// The C line `c` of a derivatives call says what the Rust result `r` says: its status
/// and error's fields (every output NaN), or each block (the vector, each matrix)
/// within `tol` of that block's largest magnitude.
fn agree_blocks(what: &str, c: &Line, r: &Blocks, tol: f64, worst: &mut f64) {
    assert_eq!(c.values.len(), 114, "{what}: {c:?}");
    match r {
        Ok(b) => {
            assert_eq!(c.status, 0, "{what}: C refused: {c:?}, Rust gave {b:?}");
            let mut at = 0;
            for (k, block) in b.iter().enumerate() {
                let scale = block
                    .iter()
                    .fold(0.0_f64, |m, x| m.max(x.abs()))
                    .max(1e-300);
                for (n, (a, e)) in c.values[at..].iter().zip(block).enumerate() {
                    let d = (a - e).abs() / scale;
                    *worst = worst.max(d / tol * TOL);
                    assert!(
                        d <= tol,
                        "{what}: block {k} value {n}: C {a:e}, Rust {e:e} ({d:e})"
                    );
                }
                at += block.len();
            }
        }
        Err(e) => {
            assert!(
                c.values.iter().all(|v| v.is_nan()),
                "{what}: a refused call's outputs are NaN: {c:?}"
            );
            agree(what, c, &Err(*e), worst);
        }
    }
}

/// Per kind of result of the derivatives (by C status): inverse, forward dynamics.
#[derive(Default)]
struct DerivativeKinds {
    inverse: Kinds,
    forward: Kinds,
    /// Forward dynamics at poses whose mass matrix has a condition number above
    /// [`MASS_CONDITION_DECIDED`]: how often the C answered, and refused (status 10).
    undecided: [usize; 2],
    /// The same for the Rust API.
    undecided_rust: [usize; 2],
    /// The largest condition number of the mass matrix where forward dynamics was
    /// compared.
    largest_condition: f64,
    /// How many calls were compared to their solve's forward error, above [`TOL`].
    amplified: usize,
    /// The largest tolerance a compared call had, and how many calls had one above
    /// 1e-10 (relative, of a block's largest magnitude).
    largest_tolerance: f64,
    wide: usize,
}

/// The relative rounding of the C's and the Rust's generated outputs (`M`, `L`, the
/// bias, the residual's partials; the C has the robot's numbers folded into its
/// constants, the Rust reads them), which each solve amplifies: inverse dynamics' by
/// `cond₂(Lᵀ)`, forward dynamics' by [`forward_tolerance`]. The derivatives are compared
/// to that forward error where it exceeds [`TOL`] (towards the parallel singularity),
/// else to [`TOL`].
const MODEL_ROUNDING: f64 = f64::EPSILON;

/// The forward error of forward dynamics' `M·ẍ = Lᵀ·τ − bias` when `M`, `L` and the
/// bias carry the relative rounding [`MODEL_ROUNDING`]: `cond(M)` times the
/// right-hand side's own amplification `(‖Lᵀ‖·‖τ‖ + ‖bias‖)/‖M·ẍ‖` (∞-norms, the bias
/// bounded by `‖Lᵀ‖·‖τ‖ + ‖M·ẍ‖`), which grows where large forces cancel: towards
/// the parallel singularity. Zero for a refusal.
fn forward_tolerance(
    robot: &Robot,
    x: &Vector6<f64>,
    tau: &[f64; 6],
    r: &Blocks,
    condition: f64,
) -> f64 {
    let (Ok(b), Ok(m), Ok(l)) = (r, robot.mass_matrix(x), robot.inverse_jacobian(x)) else {
        return 0.0;
    };
    let lt_tau = l.transpose().abs().column_sum().amax() * Vector6::from(*tau).amax();
    let m_xdd = (m * Vector6::from_fn(|i, _| b[0][i]))
        .amax()
        .max(f64::MIN_POSITIVE);
    MODEL_ROUNDING * condition * (2.0 * lt_tau + m_xdd) / m_xdd
}

/// The 2-norm condition number of the mass matrix above which its Cholesky
/// factorisation's verdict, and forward dynamics' values, are the rounding's (cond·ε
/// above 1e-4): met only at and next to a convention's singularity.
const MASS_CONDITION_DECIDED: f64 = 1e12;

/// The 2-norm condition number of the Rust API's mass matrix at `x`: infinite where it
/// is not positive definite, zero where the API refuses the pose (a non-finite or
/// unreachable one, which forward dynamics refuses first).
fn mass_condition(robot: &Robot, x: &Vector6<f64>) -> f64 {
    let Ok(m) = robot.mass_matrix(x) else {
        return 0.0;
    };
    let e = m.symmetric_eigen().eigenvalues;
    let (lo, hi) = (e.min(), e.max());
    if lo > 0.0 && hi.is_finite() {
        hi / lo
    } else {
        f64::INFINITY
    }
}

/// `pgk_residual_partials` at `states` (with forces made of each state's accelerations, so
/// that a non-finite one reaches `tau`) against `Robot::residual_derivatives`: the same
/// refusals, or each block (r, ∂r/∂x, ∂r/∂ẋ, M, L) within [`TOL`] of its largest
/// magnitude. Returns how many the C answered.
fn residual_cases(robot: &Robot, exe: &Path, states: &[[[f64; 6]; 4]], worst: &mut f64) -> usize {
    let taus: Vec<[f64; 6]> = states.iter().map(|s| s[2].map(|a| 50.0 * a)).collect();
    let mut input = String::new();
    for (s, tau) in states.iter().zip(&taus) {
        input.push_str(&line('E', &[&s[0], &s[1], &s[2], &s[3], tau]));
    }
    let lines = run(exe, &input);
    assert_eq!(lines.len(), states.len());
    let mut answered = 0;
    for ((s, tau), c) in states.iter().zip(&taus).zip(&lines) {
        let [x, xd, xdd, w] = s.map(Vector6::from);
        let what = format!("residual partials at {s:?}");
        let rows = |a: &nalgebra::Matrix6<f64>| -> Vec<f64> {
            (0..36).map(|n| a[(n / 6, n % 6)]).collect()
        };
        match robot.residual_derivatives(&x, &xd, &xdd, &w, &Vector6::from(*tau)) {
            Ok(d) => {
                assert_eq!(c.values.len(), 150, "{what}: {c:?}");
                let l = -d.d_force.transpose();
                let blocks = [
                    d.residual.iter().copied().collect(),
                    rows(&d.d_pose),
                    rows(&d.d_vel),
                    rows(&d.d_acc),
                    rows(&l),
                ];
                let mut at = 0;
                for block in &blocks {
                    let n = block.len();
                    let line = Line {
                        values: c.values[at..at + n].to_vec(),
                        ..c.clone()
                    };
                    agree(&what, &line, &Ok(block.clone()), worst);
                    at += n;
                }
                answered += 1;
            }
            Err(e) => agree(&what, c, &Err(e), worst),
        }
    }
    answered
}

/// `pgk_inverse_dynamics_derivatives` (`_rigid`) and `pgk_forward_dynamics_derivatives`
/// (`_rigid`) at `states` against `Robot::inverse_dynamics_derivatives` (`_rigid`) and
/// `Robot::forward_dynamics_derivatives_with_friction` (`forward_dynamics_derivatives`),
/// forward dynamics under the state's actuator forces where they are given (else under
/// forces made of its accelerations, so that a non-finite one reaches `tau`), and under
/// forces that overflow.
fn derivative_cases(
    robot: &Robot,
    exe: &Path,
    states: &[[[f64; 6]; 4]],
    kinds: &mut DerivativeKinds,
    worst: &mut f64,
) {
    let v = |a: &[f64; 6]| Vector6::from(*a);
    let forces = |s: &[[f64; 6]; 4], rigid: bool| -> [f64; 6] {
        let f = if rigid {
            robot.actuator_forces_rigid(&v(&s[0]), &v(&s[1]), &v(&s[2]), &v(&s[3]))
        } else {
            robot.actuator_forces(&v(&s[0]), &v(&s[1]), &v(&s[2]), &v(&s[3]))
        };
        f.map_or_else(|_| s[2].map(|a| 50.0 * a), Into::into)
    };
    let mut input = String::new();
    let mut taus = Vec::new();
    for (n, s) in states.iter().enumerate() {
        let (mut tau, mut tau_rigid) = (forces(s, false), forces(s, true));
        if n % 50 == 7 {
            tau = [f64::MAX; 6];
            tau_rigid = [-f64::MAX; 6];
        }
        input.push_str(&line('I', &[&s[0], &s[1], &s[2], &s[3]]));
        input.push_str(&line('J', &[&s[0], &s[1], &s[2], &s[3]]));
        input.push_str(&line('A', &[&s[0], &s[1], &tau, &s[3]]));
        input.push_str(&line('B', &[&s[0], &s[1], &tau_rigid, &s[3]]));
        taus.push((tau, tau_rigid));
    }
    let lines = run(exe, &input);
    assert_eq!(lines.len(), 4 * states.len());
    for ((s, (tau, tau_rigid)), c) in states.iter().zip(&taus).zip(lines.chunks(4)) {
        let [x, xd, xdd, w] = s.map(Vector6::from);
        let what = format!("state {s:?}");
        let inverse = |r: Result<pgk_generated::InverseDynamicsDerivatives, Error>| -> Blocks {
            r.map(|d| blocks(&d.tau, [&d.d_pose, &d.d_vel, &d.d_acc]))
        };
        let forward = |r: Result<pgk_generated::ForwardDynamicsDerivatives, Error>| -> Blocks {
            r.map(|d| blocks(&d.xdd, [&d.d_pose, &d.d_vel, &d.d_force]))
        };
        let state = pgk_generated::State { x, xd };
        let results = [
            inverse(robot.inverse_dynamics_derivatives(&x, &xd, &xdd, &w)),
            inverse(robot.inverse_dynamics_derivatives_rigid(&x, &xd, &xdd, &w)),
            forward(robot.forward_dynamics_derivatives_with_friction(&state, &v(tau), &w)),
            forward(robot.forward_dynamics_derivatives(&state, &v(tau_rigid), &w)),
        ];
        let condition = mass_condition(robot, &x);
        let lt_condition = robot.inverse_jacobian(&x).map_or(0.0, |l| {
            let sv = l.singular_values();
            sv.max() / sv.min()
        });
        for (k, r) in results.iter().enumerate() {
            let name = ["inverse", "rigid inverse", "forward", "rigid forward"][k];
            let what = format!("{name} derivatives at {what}");
            if k < 2 {
                *kinds
                    .inverse
                    .entry(r.as_ref().map_or_else(status, |_| 0))
                    .or_default() += 1;
                if r.is_ok() && MODEL_ROUNDING * lt_condition > TOL {
                    kinds.amplified += 1;
                }
            } else if condition > MASS_CONDITION_DECIDED {
                // Only near a convention's singularity: whether M's Cholesky factorisation
                // succeeds is decided by rounding, and where it does, ẍ and its
                // derivatives carry the rounding times cond(M): each side refuses
                // (status 10) or answers finitely.
                let c_status = c[k].status;
                let r_status = r.as_ref().map_or_else(status, |_| 0);
                assert!(
                    [0, 10].contains(&c_status) && [0, 10].contains(&r_status),
                    "{what}: C {c_status}, Rust {r_status}"
                );
                let nan = c[k].values.iter().all(|v| v.is_nan());
                let finite = c[k].values.iter().all(|v| v.is_finite());
                assert!(
                    if c_status == 10 { nan } else { finite },
                    "{what}: {:?}",
                    c[k]
                );
                kinds.undecided[usize::from(c_status == 10)] += 1;
                kinds.undecided_rust[usize::from(r_status == 10)] += 1;
                continue;
            } else {
                kinds.largest_condition = kinds.largest_condition.max(condition);
                *kinds
                    .forward
                    .entry(r.as_ref().map_or_else(status, |_| 0))
                    .or_default() += 1;
                let tau = if k == 2 { tau } else { tau_rigid };
                if forward_tolerance(robot, &x, tau, r, condition) > TOL {
                    kinds.amplified += 1;
                }
            }
            // Both solve a linear system of the two models' rounding: its forward error.
            let tol = if k < 2 {
                TOL.max(MODEL_ROUNDING * lt_condition)
            } else {
                let tau = if k == 2 { tau } else { tau_rigid };
                TOL.max(forward_tolerance(robot, &x, tau, r, condition))
            };
            if r.is_ok() {
                kinds.largest_tolerance = kinds.largest_tolerance.max(tol);
                kinds.wide += usize::from(tol > 1e-10);
            }
            agree_blocks(
                &format!("{what} (cond(M) {condition:e})"),
                &c[k],
                r,
                tol,
                worst,
            );
        }
    }
}

/// The regressor as the driver prints it: 6 × STANDARD, row-major.
fn regressor_rows(y: &pgk_generated::Regressor) -> Vec<f64> {
    (0..6 * STANDARD)
        .map(|n| y[(n / STANDARD, n % STANDARD)])
        .collect()
}

/// `pgk_regressor` at `states` against `Robot::regressor`: the same refusals, the values
/// within [`TOL`] of the regressor's largest magnitude; its refusal the one of
/// `pgk_actuator_forces` at the same state without an external wrench (same status, leg
/// and argument), where that one is not a non-finite result (the forces and the
/// regressor overflow at different accelerations); and, where both answer, `Y·π` of the
/// kit's `pgk_robot_standard` (Rust's `standard::from_params` to the bit) its forces.
fn regressor_cases(
    robot: &Robot,
    exe: &Path,
    states: &[[[f64; 6]; 4]],
    kinds: &mut Kinds,
    worst: &mut f64,
) {
    let zero = [0.0; 6];
    let mut input = String::from("P\n");
    for s in states {
        input.push_str(&line('Y', &[&s[0], &s[1], &s[2]]));
        input.push_str(&line('F', &[&s[0], &s[1], &s[2], &zero]));
    }
    let lines = run(exe, &input);
    assert_eq!(lines.len(), 1 + 2 * states.len());
    let pi = standard::from_params(robot.params());
    assert_eq!(lines[0].values.len(), STANDARD);
    for (k, (c, r)) in lines[0].values.iter().zip(&pi).enumerate() {
        assert_eq!(c.to_bits(), r.to_bits(), "π_{k}: C {c:e}, Rust {r:e}");
    }
    for (s, c) in states.iter().zip(lines[1..].chunks(2)) {
        let [x, xd, xdd, _] = s.map(Vector6::from);
        let what = format!("regressor at state {s:?}");
        let (cy, cf) = (&c[0], &c[1]);
        assert_eq!(cy.values.len(), 6 * STANDARD, "{what}: {cy:?}");
        let y = robot.regressor(&x, &xd, &xdd);
        *kinds
            .entry(y.as_ref().map_or_else(status, |_| 0))
            .or_default() += 1;
        if y.is_err() {
            assert!(
                cy.values.iter().all(|v| v.is_nan()),
                "{what}: a refused call's output is NaN: {cy:?}"
            );
        }
        agree(&what, cy, &y.map(|y| regressor_rows(&y)), worst);
        if (1..=5).contains(&cf.status) || (1..=5).contains(&cy.status) {
            assert_eq!(
                (cy.status, cy.leg, &cy.argument, cy.index),
                (cf.status, cf.leg, &cf.argument, cf.index),
                "{what}: the regressor refuses as the forces do"
            );
        }
        if cy.status == 0 && cf.status == 0 {
            let forces = &cf.values[..6];
            let scale = forces.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for (i, (row, f)) in cy.values.chunks(STANDARD).zip(forces).enumerate() {
                let tau: f64 = row.iter().zip(&pi).map(|(y, p)| y * p).sum();
                assert!(
                    (tau - f).abs() <= TOL * scale,
                    "{what}: (Y·π)_{i} {tau:e}, τ_{i} {f:e}"
                );
            }
        }
    }
}

/// Forward kinematics from random poses' actuator positions and guesses near them, far
/// from them, unreachable and non-finite, and positions outside the strokes or of no
/// pose.
#[allow(clippy::too_many_arguments, reason = "the counters of one test")]
fn fk_cases(
    robot: &Robot,
    exe: &Path,
    rng: &mut Rng,
    conv: Convention,
    kinds: &mut Kinds,
    worst: &mut f64,
    amplified: &mut usize,
    worst_fk: &mut f64,
) {
    let mut cases: Vec<([f64; 6], [f64; 6])> = Vec::new();
    let home: [f64; 6] = robot.home_pose().into();
    for k in 0..60 {
        let x = state(rng, conv)[0];
        let Ok(q) = robot.actuator_positions(&Vector6::from(x)) else {
            continue;
        };
        let q: [f64; 6] = q.into();
        let near: [f64; 6] = core::array::from_fn(|i| x[i] + rng.signed(0.0, 0.02));
        cases.push((q, near));
        let mut guess = if k % 3 == 0 { home } else { near };
        match k % 10 {
            1 => guess[(rng.unit() * 6.0) as usize] = f64::NAN,
            2 => {
                let mut bad = q;
                bad[(rng.unit() * 6.0) as usize] = f64::INFINITY;
                cases.push((bad, guess));
            }
            3 => guess[2] = 4.0,
            4 => guess[0] += 0.8,
            5 => {
                let mut bad = q;
                let i = (rng.unit() * 6.0) as usize;
                bad[i] = robot.params().stroke[i][1] + 0.01;
                cases.push((bad, guess));
            }
            6 => {
                let mut bad = q;
                bad[0] += 0.3;
                bad[3] -= 0.3;
                cases.push((bad, guess));
            }
            7 => guess[3] += 2.5,
            _ => {}
        }
        cases.push((q, guess));
    }
    // At the edge of the reach, where L is singular or nearly so.
    let edge = edge_of_reach(robot, conv);
    if let Ok(q) = robot.actuator_positions(&Vector6::from(edge)) {
        cases.push((q.into(), edge));
    }
    // Towards the parallel singularity: the roll scan's positions.
    for k in 0..=40 {
        let mut x = [0.0, 0.0, 0.3, 1.4 + 0.004 * f64::from(k), 0.0, 0.0];
        if conv == Convention::Zxz {
            x[5] = 0.2;
        }
        if let Ok(q) = robot.actuator_positions(&Vector6::from(x)) {
            cases.push((q.into(), x));
        }
    }
    let input: String = cases.iter().map(|(q, g)| line('K', &[q, g])).collect();
    let lines = run(exe, &input);
    assert_eq!(lines.len(), cases.len());
    for ((q, g), c) in cases.iter().zip(&lines) {
        let r = robot.forward_kinematics(
            &Vector6::from(*q),
            &Vector6::from(*g),
            &FkOptions::default(),
        );
        *kinds
            .entry(r.as_ref().map_or_else(status, |_| 0))
            .or_default() += 1;
        let what = format!("fk of q {q:?} from {g:?}");
        // The C's q(x) has the robot's numbers folded in and differs from the Rust's by
        // rounding, about 1e-16 m, which the forward kinematics amplifies by ‖L⁻¹‖ (1e3
        // rad/m and more near the singularities): so a pose either equals the Rust's
        // within 1e-12 of its largest magnitude or, where the amplification is larger, is
        // a solution of the Rust model itself: its q within the tolerance of the target,
        // the same pose within 1e-9.
        let pose: Result<Vec<f64>, Error> = r.map(|s| s.pose.iter().copied().collect());
        if let (Ok(p), 0) = (&pose, c.status) {
            let scale = p.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let d = p
                .iter()
                .zip(&c.values)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
            if d > TOL * scale {
                let xc = Vector6::from_fn(|i, _| c.values[i]);
                let qc = robot
                    .actuator_positions(&xc)
                    .expect("the C pose is reachable");
                let residual = (qc - Vector6::from(*q)).amax();
                assert!(
                    residual <= FkOptions::default().tolerance && d <= 1e-9,
                    "{what}: C pose {:?} off by {d:e}, its Rust residual {residual:e}",
                    &c.values[..6]
                );
                *amplified += 1;
                *worst_fk = worst_fk.max(d / scale);
            }
        } else {
            agree(&what, c, &pose, worst);
        }
        if let Ok(s) = r {
            assert!(
                c.values[7] <= FkOptions::default().tolerance,
                "{what}: C residual {}",
                c.values[7]
            );
            assert!(
                (c.values[6] - s.iterations as f64).abs() <= 1.0,
                "{what}: C {} iterations, Rust {}",
                c.values[6],
                s.iterations
            );
        }
    }
}

#[test]
fn the_c_kit_equals_the_rust_api_on_random_robots() {
    let mut rng = Rng::new(0xC0DE_C417);
    let (mut forces, mut fk) = (Kinds::new(), Kinds::new());
    let (mut worst, mut worst_fk, mut amplified) = (0.0_f64, 0.0_f64, 0);
    let (mut derivatives, mut worst_derivative) = (DerivativeKinds::default(), 0.0_f64);
    let (mut regressor, mut worst_regressor) = (Kinds::new(), 0.0_f64);
    for (k, conv) in [
        Convention::Rpy,
        Convention::Zxz,
        Convention::Rpy,
        Convention::Zxz,
    ]
    .into_iter()
    .enumerate()
    {
        let tmp = tempfile::tempdir().expect("temp dir");
        let mut desc = random_robot(&mut rng, k < 2);
        if k % 2 == 1 {
            // Rods with mass: the kit's leg kernel with the rods' terms.
            desc.design.rod_mass = core::array::from_fn(|_| rng.range(0.2, 1.5));
        }
        let (path, back) = write_robot(tmp.path(), &desc);
        let robot = Robot::new(back.design.params(), conv).expect("robot");
        assert_eq!(robot.has_friction(), desc.drive.is_some());
        assert_eq!(back.design.rod_mass, desc.design.rod_mass);
        let exe = build(tmp.path(), &path, conv, "f64");
        let mut states: Vec<[[f64; 6]; 4]> = (0..150).map(|_| state(&mut rng, conv)).collect();
        states.extend(hostile_states(&mut rng, conv));
        forces_cases(&robot, &exe, &states, &mut forces, &mut worst);
        derivative_cases(
            &robot,
            &exe,
            &states,
            &mut derivatives,
            &mut worst_derivative,
        );
        let answered = residual_cases(&robot, &exe, &states, &mut worst_derivative);
        assert!(answered >= 100, "{answered} residuals compared");
        // At the edge of the reach only the refusal is compared: q = … ± √(b² − c)
        // there amplifies the two models' rounding past any tolerance.
        let edge = edge_of_reach(&robot, conv);
        let zero = [0.0; 6];
        let mut at_edge = states.clone();
        at_edge.push([edge, zero, zero, zero]);
        regressor_cases(&robot, &exe, &at_edge, &mut regressor, &mut worst_regressor);
        let c = run(&exe, &line('F', &[&edge, &zero, &zero, &zero]));
        let z = Vector6::zeros();
        let tau = robot.actuator_forces(&Vector6::from(edge), &z, &z, &z);
        assert!(matches!(tau, Err(Error::Singular { .. })), "{tau:?}");
        *forces.entry(4).or_default() += 1;
        agree(
            "forces at the edge of the reach",
            &c[0],
            &tau.map(|t| t.iter().copied().collect()),
            &mut worst,
        );
        fk_cases(
            &robot,
            &exe,
            &mut rng,
            conv,
            &mut fk,
            &mut worst,
            &mut amplified,
            &mut worst_fk,
        );
    }
    println!(
        "forces by status: {forces:?}; fk by status: {fk:?}; largest relative difference \
         {worst:e}; {amplified} poses beyond 1e-12 (largest {worst_fk:e}), each a solution \
         of the Rust model"
    );
    println!(
        "derivatives by status: inverse {:?}, forward {:?} (at cond(M) up to {:e}); \
         largest relative difference {worst_derivative:e} (of a block's largest \
         magnitude, scaled to 1e-12 where the solve's forward error widened it: {} \
         calls, {} of them beyond 1e-10, the widest {:e}); forward dynamics where M's \
         factorisation is the rounding's: C answered {}, refused {}; Rust answered {}, \
         refused {}",
        derivatives.inverse,
        derivatives.forward,
        derivatives.largest_condition,
        derivatives.amplified,
        derivatives.wide,
        derivatives.largest_tolerance,
        derivatives.undecided[0],
        derivatives.undecided[1],
        derivatives.undecided_rust[0],
        derivatives.undecided_rust[1],
    );
    // Every refusal each can give: the forces' and the singular Lᵀ; forward dynamics
    // checks no stroke, orientation or conditioning, and refuses a mass matrix that is
    // not positive definite.
    for s in 0..=6 {
        assert!(
            derivatives.inverse.get(&s).copied().unwrap_or(0) >= 1,
            "inverse derivatives: no status {s}: {:?}",
            derivatives.inverse
        );
    }
    for s in [0, 1, 2, 6] {
        assert!(
            derivatives.forward.get(&s).copied().unwrap_or(0) >= 1,
            "forward derivatives: no status {s}: {:?}",
            derivatives.forward
        );
    }
    assert!(
        derivatives.undecided[1] >= 1 && derivatives.undecided_rust[1] >= 1,
        "forward derivatives: no refused mass matrix (status 10)"
    );
    for s in 0..=6 {
        assert!(
            forces.get(&s).copied().unwrap_or(0) >= 1,
            "forces: no status {s}: {forces:?}"
        );
    }
    println!("regressor by status: {regressor:?}; largest relative difference {worst_regressor:e}");
    for s in 0..=6 {
        assert!(
            regressor.get(&s).copied().unwrap_or(0) >= 1,
            "regressor: no status {s}: {regressor:?}"
        );
    }
    // Every refusal but another assembly mode (9), which these cases do not meet.
    for s in [0, 1, 3, 4, 7, 8] {
        assert!(
            fk.get(&s).copied().unwrap_or(0) >= 1,
            "fk: no status {s}: {fk:?}"
        );
    }
}

/// The `float` kit (`--scalar f32`) compiles as strictly and gives the forces, the
/// derivatives of inverse and forward dynamics and the regressor within single
/// precision's reach (1e-3 of their largest magnitude, per vector or matrix, at
/// well-conditioned states), the same
/// refusals at hostile inputs, and forward kinematics within its tolerance.
#[test]
fn the_float_kit_compiles_and_agrees_to_single_precision() {
    let mut rng = Rng::new(0xF1_0A7);
    let tmp = tempfile::tempdir().expect("temp dir");
    let desc = random_robot(&mut rng, true);
    let (path, back) = write_robot(tmp.path(), &desc);
    let robot = Robot::new(back.design.params(), Convention::Rpy).expect("robot");
    let exe = build(tmp.path(), &path, Convention::Rpy, "f32");
    let states: Vec<[[f64; 6]; 4]> = (0..100).map(|_| state(&mut rng, Convention::Rpy)).collect();
    let mut input: String = states
        .iter()
        .map(|s| line('F', &[&s[0], &s[1], &s[2], &s[3]]))
        .collect();
    let poses: Vec<([f64; 6], [f64; 6])> = states
        .iter()
        .map(|s| {
            let q: [f64; 6] = robot
                .actuator_positions(&Vector6::from(s[0]))
                .expect("q")
                .into();
            (q, core::array::from_fn(|i| s[0][i] + 0.01))
        })
        .collect();
    input.extend(poses.iter().map(|(q, g)| line('K', &[q, g])));
    // The derivatives: inverse dynamics at the state, forward dynamics under its forces.
    let taus: Vec<[f64; 6]> = states
        .iter()
        .map(|s| {
            let v = s.map(Vector6::from);
            robot
                .actuator_forces(&v[0], &v[1], &v[2], &v[3])
                .expect("τ")
                .into()
        })
        .collect();
    for (s, tau) in states.iter().zip(&taus) {
        input.push_str(&line('I', &[&s[0], &s[1], &s[2], &s[3]]));
        input.push_str(&line('A', &[&s[0], &s[1], tau, &s[3]]));
    }
    let mut nan = states[0];
    nan[1][2] = f64::NAN;
    input.push_str(&line('F', &[&nan[0], &nan[1], &nan[2], &nan[3]]));
    for s in &states {
        input.push_str(&line('Y', &[&s[0], &s[1], &s[2]]));
    }
    let lines = run(&exe, &input);
    let (f, rest) = lines.split_at(states.len());
    let (k, rest) = rest.split_at(poses.len());
    let (d, rest) = rest.split_at(2 * states.len());
    let (last, ys) = rest.split_at(1);
    let mut worst_y = 0.0_f64;
    for (s, c) in states.iter().zip(ys) {
        let [x, xd, xdd, _] = s.map(Vector6::from);
        let y = regressor_rows(&robot.regressor(&x, &xd, &xdd).expect("Y"));
        assert_eq!(c.status, 0, "{c:?}");
        let scale = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in c.values.iter().zip(&y) {
            worst_y = worst_y.max((a - b).abs() / scale);
        }
    }
    println!("float regressor: largest difference {worst_y:e} of its largest magnitude");
    assert!(worst_y <= 1e-3, "{worst_y:e}");
    let mut worst = 0.0_f64;
    for ((s, tau), c) in states.iter().zip(&taus).zip(d.chunks(2)) {
        let [x, xd, xdd, w] = s.map(Vector6::from);
        let state = pgk_generated::State { x, xd };
        let inverse = robot
            .inverse_dynamics_derivatives(&x, &xd, &xdd, &w)
            .expect("∂τ");
        let forward = robot
            .forward_dynamics_derivatives_with_friction(&state, &Vector6::from(*tau), &w)
            .expect("∂ẍ");
        let expected = [
            blocks(
                &inverse.tau,
                [&inverse.d_pose, &inverse.d_vel, &inverse.d_acc],
            ),
            blocks(
                &forward.xdd,
                [&forward.d_pose, &forward.d_vel, &forward.d_force],
            ),
        ];
        for (e, c) in expected.iter().zip(c) {
            assert_eq!(c.status, 0, "{c:?}");
            let mut at = 0;
            for block in e {
                let scale = block.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                for (a, b) in c.values[at..].iter().zip(block) {
                    worst = worst.max((a - b).abs() / scale);
                }
                at += block.len();
            }
        }
    }
    println!("float derivatives: largest difference {worst:e} of a block's largest magnitude");
    assert!(worst <= 1e-3, "{worst:e}");
    for (s, c) in states.iter().zip(f) {
        let v = s.map(Vector6::from);
        let tau = robot
            .actuator_forces(&v[0], &v[1], &v[2], &v[3])
            .expect("τ");
        assert_eq!(c.status, 0);
        let scale = tau.amax();
        for i in 0..6 {
            assert!(
                (c.values[i] - tau[i]).abs() <= 1e-3 * scale,
                "{s:?}: {} vs {}",
                c.values[i],
                tau[i]
            );
        }
    }
    for ((_, _), (c, s)) in poses.iter().zip(k.iter().zip(&states)) {
        assert_eq!(c.status, 0, "{c:?}");
        for i in 0..6 {
            assert!(
                (c.values[i] - s[0][i]).abs() <= 1e-4,
                "{c:?} against {:?}",
                s[0]
            );
        }
    }
    assert_eq!(
        (last[0].status, last[0].argument.as_str(), last[0].index),
        (1, "xd", 2)
    );
}

/// Friction in one place: the forces of a `pgk simulate` CSV with a drive (the
/// ball-screw robot, which has viscous and Coulomb friction) are `Robot::actuator_forces`
/// of each row's state to the bit, and the C kit's within 1e-12.
#[test]
fn a_simulations_forces_are_the_checked_apis_to_the_bit() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("run");
    let robot_path = BALLSCREW;
    let o = pgk(&[
        "simulate",
        "--robot",
        robot_path,
        "--path",
        "curvilinear",
        "--period",
        "1",
        "--samples",
        "101",
        "--label",
        "drive",
        "--out",
        out.to_str().expect("UTF-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_dir(&out)
        .expect("the output")
        .map(|e| e.expect("entry").path())
        .find(|p| p.extension().is_some_and(|e| e == "csv"))
        .expect("a CSV");
    let text = std::fs::read_to_string(&csv).expect("CSV");
    let mut rows = text.lines();
    let header: Vec<&str> = rows.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let desc = robot_file::load(Path::new(robot_path)).expect("robot");
    let robot = Robot::new(desc.design.params(), Convention::Rpy).expect("robot");
    assert!(robot.has_friction());
    let exe = driver(tmp.path(), ballscrew_kit());
    let get = |r: &[&str], names: [&str; 3]| -> [f64; 3] { names.map(|n| number(r[col(n)])) };
    let mut input = String::new();
    let mut expected = Vec::new();
    let (mut moving, mut worst) = (0, 0.0_f64);
    let mut angles = None;
    for row in rows {
        let r: Vec<&str> = row.split(',').collect();
        let p = get(&r, ["X_m", "Y_m", "Z_m"]);
        let a = get(&r, ["roll_rad", "pitch_rad", "yaw_rad"]);
        // The motion keeps the orientation, so the angle rates the CSV leaves out are 0.
        assert_eq!(*angles.get_or_insert(a), a, "a constant orientation");
        let v = get(&r, ["Xd_m_s", "Yd_m_s", "Zd_m_s"]);
        let acc = get(&r, ["Xdd_m_s2", "Ydd_m_s2", "Zdd_m_s2"]);
        let f = get(&r, ["Fx_N", "Fy_N", "Fz_N"]);
        let x = [p[0], p[1], p[2], a[0], a[1], a[2]];
        let xd = [v[0], v[1], v[2], 0.0, 0.0, 0.0];
        let xdd = [acc[0], acc[1], acc[2], 0.0, 0.0, 0.0];
        let w = [f[0], f[1], f[2], 0.0, 0.0, 0.0];
        let tau = robot
            .actuator_forces(&x.into(), &xd.into(), &xdd.into(), &w.into())
            .expect("τ");
        for i in 0..6 {
            let csv_tau = number(r[col(&format!("tau{}_N", i + 1))]);
            assert_eq!(
                csv_tau.to_bits(),
                tau[i].to_bits(),
                "row {row}: leg {}",
                i + 1
            );
        }
        let qd = number(r[col("qd1_m_s")]);
        moving += usize::from(qd.abs() > 1e-3);
        input.push_str(&line('F', &[&x, &xd, &xdd, &w]));
        expected.push(tau);
    }
    assert!(moving > 50, "{moving} rows with leg 1 moving");
    for (c, tau) in run(&exe, &input).iter().zip(&expected) {
        agree(
            "CSV row in C",
            c,
            &Ok(tau.iter().copied().collect()),
            &mut worst,
        );
    }
    println!("C against the CSV: largest difference {worst:e}");
}

/// An example of examples/c compiled against the ball-screw robot's kit and run: its
/// standard output.
fn run_example(name: &str) -> String {
    let tmp = tempfile::tempdir().expect("temp dir");
    let main = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/c")
        .join(format!("{name}.c"));
    let exe = link(ballscrew_kit(), &main, &tmp.path().join(name));
    let o = Command::new(&exe).output().expect("the example runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).expect("UTF-8")
}

/// examples/c/computed_torque.c on the C of the ball-screw robot: its forces are the Rust
/// API's at the pose forward kinematics finds from the example's measured positions.
#[test]
fn the_c_computed_torque_example_agrees_with_the_rust_api() {
    let tau_c: Vec<f64> = run_example("computed_torque").lines().map(number).collect();
    // The example's state, guess and gains.
    let x_true = [0.01, -0.005, 0.302, 0.002, -0.001, 0.003];
    let xd = [0.02, 0.01, 0.0, 0.0, 0.0, 0.01];
    let x_last = [0.0099, -0.0051, 0.302, 0.002, -0.001, 0.003];
    let (x_d, xd_d, xdd_d) = (
        [0.0, 0.0, 0.3, 0.0, 0.0, 0.0],
        [0.025, 0.012, 0.0, 0.0, 0.0, 0.0],
        [0.1, -0.05, 0.0, 0.0, 0.0, 0.0],
    );
    let wrench = [-43.3, -25.0, 0.0, 0.0, 0.0, 0.0];
    let desc = robot_file::load(Path::new(BALLSCREW)).expect("robot");
    let robot = Robot::new(desc.design.params(), Convention::Rpy).expect("robot");
    let v = Vector6::from;
    let q = robot.actuator_positions(&v(x_true)).expect("q");
    let x = robot
        .forward_kinematics(&q, &v(x_last), &FkOptions::default())
        .expect("fk")
        .pose;
    let a: Vector6<f64> =
        Vector6::from_fn(|i, _| xdd_d[i] + 40.0 * (xd_d[i] - xd[i]) + 400.0 * (x_d[i] - x[i]));
    let tau = robot
        .actuator_forces(&x, &v(xd), &a, &v(wrench))
        .expect("forces");
    assert_eq!(tau_c.len(), 6);
    agree(
        "the example",
        &values_line(tau_c),
        &Ok(tau.iter().copied().collect()),
        &mut 0.0,
    );
}

/// A driver's line of an `Ok` with `values`.
fn values_line(values: Vec<f64>) -> Line {
    Line {
        status: 0,
        leg: 0,
        argument: "-".into(),
        index: 0,
        value: 0.0,
        min: 0.0,
        max: 0.0,
        iterations: 0,
        values,
    }
}

/// examples/c/implicit_euler.c: Gauss–Newton on the implicit-Euler collocation residual
/// with the kit's derivatives converges quadratically (each residual at most 10⁻² N⁻¹
/// times the last one squared, down to 1e-9 N), its step is one of the Rust model (the
/// Rust API's forces with friction at the step's end are the drives' to 1e-9 N), its
/// drives' forces are the Rust API's, and the forward dynamics there gives the step's
/// acceleration back with ∂ẍ/∂τ the inverse of ∂τ/∂ẍ.
#[test]
fn the_c_implicit_euler_example_converges_to_a_step_of_the_rust_model() {
    let text = run_example("implicit_euler");
    let field = |name: &str| -> Vec<f64> {
        let l = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("no line {name}: {text}"));
        l.split_whitespace().skip(1).map(number).collect()
    };
    let residuals: Vec<f64> = text
        .lines()
        .filter(|l| l.starts_with("residual "))
        .map(|l| number(l.split_whitespace().nth(2).expect("a value")))
        .collect();
    assert_eq!(residuals.len(), 5, "{text}");
    assert!(residuals[0] > 1.0, "{text}");
    for k in 1..residuals.len() {
        let r = residuals[k];
        assert!(
            r <= 1e-9 || r <= 1e-2 * residuals[k - 1].powi(2),
            "not quadratic: {residuals:?}"
        );
    }
    assert!(residuals[3] <= 1e-9, "{residuals:?}");
    let (x0, xd0) = (
        [0.01, -0.005, 0.302, 0.002, -0.001, 0.003],
        [0.02, 0.01, 0.05, 0.0, 0.0, 0.01],
    );
    let (wrench, a_cmd, h) = (
        [-43.3, -25.0, 0.0, 0.0, 0.0, 0.0],
        [0.5, -0.2, 0.3, 0.0, 0.0, 0.1],
        0.01,
    );
    let desc = robot_file::load(Path::new(BALLSCREW)).expect("robot");
    let robot = Robot::new(desc.design.params(), Convention::Rpy).expect("robot");
    assert!(robot.has_friction());
    let v6 = |v: &[f64]| Vector6::from_fn(|i, _| v[i]);
    let tau = robot
        .actuator_forces(&v6(&x0), &v6(&xd0), &v6(&a_cmd), &v6(&wrench))
        .expect("τ");
    agree(
        "the drives' forces",
        &values_line(field("tau")),
        &Ok(tau.iter().copied().collect()),
        &mut 0.0,
    );
    let (x1, v) = (v6(&field("x1")), v6(&field("v")));
    let a1 = (v - v6(&xd0)) / h;
    assert!((x1 - (v6(&x0) + v * h)).amax() <= 1e-15);
    let at_end = robot
        .actuator_forces(&x1, &v, &a1, &v6(&wrench))
        .expect("τ at the step's end");
    assert!(
        (at_end - tau).amax() <= 1e-9,
        "the step's forces {at_end:?} against {tau:?}"
    );
    assert!(field("forward_acc_error")[0] <= 1e-9, "{text}");
    assert!(field("inverse_error")[0] <= 1e-12, "{text}");
}

/// `pgk_forward_kinematics` follows its guess: the actuator positions of one pose have a
/// second solution in another assembly mode (the platform rolled by about 90°, found by
/// the Rust API from a guess there), and from guesses near either pose the C kit
/// converges to that pose, as the Rust API does, and reports it as the guess's mode
/// (status 0), not the other.
#[test]
fn the_c_forward_kinematics_follows_the_guess_into_either_assembly_mode() {
    let desc = robot_file::load(Path::new(BALLSCREW)).expect("robot");
    let robot = Robot::new(desc.design.params(), Convention::Rpy).expect("robot");
    let a = Vector6::new(0.01, -0.02, 0.35, 0.02, -0.01, 0.03);
    let q = robot.actuator_positions(&a).expect("q");
    let opts = FkOptions::default();
    let b = robot
        .forward_kinematics(&q, &Vector6::new(0.0, 0.0, 0.3, 1.6, 0.0, 0.0), &opts)
        .expect("the other mode")
        .pose;
    assert!((b - a).amax() > 1.0, "another mode: {b:?}");
    let tmp = tempfile::tempdir().expect("temp dir");
    let exe = driver(tmp.path(), ballscrew_kit());
    let offsets = [0.02, -0.02, 0.01, -0.015];
    let cases: Vec<(Vector6<f64>, [f64; 6])> = [a, b]
        .iter()
        .flat_map(|x| {
            offsets.iter().enumerate().map(move |(k, d)| {
                let g = Vector6::from_fn(|i, _| x[i] + if (i + k) % 2 == 0 { *d } else { -d });
                (*x, g.into())
            })
        })
        .collect();
    let qa: [f64; 6] = q.into();
    let input: String = cases.iter().map(|(_, g)| line('K', &[&qa, g])).collect();
    for ((x, g), c) in cases.iter().zip(run(&exe, &input)) {
        let rust = robot
            .forward_kinematics(&q, &Vector6::from(*g), &opts)
            .expect("the guess's mode")
            .pose;
        assert!(
            (rust - x).amax() <= 1e-9,
            "Rust from {g:?}: {rust:?}, not {x:?}"
        );
        assert_eq!(c.status, 0, "C from {g:?}: {c:?}");
        let d = (0..6).fold(0.0_f64, |m, i| m.max((c.values[i] - x[i]).abs()));
        assert!(
            d <= 1e-9,
            "C from {g:?}: {:?}, not {x:?} ({d:e})",
            &c.values[..6]
        );
    }
}

/// The kit's `pgk_standard_names` and `pgk_standard_units` are the Rust API's, column by
/// column (`pgk identify`'s names, `standard::name`'s units), and `PGK_N_STANDARD` is
/// `STANDARD`: printed by a C program linked with the ball-screw robot's kit.
#[test]
fn the_c_standard_names_are_the_rust_ones() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let main = tmp.path().join("names.c");
    std::fs::write(
        &main,
        "#include <stdio.h>\n#include \"pgk_robot.h\"\n\nint main(void)\n{\n    \
         printf(\"%d\\n\", PGK_N_STANDARD);\n    for (int k = 0; k < PGK_N_STANDARD; ++k)\n        \
         printf(\"%s %s\\n\", pgk_standard_names[k], pgk_standard_units[k]);\n    return 0;\n}\n",
    )
    .expect("names.c");
    let exe = link(ballscrew_kit(), &main, &tmp.path().join("names"));
    let o = Command::new(&exe).output().expect("names runs");
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).expect("UTF-8");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(STANDARD.to_string().as_str()));
    let want: Vec<String> = (0..STANDARD)
        .map(|k| {
            let name = pgk_sim::identify::base::parameter_name(k);
            format!("{name} {}", standard::name(k).1)
        })
        .collect();
    assert_eq!(lines.collect::<Vec<_>>(), want);
}
