//! Identification end to end on synthetic measurements (docs/identification.md, whose
//! numbers this test prints): a robot perturbed from the default (masses, inertia,
//! rotors, rods, friction on) runs a Fourier excitation; its forces, with Gaussian noise
//! at 0.1 % of each actuator's peak, are identified with the default robot's file as the
//! starting point; a second, held-back excitation validates. The acceptance criterion of
//! docs/identification.md: validation RMS within 1 % of each actuator's range, every base
//! parameter with %σ < 10 % within 3σ of its true value, friction within 5 %. Also the
//! command's refusals: too few samples, unexcited parameters, bad rows.

#![allow(clippy::unwrap_used, clippy::needless_range_loop, missing_docs)]

use std::fmt::Write as _;
use std::process::Command;

use pgk_generated::standard::{self, STANDARD, index};
use pgk_generated::{Convention, Params, Robot, Vector6};
use pgk_sim::identify::{self, base_parameters};
use pgk_testkit::Rng;

/// The perturbed robot: the default with every inertial parameter moved and friction on.
fn true_robot() -> Params {
    let mut p = Params {
        platform_mass: 8.6,
        inertia: [0.27, 0.24, 0.48],
        payload_mass: 2.3,
        ..Params::default()
    };
    for i in 0..6 {
        p.slider_mass[i] = 1.5 + 0.05 * i as f64;
        p.rotor_mass[i] = 3.0 + 0.2 * i as f64;
        p.rod_mass[i] = 0.35 + 0.01 * i as f64;
        p.viscous[i] = 20.0 + i as f64;
        p.coulomb[i] = 5.0 + 0.5 * i as f64;
    }
    p
}

/// A Fourier excitation about the home pose (0, 0, 0.5, 0, 0, 0): per coordinate five
/// harmonics of 0.4 Hz with amplitudes falling as 1/l (±0.05 m, ±0.1 rad in all), phases
/// from `seed`; sampled at 500 Hz for `seconds`, with exact rates.
fn excitation(seed: u64, seconds: f64) -> Vec<[[f64; 6]; 3]> {
    let mut rng = Rng::new(seed);
    let w0 = 2.0 * std::f64::consts::PI * 0.4;
    let coef: Vec<[(f64, f64); 5]> = (0..6)
        .map(|k| {
            let amp = if k < 3 { 0.05 } else { 0.1 } / 2.28;
            core::array::from_fn(|l| {
                (
                    amp / (l + 1) as f64 * rng.range(0.5, 1.0),
                    rng.range(0.0, std::f64::consts::TAU),
                )
            })
        })
        .collect();
    let n = (seconds * 500.0) as usize + 1;
    (0..n)
        .map(|s| {
            let t = s as f64 / 500.0;
            let mut st = [[0.0; 6]; 3];
            st[0][2] = 0.5;
            for k in 0..6 {
                for (l, &(a, ph)) in coef[k].iter().enumerate() {
                    let w = w0 * (l + 1) as f64;
                    st[0][k] += a * (w * t + ph).sin();
                    st[1][k] += a * w * (w * t + ph).cos();
                    st[2][k] -= a * w * w * (w * t + ph).sin();
                }
            }
            st
        })
        .collect()
}

/// The measurement file of `states` on `p`'s robot: t, x, xd, xdd, τ (rigid forces plus
/// friction, plus noise of 0.1 % of each actuator's peak).
fn measurements(
    p: &Params,
    states: &[[[f64; 6]; 3]],
    seed: u64,
    rates: bool,
) -> (String, Vec<[f64; 6]>) {
    let robot = Robot::new(*p, Convention::Rpy).unwrap();
    let zero = Vector6::zeros();
    let tau: Vec<[f64; 6]> = states
        .iter()
        .map(|s| {
            let (x, xd, xdd) = (s[0].into(), s[1].into(), s[2].into());
            let t = robot.actuator_forces_rigid(&x, &xd, &xdd, &zero).unwrap();
            let qd = robot.actuator_velocities(&x, &xd).unwrap();
            core::array::from_fn(|i| t[i] + p.friction(i, qd[i]))
        })
        .collect();
    let peak: [f64; 6] =
        core::array::from_fn(|i| tau.iter().map(|t| t[i].abs()).fold(0.0, f64::max));
    let mut rng = Rng::new(seed);
    let mut gauss = || {
        let (u, v) = (rng.unit().max(1e-300), rng.unit());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    };
    let mut text = String::from("t,x1,x2,x3,x4,x5,x6");
    if rates {
        text.push_str(",xd1,xd2,xd3,xd4,xd5,xd6,xdd1,xdd2,xdd3,xdd4,xdd5,xdd6");
    }
    text.push_str(",tau1,tau2,tau3,tau4,tau5,tau6\n");
    let mut noisy = Vec::with_capacity(tau.len());
    for (k, s) in states.iter().enumerate() {
        let _ = write!(text, "{:?}", k as f64 / 500.0);
        let groups: &[usize] = if rates { &[0, 1, 2] } else { &[0] };
        for &g in groups {
            for v in s[g] {
                let _ = write!(text, ",{v:?}");
            }
        }
        let m: [f64; 6] = core::array::from_fn(|i| tau[k][i] + 1e-3 * peak[i] * gauss());
        for v in m {
            let _ = write!(text, ",{v:?}");
        }
        text.push('\n');
        noisy.push(m);
    }
    (text, noisy)
}

#[test]
fn synthetic_identification_meets_the_acceptance_criterion() {
    let truth = true_robot();
    let nominal = Robot::new(Params::default(), Convention::Rpy).unwrap();
    let base = base_parameters(&nominal, &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0]).unwrap();
    println!("n_b = {} of {STANDARD}", base.len());
    let (text, _) = measurements(&truth, &excitation(1, 30.0), 11, true);
    let data = identify::data::parse(&text, "run.csv").unwrap();
    let id = identify::identify(&nominal, &base, &data).unwrap();
    let (vtext, _) = measurements(&truth, &excitation(2, 10.0), 12, true);
    let vdata = identify::data::parse(&vtext, "validate.csv").unwrap();
    let predicted = identify::predict(&nominal, &base, &id.wls.values, &vdata).unwrap();
    let rms = identify::rms_error(&vdata.tau, &predicted);
    let pi = standard::from_params(&truth);
    let true_base = base.values(&pi);
    println!("samples {}, cond(W) {:.3e}", data.len(), id.condition);
    for i in 0..6 {
        let (lo, hi) = vdata
            .tau
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                (a.min(t[i]), b.max(t[i]))
            });
        let pct = 100.0 * rms[i] / (hi - lo);
        println!(
            "actuator {}: residual RMS {:.4} N, validation RMS {:.4} N = {:.3} % of range {:.1} N",
            i + 1,
            id.wls.residual_rms[i],
            rms[i],
            pct,
            hi - lo
        );
        assert!(
            pct <= 1.0,
            "actuator {}: validation RMS {pct} % of range",
            i + 1
        );
    }
    for b in 0..base.len() {
        let (v, s, t) = (id.wls.values[b], id.wls.std[b], true_base[b]);
        let rel = 100.0 * s / v.abs();
        println!(
            "{:>3} {:<28} true {:>12.6} estimate {:>12.6} std {:.2e} %σ {:>8.3}",
            b + 1,
            base.expression(b),
            t,
            v,
            s,
            rel
        );
        if rel < 10.0 {
            assert!(
                (v - t).abs() <= 3.0 * s,
                "{}: {v} is not within 3σ = {} of {t}",
                base.expression(b),
                3.0 * s
            );
        }
        let k = base.terms[b][0].0;
        if (index::VISCOUS..index::OFFSET).contains(&k) {
            assert_eq!(
                base.terms[b].len(),
                1,
                "friction is a base parameter on its own"
            );
            assert!(
                (v - t).abs() <= 0.05 * t.abs(),
                "{}: {v} against {t}",
                base.expression(b)
            );
        }
    }
}

#[test]
fn rates_from_the_differentiator_identify_too() {
    // Positions only: the Savitzky–Golay rates (their bias on a 2 Hz harmonic at 500 Hz
    // sampling is far below the noise); friction still within 5 %.
    let truth = true_robot();
    let nominal = Robot::new(Params::default(), Convention::Rpy).unwrap();
    let base = base_parameters(&nominal, &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0]).unwrap();
    let (text, _) = measurements(&truth, &excitation(1, 30.0), 11, false);
    let data = identify::data::parse(&text, "run.csv").unwrap();
    assert!(!data.rates_given);
    let id = identify::identify(&nominal, &base, &data).unwrap();
    let true_base = base.values(&standard::from_params(&truth));
    for b in 0..base.len() {
        let k = base.terms[b][0].0;
        if (index::VISCOUS..index::OFFSET).contains(&k) {
            let (v, t) = (id.wls.values[b], true_base[b]);
            assert!(
                (v - t).abs() <= 0.05 * t.abs(),
                "{}: {v} against {t}",
                base.expression(b)
            );
        }
    }
}

#[test]
fn actuator_positions_give_the_poses_by_forward_kinematics() {
    // The same measurements with q1..q6 (the legs' positions at each pose) in place of
    // x1..x6: the poses come back by forward kinematics, each from the one before.
    let nominal = Robot::new(Params::default(), Convention::Rpy).unwrap();
    let home = [0.0, 0.0, 0.5, 0.0, 0.0, 0.0];
    let (text, _) = measurements(&true_robot(), &excitation(3, 2.0), 5, true);
    let poses = identify::data::parse(&text, "x.csv").unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let mut q_text = header.replacen("t,x1,x2,x3,x4,x5,x6,", "t,q1,q2,q3,q4,q5,q6,", 1);
    q_text.push('\n');
    for (line, x) in lines.zip(&poses.x) {
        let q = nominal.actuator_positions(&Vector6::from(*x)).unwrap();
        let cells: Vec<&str> = line.split(',').collect();
        let mut row = vec![cells[0].to_owned()];
        row.extend(q.iter().map(|v| format!("{v:e}")));
        row.extend(cells[7..].iter().map(|c| (*c).to_owned()));
        q_text.push_str(&row.join(","));
        q_text.push('\n');
    }
    assert!(
        q_text.starts_with("t,q1,q2,q3,q4,q5,q6,xd1"),
        "{}",
        &q_text[..60]
    );
    let kinematics = identify::data::Kinematics {
        robot: &nominal,
        start: &home,
    };
    let from_q = identify::data::parse_with(&q_text, "q.csv", Some(kinematics)).unwrap();
    assert!(from_q.poses_from_actuators && !poses.poses_from_actuators);
    let worst = poses
        .x
        .iter()
        .zip(&from_q.x)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "poses from q differ by {worst:e}");
    assert_eq!(from_q.tau, poses.tau);
    // Without the robot, and with both kinds of columns, the file is refused.
    let e = identify::data::parse(&q_text, "q.csv")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("q.csv: line 1: actuator positions q1..q6 need the robot"),
        "{e}"
    );
    let both = q_text.replacen("t,q1,", "t,x1,q1,", 1);
    let mut rows = both.lines();
    let mut bad = format!("{}\n", rows.next().unwrap());
    for r in rows {
        let (t, rest) = r.split_once(',').unwrap();
        bad.push_str(&format!("{t},0,{rest}\n"));
    }
    let e = identify::data::parse_with(&bad, "both.csv", Some(kinematics))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("both poses x1..x6 and actuator positions q1..q6"),
        "{e}"
    );
    // A leg position no pose reaches is refused on its line.
    let mut rows: Vec<String> = q_text.lines().map(str::to_owned).collect();
    let cells: Vec<String> = rows[4].split(',').map(str::to_owned).collect();
    rows[4] = format!("{},9.0,{}", cells[0], cells[2..].join(","));
    let e = identify::data::parse_with(&rows.join("\n"), "far.csv", Some(kinematics))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("far.csv: line 5: forward kinematics of q1..q6:"),
        "{e}"
    );
}

#[test]
fn bad_data_is_refused_naming_what() {
    let nominal = Robot::new(Params::default(), Convention::Rpy).unwrap();
    let base = base_parameters(&nominal, &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0]).unwrap();
    // A motion of P along X alone leaves most parameters unexcited.
    let states: Vec<[[f64; 6]; 3]> = (0..200)
        .map(|k| {
            let t = k as f64 / 100.0;
            let mut s = [[0.0; 6]; 3];
            s[0][2] = 0.5;
            s[0][0] = 0.05 * t.sin();
            s[1][0] = 0.05 * t.cos();
            s[2][0] = -0.05 * t.sin();
            s
        })
        .collect();
    let (text, _) = measurements(&Params::default(), &states, 3, true);
    let data = identify::data::parse(&text, "line.csv").unwrap();
    let e = identify::identify(&nominal, &base, &data)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("do not excite the base parameters") && e.contains("Ixx"),
        "{e}"
    );
    // Too few samples for the unknowns.
    let short: String = text.lines().take(9).map(|l| format!("{l}\n")).collect();
    let data = identify::data::parse(&short, "short.csv").unwrap();
    let e = identify::identify(&nominal, &base, &data)
        .unwrap_err()
        .to_string();
    assert!(e.contains("short.csv: 8 samples give 48 equations"), "{e}");
    // Rows refused with their line.
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines[5] = lines[5].replacen(&lines[5].split(',').nth(1).unwrap().to_owned(), "nan", 1);
    let e = identify::data::parse(&lines.join("\n"), "nan.csv")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("nan.csv: line 6, column 2 (`x1`)") && e.contains("not finite"),
        "{e}"
    );
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines.swap(7, 8);
    let e = identify::data::parse(&lines.join("\n"), "order.csv")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("order.csv: line 9: t = ") && e.contains("is not after"),
        "{e}"
    );
}

#[test]
fn the_command_prints_the_base_parameters_and_identifies() {
    let pgk = env!("CARGO_BIN_EXE_pgk");
    let out = Command::new(pgk)
        .args(["identify", "--base", "--robot", "robots/default.toml"])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{text}");
    assert!(
        text.contains("m + m_p\n")
            && text.contains("m_r1 + m_s1\n")
            && text.contains("f_01 + 9.81·m_s1\n"),
        "{text}"
    );
    let dir = tempfile::tempdir().unwrap();
    let (run, _) = measurements(&true_robot(), &excitation(1, 12.0), 11, true);
    let (val, _) = measurements(&true_robot(), &excitation(2, 4.0), 12, true);
    std::fs::write(dir.path().join("run.csv"), run).unwrap();
    std::fs::write(dir.path().join("validate.csv"), val).unwrap();
    let res = dir.path().join("res");
    let out = Command::new(pgk)
        .args(["identify", "--robot", "robots/default.toml", "--data"])
        .arg(dir.path().join("run.csv"))
        .arg("--validate")
        .arg(dir.path().join("validate.csv"))
        .arg("--out")
        .arg(&res)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(res.join("summary.json")).unwrap()).unwrap();
    let b = &summary["base_parameters"][0];
    for key in ["name", "expression", "value", "std", "rel_std_percent"] {
        assert!(b.get(key).is_some(), "base_parameters[0].{key}");
    }
    assert!(summary["condition_number"].as_f64().unwrap() > 1.0);
    assert_eq!(summary["residual_rms_N"].as_array().unwrap().len(), 6);
    assert_eq!(summary["validation"]["rms_N"].as_array().unwrap().len(), 6);
    let toml = std::fs::read_to_string(res.join("identified.toml")).unwrap();
    let robot = pgk_sim::robot_file::parse(&toml, "identified.toml").unwrap();
    assert!(
        (robot.design.viscous[0] - 20.0).abs() < 1.0,
        "{:?}",
        robot.design.viscous
    );
    for f in [
        "forces.svg",
        "forces.png",
        "residuals.svg",
        "rel_std.svg",
        "validation.svg",
    ] {
        assert!(res.join(f).is_file(), "{f}");
    }
}
