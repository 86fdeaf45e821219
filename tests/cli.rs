//! The `pgk` binary: eval's JSON, one-line errors without panics, generate, simulate and
//! a full `pgk paper` run into a temporary directory.

use std::path::Path;
use std::process::{Command, Output};

fn pgk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .output()
        .expect("the pgk binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exits non-zero with exactly one line on stderr, `error: …`, and no panic.
fn assert_one_line_error(o: &Output, wanted: &[&str]) {
    let err = stderr(o);
    assert!(!o.status.success(), "succeeded; stderr {err:?}");
    assert_eq!(err.lines().count(), 1, "not one line: {err:?}");
    assert!(err.starts_with("error: "), "{err:?}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err:?}"
    );
    for w in wanted {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).expect("valid JSON")
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

#[test]
fn eval_prints_every_key() {
    let o = pgk(&["eval", "--pose", "0,0,0.3,0,0,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&stdout(&o));
    let keys = [
        "q",
        "qd",
        "qdd",
        "inverse_jacobian",
        "mass_matrix",
        "coriolis_matrix",
        "coriolis_vector",
        "gravity",
        "generalized_forces",
        "actuator_forces",
        "friction",
        "actuator_forces_rigid",
        "afi",
        "angular_velocity",
        "angular_acceleration",
        "stiffness_matrix",
        "deflection",
        "min_translational_stiffness_N_per_m",
    ];
    let obj = v.as_object().expect("an object");
    for k in keys {
        assert!(obj.contains_key(k), "missing {k}");
    }
    assert_eq!(obj.len(), keys.len());
    for q in numbers(&v["q"]) {
        assert!((q - 0.966).abs() < 5e-4, "q = {q}");
    }
    for t in numbers(&v["actuator_forces"]) {
        assert!((t - 31.1).abs() < 0.05, "τ = {t}");
    }
    for m in ["inverse_jacobian", "mass_matrix", "coriolis_matrix"] {
        let rows = v[m].as_array().expect("rows");
        assert_eq!(rows.len(), 6, "{m}");
        assert!(rows.iter().all(|r| numbers(r).len() == 6), "{m}");
    }
    // Row i of the inverse Jacobian is leg i: vertical guides give ∂q_i/∂Z = 1.
    for row in v["inverse_jacobian"].as_array().expect("rows") {
        assert!((numbers(row)[2] - 1.0).abs() < 1e-12);
    }
    assert_eq!(numbers(&v["angular_velocity"]).len(), 3);
    // docs/model.md section 12: K symmetric, no wrench no deflection, and P stiffest
    // along Z with vertical guides.
    let k: Vec<Vec<f64>> = v["stiffness_matrix"]
        .as_array()
        .expect("rows")
        .iter()
        .map(numbers)
        .collect();
    assert_eq!(k.len(), 6);
    for i in 0..6 {
        for j in 0..6 {
            assert!((k[i][j] - k[j][i]).abs() <= 1e-9 * k[i][i].abs().max(k[j][j].abs()));
        }
    }
    assert!(numbers(&v["deflection"]).iter().all(|&d| d == 0.0));
    let k_min = v["min_translational_stiffness_N_per_m"]
        .as_f64()
        .expect("k_min");
    assert!(
        k_min > 0.0 && k_min < k[2][2],
        "{k_min} against K_zz {}",
        k[2][2]
    );
    let o = pgk(&[
        "eval",
        "--pose",
        "0,0,0.3,0,0,0",
        "--wrench",
        "0,0,-100,0,0,0",
    ]);
    let d = numbers(&json(&stdout(&o))["deflection"]);
    assert!(d[2] < 0.0 && d[2] > -1e-5, "δZ = {}", d[2]);
}

/// `--derivatives` adds the six 6×6 derivatives (docs/model.md section 14), equal to the
/// checked API's at the same state, and nothing else changes.
#[test]
fn eval_derivatives_are_the_apis() {
    let args = [
        "eval",
        "--pose",
        "0.01,-0.02,0.35,0.05,-0.03,0.02",
        "--vel",
        "0.1,0,0.05,0,0.5,0",
        "--acc",
        "0,0,-1,0.2,0,0",
        "--wrench",
        "10,0,-5,0,0,1",
    ];
    let plain = json(&stdout(&pgk(&args)));
    let o = pgk(&[&args[..], &["--derivatives"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&stdout(&o));
    let robot = pgk_generated::Robot::new(
        pgk_generated::Params::default(),
        pgk_generated::Convention::Rpy,
    )
    .unwrap();
    let x = nalgebra::Vector6::new(0.01, -0.02, 0.35, 0.05, -0.03, 0.02);
    let xd = nalgebra::Vector6::new(0.1, 0.0, 0.05, 0.0, 0.5, 0.0);
    let xdd = nalgebra::Vector6::new(0.0, 0.0, -1.0, 0.2, 0.0, 0.0);
    let w = nalgebra::Vector6::new(10.0, 0.0, -5.0, 0.0, 0.0, 1.0);
    let inv = robot
        .inverse_dynamics_derivatives(&x, &xd, &xdd, &w)
        .unwrap();
    let state = pgk_generated::State { x, xd };
    let fwd = robot
        .forward_dynamics_derivatives_with_friction(&state, &inv.tau, &w)
        .unwrap();
    let keys = [
        ("d_actuator_forces_d_pose", inv.d_pose),
        ("d_actuator_forces_d_vel", inv.d_vel),
        ("d_actuator_forces_d_acc", inv.d_acc),
        ("d_acc_d_pose", fwd.d_pose),
        ("d_acc_d_vel", fwd.d_vel),
        ("d_acc_d_force", fwd.d_force),
    ];
    for (key, m) in keys {
        let rows = v[key].as_array().unwrap_or_else(|| panic!("{key}"));
        assert_eq!(rows.len(), 6, "{key}");
        for (i, row) in rows.iter().enumerate() {
            // serde_json's reader (without its float_roundtrip feature) may be an ulp off
            // the shortest decimal the command printed.
            for (j, got) in numbers(row).into_iter().enumerate() {
                let want = m[(i, j)];
                assert!(
                    (got - want).abs() <= 2.0 * f64::EPSILON * want.abs(),
                    "{key}[{i}][{j}]: printed {got}, API {want}"
                );
            }
        }
        assert!(m.iter().any(|e| *e != 0.0), "{key} is zero");
    }
    let (mut with, plain) = (v.as_object().unwrap().clone(), plain.as_object().unwrap());
    for (key, _) in keys {
        with.remove(key);
    }
    assert_eq!(&with, plain);
}

#[test]
fn eval_with_rates_and_a_wrench() {
    let o = pgk(&[
        "eval",
        "--convention",
        "zxz",
        "--pose",
        "0.01,-0.02,0.35,0.1,0.2,0.3",
        "--vel",
        "0.1,0,0,0,0.5,0",
        "--acc",
        "0,0,-1,0,0,0",
        "--wrench",
        "10,0,-5,0,0,1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&stdout(&o));
    assert!(numbers(&v["qd"]).iter().any(|x| x.abs() > 1e-6));
    assert!(
        numbers(&v["angular_velocity"])
            .iter()
            .any(|x| x.abs() > 1e-6)
    );
}

#[test]
fn bad_input_is_one_line_without_a_panic() {
    assert_one_line_error(&pgk(&["eval", "--bogus"]), &["--bogus"]);
    assert_one_line_error(&pgk(&["eval", "--pose", "0,0,0.3"]), &["--pose", "6"]);
    assert_one_line_error(&pgk(&["eval", "--pose", "0,0,x,0,0,0"]), &["not a number"]);
    assert_one_line_error(&pgk(&["paper"]), &["--out"]);
    assert_one_line_error(&pgk(&["frobnicate"]), &["frobnicate"]);
    assert_one_line_error(
        &pgk(&["eval", "--pose", "0,0,3,0,0,0"]),
        &["actuator 1", "stroke"],
    );
    assert_one_line_error(
        &pgk(&["eval", "--pose", "2,0,0.3,0,0,0"]),
        &["cannot reach"],
    );
    assert_one_line_error(
        &pgk(&["eval", "--convention", "zxz", "--pose", "0,0,0.3,0,0,0"]),
        &["zxz"],
    );
    assert_one_line_error(
        &pgk(&[
            "eval",
            "--robot",
            "/nonexistent.toml",
            "--pose",
            "0,0,0.3,0,0,0",
        ]),
        &["/nonexistent.toml"],
    );
    let dir = tempfile::tempdir().expect("temp dir");
    assert_one_line_error(
        &pgk(&[
            "simulate",
            "--period",
            "0",
            "--out",
            &dir.path().display().to_string(),
        ]),
        &["period"],
    );
    assert_one_line_error(
        &pgk(&[
            "simulate",
            "--length",
            "2",
            "--out",
            &dir.path().display().to_string(),
        ]),
        &["sample"],
    );
}

#[test]
fn a_bad_robot_file_names_key_and_leg() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("x.toml");
    let text = pgk_sim::robot_file::DEFAULT_TOML.replacen(
        "stroke = [0.1, 1.6]",
        "stroke = [[0.1, 1.6], [0.1, 1.6], [1.6, 0.1], [0.1, 1.6], [0.1, 1.6], [0.1, 1.6]]",
        1,
    );
    std::fs::write(&path, text).expect("write");
    let p = path.display().to_string();
    let o = pgk(&["eval", "--robot", &p, "--pose", "0,0,0.3,0,0,0"]);
    assert_one_line_error(
        &o,
        &[&p, "key `guide.stroke`: leg 3: q_min must be < q_max"],
    );
}

#[test]
fn help_texts_give_units() {
    for (args, wanted) in [
        (vec!["--help"], "paper"),
        (vec!["paper", "--help"], "--robot"),
        (vec!["simulate", "--help"], "(s)"),
        (vec!["simulate", "--help"], "(N)"),
        (vec!["eval", "--help"], "(m)"),
        (vec!["eval", "--help"], "(N·m)"),
        (vec!["generate", "--help"], "no_std"),
    ] {
        let o = pgk(&args);
        assert!(o.status.success(), "{args:?}");
        assert!(stdout(&o).contains(wanted), "{args:?} lacks {wanted:?}");
    }
}

#[test]
fn generate_folds_the_robot_in() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Into a directory that does not exist yet: made, as for an output directory.
    let out = dir.path().join("firmware/src/robot.rs");
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/default.toml");
    let o = pgk(&[
        "generate",
        "--robot",
        robot,
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).expect("generated file");
    assert!(!text.contains("p: &Params"), "parameters not folded in");
    assert!(text.contains("pub fn inverse_dynamics("));
    // The regressor's terms too (docs/model.md section 15), without parameters.
    assert!(
        text.contains("pub fn regressor_terms(\n    x: &[f64; 6],"),
        "regressor_terms"
    );
    assert!(text.contains("libm::"), "no_std math");
    assert!(text.contains("6-PGK default"), "header names the robot");
}

#[test]
fn generate_in_single_precision() {
    // `--scalar f32`: the same functions over f32 (Rust) and float (C).
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/default.toml");
    let rs = dir.path().join("robot_f32.rs");
    let o = pgk(&[
        "generate",
        "--robot",
        robot,
        "--scalar",
        "f32",
        "--out",
        &rs.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&rs).expect("generated file");
    assert!(text.contains("x: &[f32; 6]"), "f32 inputs");
    assert!(text.contains("pub fn regressor_terms("), "regressor_terms");
    assert!(text.contains("libm::sqrtf"), "f32 no_std math");
    assert!(!text.contains("f64"), "no f64 left");
    let c_dir = dir.path().join("c");
    let o = pgk(&[
        "generate",
        "--lang",
        "c",
        "--robot",
        robot,
        "--scalar",
        "f32",
        "--out",
        &c_dir.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c = std::fs::read_to_string(c_dir.join("pgk_robot.c")).expect("C source");
    assert!(
        c.contains("const float *x") && c.contains("sqrtf("),
        "float C"
    );
    let h = std::fs::read_to_string(c_dir.join("pgk_robot.h")).expect("C header");
    assert!(
        h.contains("void pgk_regressor_terms(const float *x")
            && h.contains("int pgk_regressor(const float x[6]"),
        "the regressor's terms and the kit's regressor in float"
    );
    assert!(!c.contains("double"), "no double left");
    let o = pgk(&[
        "generate", "--robot", robot, "--scalar", "f16", "--out", "x.rs",
    ]);
    assert!(!o.status.success(), "an unknown scalar is refused");
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .count()
}

#[test]
fn paper_writes_six_figures_and_the_summary() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("paper");
    let o = pgk(&["paper", "--out", &out.display().to_string()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    let summary = json(&std::fs::read_to_string(out.join("summary.json")).expect("summary"));
    let obj = summary.as_object().expect("an object");
    let ids = [
        "fig3",
        "fig4",
        "fig5",
        "fig6",
        "fig7",
        "fig8",
        "fig5_mirrored",
        "fig6_mirrored",
    ];
    assert_eq!(obj.len(), ids.len());
    for id in ids {
        let variants = summary[id].as_array().expect("a list per figure");
        assert_eq!(variants.len(), 3, "{id}");
        for v in variants {
            let label = v["label"].as_str().expect("label");
            let f = v["max_abs_force"].as_f64().expect("max_abs_force");
            let a = v["min_afi"].as_f64().expect("min_afi");
            assert!(f > 31.0 && f < 400.0, "{id} {label}: {f}");
            assert!(
                (a - 100.0 * (400.0 - f) / 400.0).abs() < 1e-9,
                "{id} {label}"
            );
            assert!(table.contains(label), "table lacks {label}");
        }
        assert!(table.contains(id));
        assert_eq!(lines(&out.join(format!("{id}.csv"))), 1 + 3 * 401, "{id}");
        for p in ["forces", "afi", "force_speed", "min_afi"] {
            for ext in ["svg", "png"] {
                let f = out.join(format!("{id}_{p}.{ext}"));
                let n = std::fs::metadata(&f).map(|m| m.len()).unwrap_or(0);
                assert!(n > 10_000, "{} missing or empty", f.display());
            }
        }
    }
    // The committed figures are this binary's: docs/figures cannot go stale (regenerate
    // with `pgk paper --out out/paper` and copy the summary and the PNGs when this fails).
    let docs = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/figures");
    let committed = std::fs::read(format!("{docs}/summary.json")).expect("docs summary");
    let fresh = std::fs::read(out.join("summary.json")).expect("summary");
    assert!(committed == fresh, "docs/figures/summary.json is stale");
    let mut names: Vec<String> = ids
        .iter()
        .flat_map(|id| ["forces", "afi"].map(|p| format!("{id}_{p}.png")))
        .collect();
    names.extend(["layout.png", "fig8_force_speed.png", "fig8_min_afi.png"].map(String::from));
    for name in names {
        let committed = std::fs::read(format!("{docs}/{name}")).expect("docs png");
        let fresh = std::fs::read(out.join(&name)).expect("png");
        assert!(committed == fresh, "docs/figures/{name} is stale");
    }
    // Every variant's motion file reruns it: fig5's λ = 30° through `simulate`.
    let rerun = dir.path().join("rerun");
    let o = pgk(&[
        "simulate",
        "--robot",
        &out.join("robot.toml").display().to_string(),
        "--motion",
        &out.join("motions/fig5_2.toml").display().to_string(),
        "--out",
        &rerun.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = json(&std::fs::read_to_string(rerun.join("summary.json")).expect("summary"));
    assert_eq!(again["label"], "λ = 30°");
    assert_eq!(again["max_abs_force"], summary["fig5"][1]["max_abs_force"]);
    assert_eq!(again["actuators"], summary["fig5"][1]["actuators"]);
    // Section 6's prediction: at λ = 0 the height changes nothing.
    let f3: Vec<f64> = summary["fig3"]
        .as_array()
        .expect("fig3")
        .iter()
        .map(|v| v["max_abs_force"].as_f64().expect("number"))
        .collect();
    assert!((f3[0] - f3[1]).abs() < 1e-9 && (f3[0] - f3[2]).abs() < 1e-9);
    // The written robot is the default one.
    let r = pgk_sim::robot_file::load(&out.join("robot.toml")).expect("robot.toml");
    assert_eq!(r.design.stroke, pgk_params::Design::default_robot().stroke);
}

#[test]
fn simulate_writes_csv_plots_and_summary() {
    let dir = tempfile::tempdir().expect("temp dir");
    let motion = dir.path().join("m.toml");
    std::fs::write(&motion, "path = \"curvilinear\"\nlaw = \"cycloidal\"\n").expect("write");
    let out = dir.path().join("sim");
    let o = pgk(&[
        "simulate",
        "--motion",
        &motion.display().to_string(),
        "--law",
        "trapezoidal",
        "--period",
        "5",
        "--samples",
        "51",
        "--tilt-deg",
        "20",
        "--label",
        "my run",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("my run"));
    assert_eq!(lines(&out.join("motion.csv")), 52);
    let s = json(&std::fs::read_to_string(out.join("summary.json")).expect("summary"));
    assert_eq!(s["label"], "my run");
    assert!(s["max_abs_force"].as_f64().expect("number") > 0.0);
    for f in ["forces.svg", "forces.png", "afi.svg", "afi.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let r = pgk_sim::robot_file::load(&out.join("robot.toml")).expect("robot.toml");
    assert!((r.design.tilt[0] - 20f64.to_radians()).abs() < 1e-15);
    // The directory reproduces itself: its robot and motion files give the same samples.
    let run = json(&std::fs::read_to_string(out.join("run.json")).expect("run.json"));
    assert_eq!(run["pgk_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(run["command"][1], "simulate");
    let again = dir.path().join("again");
    let o = pgk(&[
        "simulate",
        "--robot",
        &out.join("robot.toml").display().to_string(),
        "--motion",
        &out.join("motion.toml").display().to_string(),
        "--out",
        &again.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = |d: &Path| std::fs::read_to_string(d.join("motion.csv")).expect("csv");
    assert!(
        csv(&out) == csv(&again),
        "the written robot and motion reproduce the run"
    );
}

#[test]
fn negative_values_are_values_not_flags() {
    let dir = tempfile::tempdir().expect("temp dir");
    let o = pgk(&[
        "simulate",
        "--alpha-deg",
        "-45",
        "--start",
        "-0.05,0.05,0.3",
        "--samples",
        "11",
        "--out",
        &dir.path().display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = pgk(&["eval", "--pose", "-0.01,0,0.3,0,0,-0.1"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn fk_round_trips_eval() {
    // eval's q at a pose, fed to fk, gives the pose back.
    let pose = "0.03,-0.02,0.4,0.05,-0.04,0.1";
    let out = pgk(&["eval", "--pose", pose]);
    assert!(out.status.success(), "{}", stderr(&out));
    let q = numbers(&json(&stdout(&out))["q"]);
    let qs: Vec<String> = q.iter().map(|v| format!("{v:.17}")).collect();
    let out = pgk(&["fk", "--q", &qs.join(",")]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&stdout(&out));
    let got = numbers(&v["pose"]);
    let want: Vec<f64> = pose.split(',').map(|s| s.parse().unwrap()).collect();
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-9, "{got:?} vs {want:?}");
    }
    assert!(v["residual"].as_f64().unwrap() <= 1e-12);
    assert!(v["iterations"].as_u64().unwrap() <= 8);
    // Leg lengths no pose has: one line, non-zero exit.
    let bad = pgk(&["fk", "--q", "0.9,0.9,0.9,0.9,0.9,3"]);
    assert_one_line_error(&bad, &["forward kinematics"]);
}

#[test]
fn saturation_warns_and_fails_only_when_asked() {
    // About 550 N against a capacity of 400 N on the default robot.
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("sat");
    let args = |extra: &[&'static str]| {
        let mut a = vec![
            "simulate",
            "--path",
            "curvilinear",
            "--tilt-deg",
            "45",
            "--period",
            "0.5",
            "--cutting-force",
            "200",
        ];
        a.extend_from_slice(extra);
        a.push("--out");
        a
    };
    let out_s = out.display().to_string();
    let mut a = args(&[]);
    a.push(&out_s);
    let o = pgk(&a);
    assert!(o.status.success(), "saturation alone is not an error");
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err:?}");
    assert!(
        err.starts_with("warning: ") && err.contains("actuator 2 exceeds its capacity of 400 N"),
        "{err:?}"
    );
    assert!(stdout(&o).contains("saturated: yes"), "{}", stdout(&o));
    let s = json(&std::fs::read_to_string(out.join("summary.json")).expect("summary"));
    assert_eq!(s["saturated"], true);
    let actuators = s["actuators"].as_array().expect("actuators");
    assert_eq!(actuators.len(), 6);
    for (i, a) in actuators.iter().enumerate() {
        assert_eq!(a["leg"], i + 1);
        for key in [
            "peak_force_N",
            "peak_force_time_s",
            "rms_force_N",
            "peak_speed_m_s",
            "peak_power_W",
            "positive_work_J",
            "capacity_N",
            "time_over_capacity_s",
            "min_afi_percent",
            "min_afi_time_s",
            "stroke_margin_m",
        ] {
            assert!(
                a[key].as_f64().is_some_and(f64::is_finite),
                "{key}: {}",
                a[key]
            );
        }
    }
    assert!(
        actuators[1]["time_over_capacity_s"]
            .as_f64()
            .expect("number")
            > 0.1
    );
    assert_eq!(s["inputs"]["path"], "curvilinear");
    assert_eq!(s["inputs"]["period_s"], 0.5);
    assert_eq!(s["inputs"]["cutting_force_N"], 200.0);

    let mut a = args(&["--fail-on-saturation"]);
    a.push(&out_s);
    let o = pgk(&a);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.lines()
            .next()
            .is_some_and(|l| l.starts_with("warning: ")),
        "{err:?}"
    );
    assert!(
        err.lines()
            .last()
            .is_some_and(|l| l.starts_with("error: 1 run(s) exceed")),
        "{err:?}"
    );
    assert!(
        out.join("summary.json").exists(),
        "the outputs are written first"
    );
}

#[test]
fn a_drive_table_of_zeros_changes_nothing() {
    // Without a drive's effect, the outputs are those of the robot without `[drive]`,
    // byte for byte (the rotor term, the friction and the capacity all vanish exactly).
    let dir = tempfile::tempdir().expect("temp dir");
    let zero = dir.path().join("zero.toml");
    let text = format!(
        "{}\n[drive]\nlead = 0.01\nrotor_inertia = 0\nviscous = 0\ncoulomb = 0\n",
        pgk_sim::robot_file::DEFAULT_TOML
    );
    std::fs::write(&zero, text).expect("write");
    let run = |robot: Option<&Path>, out: &Path| {
        let mut args = vec!["simulate", "--path", "curvilinear", "--period", "2"];
        let r = robot.map(|r| r.display().to_string());
        if let Some(r) = &r {
            args.extend(["--robot", r.as_str()]);
        }
        let o = out.display().to_string();
        args.extend(["--out", o.as_str()]);
        let result = pgk(&args);
        assert!(result.status.success(), "{}", stderr(&result));
        std::fs::read(out.join("motion.csv")).expect("csv")
    };
    let plain = run(None, &dir.path().join("plain"));
    let with_zeros = run(Some(&zero), &dir.path().join("zeros"));
    assert!(plain == with_zeros, "a zero drive changed the CSV");
}

#[test]
fn the_readme_quotes_the_committed_figures() {
    // The docs' tables of the paper's numbers against docs/figures/summary.json (which the
    // paper test keeps equal to fresh output), to the three decimals they print.
    let root = env!("CARGO_MANIFEST_DIR");
    let summary = json(
        &std::fs::read_to_string(format!("{root}/docs/figures/summary.json")).expect("summary"),
    );
    // docs/reproducing.md has every run of the paper; the README six of them.
    for (doc, runs) in [("README.md", 6), ("docs/reproducing.md", 24)] {
        let text = std::fs::read_to_string(format!("{root}/{doc}")).expect("doc");
        assert_eq!(
            quoted_runs(&text, &summary),
            runs,
            "{doc}: runs of the paper"
        );
    }
}

/// Checks every row `| figN … | label | max | min |` of `text` against `summary`; returns
/// how many there were.
fn quoted_runs(text: &str, summary: &serde_json::Value) -> usize {
    let mut checked = 0;
    for line in text.lines() {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if cells.len() != 4 || !cells[0].starts_with("fig") {
            continue;
        }
        let figure = cells[0].split_whitespace().next().expect("id");
        let variants = summary[figure]
            .as_array()
            .unwrap_or_else(|| panic!("{figure}"));
        let v = variants
            .iter()
            .find(|v| v["label"] == cells[1])
            .unwrap_or_else(|| panic!("{figure} {}", cells[1]));
        let f = v["max_abs_force"].as_f64().expect("number");
        let a = v["min_afi"].as_f64().expect("number");
        assert_eq!(cells[2], format!("{f:.3}"), "{figure} {}", cells[1]);
        assert_eq!(cells[3], format!("{a:.3}"), "{figure} {}", cells[1]);
        checked += 1;
    }
    checked
}

/// The top view names each guide's tilt with its sign, as the robot file gives it (a
/// mirrored pattern reads +15°, −15°, … and not six times 15°).
#[test]
fn the_layout_gives_signed_tilts() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = dir.path().join("mirrored.toml");
    let text = pgk_sim::robot_file::DEFAULT_TOML.replacen(
        "tilt_deg = 0.0",
        "tilt_deg = [15.0, -15.0, 15.0, -15.0, 15.0, -15.0]",
        1,
    );
    assert_ne!(text, pgk_sim::robot_file::DEFAULT_TOML);
    std::fs::write(&robot, text).expect("write");
    let out = dir.path().join("sim");
    let o = pgk(&[
        "simulate",
        "--robot",
        &robot.display().to_string(),
        "--samples",
        "11",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(out.join("layout.svg")).expect("layout.svg");
    for leg in 1..=6 {
        let tilt = if leg % 2 == 1 { 15 } else { -15 };
        let label = format!("{leg} (λ = {tilt}°)");
        assert!(svg.contains(&label), "no `{label}` in layout.svg");
    }
}

/// The layout picture marks the run's closest pair as its summary.json reports it: an
/// interfering robot (mirrored ±35° tilts: guides 1 and 6 through each other) and the
/// default robot, whose closest pair clears.
#[test]
fn the_layout_names_the_runs_closest_pair() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = dir.path().join("mirrored.toml");
    std::fs::write(
        &robot,
        pgk_sim::robot_file::DEFAULT_TOML.replacen(
            "tilt_deg = 0.0",
            "tilt_deg = [35, -35, 35, -35, 35, -35]",
            1,
        ),
    )
    .expect("write");
    for (robot, what) in [
        (Some(&robot), "(interference)"),
        (None, "(the closest pair)"),
    ] {
        let out = dir.path().join(format!("sim{}", robot.is_some()));
        let mut args = vec!["simulate".to_owned(), "--samples".into(), "21".into()];
        if let Some(r) = robot {
            args.extend(["--robot".to_owned(), r.display().to_string()]);
        }
        args.extend(["--out".to_owned(), out.display().to_string()]);
        let o = pgk(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", stderr(&o));
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("summary.json")).expect("summary"),
        )
        .expect("json");
        let (key, c) = summary["clearances"]
            .as_object()
            .expect("clearances")
            .iter()
            .min_by(|a, b| {
                let v = |c: &serde_json::Value| c["value_m"].as_f64().expect("value");
                v(a.1).total_cmp(&v(b.1))
            })
            .expect("a clearance");
        let [i, j] = [0, 1].map(|k| c["pair"][k].as_u64().expect("leg"));
        let parts = match key.as_str() {
            "guide_guide_m" => format!("guides {i} and {j}"),
            "slider_slider_m" => format!("sliders {i} and {j}"),
            "rod_rod_m" => format!("rods {i} and {j}"),
            _ => format!("rod {i} and guide {j}"),
        };
        let svg = std::fs::read_to_string(out.join("layout.svg")).expect("layout.svg");
        let line = svg
            .lines()
            .find(|l| l.contains(&format!("{parts}: clearance ")))
            .unwrap_or_else(|| panic!("no `{parts}` in layout.svg"));
        assert!(line.contains(what), "{line}");
        assert!(svg.contains("from the side (X–Z, seen from −Y)"));
        assert!(std::fs::metadata(out.join("layout.png")).is_ok_and(|m| m.len() > 10_000));
    }
}
