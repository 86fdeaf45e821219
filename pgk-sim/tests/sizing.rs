//! The sizing metrics against direct computations on runs with known answers: a
//! sinusoidal actuator force at constant speed (closed forms for the RMS force, the work,
//! the time over capacity), a constant force (a static pose), and a real simulation that
//! saturates; and `sizing::Metrics`, fed in chunks of every size, against a plain
//! per-actuator computation, to the bit.

use nalgebra::Vector6;
use pgk_generated::{Convention, Robot};
use pgk_params::Params;
use pgk_sim::motion::{LawKind, MotionConfig, PathKind, State};
use pgk_sim::paper;
use pgk_sim::robot_file::RobotDescription;
use pgk_sim::simulate::{Sample, simulate};
use pgk_sim::sizing;

/// Tolerances, each with its reason.
/// The trapezoidal rule on a smooth periodic integrand over whole periods: spectrally
/// accurate, so rounding only (relative).
const PERIODIC_TOL: f64 = 1e-12;

/// Samples at `n` equal steps over `[0, t_end]` with `τ_i(t)`, `q̇_i(t)`, `q_i(t)` given.
fn samples(
    n: usize,
    t_end: f64,
    tau: impl Fn(usize, f64) -> f64,
    qd: impl Fn(usize, f64) -> f64,
    q: impl Fn(usize, f64) -> f64,
    capacity: f64,
) -> Vec<Sample> {
    (0..=n)
        .map(|k| {
            let t = t_end * k as f64 / n as f64;
            let tau = Vector6::from_fn(|i, _| tau(i, t));
            Sample {
                index: k,
                state: State {
                    t,
                    s: [0.0; 3],
                    x: Vector6::zeros(),
                    xd: Vector6::zeros(),
                    xdd: Vector6::zeros(),
                    wrench: Vector6::zeros(),
                },
                q: Vector6::from_fn(|i, _| q(i, t)),
                qd: Vector6::from_fn(|i, _| qd(i, t)),
                qdd: Vector6::zeros(),
                tau,
                rod_force: tau,
                capacity: Vector6::repeat(capacity),
                afi: tau.map(|x| 100.0 * (1.0 - x.abs() / capacity)),
                // 1/cond₂ = 0.5 + 0.25·|t/T − 0.5|: smallest, 0.5, at the middle.
                twist_jacobian: nalgebra::Matrix6::from_diagonal(&Vector6::new(
                    2.0,
                    2.0,
                    2.0,
                    2.0,
                    2.0,
                    2.0 * (0.5 + 0.25 * (t / t_end - 0.5).abs()),
                )),
                rotation: nalgebra::Matrix3::identity(),
                joints: [nalgebra::Vector3::zeros(); 6],
                deflection: f64::NAN,
                stiffness: f64::NAN,
            }
        })
        .collect()
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs().max(1.0),
        "{what}: got {got}, want {want}"
    );
}

#[test]
fn sinusoidal_force_at_constant_speed() {
    // τ_i = A_i sin(2πt/P) over two periods P = 0.5 s, q̇_i = v, capacity C = 400 N.
    let (period, t_end, v, c) = (0.5, 1.0, 0.2, 400.0);
    let amp = |i: usize| 300.0 + 50.0 * i as f64; // 300 … 550 N
    let w = 2.0 * std::f64::consts::PI / period;
    let params = Params::default();
    let s = samples(
        4000,
        t_end,
        |i, t| amp(i) * (w * t).sin(),
        |_, _| v,
        |_, t| 0.5 + 0.1 * t,
        c,
    );
    let z = sizing::of(&s, &params);
    for a in &z.actuators {
        let i = a.leg - 1;
        let amp = amp(i);
        close(a.peak_force, amp, 1e-6, "peak force");
        // The first peak is at P/4.
        close(a.peak_force_time, period / 4.0, 1e-3, "peak time");
        close(a.rms_force, amp / 2f64.sqrt(), PERIODIC_TOL, "RMS force");
        close(a.peak_speed, v, 1e-15, "peak speed");
        close(a.peak_power, amp * v, 1e-6, "peak power");
        // ∫ max(A v sin, 0) dt over two periods = 2·A·v·P/π; the kink at each zero makes
        // the trapezoid's error O(Δt²).
        close(
            a.positive_work,
            2.0 * amp * v * period / std::f64::consts::PI,
            1e-6,
            "positive work",
        );
        // |sin| > c/A for the fraction 1 − (2/π)·asin(c/A) of the time.
        let over = if amp > c {
            t_end * (1.0 - 2.0 / std::f64::consts::PI * (c / amp).asin())
        } else {
            0.0
        };
        // Linear interpolation between samples moves each crossing of ±C by at most
        // (Δt²/8)·max|τ''|/|τ'| ≤ (Δt²/8)·A·ω²/(A·ω·cos θ*) with sin θ* = C/A; eight
        // crossings in two periods.
        let dt = t_end / 4000.0;
        let cos = (1.0 - (c / amp).powi(2)).max(0.0).sqrt();
        let bound = if amp > c { dt * dt * w / cos } else { 0.0 };
        assert!(
            (a.time_over_capacity - over).abs() <= bound,
            "time over capacity: got {}, want {over} ± {bound}",
            a.time_over_capacity
        );
        close(a.min_afi, 100.0 * (1.0 - amp / c), 1e-6, "min AFI");
        assert_eq!(a.capacity, c);
        // q from 0.5 to 0.6 m in a stroke of [0.1, 1.6]: nearest end 0.4 m away, at t = 0.
        close(a.stroke_margin, 0.4, 1e-12, "stroke margin");
    }
    assert!(z.saturated, "amplitudes above 400 N saturate");
    assert_eq!(
        z.saturating().iter().map(|a| a.leg).collect::<Vec<_>>(),
        vec![6, 5, 4],
        "worst (longest) first: 550, 500, 450 N; leg 3 at 400 N only touches its capacity"
    );
    close(
        z.all_actuator_min_afi,
        100.0 * (1.0 - 550.0 / c),
        1e-6,
        "all-actuator AFI",
    );
    close(z.min_inverse_condition, 0.5, 1e-12, "min 1/cond");
}

#[test]
fn constant_force_of_a_static_pose() {
    // A pose held still: τ constant, q̇ = 0; below capacity nothing saturates.
    let params = Params::default();
    let s = samples(
        10,
        2.0,
        |i, _| -31.1 - i as f64,
        |_, _| 0.0,
        |_, _| 0.966,
        400.0,
    );
    let z = sizing::of(&s, &params);
    for a in &z.actuators {
        let f = 31.1 + (a.leg - 1) as f64;
        close(a.peak_force, f, 1e-15, "peak");
        assert_eq!(a.peak_force_time, 0.0, "the first sample holds the peak");
        close(a.rms_force, f, 1e-14, "RMS of a constant");
        assert_eq!(
            (a.peak_speed, a.peak_power, a.positive_work),
            (0.0, 0.0, 0.0)
        );
        assert_eq!(a.time_over_capacity, 0.0);
        // The nearer stroke end of [0.1, 1.6] m is the top.
        close(a.stroke_margin, 1.6 - 0.966, 1e-12, "stroke margin");
    }
    assert!(!z.saturated);
}

#[test]
fn time_over_capacity_is_exact_for_linear_force() {
    // τ from −600 to 600 N linearly over 1 s in one step: above 400 N for 1/6 s, below
    // −400 N for 1/6 s.
    let params = Params::default();
    let s = samples(
        1,
        1.0,
        |_, t| -600.0 + 1200.0 * t,
        |_, _| 1.0,
        |_, _| 0.5,
        400.0,
    );
    let z = sizing::of(&s, &params);
    close(
        z.actuators[0].time_over_capacity,
        1.0 / 3.0,
        1e-15,
        "two crossings",
    );
}

#[test]
fn a_saturating_simulation_reports_its_worst_actuator() {
    // The saturating example of docs/commands.md: curvilinear, λ = 45°, T = 0.5 s, F_c = 200 N
    // on the default robot reaches about 550 N against 400 N.
    let config = MotionConfig {
        path: Some(PathKind::Curvilinear),
        law: Some(LawKind::Quintic),
        period: Some(0.5),
        cutting_force: Some(200.0),
        tilt_deg: Some(45.0),
        ..MotionConfig::default()
    };
    let job = paper::job(&RobotDescription::default_robot(), "saturating", &config).expect("job");
    let run = simulate(&job.robot, &job.motion, "saturating").expect("run");
    let z = &run.sizing;
    assert!(z.saturated);
    let worst = z.saturating()[0];
    // Each metric against a direct computation on the run's own samples.
    let i = worst.leg - 1;
    let peak = run
        .samples
        .iter()
        .map(|s| s.tau[i].abs())
        .fold(0.0, f64::max);
    assert_eq!(worst.peak_force, peak);
    assert_eq!(
        run.max_abs_force().value,
        peak,
        "the worst actuator holds the run's peak"
    );
    let over_samples = run
        .samples
        .iter()
        .filter(|s| s.tau[i].abs() > 400.0)
        .count();
    let dt = run.motion.duration() / (run.motion.len() - 1) as f64;
    assert!(
        (worst.time_over_capacity - over_samples as f64 * dt).abs() <= 2.0 * dt,
        "time over capacity {} s vs {} samples of {dt} s",
        worst.time_over_capacity,
        over_samples
    );
    assert!(z.min_inverse_condition > 0.0 && z.min_inverse_condition < 1.0);
}

#[test]
fn inverse_condition_of_known_matrices() {
    use nalgebra::Matrix6;
    use pgk_sim::simulate::inverse_condition;
    assert_eq!(inverse_condition(&Matrix6::identity()), 1.0);
    let d = Matrix6::from_diagonal(&Vector6::new(1.0, 2.0, 4.0, 8.0, 0.5, 3.0));
    close(inverse_condition(&d), 0.5 / 8.0, 1e-15, "diagonal");
    assert_eq!(inverse_condition(&Matrix6::zeros()), 0.0);
}

#[test]
fn the_paper_runs_do_not_saturate_the_default_robot() {
    let robot = Robot::new(Params::default(), Convention::Rpy).expect("robot");
    assert_eq!(robot.params().max_force, [400.0; 6]);
    let figures = paper::run(&RobotDescription::default_robot()).expect("paper");
    for f in &figures {
        for r in &f.runs {
            assert!(!r.sizing.saturated, "{} {}", f.id, r.label);
            assert!(r.sizing.min_inverse_condition > 0.0);
        }
    }
}

/// The warm-started Jacobi of `pgk_sim::conditioning` against nalgebra's SVD: along
/// smooth sequences (warm) and on unrelated matrices (cold, then warm from an unrelated
/// one), conditioned from 1 to 10⁻¹⁰, and singular, zero and non-finite matrices.
#[test]
fn jacobi_inverse_condition_agrees_with_the_svd() {
    use nalgebra::Matrix6;
    use pgk_sim::conditioning::{Bound, Conditioning, bounds};
    use pgk_sim::simulate::inverse_condition;
    let mut rng = pgk_testkit::Rng::new(11);
    let mut worst: f64 = 0.0;
    let mut seq = Vec::new();
    for case in 0..200 {
        // A random orthogonal-ish mix with singular values spread over `decades`.
        let decades = f64::from(case % 11);
        let a = Matrix6::from_fn(|_, _| rng.signed(0.1, 1.0));
        let b = Matrix6::from_fn(|_, _| rng.signed(0.1, 1.0));
        let qa = a.qr().q();
        let qb = b.qr().q();
        let mut c = Conditioning::new();
        for step in 0..20 {
            let s = Matrix6::from_fn(|i, j| {
                if i == j {
                    10f64.powf(-decades * i as f64 / 5.0) * (1.0 + 0.01 * f64::from(step))
                } else {
                    0.0
                }
            });
            let bend = Matrix6::from_fn(|i, j| 1e-3 * f64::from(step) * ((i + 2 * j) as f64).sin());
            let j = qa * s * qb.transpose() + bend * 10f64.powf(-decades);
            let exact = inverse_condition(&j);
            let got = c.inverse_condition(&j);
            // Both are accurate to a few ulps of σ_max in σ_min: relative to σ_min/σ_max
            // that is about 1e-15·cond.
            let tol = 1e-13 * exact + 4e-15;
            worst = worst.max((got - exact).abs() / exact.max(1e-300));
            assert!(
                (got - exact).abs() <= tol,
                "case {case} step {step}: {got} vs {exact}"
            );
            seq.push(j);
        }
        // The bounds hold (these sequences change by about 4 % per chain step, so most
        // samples restart: `bounds_along_the_paper_runs` has the brackets).
        let refs: Vec<&Matrix6<f64>> = seq.iter().collect();
        for (step, (b, j)) in bounds(&refs).into_iter().zip(&seq).enumerate() {
            let exact = inverse_condition(j);
            match b {
                Bound::Exact(v) => assert_eq!(v, Conditioning::new().inverse_condition(j)),
                Bound::Bracket { lo, .. } => {
                    assert!(lo <= exact, "case {case} step {step}: {lo} > {exact}");
                }
            }
        }
        // The run's minimum, pruned by the bounds, is the minimum of the exact values.
        let exact = seq
            .iter()
            .map(inverse_condition)
            .fold(f64::INFINITY, f64::min);
        let got = pgk_sim::conditioning::min_inverse_condition(&seq);
        assert!(
            (got - exact).abs() <= 1e-13 * exact + 4e-15,
            "case {case}: {got} vs {exact}"
        );
        seq.clear();
    }
    assert!(worst < 1e-5, "{worst}");
    // Along the paper's runs: the sizing's minimum is the smallest exact value.
    for fig in
        pgk_sim::paper::run(&pgk_sim::robot_file::RobotDescription::default_robot()).expect("runs")
    {
        for run in fig.runs {
            let exact = run
                .samples
                .iter()
                .map(|s| inverse_condition(&s.twist_jacobian))
                .fold(f64::INFINITY, f64::min);
            let got = run.sizing.min_inverse_condition;
            assert!(
                (got - exact).abs() <= 1e-13 * exact,
                "{}: {got} vs {exact}",
                run.label
            );
        }
    }
    let mut c = Conditioning::new();
    assert_eq!(c.inverse_condition(&Matrix6::identity()), 1.0);
    assert_eq!(c.inverse_condition(&Matrix6::zeros()), 0.0);
    let mut rank5 = Matrix6::identity();
    rank5[(3, 3)] = 0.0;
    assert_eq!(c.inverse_condition(&rank5), 0.0);
    assert_eq!(c.inverse_condition(&Matrix6::repeat(f64::NAN)), 0.0);
    assert_eq!(
        c.inverse_condition(&Matrix6::identity()),
        1.0,
        "recovers after NaN"
    );
}

/// `pgk_sim::conditioning::bounds` along the paper's runs (smooth, as studies are): every
/// lower bound holds against nalgebra's SVD, nearly every sample is bracketed rather than
/// computed exactly, the estimates are close, and the candidates ruled out by `spared`
/// are above the run's minimum.
#[test]
fn bounds_along_the_paper_runs() {
    use nalgebra::Matrix6;
    use pgk_sim::conditioning::{Bound, Candidate, bounds, spared};
    use pgk_sim::simulate::inverse_condition;
    let (mut samples, mut brackets, mut ruled_out, mut runs) = (0, 0, 0, 0);
    let (mut errors, mut looseness) = (Vec::new(), Vec::new());
    for fig in
        pgk_sim::paper::run(&pgk_sim::robot_file::RobotDescription::default_robot()).expect("runs")
    {
        for run in fig.runs {
            runs += 1;
            let js: Vec<&Matrix6<f64>> = run.samples.iter().map(|s| &s.twist_jacobian).collect();
            let exact: Vec<f64> = js.iter().map(|j| inverse_condition(j)).collect();
            let least = exact.iter().copied().fold(f64::INFINITY, f64::min);
            for (k, b) in bounds(&js).into_iter().enumerate() {
                samples += 1;
                let Bound::Bracket { lo, hi, rho } = b else {
                    continue;
                };
                brackets += 1;
                assert!(lo <= exact[k], "{} {k}: {lo} > {}", run.label, exact[k]);
                looseness.push((exact[k] - lo) / exact[k]);
                errors.push((hi - exact[k]).abs() / exact[k]);
                let candidate = [Candidate { j: js[k], rho, hi }];
                if spared(&candidate, least)[0] {
                    ruled_out += 1;
                    assert!(exact[k] > least, "{} {k}", run.label);
                }
            }
        }
    }
    errors.sort_by(f64::total_cmp);
    looseness.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    let loose = looseness[looseness.len() / 2];
    eprintln!(
        "{brackets} of {samples} bracketed, {ruled_out} ruled out at the minimum; median estimate error {median:e}, median looseness {loose:e}, largest {:e}",
        looseness[looseness.len() - 1]
    );
    assert!(loose < 2e-3, "median looseness {loose:e}");
    // One exact value per run (its first sample, shared by the chains) and a few restarts.
    assert!(
        samples - brackets < runs + runs / 2,
        "{} exact values over {runs} runs",
        samples - brackets
    );
    assert!(median < 1e-10, "median estimate error {median:e}");
    assert!(
        ruled_out * 2 > brackets,
        "{ruled_out} of {brackets} ruled out"
    );
}

/// One actuator's metrics the plain way, a sample at a time with branches: the oracle of
/// `sizing::Metrics`, which takes two legs side by side without branches.
fn plain(leg: usize, params: &Params, points: &[sizing::LegPoints]) -> sizing::ActuatorSizing {
    let positive = |a: f64, b: f64| match (a > 0.0, b > 0.0) {
        (true, true) => 1.0,
        (false, false) => 0.0,
        (true, false) => a / (a - b),
        (false, true) => b / (b - a),
    };
    let [q_min, q_max] = params.stroke[leg];
    let mut z = sizing::ActuatorSizing {
        leg: leg + 1,
        peak_force: f64::NEG_INFINITY,
        capacity: params.max_force[leg],
        min_afi: f64::INFINITY,
        peak_speed: f64::NEG_INFINITY,
        peak_power: f64::NEG_INFINITY,
        positive_work: -0.0,
        time_over_capacity: -0.0,
        stroke_margin: f64::INFINITY,
        rod_force_min: f64::INFINITY,
        rod_force_max: f64::NEG_INFINITY,
        ..sizing::ActuatorSizing::default()
    };
    let mut square = -0.0;
    for (k, p) in points.iter().enumerate() {
        let (tau, qd, c) = (p.tau[leg], p.qd[leg], p.capacity[leg]);
        if tau.abs() > z.peak_force {
            (z.peak_force, z.peak_force_time, z.capacity) = (tau.abs(), p.t, c);
        }
        if -p.afi[leg] > -z.min_afi {
            (z.min_afi, z.min_afi_time) = (p.afi[leg], p.t);
        }
        z.peak_speed = if qd.abs() > z.peak_speed {
            qd.abs()
        } else {
            z.peak_speed
        };
        z.peak_power = if (tau * qd).abs() > z.peak_power {
            (tau * qd).abs()
        } else {
            z.peak_power
        };
        if k > 0 {
            let o = &points[k - 1];
            let (pt, pq, pc, dt) = (o.tau[leg], o.qd[leg], o.capacity[leg], p.t - o.t);
            square += 0.5 * (pt * pt + tau * tau) * dt;
            z.positive_work += 0.5 * ((pt * pq).max(0.0) + (tau * qd).max(0.0)) * dt;
            z.time_over_capacity +=
                dt * (positive(pt - pc, tau - c) + positive(-pt - pc, -tau - c));
        }
        let q = p.q[leg];
        z.stroke_margin = z.stroke_margin.min((q - q_min).min(q_max - q));
        z.rod_force_min = z.rod_force_min.min(p.rod_force[leg]);
        z.rod_force_max = z.rod_force_max.max(p.rod_force[leg]);
    }
    let duration = points.last().map_or(f64::NAN, |l| l.t - points[0].t);
    z.rms_force = (square / duration).sqrt();
    z
}

#[test]
fn metrics_in_chunks_are_the_plain_ones_to_the_bit() {
    let params = Params::default();
    // Forces that cross ± the capacity (and a speed-dependent capacity), ties of the
    // peak and of the index, zero speeds, a NaN force and a capacity of zero.
    let n = 300;
    let points: Vec<sizing::LegPoints> = (0..n)
        .map(|k| {
            let t = 0.01 * k as f64;
            let leg = |f: &dyn Fn(f64) -> f64| core::array::from_fn(|i| f(i as f64));
            let tau: [f64; 6] = leg(&|i| {
                if i == 5.0 && k == 77 {
                    f64::NAN
                } else if i == 4.0 {
                    (300.0 * (3.0 * t).sin()).round().clamp(-250.0, 250.0)
                } else {
                    (500.0 + 200.0 * i) * (t * (1.0 + i)).sin()
                }
            });
            let qd: [f64; 6] = leg(&|i| if k % 7 == 0 { 0.0 } else { (t + i).cos() });
            let capacity: [f64; 6] = leg(&|i| {
                if i == 3.0 && k > 250 {
                    0.0
                } else {
                    600.0 - 50.0 * qd[i as usize].abs()
                }
            });
            sizing::LegPoints {
                t,
                q: leg(&|i| 0.3 + 0.2 * (t - i).sin()),
                qd,
                tau,
                rod_force: leg(&|i| -tau[i as usize] * 1.1),
                capacity,
                afi: core::array::from_fn(|i| pgk_params::force_index(tau[i], capacity[i])),
            }
        })
        .collect();
    let want: [sizing::ActuatorSizing; 6] = core::array::from_fn(|i| plain(i, &params, &points));
    assert!(want.iter().any(|a| a.time_over_capacity > 0.1), "{want:?}");
    let whole = sizing::actuators(&params, n, |k| points[k]);
    assert_eq!(format!("{whole:?}"), format!("{want:?}"));
    for chunk in [1, 2, 3, 4, 7, 128, 299] {
        let mut m = sizing::Metrics::new(&params);
        for c in points.chunks(chunk) {
            m.extend(c.len(), |k| c[k]);
        }
        assert_eq!(
            format!("{:?}", m.finish()),
            format!("{want:?}"),
            "chunks of {chunk}"
        );
    }
}
