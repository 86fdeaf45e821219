//! How accurate the single-precision generated functions are, against `f64`: the actuator
//! positions q, the mass matrix M and the actuator forces τ along the paper's test motions
//! (every sample of every variant of `paper::test_sets()`, default robot, `rpy`) and on
//! random reachable states of random robots, binned by the conditioning of the twist
//! Jacobian and by the stroke. Prints docs/codegen.md's table ("Single precision"):
//!
//! ```sh
//! cargo test --release -p pgk-sim --test single_precision -- --nocapture
//! ```
//!
//! **Relative error**, per state, norm-wise: `‖a₃₂ − a₆₄‖₂ / ‖a₆₄‖₂` for the vectors q and
//! τ, the Frobenius norm for M. `a₆₄` is the checked f64 API on the f64 state; `a₃₂` the
//! `rpy_f32` functions on the state and parameters rounded to f32 (what a controller that
//! keeps everything in f32 computes), τ₃₂ = J₃₂⁻ᵀ·(W − W_ext)₃₂ + f_s,₃₂ with nalgebra's
//! partially pivoted LU in f32.
#![allow(clippy::unwrap_used, missing_docs)]

use nalgebra::{Matrix6, Vector6};
use pgk_generated::{Convention, Design, Params, Robot, rpy_f32};
use pgk_sim::paper::{test_sets, with_tilt};
use pgk_sim::simulate::inverse_condition;
use pgk_testkit::Rng;

/// The errors of one state.
#[derive(Clone, Copy, Debug)]
struct Errors {
    q: f64,
    m: f64,
    tau: f64,
    /// `max |Δq_i|` (m) and `max |Δτ_i|` (N).
    q_abs: f64,
    tau_abs: f64,
    /// `1/cond₂(J)` of the twist Jacobian, and `max |q_i|` (m).
    inverse_condition: f64,
    stroke: f64,
}

fn relative(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    (d / n).sqrt()
}

fn max_abs(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn narrow(v: &Vector6<f64>) -> [f32; 6] {
    core::array::from_fn(|i| v[i] as f32)
}

/// The errors of f32 against f64 at one state, or `None` where the f64 API refuses it
/// (unreachable, out of stroke, singular).
fn errors(
    robot: &Robot,
    p32: &Params<f32>,
    x: &Vector6<f64>,
    xd: &Vector6<f64>,
    xdd: &Vector6<f64>,
    w: &Vector6<f64>,
) -> Option<Errors> {
    let q64 = robot.actuator_positions(x).ok()?;
    let m64 = robot.mass_matrix(x).ok()?;
    let f64s = robot.forces(x, xd, xdd, w).ok()?;
    let (x32, xd32, xdd32, w32) = (narrow(x), narrow(xd), narrow(xdd), narrow(w));
    let (mut q, mut m, mut reach) = ([0.0_f32; 6], [0.0_f32; 36], [0.0_f32; 6]);
    rpy_f32::actuator_positions(p32, &x32, &mut q, &mut reach);
    rpy_f32::mass_matrix(p32, &x32, &mut m, &mut reach);
    let (mut q2, mut j, mut pw, mut fs) = ([0.0_f32; 6], [0.0_f32; 36], [0.0_f32; 6], [0.0_f32; 6]);
    rpy_f32::inverse_dynamics(
        p32, &x32, &xd32, &xdd32, &w32, &mut q2, &mut j, &mut pw, &mut fs, &mut reach,
    );
    // J is row-major; Jᵀ·(τ − f_s) = W − W_ext.
    let jt = Matrix6::<f32>::from_row_slice(&j).transpose();
    let tau32 = jt.lu().solve(&Vector6::from(pw))? + Vector6::from(fs);
    let wide = |v: &[f32]| v.iter().map(|&a| f64::from(a)).collect::<Vec<f64>>();
    let (q32, m32, tau32) = (wide(&q), wide(&m), wide(tau32.as_slice()));
    // M row-major against nalgebra's column-major storage: compare transposed.
    let m64: Vec<f64> = m64.transpose().as_slice().to_vec();
    Some(Errors {
        q: relative(&q32, q64.as_slice()),
        m: relative(&m32, &m64),
        tau: relative(&tau32, f64s.actuator.as_slice()),
        q_abs: max_abs(&q32, q64.as_slice()),
        tau_abs: max_abs(&tau32, f64s.actuator.as_slice()),
        inverse_condition: inverse_condition(&f64s.twist_jacobian),
        stroke: q64.iter().fold(0.0_f64, |a, v| a.max(v.abs())),
    })
}

/// The `p`-quantile of `v` (nearest rank).
fn quantile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// One table row: count, then for q, M, τ the 99th percentile and the maximum, and the
/// largest absolute errors of q (µm) and τ (N).
fn row(label: &str, e: &[Errors]) -> String {
    if e.is_empty() {
        return format!("| {label} | 0 | – | – | – | – | – |");
    }
    let stat = |f: fn(&Errors) -> f64| {
        let mut v: Vec<f64> = e.iter().map(f).collect();
        (quantile(&mut v, 0.99), quantile(&mut v, 1.0))
    };
    let (q, m, t) = (stat(|e| e.q), stat(|e| e.m), stat(|e| e.tau));
    let q_abs = e.iter().fold(0.0_f64, |a, e| a.max(e.q_abs));
    let tau_abs = e.iter().fold(0.0_f64, |a, e| a.max(e.tau_abs));
    format!(
        "| {label} | {} | {:.1e} / {:.1e} | {:.1e} / {:.1e} | {:.1e} / {:.1e} | {:.2} | {:.2e} |",
        e.len(),
        q.0,
        q.1,
        m.0,
        m.1,
        t.0,
        t.1,
        q_abs * 1e6,
        tau_abs
    )
}

const HEADER: &str = "| states | N | q: p99 / max | M: p99 / max | τ: p99 / max | max abs Δq (µm) | max abs Δτ (N) |\n|---|---:|---:|---:|---:|---:|---:|";

/// Every sample of every variant of the paper's test sets, per set.
fn paper_errors() -> Vec<(&'static str, Vec<Errors>)> {
    test_sets()
        .into_iter()
        .map(|set| {
            let mut all = Vec::new();
            for v in &set.variants {
                let design = with_tilt(&Design::default_robot(), &v.config);
                let robot = Robot::new(design.params(), Convention::Rpy).unwrap();
                let p32 = design.params().to_f32();
                for s in v.config.motion().unwrap().states() {
                    let e = errors(&robot, &p32, &s.x, &s.xd, &s.xdd, &s.wrench);
                    all.push(e.unwrap_or_else(|| panic!("{} {}: t = {}", set.id, v.label, s.t)));
                }
            }
            (set.id, all)
        })
        .collect()
}

/// A random robot around the default one (strokes wide enough for its poses).
fn random_design(rng: &mut Rng) -> Design {
    let mut d = Design::default_robot();
    for i in 0..6 {
        d.base_radius[i] *= rng.range(0.85, 1.15);
        d.base_angle[i] += rng.range(-0.08, 0.08);
        d.platform_radius[i] *= rng.range(0.85, 1.15);
        d.platform_angle[i] += rng.range(-0.08, 0.08);
        d.tilt[i] = rng.signed(0.03, 0.6);
        d.rod_length[i] *= rng.range(0.9, 1.1);
        d.slider_mass[i] = rng.range(0.5, 3.0);
        d.rotor_mass[i] = rng.range(0.0, 20.0);
        d.stroke[i] = [0.0, 1.8];
    }
    d.tool_point = [
        rng.signed(0.01, 0.08),
        rng.signed(0.01, 0.08),
        rng.signed(0.02, 0.1),
    ];
    d.platform_mass = rng.range(4.0, 12.0);
    d.payload_mass = rng.range(0.0, 4.0);
    d
}

/// `per_robot` accepted random states on each of `robots` random robots: poses spread
/// wide (so that some are near singular), rates and wrenches of machining size.
fn random_errors(robots: usize, per_robot: usize) -> Vec<Errors> {
    let mut rng = Rng::new(1515);
    let mut out = Vec::new();
    for _ in 0..robots {
        let d = random_design(&mut rng);
        let robot = Robot::new(d.params(), Convention::Rpy).unwrap();
        let p32 = d.params().to_f32();
        let mut got = 0;
        for _ in 0..100 * per_robot {
            let a = |rng: &mut Rng, s: f64| rng.range(-s, s);
            let x = Vector6::new(
                a(&mut rng, 0.3),
                a(&mut rng, 0.3),
                rng.range(0.1, 0.9),
                a(&mut rng, 0.6),
                a(&mut rng, 0.6),
                a(&mut rng, 0.6),
            );
            let xd = Vector6::from_fn(|i, _| a(&mut rng, if i < 3 { 0.5 } else { 1.0 }));
            let xdd = Vector6::from_fn(|i, _| a(&mut rng, if i < 3 { 3.0 } else { 5.0 }));
            let w = Vector6::from_fn(|i, _| a(&mut rng, if i < 3 { 100.0 } else { 20.0 }));
            if let Some(e) = errors(&robot, &p32, &x, &xd, &xdd, &w) {
                out.push(e);
                got += 1;
                if got == per_robot {
                    break;
                }
            }
        }
    }
    out
}

/// Measured bounds (the command in the module doc; docs/codegen.md has the table), each about 2×
/// the largest error measured, for other libms and compilers. On the paper's test sets
/// (all 8 × 3 × 401 samples) the largest errors were q 9.5e-8, M 9.2e-8, τ 1.7e-6 (the
/// f32 solve of a Jacobian whose 1/cond₂ goes down to 0.014 there).
const PAPER_Q: f64 = 2e-7;
const PAPER_M: f64 = 2e-7;
const PAPER_TAU: f64 = 4e-6;
/// On the random states with 1/cond₂(J) > 0.1 the largest were q 1.2e-7, M 5.8e-7, τ
/// 1.0e-6; the bound on all three.
const WELL_CONDITIONED: f64 = 2e-6;

#[test]
fn single_precision_accuracy_table() {
    let paper = paper_errors();
    println!("\nPaper's test sets (default robot, rpy), all samples:\n{HEADER}");
    for (id, e) in &paper {
        println!("{}", row(id, e));
    }
    let all: Vec<Errors> = paper.iter().flat_map(|(_, e)| e.iter().copied()).collect();
    println!("{}", row("all", &all));

    let random = random_errors(100, 100);
    println!(
        "\nRandom robots and reachable states, by 1/cond₂(J) of the twist Jacobian:\n{HEADER}"
    );
    let bins = [1.0, 1e-1, 1e-2, 1e-3, 1e-4, 0.0];
    for w in bins.windows(2) {
        let e: Vec<Errors> = random
            .iter()
            .filter(|e| e.inverse_condition <= w[0] && e.inverse_condition > w[1])
            .copied()
            .collect();
        let lo = if w[1] == 0.0 {
            "0".to_owned()
        } else {
            format!("{:.0e}", w[1])
        };
        println!("{}", row(&format!("1/cond ∈ ({lo}, {:.0e}]", w[0]), &e));
    }
    println!("{}", row("all", &random));
    println!("\nThe same states by stroke, max |q_i| (m):\n{HEADER}");
    let strokes = [0.3, 0.8, 1.0, 1.2, 1.4, 1.8];
    for w in strokes.windows(2) {
        let e: Vec<Errors> = random
            .iter()
            .filter(|e| e.stroke >= w[0] && e.stroke < w[1])
            .copied()
            .collect();
        println!("{}", row(&format!("max q ∈ [{}, {}) m", w[0], w[1]), &e));
    }
    let worst = |f: fn(&Errors) -> f64| all.iter().map(f).fold(0.0, f64::max);
    let min_ic = all.iter().map(|e| e.inverse_condition).fold(1.0, f64::min);
    println!("\nPaper sets: smallest 1/cond₂(J) {min_ic:.3}");
    assert!(worst(|e| e.q) < PAPER_Q, "q: {:e}", worst(|e| e.q));
    assert!(worst(|e| e.m) < PAPER_M, "M: {:e}", worst(|e| e.m));
    assert!(worst(|e| e.tau) < PAPER_TAU, "τ: {:e}", worst(|e| e.tau));
    assert_eq!(random.len(), 10_000, "every random robot gave its states");
    for e in random.iter().filter(|e| e.inverse_condition > 0.1) {
        assert!(e.q.max(e.m).max(e.tau) < WELL_CONDITIONED, "{e:?}");
    }
}
