//! Batched evaluation (feature `batch`) against the scalar code it must equal to the
//! bit: the batched generated functions lane by lane against the scalar generated ones on
//! random robots, and every `Robot::…_batch` call against the scalar API state by state,
//! on random states of which about a third fail (each way the scalar API can refuse a
//! state), for every length of the tail after full groups and blocks of groups. Each test
//! runs twice: with what the CPU gets (the kernels compiled for AVX2 and FMA where
//! `x86_64` has them) and with the baseline path forced (on `x86_64` the scalar code lane by
//! lane, elsewhere the kernels compiled for the target).
#![cfg(feature = "batch")]
#![allow(clippy::unwrap_used, missing_docs)]

use std::collections::BTreeMap;
use std::fmt::Debug;

use pgk_generated::{
    Convention, DynamicState, Error, LANES, Lane, LaneCode, Params, Robot, State, Vector6,
    lane_code, rpy, rpy_lanes, with_baseline_lanes, zxz, zxz_lanes,
};
use pgk_testkit::Rng;

/// Equal to the bit: `Debug` prints every `f64` as the shortest decimal that reads back
/// as it (so `0.0` and `-0.0` differ), and every error with its fields.
fn assert_same<T: Debug>(what: &str, k: usize, batched: &T, scalar: &T) {
    let (b, s) = (format!("{batched:?}"), format!("{scalar:?}"));
    assert_eq!(b, s, "{what}: state {k} differs from the scalar call");
}

/// Runs `test` with the batched path this CPU gets, then with the baseline path, checking
/// that each is the one that runs.
fn with_each_copy(test: impl Fn()) {
    #[cfg(target_arch = "x86_64")]
    let detected = if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        LaneCode::Avx2Fma
    } else {
        LaneCode::Baseline
    };
    #[cfg(not(target_arch = "x86_64"))]
    let detected = LaneCode::Baseline;
    assert_eq!(lane_code(), detected);
    test();
    with_baseline_lanes(|| {
        assert_eq!(lane_code(), LaneCode::Baseline);
        test();
    });
    assert_eq!(lane_code(), detected, "the setting is restored");
}

fn random_params(rng: &mut Rng) -> Params {
    pgk_testkit::robot_near_default(rng).params()
}

fn vector(rng: &mut Rng, half: f64) -> [f64; 6] {
    core::array::from_fn(|_| rng.signed(0.0, half))
}

/// A pose near the workspace's centre.
fn pose(rng: &mut Rng, conv: Convention) -> [f64; 6] {
    let mut x = [
        rng.range(-0.15, 0.15),
        rng.range(-0.15, 0.15),
        rng.range(0.2, 0.7),
        rng.range(-0.3, 0.3),
        rng.range(-0.3, 0.3),
        rng.range(-0.3, 0.3),
    ];
    if conv == Convention::Zxz {
        x[5] = rng.range(0.15, 0.5);
    }
    x
}

/// A random state, which in about one case of three the scalar API refuses: a non-finite
/// element of one of the four inputs, an unreachable pose, a stroke violation, the
/// convention's orientation singularity, or accelerations so large that the result
/// overflows.
fn state(rng: &mut Rng, conv: Convention) -> DynamicState {
    let mut s = [
        pose(rng, conv),
        vector(rng, 0.5),
        vector(rng, 2.0),
        vector(rng, 80.0),
    ];
    let pick = (rng.unit() * 30.0) as usize;
    let element = (rng.unit() * 6.0) as usize % 6;
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][element % 3];
    match pick {
        0..=3 => s[pick][element] = bad,
        4 => s[0][0] = 0.9,  // leg beyond reach
        5 => s[0][2] = -0.9, // below every stroke
        6 => match conv {
            Convention::Rpy => s[0][4] = core::f64::consts::FRAC_PI_2,
            Convention::Zxz => s[0][5] = 0.0,
        },
        7 => s[2][element] = 1e308, // overflow
        _ => {}
    }
    let v = Vector6::from;
    DynamicState {
        x: v(s[0]),
        xd: v(s[1]),
        xdd: v(s[2]),
        wrench: v(s[3]),
    }
}

/// The lengths tried: every tail length below `LANES`, alone, after three full groups,
/// and after nine (the batched calls take up to four groups per block: two full blocks
/// and one of a single group).
fn lengths() -> Vec<usize> {
    (0..LANES)
        .flat_map(|t| [t, 3 * LANES + t, 9 * LANES + t])
        .collect()
}

/// Counts each kind of result, so that the test shows it met every kind.
fn kind<T>(r: &Result<T, Error>) -> &'static str {
    match r {
        Ok(_) => "ok",
        Err(Error::NonFinite { .. }) => "non-finite input",
        Err(Error::Unreachable { .. }) => "unreachable",
        Err(Error::Stroke { .. }) => "stroke",
        Err(Error::OrientationSingular { .. }) => "orientation",
        Err(Error::NonFiniteResult) => "non-finite result",
        Err(Error::Singular { .. }) => "singular",
        Err(_) => "other",
    }
}

/// Round `round`'s robot in convention `conv`: the default one first, then random ones;
/// those of odd rounds with friction on legs 1–5 (not on leg 6), so that the forces go
/// through the friction's path of the batched and the scalar API.
fn robot(rng: &mut Rng, conv: Convention, round: usize) -> Robot {
    let mut p = if round == 0 {
        Params::default()
    } else {
        random_params(rng)
    };
    if round % 2 == 1 {
        for i in 0..5 {
            p.viscous[i] = 10.0 * i as f64;
            p.coulomb[i] = 20.0 - 4.0 * i as f64;
        }
    }
    let robot = Robot::new(p, conv).unwrap();
    assert_eq!(robot.has_friction(), round % 2 == 1);
    robot
}

/// Every kind of result the scalar API can give, met at least five times.
fn assert_every_kind(kinds: &BTreeMap<&str, usize>) {
    for k in [
        "ok",
        "non-finite input",
        "unreachable",
        "stroke",
        "orientation",
        "non-finite result",
    ] {
        assert!(
            kinds.get(k).copied().unwrap_or(0) >= 5,
            "too few `{k}`: {kinds:?}"
        );
    }
}

#[test]
fn checked_batches_equal_the_scalar_api_state_by_state() {
    with_each_copy(checked_batches_equal_the_scalar_api);
}

fn checked_batches_equal_the_scalar_api() {
    let mut rng = Rng::new(1515);
    let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
    for conv in [Convention::Rpy, Convention::Zxz] {
        for round in 0..6 {
            let robot = robot(&mut rng, conv, round);
            for n in lengths() {
                let states: Vec<DynamicState> = (0..n).map(|_| state(&mut rng, conv)).collect();
                let poses: Vec<Vector6<f64>> = states.iter().map(|s| s.x).collect();

                let mut q = vec![Ok(Vector6::zeros()); n];
                robot.actuator_positions_batch(&poses, &mut q);
                let mut m = vec![Err(Error::NonFiniteResult); n];
                robot.mass_matrix_batch(&poses, &mut m);
                let mut gf = vec![Err(Error::NonFiniteResult); n];
                robot.generalized_forces_batch(&states, &mut gf);
                let mut tau = vec![Err(Error::NonFiniteResult); n];
                robot.actuator_forces_batch(&states, &mut tau);
                let mut forces = vec![Err(Error::NonFiniteResult); n];
                robot.forces_batch(&states, &mut forces);
                let mut eval = vec![Err(Error::NonFiniteResult); n];
                robot.evaluation_batch(&states, &mut eval);
                // A buffer that already holds evaluations and errors (of the states in
                // reverse order), as a caller's buffer reused from run to run does: the
                // evaluations written in place must leave nothing of the old ones.
                let mut reused: Vec<_> = eval.iter().rev().cloned().collect();
                robot.evaluation_batch(&states, &mut reused);
                // The derivatives: the inverse ones at the states; the forward ones at the
                // states' poses and rates, at their forces where there are some (else a
                // random force), with the states' wrenches.
                let mut inv = vec![Err(Error::NonFiniteResult); n];
                robot.inverse_dynamics_derivatives_batch(&states, &mut inv);
                let mut inv_rigid = vec![Err(Error::NonFiniteResult); n];
                robot.inverse_dynamics_derivatives_rigid_batch(&states, &mut inv_rigid);
                let motion: Vec<State> =
                    states.iter().map(|s| State { x: s.x, xd: s.xd }).collect();
                let forces_at: Vec<Vector6<f64>> = tau
                    .iter()
                    .map(|t| match t {
                        Ok(t) => *t,
                        Err(_) => Vector6::from(vector(&mut rng, 300.0)),
                    })
                    .collect();
                let wrenches: Vec<Vector6<f64>> = states.iter().map(|s| s.wrench).collect();
                let mut residual = vec![Err(Error::NonFiniteResult); n];
                robot.residual_derivatives_batch(&states, &forces_at, &mut residual);
                let mut fwd = vec![Err(Error::NonFiniteResult); n];
                robot.forward_dynamics_derivatives_batch(&motion, &forces_at, &wrenches, &mut fwd);
                let mut fwd_friction = vec![Err(Error::NonFiniteResult); n];
                robot.forward_dynamics_derivatives_with_friction_batch(
                    &motion,
                    &forces_at,
                    &wrenches,
                    &mut fwd_friction,
                );

                for (k, s) in states.iter().enumerate() {
                    let (x, xd, xdd, w) = (&s.x, &s.xd, &s.xdd, &s.wrench);
                    assert_same("q", k, &q[k], &robot.actuator_positions(x));
                    assert_same("M", k, &m[k], &robot.mass_matrix(x));
                    assert_same("Q", k, &gf[k], &robot.generalized_forces(x, xd, xdd, w));
                    assert_same("τ", k, &tau[k], &robot.actuator_forces(x, xd, xdd, w));
                    assert_same("forces", k, &forces[k], &robot.forces(x, xd, xdd, w));
                    let scalar = robot.evaluation(s);
                    assert_same("evaluation", k, &eval[k], &scalar);
                    assert_same("evaluation in a reused buffer", k, &reused[k], &scalar);
                    let d = robot.inverse_dynamics_derivatives(x, xd, xdd, w);
                    assert_same("∂τ", k, &inv[k], &d);
                    let dr = robot.inverse_dynamics_derivatives_rigid(x, xd, xdd, w);
                    assert_same("∂τ rigid", k, &inv_rigid[k], &dr);
                    let (m_k, t_k) = (&motion[k], &forces_at[k]);
                    let f = robot.forward_dynamics_derivatives(m_k, t_k, w);
                    assert_same("∂ẍ", k, &fwd[k], &f);
                    let rd = robot.residual_derivatives(x, xd, xdd, w, t_k);
                    assert_same("∂r", k, &residual[k], &rd);
                    let ff = robot.forward_dynamics_derivatives_with_friction(m_k, t_k, w);
                    assert_same("∂ẍ with friction", k, &fwd_friction[k], &ff);
                    *kinds.entry(kind(&d)).or_default() += 1;
                    *kinds.entry(kind(&f)).or_default() += 1;
                    *kinds.entry(kind(&scalar)).or_default() += 1;
                    *kinds.entry(kind(&m[k])).or_default() += 1;
                }
            }
        }
    }
    println!("results by kind: {kinds:?}");
    assert_every_kind(&kinds);
}

/// `Robot::evaluation` (one generated `simulation_terms` call) gives what the four
/// scalar calls give: the same first error (kind, leg, argument), or values within
/// `1e-13` of the result's largest magnitude. Not to the bit: `simulation_terms` shares the inverse
/// kinematics of the four generated functions, and the lowering of a shared term (a
/// reciprocal used by several outputs, say) rounds differently from the lowering of one
/// function. Both conventions, the default robot and random ones, every kind of refused
/// state.
#[test]
fn evaluation_is_the_four_scalar_calls() {
    let mut rng = Rng::new(99);
    let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
    for conv in [Convention::Rpy, Convention::Zxz] {
        for round in 0..8 {
            let robot = robot(&mut rng, conv, round);
            for _ in 0..150 {
                let s = state(&mut rng, conv);
                let (x, xd, xdd, w) = (&s.x, &s.xd, &s.xdd, &s.wrench);
                let separate = robot.actuator_positions(x).and_then(|q| {
                    let qd = robot.actuator_velocities(x, xd)?;
                    let qdd = robot.actuator_accelerations(x, xd, xdd)?;
                    Ok((q, qd, qdd, robot.forces(x, xd, xdd, w)?))
                });
                let e = robot.evaluation(&s).map(|e| (e.q, e.qd, e.qdd, e.forces));
                close_results(&e, &separate);
                *kinds.entry(kind(&separate)).or_default() += 1;
            }
        }
    }
    assert_every_kind(&kinds);
}

/// The numbers in a result's `Debug` text (values or an error's fields), each with
/// whether it is an integer (`Debug` prints every `f64` with a `.` or an exponent), and
/// the text with each replaced by `#`.
fn numbers(text: &str) -> (Vec<(f64, bool)>, String) {
    let mut shape = String::new();
    let mut values = Vec::new();
    let mut token = String::new();
    let number = |c: char| c.is_ascii_digit() || matches!(c, '.' | '-' | 'e' | '+');
    for c in text.chars().chain(std::iter::once(' ')) {
        if number(c) && (c.is_ascii_digit() || !token.is_empty() || c == '-' || c == '.') {
            token.push(c);
            continue;
        }
        if !token.is_empty() {
            match token.parse::<f64>() {
                Ok(v) => {
                    values.push((v, !token.contains(['.', 'e'])));
                    shape.push('#');
                }
                Err(_) => shape.push_str(&token),
            }
            token.clear();
        }
        shape.push(c);
    }
    (values, shape)
}

/// Two results with the same structure (the same variant, error kind, leg and argument
/// names) whose numbers agree to `1e-13` of the largest magnitude among them; integers
/// (leg numbers) agree exactly.
fn close_results<T: Debug>(a: &T, b: &T) {
    let (a, b) = (format!("{a:?}"), format!("{b:?}"));
    let ((va, sa), (vb, sb)) = (numbers(&a), numbers(&b));
    assert_eq!(sa, sb, "different results:\n{a}\n{b}");
    let scale = va.iter().chain(&vb).fold(0.0f64, |m, v| m.max(v.0.abs()));
    for (&(x, integer), &(y, _)) in va.iter().zip(&vb) {
        let ok = if integer {
            x == y
        } else {
            (x - y).abs() <= 1e-13 * scale
        };
        assert!(ok, "{x} vs {y} (scale {scale}):\n{a}\n{b}");
    }
}

fn lanes<const D: usize>(v: &[[f64; D]]) -> [Lane; D] {
    core::array::from_fn(|i| Lane(core::array::from_fn(|k| v[k][i])))
}

fn lane<const D: usize>(v: &[Lane; D], k: usize) -> [f64; D] {
    core::array::from_fn(|i| v[i].0[k])
}

/// Every output of the batched generated functions of module `$lanes`, lane by lane,
/// against `$scalar`'s on that lane's state, bit for bit.
macro_rules! same_bits {
    ($lanes:ident, $scalar:ident, $p:expr, $s:expr) => {{
        let (p, s): (&Params, &[[[f64; 6]; 4]]) = ($p, $s);
        let col = |i: usize| s.iter().map(|st| st[i]).collect::<Vec<_>>();
        let (x, xd, xdd, w) = (
            lanes(&col(0)),
            lanes(&col(1)),
            lanes(&col(2)),
            lanes(&col(3)),
        );
        let z6 = || [Lane::splat(0.0); 6];
        let z36 = || [Lane::splat(0.0); 36];
        let (mut q, mut qd, mut qdd, mut m, mut gf) = (z6(), z6(), z6(), z36(), z6());
        let (mut iq, mut j, mut pw, mut fs) = (z6(), z36(), z6(), z6());
        let mut r = [z6(), z6(), z6(), z6(), z6(), z6(), z6()];
        let (mut sq, mut sqd, mut sqdd, mut sj, mut spw, mut sfs) =
            (z6(), z6(), z6(), z36(), z6(), z6());
        let (mut sr, mut ss) = ([Lane::splat(0.0); 9], [Lane::splat(0.0); 18]);
        $lanes::actuator_positions(p, &x, &mut q, &mut r[0]);
        $lanes::actuator_velocities(p, &x, &xd, &mut qd, &mut r[1]);
        $lanes::actuator_accelerations(p, &x, &xd, &xdd, &mut qdd, &mut r[2]);
        $lanes::mass_matrix(p, &x, &mut m, &mut r[3]);
        $lanes::generalized_forces(p, &x, &xd, &xdd, &w, &mut gf, &mut r[4]);
        $lanes::inverse_dynamics(
            p, &x, &xd, &xdd, &w, &mut iq, &mut j, &mut pw, &mut fs, &mut r[5],
        );
        $lanes::simulation_terms(
            p, &x, &xd, &xdd, &w, &mut sq, &mut sqd, &mut sqdd, &mut sj, &mut spw, &mut sfs,
            &mut sr, &mut ss, &mut r[6],
        );
        let (mut yq, mut yqd, mut yj) = (z6(), z6(), z36());
        let (mut yw, mut ys, mut yr) = ([Lane::splat(0.0); 96], [Lane::splat(0.0); 18], z6());
        $lanes::regressor_terms(
            p, &x, &xd, &xdd, &mut yq, &mut yqd, &mut yj, &mut yw, &mut ys, &mut yr,
        );
        for (k, st) in s.iter().enumerate() {
            let [x, xd, xdd, w] = st;
            let (mut o6, mut o36, mut reach) = ([0.0; 6], [0.0; 36], [0.0; 6]);
            let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
            let check = |name: &str, l: &[f64], s: &[f64]| {
                assert_eq!(bits(l), bits(s), "{name}, lane {k}");
            };
            $scalar::actuator_positions(p, x, &mut o6, &mut reach);
            check("q", &lane(&q, k), &o6);
            check("reach q", &lane(&r[0], k), &reach);
            $scalar::actuator_velocities(p, x, xd, &mut o6, &mut reach);
            check("q̇", &lane(&qd, k), &o6);
            check("reach q̇", &lane(&r[1], k), &reach);
            $scalar::actuator_accelerations(p, x, xd, xdd, &mut o6, &mut reach);
            check("q̈", &lane(&qdd, k), &o6);
            check("reach q̈", &lane(&r[2], k), &reach);
            $scalar::mass_matrix(p, x, &mut o36, &mut reach);
            check("M", &lane(&m, k), &o36);
            check("reach M", &lane(&r[3], k), &reach);
            $scalar::generalized_forces(p, x, xd, xdd, w, &mut o6, &mut reach);
            check("Q", &lane(&gf, k), &o6);
            check("reach Q", &lane(&r[4], k), &reach);
            let (mut q2, mut pw2, mut fs2) = ([0.0; 6], [0.0; 6], [0.0; 6]);
            $scalar::inverse_dynamics(
                p, x, xd, xdd, w, &mut q2, &mut o36, &mut pw2, &mut fs2, &mut reach,
            );
            check("inverse dynamics q", &lane(&iq, k), &q2);
            check("J", &lane(&j, k), &o36);
            check("W − W_ext", &lane(&pw, k), &pw2);
            check("f_s", &lane(&fs, k), &fs2);
            check("reach inverse dynamics", &lane(&r[5], k), &reach);
            let (mut qd2, mut qdd2, mut r2, mut s2) = ([0.0; 6], [0.0; 6], [0.0; 9], [0.0; 18]);
            $scalar::simulation_terms(
                p, x, xd, xdd, w, &mut q2, &mut qd2, &mut qdd2, &mut o36, &mut pw2, &mut fs2,
                &mut r2, &mut s2, &mut reach,
            );
            check("simulation terms q", &lane(&sq, k), &q2);
            check("simulation terms q̇", &lane(&sqd, k), &qd2);
            check("simulation terms q̈", &lane(&sqdd, k), &qdd2);
            check("simulation terms J", &lane(&sj, k), &o36);
            check("simulation terms W − W_ext", &lane(&spw, k), &pw2);
            check("simulation terms f_s", &lane(&sfs, k), &fs2);
            check("simulation terms R", &lane(&sr, k), &r2);
            check("simulation terms s", &lane(&ss, k), &s2);
            check("reach simulation terms", &lane(&r[6], k), &reach);
            let (mut w96, mut s18) = ([0.0; 96], [0.0; 18]);
            $scalar::regressor_terms(
                p, x, xd, xdd, &mut q2, &mut qd2, &mut o36, &mut w96, &mut s18, &mut reach,
            );
            check("regressor terms q", &lane(&yq, k), &q2);
            check("regressor terms q̇", &lane(&yqd, k), &qd2);
            check("regressor terms J", &lane(&yj, k), &o36);
            check("regressor terms ∂W/∂π", &lane(&yw, k), &w96);
            check("regressor terms ∂f_s/∂π", &lane(&ys, k), &s18);
            check("reach regressor terms", &lane(&yr, k), &reach);
        }
    }};
}

#[test]
fn batched_generated_functions_equal_the_scalar_ones_to_the_bit() {
    with_each_copy(batched_generated_functions_equal_the_scalar_ones);
}

fn batched_generated_functions_equal_the_scalar_ones() {
    let mut rng = Rng::new(4242);
    for _ in 0..100 {
        let p = random_params(&mut rng);
        for conv in [Convention::Rpy, Convention::Zxz] {
            let s: Vec<[[f64; 6]; 4]> = (0..LANES)
                .map(|_| {
                    [
                        pose(&mut rng, conv),
                        vector(&mut rng, 0.5),
                        vector(&mut rng, 2.0),
                        vector(&mut rng, 80.0),
                    ]
                })
                .collect();
            match conv {
                Convention::Rpy => same_bits!(rpy_lanes, rpy, &p, &s),
                Convention::Zxz => same_bits!(zxz_lanes, zxz, &p, &s),
            }
        }
    }
}

#[test]
fn a_batch_needs_one_output_per_state() {
    let robot = Robot::new(Params::default(), Convention::Rpy).unwrap();
    let x = [Vector6::new(0.0, 0.0, 0.3, 0.0, 0.0, 0.0); 3];
    let mut out = vec![Ok(Vector6::zeros()); 2];
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        robot.actuator_positions_batch(&x, &mut out);
    }));
    assert!(
        caught.is_err(),
        "a length mismatch must not be silently truncated"
    );
    let s = [State {
        x: x[0],
        xd: Vector6::zeros(),
    }; 3];
    let v3 = [Vector6::zeros(); 3];
    for (taus, out) in [(2, 3), (3, 2)] {
        let mut o = vec![Err(Error::NonFiniteResult); out];
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            robot.forward_dynamics_derivatives_batch(&s, &v3[..taus], &v3, &mut o);
        }));
        assert!(caught.is_err(), "{taus} forces, {out} outputs for 3 states");
    }
}
