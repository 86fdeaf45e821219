//! The generated 6-PGK code (pgk-generated, derived symbolically from the Lagrangian)
//! against the hand-written reference (`pgk_reference`, twist / Newton–Euler / virtual
//! power), over random robots and random reachable states in both orientation conventions;
//! then finite-difference checks and physics identities that hold whatever the model.
//!
//! Every tolerance of this file is in [`TOLERANCES`], with its reason. States are drawn by a
//! seeded generator (`pgk_testkit::Rng`), so every run sees the same states; rejected states are
//! counted by reason and printed (`cargo test --release --test reference_vs_generated --
//! --nocapture` shows the tables).

use std::collections::BTreeMap;
use std::f64::consts::PI;

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use pgk_generated::{Convention, Design, Error as GenError, LEGS, Params, Robot};
use pgk_reference::{self as reference, Reference};
use pgk_testkit::Rng;

// ---------------------------------------------------------------------------------------
// The tolerance table.
// ---------------------------------------------------------------------------------------

/// One tolerance: the largest accepted error of a named check.
struct Tol {
    /// The check's name, as used in [`Stats::record`].
    name: &'static str,
    /// Largest accepted error (relative unless the reason says otherwise).
    max: f64,
    /// Why this bound.
    reason: &'static str,
}

/// Every tolerance used in this file. Generated-vs-reference errors are norm-wise relative,
/// `‖gen − ref‖∞ / ‖ref‖∞` (the mass matrix entry-wise scaled by `√(M_jj·M_kk)`, which
/// makes translational and rotational entries comparable); finite-difference errors are
/// relative to the exact quantity's norm.
#[rustfmt::skip]
const TOLERANCES: &[Tol] = &[
    // --- generated vs reference, same state (both are exact formulas, so only rounding) ---
    Tol { name: "q", max: 1e-9, reason: "exact closed form in both; rounding only (brief: ≤ 1e-9 away from singularities)" },
    Tol { name: "qd", max: 1e-9, reason: "exact in both; rounding amplified at most by 1/|n·u| of a near-singular leg" },
    Tol { name: "qdd", max: 1e-9, reason: "exact in both; rounding only" },
    Tol { name: "L", max: 1e-9, reason: "exact in both; rounding only" },
    Tol { name: "H", max: 1e-9, reason: "exact trigonometric closed forms in both" },
    Tol { name: "omega", max: 1e-9, reason: "ω = H·ȧ in both" },
    Tol { name: "eps", max: 1e-9, reason: "ε = H·ä + Ḣ·ȧ in both" },
    Tol { name: "M", max: 1e-9, reason: "Hessian of T (generated) vs Tᵀ M_twist T + Σ m L_iᵀL_i (reference); rounding only" },
    Tol { name: "Cxd", max: 1e-9, reason: "Christoffel form (generated) vs Newton–Euler velocity terms (reference); rounding only" },
    Tol { name: "G", max: 1e-9, reason: "∂V/∂x (generated) vs virtual power of gravity (reference); rounding only" },
    Tol { name: "Q", max: 1e-9, reason: "sum of the above with the external wrench" },
    Tol { name: "tau", max: 1e-9, reason: "both solve Jᵀ in twist space; rounding ≲ cond(J)·1e-16, small at the states kept (cond(L) ≤ MAX_COND)" },
    Tol { name: "L_twist", max: 1e-9, reason: "reference J_twist·blockdiag(I, H) vs generated L; rounding only" },
    Tol { name: "Q_decomposition", max: 1e-12, reason: "reference M·ẍ + C·ẋ + G − (F, HᵀN) vs its direct Newton–Euler Q: rounding only" },
    Tol { name: "Q_residual", max: 1e-9, reason: "‖Lᵀτ − Q‖∞/‖Q‖∞ of each code's τ: backward-stable solve of Jᵀ, ≲ cond(J)·cond(H)·1e-16" },
    Tol { name: "C_matrix_x_xd", max: 1e-9, reason: "generated coriolis_matrix·ẋ vs the reference's C·ẋ; rounding only" },
    // --- finite differences (4th-order central stencils; steps: see MAX_LEG_FACTOR_FD) ---
    Tol { name: "fd_L", max: 1e-8, reason: "∂q/∂x, h = 1e-4/k²: truncation ~h⁴, rounding ~1e-16·|q|/h ≲ 3e-11 (k ≤ 5)" },
    Tol { name: "fd_qd", max: 1e-8, reason: "dq/dt along x(t), time step scaled to the state (MAX_LEG_FACTOR_FD): truncation ~1e-10, rounding ≲ 1e-11" },
    Tol { name: "fd_qdd", max: 1e-6, reason: "d²q/dt², same step: rounding ~16·1e-16·|q|/(12h²) up to ~1e-7 at the smallest steps" },
    Tol { name: "fd_omega", max: 1e-8, reason: "[ω]× = Ṙ·Rᵀ, Ṙ by 4th-order stencil, h = 1e-3" },
    Tol { name: "fd_eps", max: 1e-8, reason: "ε = dω/dt by 4th-order stencil of H(a(t))·ȧ(t), h = 1e-3" },
    Tol { name: "fd_G", max: 1e-8, reason: "G = ∂V/∂x, V by the reference's energy formula, h = 1e-4/k²" },
    Tol { name: "energies_generated", max: 1e-12, reason: "generated [T, V] vs the reference's T and V (V relative to max(|V|, 1 J)); rounding only" },
    Tol { name: "energy_T", max: 1e-12, reason: "½ẋᵀMẋ vs T from body velocities: same quantity, rounding only" },
    Tol { name: "power", max: 1e-8, reason: "d(T+V)/dt by stencil (time step scaled to the state) vs τ·q̇ + Q_ext·ẋ; relative to Σ|power terms|" },
    Tol { name: "skew", max: 1e-8, reason: "Ṁ by stencil along ẋ (time step scaled to the state), ‖(Ṁ−2C)+(Ṁ−2C)ᵀ‖∞ relative to ‖Ṁ‖∞ + 2‖C‖∞" },
    Tol { name: "skew_quadratic_ref", max: 1e-8, reason: "ẋ·(C·ẋ) = ½ẋᵀṀẋ with the reference's C·ẋ and Ṁ (same stencil)" },
    Tol { name: "C_matrix_vs_vector", max: 1e-12, reason: "generated coriolis_matrix·ẋ vs generated coriolis_vector: same expressions" },
    Tol { name: "M_symmetry", max: 1e-12, reason: "|M_jk − M_kj|/√(M_jj M_kk): rounding only" },
    // --- rotation matrices and convention equivalence ---
    Tol { name: "rotation", max: 1e-13, reason: "reference R vs products of nalgebra axis rotations; R orthonormal" },
    Tol { name: "conv_q", max: 1e-9, reason: "zxz and rpy of one physical pose; angle conversion by atan2/asin: rounding only" },
    Tol { name: "conv_qd", max: 1e-9, reason: "ȧ converted by a 3×3 solve with H_rpy (cond ≈ 1 near home)" },
    Tol { name: "conv_qdd", max: 1e-9, reason: "ä converted by a 3×3 solve with H_rpy" },
    Tol { name: "conv_tau", max: 1e-9, reason: "forces of one physical state; rounding ≲ cond(L)·1e-16" },
    Tol { name: "conv_omega_eps", max: 1e-12, reason: "ω, ε from the convention's H vs the test's axis composition" },
    // --- the default robot at rest (docs/model.md section 7); absolute ---
    Tol { name: "home_q", max: 5e-4, reason: "docs/model.md quotes q ≈ 0.966 m: half a unit of its last digit (m, absolute)" },
    Tol { name: "home_tau", max: 0.05, reason: "docs/model.md quotes τ ≈ 31.1 N: half a unit of its last digit (N, absolute)" },
];

/// States whose inverse Jacobian has a 2-norm condition number above this are skipped
/// (near a singularity the comparison measures conditioning, not correctness).
const MAX_COND: f64 = 1e6;

/// Finite-difference checks (stencils over a step h) need the functions smooth on the
/// scale of h. Near a leg singularity they are not: `q_i ∝ √(b_i² − c_i)` has a branch
/// point at a distance that shrinks like `ρ_i·(n_i·u_i / ρ_i)²` in the pose (and like that
/// over the leg's speed in time), so a stencil of fixed h measures truncation, not
/// correctness. Hence every stencil that goes through the legs uses a step scaled to the
/// state: `h = h0/k²` for steps in the pose and `h = h0/(k²·max(1, ‖q̇‖∞ / (1 m/s)))` for
/// steps in time, where k is the *leg factor* `max_i ρ_i/|n_i·u_i|` (the norm of the
/// translational part of row i of L, `1/|cos∠(rod, guide)|`; see [`fd_steps`]). States
/// with `k` above this bound are skipped by the stencil checks and counted: there the
/// scaled step would be so small that rounding (∝ 1/h, 1/h²) takes over. 5 means every rod
/// within 78.5° of its guide.
///
/// Measured examples with a fixed h = 1e-3 s: robot #51 of `physics_identities`, zxz,
/// k = 17.8 with cond(L) = 559: d(T+V)/dt off by 10 %, with h = 1e-5 s it agrees with
/// τ·q̇ + Q_ext·ẋ to 5e-10. Robot #8 of `finite_differences`, zxz, k = 4.0, ‖q̇‖∞ = 3.5 m/s:
/// the q̇ stencil's error falls as h⁴ (2.8e-7 at 1e-3 s, 2.3e-9 at 3e-4 s, 2.6e-11 at 1e-4 s).
const MAX_LEG_FACTOR_FD: f64 = 5.0;

/// `max_i ‖L_i,(1..3)‖ = max_i ρ_i/|n_i·u_i|`.
fn leg_factor(l: &Matrix6<f64>) -> f64 {
    (0..LEGS)
        .map(|i| l.fixed_view::<1, 3>(i, 0).norm())
        .fold(0.0, f64::max)
}

/// Base steps h0 of the stencils: in the pose (m, rad) and in time (s).
const H0_POSE: f64 = 1e-4;
const H0_TIME: f64 = 1e-3;

/// Stencil steps `(pose, time)` scaled to the state (see [`MAX_LEG_FACTOR_FD`]), or `None`
/// if the state's leg factor is above [`MAX_LEG_FACTOR_FD`].
fn fd_steps(r: &Reference, s: &State) -> Option<(f64, f64)> {
    let k = leg_factor(&r.inverse_jacobian(&s.x).expect("L"));
    let speed = max_abs(r.actuator_velocities(&s.x, &s.xd).expect("q̇").as_slice()).max(1.0);
    (k <= MAX_LEG_FACTOR_FD).then(|| (H0_POSE / (k * k), H0_TIME / (k * k * speed)))
}

fn tolerance(name: &str) -> &'static Tol {
    TOLERANCES
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no tolerance named {name}"))
}

// ---------------------------------------------------------------------------------------
// Deterministic RNG (splitmix64).
// ---------------------------------------------------------------------------------------

fn deg(d: f64) -> f64 {
    d * PI / 180.0
}

// ---------------------------------------------------------------------------------------
// Random robots and states.
// ---------------------------------------------------------------------------------------

/// A random robot: the default robot with every parameter perturbed. Returns the design and
/// the height of P around which its poses are drawn.
fn random_design(rng: &mut Rng) -> (Design, f64) {
    let mut d = Design::default_robot();
    // Branch pattern: mostly all +1 (sliders above the platform), some all −1, some mixed.
    let kind = rng.unit();
    for i in 0..LEGS {
        d.base_radius[i] *= rng.range(0.85, 1.15);
        d.base_angle[i] += deg(rng.range(-5.0, 5.0));
        d.platform_radius[i] *= rng.range(0.85, 1.15);
        d.platform_angle[i] += deg(rng.range(-5.0, 5.0));
        d.tilt[i] = deg(rng.signed(2.0, 20.0));
        d.rod_length[i] *= rng.range(0.9, 1.1);
        d.branch[i] = if kind < 0.7 {
            1.0
        } else if kind < 0.85 {
            -1.0
        } else {
            rng.sign()
        };
        // Strokes: perturbed defaults for branch +1; for branch −1 the slider sits below
        // the platform (q < 0 near the home height), so its stroke is shifted down.
        d.stroke[i] = if d.branch[i] > 0.0 {
            [rng.range(0.0, 0.15), rng.range(1.5, 1.8)]
        } else {
            [rng.range(-1.8, -1.5), rng.range(0.0, 0.15)]
        };
        d.slider_mass[i] = rng.range(0.5, 3.0);
        // A drive's reflected rotor mass J_r·(2π/ℓ)²: 0 to 20 kg (1e-4 kg·m² on a 10 mm
        // lead reflects about 40 kg), so the derived rotor term is checked too.
        d.rotor_mass[i] = rng.range(0.0, 20.0);
        d.max_force[i] = rng.range(300.0, 500.0);
    }
    d.tool_point = [
        rng.signed(0.01, 0.08),
        rng.signed(0.01, 0.08),
        rng.signed(0.02, 0.1),
    ];
    d.platform_mass = rng.range(4.0, 12.0);
    loop {
        let j = [
            rng.range(0.1, 0.6),
            rng.range(0.1, 0.6),
            rng.range(0.2, 0.8),
        ];
        let distinct = (j[0] - j[1]).abs() > 0.01 && (j[1] - j[2]).abs() > 0.01;
        if distinct && j[0] <= j[1] + j[2] && j[1] <= j[0] + j[2] && j[2] <= j[0] + j[1] {
            d.inertia = j;
            break;
        }
    }
    d.payload_mass = rng.range(0.0, 4.0);
    d.gravity = rng.range(9.0, 10.5);
    // Rods of 0 to 3 kg (docs/model.md section 10), so that the derived rod terms are
    // checked too; drawn from a generator of their own, seeded by the robot, so that the
    // robots and states drawn above are the same with and without rod masses.
    let mut rods = Rng::new(d.base_radius[0].to_bits() ^ d.platform_mass.to_bits());
    for m in &mut d.rod_mass {
        *m = rods.range(0.0, 3.0);
    }
    (d, rng.range(0.25, 0.5))
}

/// One random state of one robot.
#[derive(Clone, Copy, Debug)]
struct State {
    /// Which random robot (for messages).
    robot: usize,
    params: Params,
    convention: Convention,
    x: Vector6<f64>,
    xd: Vector6<f64>,
    xdd: Vector6<f64>,
    /// External wrench (F, N) at P, OXYZ.
    wrench: Vector6<f64>,
}

impl State {
    fn generated(&self) -> Robot {
        Robot::new(self.params, self.convention).expect("valid random robot")
    }
    fn reference(&self) -> Reference {
        Reference::new(&self.params, self.convention)
    }
    fn describe(&self) -> String {
        format!(
            "robot #{} ({}), x = {:?}, ẋ = {:?}, ẍ = {:?}, wrench = {:?}\n  params = {:?}",
            self.robot,
            self.convention.name(),
            self.x.as_slice(),
            self.xd.as_slice(),
            self.xdd.as_slice(),
            self.wrench.as_slice(),
            self.params
        )
    }
}

/// Random orientation angles around the home orientation, wide enough that some poses are
/// unreachable or near-singular (and rejected). For `zxz`, θ ∈ [0.2, 1.2] stays
/// away from the convention's singularity sin θ = 0, ψ is anywhere and φ ≈ −ψ keeps the net
/// yaw small (the tilt of the platform is θ, about a random horizontal axis).
fn random_angles(rng: &mut Rng, convention: Convention) -> [f64; 3] {
    match convention {
        Convention::Rpy => [
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
        ],
        Convention::Zxz => {
            let psi = rng.range(-PI, PI);
            [psi, -psi + rng.range(-0.5, 0.5), rng.range(0.2, 1.2)]
        }
    }
}

fn random_vec6(rng: &mut Rng, lin: f64, ang: f64) -> Vector6<f64> {
    Vector6::new(
        rng.range(-lin, lin),
        rng.range(-lin, lin),
        rng.range(-lin, lin),
        rng.range(-ang, ang),
        rng.range(-ang, ang),
        rng.range(-ang, ang),
    )
}

/// Counts of drawn, accepted and rejected states.
#[derive(Default, Debug)]
struct Rejections {
    drawn: usize,
    accepted: usize,
    unreachable: usize,
    stroke: usize,
    ill_conditioned: usize,
    robots: usize,
    /// Random robots abandoned because fewer than `per_robot` of `50·per_robot` draws were
    /// usable (their states stay counted as drawn and rejected).
    abandoned_robots: usize,
    /// Unreachable states where the generated code named the same leg as the reference.
    unreachable_same_leg: usize,
}

impl Rejections {
    fn print(&self, title: &str) {
        println!(
            "[{title}] {} robots ({} more abandoned), {} states drawn, {} accepted; rejected: \
             {} unreachable (generated named the same leg in {}), {} outside a stroke, {} with \
             cond(L) > {MAX_COND:e}",
            self.robots,
            self.abandoned_robots,
            self.drawn,
            self.accepted,
            self.unreachable,
            self.unreachable_same_leg,
            self.stroke,
            self.ill_conditioned
        );
        assert_eq!(
            self.drawn,
            self.accepted + self.unreachable + self.stroke + self.ill_conditioned
        );
    }
}

/// 2-norm condition number of a 6×6 matrix.
fn cond(m: &Matrix6<f64>) -> f64 {
    let s = m.singular_values();
    s.max() / s.min()
}

/// Whether the state's pose is usable: reachable (reference and generated agree on the
/// failing leg), inside the strokes, and `cond(L) ≤ MAX_COND`. Counts rejections.
fn usable(s: &State, rej: &mut Rejections) -> bool {
    rej.drawn += 1;
    let (gen_robot, refm) = (s.generated(), s.reference());
    match refm.actuator_positions(&s.x) {
        Err(reference::Error::Unreachable { leg, .. }) => {
            rej.unreachable += 1;
            match gen_robot.actuator_positions(&s.x) {
                Err(GenError::Unreachable { leg: g, .. }) => {
                    assert_eq!(
                        g,
                        leg,
                        "generated and reference name different legs: {}",
                        s.describe()
                    );
                    rej.unreachable_same_leg += 1;
                }
                other => panic!(
                    "reference: leg {leg} unreachable, generated: {other:?}\n{}",
                    s.describe()
                ),
            }
            return false;
        }
        Err(e) => panic!("reference failed: {e}\n{}", s.describe()),
        Ok(_) => {}
    }
    match gen_robot.actuator_positions(&s.x) {
        Err(GenError::Stroke { .. }) => {
            rej.stroke += 1;
            return false;
        }
        Err(e) => panic!("generated refused a reachable pose: {e}\n{}", s.describe()),
        Ok(_) => {}
    }
    let l = refm.inverse_jacobian(&s.x).expect("reachable pose");
    if cond(&l) > MAX_COND {
        rej.ill_conditioned += 1;
        return false;
    }
    rej.accepted += 1;
    true
}

/// Draws `per_robot` usable states on each of `robots` random robots, in `convention`.
fn random_states(
    seed: u64,
    convention: Convention,
    robots: usize,
    per_robot: usize,
) -> (Vec<State>, Rejections) {
    let mut rng = Rng::new(seed);
    let mut rej = Rejections::default();
    let mut states = Vec::with_capacity(robots * per_robot);
    let mut robot = 0;
    while rej.robots < robots {
        robot += 1;
        let (design, z0) = random_design(&mut rng);
        let params = design.params();
        Robot::new(params, convention).expect("random robot is valid");
        let mut got = 0;
        // A robot whose home neighbourhood is mostly unusable is abandoned (and counted).
        for _ in 0..50 * per_robot {
            let a = random_angles(&mut rng, convention);
            let x = Vector6::new(
                rng.range(-0.25, 0.25),
                rng.range(-0.25, 0.25),
                z0 + rng.range(-0.2, 0.2),
                a[0],
                a[1],
                a[2],
            );
            let s = State {
                robot,
                params,
                convention,
                x,
                xd: random_vec6(&mut rng, 0.5, 1.0),
                xdd: random_vec6(&mut rng, 3.0, 5.0),
                wrench: random_vec6(&mut rng, 100.0, 20.0),
            };
            if usable(&s, &mut rej) {
                states.push(s);
                got += 1;
                if got == per_robot {
                    break;
                }
            }
        }
        if got == per_robot {
            rej.robots += 1;
        } else {
            states.truncate(states.len() - got);
            rej.accepted -= got;
            rej.drawn -= got;
            rej.abandoned_robots += 1;
        }
    }
    (states, rej)
}

// ---------------------------------------------------------------------------------------
// Error measures and the statistics table.
// ---------------------------------------------------------------------------------------

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// `‖a − b‖∞ / ‖b‖∞` (absolute when `b` = 0).
fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let d = a
        .iter()
        .zip(b)
        .fold(0.0, |m: f64, (x, y)| m.max((x - y).abs()));
    let n = max_abs(b);
    if n > 0.0 { d / n } else { d }
}

/// `max_jk |A_jk − M_jk| / √(M_jj·M_kk)` for a positive definite `m`.
fn rel_scaled(a: &Matrix6<f64>, m: &Matrix6<f64>) -> f64 {
    let mut e: f64 = 0.0;
    for j in 0..6 {
        for k in 0..6 {
            e = e.max((a[(j, k)] - m[(j, k)]).abs() / (m[(j, j)] * m[(k, k)]).sqrt());
        }
    }
    e
}

/// Largest error per check, with the worst state.
#[derive(Default)]
struct Stats {
    entries: BTreeMap<&'static str, (usize, f64, String)>,
}

impl Stats {
    /// Records error `err` of check `name`; `detail` describes the state if it is the worst.
    fn record(&mut self, name: &'static str, err: f64, detail: impl FnOnce() -> String) {
        tolerance(name);
        let e = self.entries.entry(name).or_insert((0, -1.0, String::new()));
        e.0 += 1;
        if err.is_nan() || err > e.1 {
            e.1 = err;
            e.2 = detail();
        }
    }

    /// Prints the table and fails on any check above its tolerance (NaN fails too).
    fn finish(&self, title: &str) {
        println!("[{title}] check: count, max error / tolerance (reason)");
        let mut failures = Vec::new();
        for (name, (count, max, detail)) in &self.entries {
            let t = tolerance(name);
            println!(
                "  {name:20} {count:6} {max:10.3e} / {:8.1e}  ({})",
                t.max, t.reason
            );
            if max.is_nan() || *max > t.max {
                failures.push(format!(
                    "{name}: {max:e} > {:e}\n  worst state: {detail}",
                    t.max
                ));
            }
        }
        assert!(
            failures.is_empty(),
            "[{title}] failed checks:\n{}",
            failures.join("\n")
        );
    }
}

// ---------------------------------------------------------------------------------------
// Finite differences (4th-order central stencils).
// ---------------------------------------------------------------------------------------

/// `f'(0) ≈ (f(−2h) − 8f(−h) + 8f(h) − f(2h)) / 12h` on vectors.
fn d1<const N: usize>(f: impl Fn(f64) -> [f64; N], h: f64) -> [f64; N] {
    let (m2, m1, p1, p2) = (f(-2.0 * h), f(-h), f(h), f(2.0 * h));
    std::array::from_fn(|i| (m2[i] - 8.0 * m1[i] + 8.0 * p1[i] - p2[i]) / (12.0 * h))
}

/// `f''(0) ≈ (−f(−2h) + 16f(−h) − 30f(0) + 16f(h) − f(2h)) / 12h²` on vectors.
fn d2<const N: usize>(f: impl Fn(f64) -> [f64; N], h: f64) -> [f64; N] {
    let (m2, m1, z, p1, p2) = (f(-2.0 * h), f(-h), f(0.0), f(h), f(2.0 * h));
    std::array::from_fn(|i| {
        (-m2[i] + 16.0 * m1[i] - 30.0 * z[i] + 16.0 * p1[i] - p2[i]) / (12.0 * h * h)
    })
}

fn arr6(v: &Vector6<f64>) -> [f64; 6] {
    (*v).into()
}

fn arr36(m: &Matrix6<f64>) -> [f64; 36] {
    std::array::from_fn(|k| m[k])
}

fn arr9(m: &Matrix3<f64>) -> [f64; 9] {
    std::array::from_fn(|k| m[k])
}

/// The path `x(t) = x + ẋ t + ½ ẍ t² + ⅙ j t³` and its rate and acceleration.
fn path(s: &State, jerk: &Vector6<f64>, t: f64) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
    (
        s.x + s.xd * t + s.xdd * (0.5 * t * t) + jerk * (t * t * t / 6.0),
        s.xd + s.xdd * t + jerk * (0.5 * t * t),
        s.xdd + jerk * t,
    )
}

// ---------------------------------------------------------------------------------------
// Tests.
// ---------------------------------------------------------------------------------------

/// Generated against reference on q, q̇, q̈, L, H, ω, ε, M, C·ẋ, G, Q and τ: 1,000 states in
/// each convention, 200 random robots × 5 states.
#[test]
fn generated_matches_reference() {
    for (seed, convention) in [(1, Convention::Rpy), (2, Convention::Zxz)] {
        let title = format!("generated vs reference, {}", convention.name());
        let (states, rej) = random_states(seed, convention, 200, 5);
        assert!(states.len() >= 1000);
        rej.print(&title);
        let mut st = Stats::default();
        for s in &states {
            let (g, r) = (s.generated(), s.reference());
            let (x, xd, xdd, w) = (&s.x, &s.xd, &s.xdd, &s.wrench);
            let mut cmp = |name: &'static str, gv: &[f64], rv: &[f64]| {
                let e = rel(gv, rv);
                st.record(name, e, || {
                    format!(
                        "{}\n  generated = {gv:?}\n  reference = {rv:?}",
                        s.describe()
                    )
                });
            };
            cmp(
                "q",
                g.actuator_positions(x).expect("gen q").as_slice(),
                r.actuator_positions(x).expect("ref q").as_slice(),
            );
            cmp(
                "qd",
                g.actuator_velocities(x, xd).expect("gen qd").as_slice(),
                r.actuator_velocities(x, xd).expect("ref qd").as_slice(),
            );
            cmp(
                "qdd",
                g.actuator_accelerations(x, xd, xdd)
                    .expect("gen qdd")
                    .as_slice(),
                r.actuator_accelerations(x, xd, xdd)
                    .expect("ref qdd")
                    .as_slice(),
            );
            cmp(
                "L",
                g.inverse_jacobian(x).expect("gen L").as_slice(),
                r.inverse_jacobian(x).expect("ref L").as_slice(),
            );
            cmp(
                "H",
                g.angular_velocity_matrix(x).expect("gen H").as_slice(),
                r.angular_velocity_matrix(x).expect("ref H").as_slice(),
            );
            cmp(
                "omega",
                g.angular_velocity(x, xd).expect("gen ω").as_slice(),
                r.angular_velocity(x, xd).expect("ref ω").as_slice(),
            );
            cmp(
                "eps",
                g.angular_acceleration(x, xd, xdd)
                    .expect("gen ε")
                    .as_slice(),
                r.angular_acceleration(x, xd, xdd)
                    .expect("ref ε")
                    .as_slice(),
            );
            let cxd_ref = r.coriolis_vector(x, xd).expect("ref C·ẋ");
            cmp(
                "Cxd",
                g.coriolis_vector(x, xd).expect("gen C·ẋ").as_slice(),
                cxd_ref.as_slice(),
            );
            cmp(
                "C_matrix_x_xd",
                (g.coriolis_matrix(x, xd).expect("gen C") * xd).as_slice(),
                cxd_ref.as_slice(),
            );
            cmp(
                "G",
                g.gravity(x).expect("gen G").as_slice(),
                r.gravity(x).expect("ref G").as_slice(),
            );
            cmp(
                "Q",
                g.generalized_forces(x, xd, xdd, w)
                    .expect("gen Q")
                    .as_slice(),
                r.generalized_forces(x, xd, xdd, w)
                    .expect("ref Q")
                    .as_slice(),
            );
            let (tau_g, tau_r) = (
                g.actuator_forces(x, xd, xdd, w).expect("gen τ"),
                r.actuator_forces(x, xd, xdd, w).expect("ref τ"),
            );
            cmp("tau", tau_g.as_slice(), tau_r.as_slice());
            let (mg, mr) = (
                g.mass_matrix(x).expect("gen M"),
                r.mass_matrix(x).expect("ref M"),
            );
            // The reference's Q by its pieces, M·ẍ + C·ẋ + G − (F, Hᵀ·N).
            let h = r.angular_velocity_matrix(x).expect("H");
            let n_ext = h.tr_mul(&w.fixed_rows::<3>(3));
            let q_ext = Vector6::new(w[0], w[1], w[2], n_ext[0], n_ext[1], n_ext[2]);
            let q_parts = mr * xdd + cxd_ref + r.gravity(x).expect("ref G") - q_ext;
            let q_ref = r.generalized_forces(x, xd, xdd, w).expect("ref Q");
            cmp("Q_decomposition", q_parts.as_slice(), q_ref.as_slice());
            // L = J_twist·blockdiag(I, H).
            let mut t_blk = Matrix6::identity();
            t_blk.fixed_view_mut::<3, 3>(3, 3).copy_from(&h);
            let l_tw = r.twist_jacobian(x).expect("ref J_twist") * t_blk;
            let l_gen = g.inverse_jacobian(x).expect("gen L");
            cmp("L_twist", l_gen.as_slice(), l_tw.as_slice());
            // Lᵀτ = Q for each code's own τ.
            let q_gen = g.generalized_forces(x, xd, xdd, w).expect("gen Q");
            let l_g = g.inverse_jacobian(x).expect("gen L");
            let l_r = r.inverse_jacobian(x).expect("ref L");
            cmp(
                "Q_residual",
                (l_g.transpose() * tau_g).as_slice(),
                q_gen.as_slice(),
            );
            cmp(
                "Q_residual",
                (l_r.transpose() * tau_r).as_slice(),
                q_ref.as_slice(),
            );
            let e = rel_scaled(&mg, &mr);
            st.record("M", e, || {
                format!("{}\n  generated = {mg}\n  reference = {mr}", s.describe())
            });
        }
        st.finish(&title);
    }
}

/// Finite differences: L = ∂q/∂x; q̇ and q̈ along a path; ω from Ṙ·Rᵀ and ε = dω/dt;
/// G = ∂V/∂x; ½ẋᵀMẋ equals the kinetic energy from the body velocities.
#[test]
fn finite_differences() {
    for (seed, convention) in [(11, Convention::Rpy), (12, Convention::Zxz)] {
        let title = format!("finite differences, {}", convention.name());
        let (states, rej) = random_states(seed, convention, 100, 5);
        rej.print(&title);
        let mut st = Stats::default();
        let mut skipped = 0;
        let mut near_singular = 0;
        for s in &states {
            let (g, r) = (s.generated(), s.reference());
            let x = s.x;
            // ½ẋᵀMẋ against T from the body velocities (no stencil: every state).
            let t_direct = r.kinetic_energy(&x, &s.xd).expect("T");
            // The generated energies against the reference's (docs/model.md sections 3, 10).
            let (t_gen, v_gen) = g
                .energy(&pgk_generated::State { x, xd: s.xd })
                .expect("energies");
            let v_direct = r.potential_energy(&x).expect("V");
            st.record(
                "energies_generated",
                ((t_gen - t_direct) / t_direct).abs(),
                || format!("{}\n  T = {t_gen}, reference {t_direct}", s.describe()),
            );
            let v_scale = v_direct.abs().max(1.0);
            st.record(
                "energies_generated",
                (v_gen - v_direct).abs() / v_scale,
                || format!("{}\n  V = {v_gen}, reference {v_direct}", s.describe()),
            );
            for (who, m) in [
                ("generated", g.mass_matrix(&x).expect("M")),
                ("reference", r.mass_matrix(&x).expect("M")),
            ] {
                let t_m = 0.5 * s.xd.dot(&(m * s.xd));
                st.record("energy_T", ((t_m - t_direct) / t_direct).abs(), || {
                    format!("{who} {}\n  ½ẋᵀMẋ = {t_m}, T = {t_direct}", s.describe())
                });
            }
            let Some((hx, ht)) = fd_steps(&r, s) else {
                near_singular += 1;
                continue;
            };
            // Generated positions at perturbed poses; NaN if a perturbed pose leaves the
            // stroke (then the state is skipped).
            let q_at = |y: Vector6<f64>| -> [f64; 6] {
                g.actuator_positions(&y).map_or([f64::NAN; 6], |q| arr6(&q))
            };
            // L column by column.
            let mut lfd = Matrix6::zeros();
            for j in 0..6 {
                let col = d1(|t| q_at(x + Vector6::ith(j, t)), hx);
                lfd.set_column(j, &Vector6::from(col));
            }
            if lfd.iter().any(|v| !v.is_finite()) {
                skipped += 1;
                continue;
            }
            let (lg, lr) = (
                g.inverse_jacobian(&x).expect("L"),
                r.inverse_jacobian(&x).expect("L"),
            );
            st.record("fd_L", rel(lg.as_slice(), lfd.as_slice()), || {
                format!("generated {}\n  L = {lg}\n  fd = {lfd}", s.describe())
            });
            st.record("fd_L", rel(lr.as_slice(), lfd.as_slice()), || {
                format!("reference {}\n  L = {lr}\n  fd = {lfd}", s.describe())
            });

            // q̇, q̈ along the path x(t) = x + ẋt + ½ẍt² (jerk 0).
            let zero = Vector6::zeros();
            let qd_fd = d1(|t| q_at(path(s, &zero, t).0), ht);
            let qdd_fd = d2(|t| q_at(path(s, &zero, t).0), ht);
            if qd_fd.iter().chain(&qdd_fd).any(|v| !v.is_finite()) {
                skipped += 1;
                continue;
            }
            for (who, qd, qdd) in [
                (
                    "generated",
                    g.actuator_velocities(&x, &s.xd).expect("q̇"),
                    g.actuator_accelerations(&x, &s.xd, &s.xdd).expect("q̈"),
                ),
                (
                    "reference",
                    r.actuator_velocities(&x, &s.xd).expect("q̇"),
                    r.actuator_accelerations(&x, &s.xd, &s.xdd).expect("q̈"),
                ),
            ] {
                st.record("fd_qd", rel(qd.as_slice(), &qd_fd), || {
                    format!(
                        "{who} {}\n  q̇ = {:?}\n  fd = {qd_fd:?}",
                        s.describe(),
                        qd.as_slice()
                    )
                });
                st.record("fd_qdd", rel(qdd.as_slice(), &qdd_fd), || {
                    format!(
                        "{who} {}\n  q̈ = {:?}\n  fd = {qdd_fd:?}",
                        s.describe(),
                        qdd.as_slice()
                    )
                });
            }

            // ω from [ω]× = Ṙ·Rᵀ (reference R) and ε = d/dt (H(a(t))·ȧ(t)) (reference H).
            let rot_at = |t: f64| arr9(&r.rotation(&path(s, &zero, t).0));
            let rdot = Matrix3::from_column_slice(&d1(rot_at, H0_TIME));
            let wx = rdot * r.rotation(&x).transpose();
            let w_fd = [
                0.5 * (wx[(2, 1)] - wx[(1, 2)]),
                0.5 * (wx[(0, 2)] - wx[(2, 0)]),
                0.5 * (wx[(1, 0)] - wx[(0, 1)]),
            ];
            let w_at = |t: f64| -> [f64; 3] {
                let (y, yd, _) = path(s, &zero, t);
                r.angular_velocity(&y, &yd).expect("ω").into()
            };
            let e_fd = d1(w_at, H0_TIME);
            for (who, w, e) in [
                (
                    "generated",
                    g.angular_velocity(&x, &s.xd).expect("ω"),
                    g.angular_acceleration(&x, &s.xd, &s.xdd).expect("ε"),
                ),
                (
                    "reference",
                    r.angular_velocity(&x, &s.xd).expect("ω"),
                    r.angular_acceleration(&x, &s.xd, &s.xdd).expect("ε"),
                ),
            ] {
                st.record("fd_omega", rel(w.as_slice(), &w_fd), || {
                    format!("{who} {}\n  ω = {w}\n  fd = {w_fd:?}", s.describe())
                });
                st.record("fd_eps", rel(e.as_slice(), &e_fd), || {
                    format!("{who} {}\n  ε = {e}\n  fd = {e_fd:?}", s.describe())
                });
            }

            // G = ∂V/∂x with V from the reference's energy formula.
            let g_fd: [f64; 6] = std::array::from_fn(|j| {
                d1(
                    |t| [r.potential_energy(&(x + Vector6::ith(j, t))).expect("V")],
                    hx,
                )[0]
            });
            for (who, gv) in [
                ("generated", g.gravity(&x).expect("G")),
                ("reference", r.gravity(&x).expect("G")),
            ] {
                st.record("fd_G", rel(gv.as_slice(), &g_fd), || {
                    format!(
                        "{who} {}\n  G = {:?}\n  fd = {g_fd:?}",
                        s.describe(),
                        gv.as_slice()
                    )
                });
            }
        }
        println!(
            "[{title}] stencil checks skipped on {near_singular} states with leg factor > \
             {MAX_LEG_FACTOR_FD} and on {skipped} where a stencil point left a stroke"
        );
        st.finish(&title);
    }
}

/// Physics identities: M symmetric positive definite; Ṁ − 2C skew-symmetric; the energy
/// balance d(T + V)/dt = τ·q̇ + Q_ext·ẋ.
#[test]
fn physics_identities() {
    for (seed, convention) in [(21, Convention::Rpy), (22, Convention::Zxz)] {
        let title = format!("physics identities, {}", convention.name());
        let (states, rej) = random_states(seed, convention, 100, 5);
        rej.print(&title);
        let mut st = Stats::default();
        let mut rng = Rng::new(seed + 1000);
        let mut near_singular = 0;
        for s in &states {
            let (g, r) = (s.generated(), s.reference());
            let (x, xd) = (s.x, s.xd);
            // M symmetric and positive definite.
            for (who, m) in [
                ("generated", g.mass_matrix(&x).expect("M")),
                ("reference", r.mass_matrix(&x).expect("M")),
            ] {
                st.record("M_symmetry", rel_scaled(&m.transpose(), &m), || {
                    format!("{who} {}\n  M = {m}", s.describe())
                });
                assert!(
                    m.cholesky().is_some(),
                    "{who} M is not positive definite: {}\n  M = {m}",
                    s.describe()
                );
            }
            let c = g.coriolis_matrix(&x, &xd).expect("C");
            st.record(
                "C_matrix_vs_vector",
                rel(
                    (c * xd).as_slice(),
                    g.coriolis_vector(&x, &xd).expect("C·ẋ").as_slice(),
                ),
                || s.describe(),
            );
            let jerk = random_vec6(&mut rng, 5.0, 10.0);
            let Some((_, ht)) = fd_steps(&r, s) else {
                near_singular += 1;
                continue;
            };
            // Ṁ − 2C skew-symmetric, Ṁ by differences of M along x + ẋt.
            let mdot_of = |f: &dyn Fn(&Vector6<f64>) -> Matrix6<f64>| {
                Matrix6::from_column_slice(&d1(|t| arr36(&f(&(x + xd * t))), ht))
            };
            let mdot_g = mdot_of(&|y| g.mass_matrix(y).expect("M"));
            let sk = mdot_g - 2.0 * c;
            let err = max_abs((sk + sk.transpose()).as_slice())
                / (max_abs(mdot_g.as_slice()) + 2.0 * max_abs(c.as_slice()));
            st.record("skew", err, || {
                format!("{}\n  Ṁ = {mdot_g}\n  C = {c}", s.describe())
            });

            // ẋ·(C·ẋ) = ½ẋᵀṀẋ for the reference (which has no C matrix).
            let mdot_r = mdot_of(&|y| r.mass_matrix(y).expect("M"));
            let lhs = xd.dot(&r.coriolis_vector(&x, &xd).expect("C·ẋ"));
            let rhs = 0.5 * xd.dot(&(mdot_r * xd));
            let scale = 0.5 * xd.abs().dot(&(mdot_r.abs() * xd.abs()));
            st.record("skew_quadratic_ref", (lhs - rhs).abs() / scale, || {
                format!("{}\n  ẋ·Cẋ = {lhs}, ½ẋᵀṀẋ = {rhs}", s.describe())
            });

            // Energy balance along x(t) = x + ẋt + ½ẍt² + ⅙jt³.
            let energy = |t: f64| -> [f64; 1] {
                let (y, yd, _) = path(s, &jerk, t);
                [r.kinetic_energy(&y, &yd).expect("T") + r.potential_energy(&y).expect("V")]
            };
            let de = d1(energy, ht)[0];
            let w = r.angular_velocity(&x, &xd).expect("ω");
            let (f, n) = (s.wrench.fixed_rows::<3>(0), s.wrench.fixed_rows::<3>(3));
            let v = xd.fixed_rows::<3>(0);
            let p_ext = f.dot(&v) + n.dot(&w);
            for (who, tau, qd) in [
                (
                    "generated",
                    g.actuator_forces(&x, &xd, &s.xdd, &s.wrench).expect("τ"),
                    g.actuator_velocities(&x, &xd).expect("q̇"),
                ),
                (
                    "reference",
                    r.actuator_forces(&x, &xd, &s.xdd, &s.wrench).expect("τ"),
                    r.actuator_velocities(&x, &xd).expect("q̇"),
                ),
            ] {
                let p_act = tau.dot(&qd);
                let scale =
                    tau.abs().dot(&qd.abs()) + f.abs().dot(&v.abs()) + n.abs().dot(&w.abs());
                st.record("power", (de - p_act - p_ext).abs() / scale, || {
                    format!(
                        "{who} {}\n  d(T+V)/dt = {de}, τ·q̇ = {p_act}, Q_ext·ẋ = {p_ext}",
                        s.describe()
                    )
                });
            }
        }
        println!(
            "[{title}] stencil checks (skew, power) skipped on {near_singular} states with leg \
             factor > {MAX_LEG_FACTOR_FD}"
        );
        st.finish(&title);
    }
}

/// Rotation from the zxz angles (ψ, φ, θ) as a product of nalgebra axis rotations.
fn zxz_rotation(a: &Vector3<f64>) -> Matrix3<f64> {
    (Rotation3::from_axis_angle(&Vector3::z_axis(), a[0])
        * Rotation3::from_axis_angle(&Vector3::x_axis(), a[2])
        * Rotation3::from_axis_angle(&Vector3::z_axis(), a[1]))
    .into_inner()
}

/// Rotation from the rpy angles (α, β, γ) as a product of nalgebra axis rotations.
fn rpy_rotation(a: &Vector3<f64>) -> Matrix3<f64> {
    (Rotation3::from_axis_angle(&Vector3::z_axis(), a[2])
        * Rotation3::from_axis_angle(&Vector3::y_axis(), a[1])
        * Rotation3::from_axis_angle(&Vector3::x_axis(), a[0]))
    .into_inner()
}

/// One physical state (pose, velocity, acceleration) given in zxz, re-expressed in rpy by
/// hand: angles from R's entries, ȧ and ä from the composition of the elementary rotations'
/// axes (ω = Σ ȧ_k e_k, each axis e_k turning with the rotations before it).
fn zxz_to_rpy(s: &State) -> State {
    let (a, ad, add) = (
        s.x.fixed_rows::<3>(3).into_owned(),
        s.xd.fixed_rows::<3>(3).into_owned(),
        s.xdd.fixed_rows::<3>(3).into_owned(),
    );
    let (psid, phid, thd) = (ad[0], ad[1], ad[2]);
    // zxz axes: e1 = e_z (ψ), e2 = Rz(ψ)e_x (θ), e3 = Rz(ψ)Rx(θ)e_z (φ).
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), a[0]);
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), a[2]);
    let e1 = Vector3::z();
    let e2 = rz * Vector3::x();
    let e3 = rz * rx * Vector3::z();
    let w = psid * e1 + thd * e2 + phid * e3;
    let eps = add[0] * e1
        + add[2] * e2
        + add[1] * e3
        + thd * (psid * e1).cross(&e2)
        + phid * (psid * e1 + thd * e2).cross(&e3);
    // rpy angles from R = Rz(γ)Ry(β)Rx(α): R31 = −sin β, R32 = cos β sin α, R33 = cos β cos α,
    // R21 = sin γ cos β, R11 = cos γ cos β.
    let rot = zxz_rotation(&a);
    let beta = (-rot[(2, 0)]).asin();
    let alpha = rot[(2, 1)].atan2(rot[(2, 2)]);
    let gamma = rot[(1, 0)].atan2(rot[(0, 0)]);
    // rpy axes: f1 = Rz(γ)Ry(β)e_x (α), f2 = Rz(γ)e_y (β), f3 = e_z (γ).
    let rzg = Rotation3::from_axis_angle(&Vector3::z_axis(), gamma);
    let ryb = Rotation3::from_axis_angle(&Vector3::y_axis(), beta);
    let f1 = rzg * ryb * Vector3::x();
    let f2 = rzg * Vector3::y();
    let f3 = Vector3::z();
    let h = Matrix3::from_columns(&[f1, f2, f3]);
    let lu = h.lu();
    let rd = lu.solve(&w).expect("rpy regular");
    // ε = Σ ä_k f_k + α̇ ḟ1 + β̇ ḟ2, ḟ1 = (γ̇ e_z + β̇ f2)×f1, ḟ2 = γ̇ e_z × f2.
    let f1d = (rd[2] * f3 + rd[1] * f2).cross(&f1);
    let f2d = (rd[2] * f3).cross(&f2);
    let rdd = lu
        .solve(&(eps - rd[0] * f1d - rd[1] * f2d))
        .expect("rpy regular");
    let join = |p: &Vector6<f64>, q: Vector3<f64>| Vector6::new(p[0], p[1], p[2], q[0], q[1], q[2]);
    State {
        convention: Convention::Rpy,
        x: join(&s.x, Vector3::new(alpha, beta, gamma)),
        xd: join(&s.xd, rd),
        xdd: join(&s.xdd, rdd),
        ..*s
    }
}

/// zxz and rpy give the same q, q̇, q̈ and τ for the same physical state; both conventions'
/// R, ω and ε agree with the test's own axis compositions.
#[test]
fn conventions_agree() {
    let title = "zxz vs rpy";
    let (states, rej) = random_states(31, Convention::Zxz, 200, 5);
    rej.print(title);
    let mut st = Stats::default();
    let mut ill = 0;
    for s in &states {
        let t = zxz_to_rpy(s);
        let (rz, rr) = (s.reference(), t.reference());
        if cond(&rr.inverse_jacobian(&t.x).expect("L")) > MAX_COND {
            ill += 1;
            continue;
        }
        // Rotation matrices: reference closed forms vs axis products; same physical R.
        let (az, ar) = (
            s.x.fixed_rows::<3>(3).into_owned(),
            t.x.fixed_rows::<3>(3).into_owned(),
        );
        let rot = zxz_rotation(&az);
        st.record(
            "rotation",
            rel(rz.rotation(&s.x).as_slice(), rot.as_slice()),
            || s.describe(),
        );
        st.record(
            "rotation",
            rel(rr.rotation(&t.x).as_slice(), rot.as_slice()),
            || t.describe(),
        );
        st.record(
            "rotation",
            rel(rpy_rotation(&ar).as_slice(), rot.as_slice()),
            || t.describe(),
        );
        st.record(
            "rotation",
            max_abs((rot.transpose() * rr.rotation(&t.x) - Matrix3::identity()).as_slice()),
            || t.describe(),
        );
        let (gz, gr) = (s.generated(), t.generated());
        // ω, ε: both conventions describe the same motion.
        for (who, w1, w2, e1, e2) in [
            (
                "generated",
                gz.angular_velocity(&s.x, &s.xd).expect("ω"),
                gr.angular_velocity(&t.x, &t.xd).expect("ω"),
                gz.angular_acceleration(&s.x, &s.xd, &s.xdd).expect("ε"),
                gr.angular_acceleration(&t.x, &t.xd, &t.xdd).expect("ε"),
            ),
            (
                "reference",
                rz.angular_velocity(&s.x, &s.xd).expect("ω"),
                rr.angular_velocity(&t.x, &t.xd).expect("ω"),
                rz.angular_acceleration(&s.x, &s.xd, &s.xdd).expect("ε"),
                rr.angular_acceleration(&t.x, &t.xd, &t.xdd).expect("ε"),
            ),
        ] {
            st.record("conv_omega_eps", rel(w2.as_slice(), w1.as_slice()), || {
                format!("{who} {}", s.describe())
            });
            st.record("conv_omega_eps", rel(e2.as_slice(), e1.as_slice()), || {
                format!("{who} {}", s.describe())
            });
        }
        let q = |v: Result<Vector6<f64>, GenError>| v.expect("generated");
        let qr = |v: Result<Vector6<f64>, reference::Error>| v.expect("reference");
        // (check, generated zxz, generated rpy, reference zxz, reference rpy)
        type Row = (
            &'static str,
            Vector6<f64>,
            Vector6<f64>,
            Vector6<f64>,
            Vector6<f64>,
        );
        let rows: [Row; 4] = [
            (
                "conv_q",
                q(gz.actuator_positions(&s.x)),
                q(gr.actuator_positions(&t.x)),
                qr(rz.actuator_positions(&s.x)),
                qr(rr.actuator_positions(&t.x)),
            ),
            (
                "conv_qd",
                q(gz.actuator_velocities(&s.x, &s.xd)),
                q(gr.actuator_velocities(&t.x, &t.xd)),
                qr(rz.actuator_velocities(&s.x, &s.xd)),
                qr(rr.actuator_velocities(&t.x, &t.xd)),
            ),
            (
                "conv_qdd",
                q(gz.actuator_accelerations(&s.x, &s.xd, &s.xdd)),
                q(gr.actuator_accelerations(&t.x, &t.xd, &t.xdd)),
                qr(rz.actuator_accelerations(&s.x, &s.xd, &s.xdd)),
                qr(rr.actuator_accelerations(&t.x, &t.xd, &t.xdd)),
            ),
            (
                "conv_tau",
                q(gz.actuator_forces(&s.x, &s.xd, &s.xdd, &s.wrench)),
                q(gr.actuator_forces(&t.x, &t.xd, &t.xdd, &t.wrench)),
                qr(rz.actuator_forces(&s.x, &s.xd, &s.xdd, &s.wrench)),
                qr(rr.actuator_forces(&t.x, &t.xd, &t.xdd, &t.wrench)),
            ),
        ];
        for (name, g_zxz, g_rpy, r_zxz, r_rpy) in rows {
            let detail = |a: &Vector6<f64>, b: &Vector6<f64>, who: &str| {
                format!(
                    "{who}\n  zxz: {}\n  rpy: {}\n  zxz value = {:?}\n  rpy value = {:?}",
                    s.describe(),
                    t.describe(),
                    a.as_slice(),
                    b.as_slice()
                )
            };
            st.record(name, rel(g_rpy.as_slice(), g_zxz.as_slice()), || {
                detail(&g_zxz, &g_rpy, "generated")
            });
            st.record(name, rel(r_rpy.as_slice(), r_zxz.as_slice()), || {
                detail(&r_zxz, &r_rpy, "reference")
            });
        }
    }
    println!("[{title}] {ill} states skipped: rpy cond(L) > {MAX_COND:e}");
    st.finish(title);
}

/// docs/model.md section 7: the default robot at rest at (0, 0, 0.3) with zero orientation has
/// every q_i ≈ 0.966 m and every τ_i ≈ 31.1 N. The reference's twist-space forces also exist
/// at the zxz home orientation (sin θ = 0), where the generated code refuses, and equal the
/// rpy ones there.
#[test]
fn default_robot_at_rest() {
    let params = Params::default();
    let x = Vector6::new(0.0, 0.0, 0.3, 0.0, 0.0, 0.0);
    let zero = Vector6::zeros();
    let rpy = Reference::new(&params, Convention::Rpy);
    let zxz = Reference::new(&params, Convention::Zxz);
    let q = rpy.actuator_positions(&x).expect("home reachable");
    let tau = rpy
        .actuator_forces(&x, &zero, &zero, &zero)
        .expect("home regular");
    let tau_zxz = zxz
        .actuator_forces(&x, &zero, &zero, &zero)
        .expect("twist forces exist");
    let mut st = Stats::default();
    st.record(
        "home_q",
        max_abs((q - Vector6::repeat(0.966)).as_slice()),
        || format!("{q}"),
    );
    st.record(
        "home_tau",
        max_abs((tau - Vector6::repeat(31.1)).as_slice()),
        || format!("{tau}"),
    );
    st.record("conv_tau", rel(tau_zxz.as_slice(), tau.as_slice()), || {
        format!("{tau_zxz}")
    });
    let g = Robot::new(params, Convention::Rpy).expect("valid");
    let tg = g
        .actuator_forces(&x, &zero, &zero, &zero)
        .expect("generated home forces");
    st.record("tau", rel(tg.as_slice(), tau.as_slice()), || {
        format!("{tg}")
    });
    let gz = Robot::new(params, Convention::Zxz).expect("valid");
    assert!(matches!(
        gz.actuator_forces(&x, &zero, &zero, &zero),
        Err(GenError::OrientationSingular { .. })
    ));
    println!(
        "[default robot at rest] q = {:?}\n  τ = {:?}",
        q.as_slice(),
        tau.as_slice()
    );
    st.finish("default robot at rest");
}

/// The reference's errors: an unreachable pose names a leg (the same one as the generated
/// code), non-finite inputs are refused.
#[test]
fn reference_errors() {
    let params = Params::default();
    let r = Reference::new(&params, Convention::Rpy);
    let g = Robot::new(params, Convention::Rpy).expect("valid");
    // Far to +X: the legs on the −X side (3–6) cannot reach; the first of them is named.
    let x = Vector6::new(1.0, 0.0, 0.3, 0.0, 0.0, 0.0);
    let Err(reference::Error::Unreachable { leg, discriminant }) = r.actuator_positions(&x) else {
        panic!("pose should be unreachable");
    };
    assert!(discriminant < 0.0 && (1..=6).contains(&leg));
    assert!(
        matches!(g.actuator_positions(&x), Err(GenError::Unreachable { leg: l, .. }) if l == leg)
    );
    for f in [
        r.actuator_velocities(&x, &Vector6::zeros()).err(),
        r.mass_matrix(&x).err(),
        r.actuator_forces(&x, &Vector6::zeros(), &Vector6::zeros(), &Vector6::zeros())
            .err(),
    ] {
        assert!(matches!(f, Some(reference::Error::Unreachable { leg: l, .. }) if l == leg));
    }
    let mut bad = Vector6::new(0.0, 0.0, 0.3, 0.0, 0.0, 0.0);
    bad[4] = f64::NAN;
    assert_eq!(
        r.actuator_positions(&bad),
        Err(reference::Error::NonFinite { argument: "x" })
    );
    let message = reference::Error::Unreachable { leg, discriminant }.to_string();
    assert!(message.contains(&format!("leg {leg}")), "{message}");
}
