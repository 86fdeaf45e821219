//! The constant-orientation workspace (docs/model.md section 13) against an independent
//! evaluation written here: the reference model's rotation and twist Jacobian
//! (pgk-reference), this file's own leg closure, joint angles and segment distances,
//! nalgebra's SVD. Then the command: its files, its errors, its bytes for one and two
//! threads; and a study that ranks designs by their workspace volume.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// Legs are indices into several arrays at once, as in the model's equations.
#![allow(clippy::needless_range_loop)]

use std::path::Path;
use std::process::{Command, Output};

use nalgebra::{Matrix3, Vector3, Vector6};
use pgk_generated::Convention;
use pgk_sim::robot_file::{self, RobotDescription};
use pgk_sim::workspace::{Field, Reason, Workspace, WorkspaceGrid};

/// How close to its limit a check must be for the two evaluations to differ on it.
const NEAR: f64 = 1e-9;

fn pgk(args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pgk"));
    c.args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().expect("the pgk binary runs")
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// The smallest distance between segments `p0p1` and `q0q1`: Ericson's closed form
/// (*Real-Time Collision Detection*, 5.1.9), written independently of pgk-sim's.
fn segments(p0: Vector3<f64>, p1: Vector3<f64>, q0: Vector3<f64>, q1: Vector3<f64>) -> f64 {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (s, t) = if a <= 1e-300 && e <= 1e-300 {
        (0.0, 0.0)
    } else if a <= 1e-300 {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= 1e-300 {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let den = a * e - b * b;
            let mut s = if den > 0.0 {
                ((b * f - c * e) / den).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p0 + d1 * s) - (q0 + d2 * t)).norm()
}

/// One point's verdict by the independent evaluation, and how far the deciding check was
/// from its limit (the quantity minus the limit, in its unit).
fn independent(
    d: &RobotDescription,
    reference: &pgk_reference::Reference,
    home: &([Vector3<f64>; 6], [Vector3<f64>; 6]),
    x: &Vector6<f64>,
    threshold: f64,
) -> (Option<Reason>, f64) {
    let p = d.design.params();
    let r: Matrix3<f64> = reference.rotation(x);
    let pos = Vector3::new(x[0], x[1], x[2]);
    let mut a = [Vector3::zeros(); 6];
    let mut c = [Vector3::zeros(); 6];
    let mut margin = f64::INFINITY;
    for i in 0..6 {
        c[i] = pos + r * (Vector3::from(p.joint[i]) - Vector3::from(p.tool));
        let u = Vector3::from(p.guide[i]);
        let dd = c[i] - Vector3::from(p.base[i]);
        let b = dd.dot(&u);
        let disc = b * b - (dd.norm_squared() - p.rod[i] * p.rod[i]);
        margin = margin.min(disc);
        if disc <= 0.0 {
            return (Some(Reason::Reach), margin);
        }
        let q = b + p.branch[i] * disc.sqrt();
        a[i] = Vector3::from(p.base[i]) + q * u;
    }
    let mut margin = f64::INFINITY;
    for i in 0..6 {
        let q = (a[i] - Vector3::from(p.base[i])).dot(&Vector3::from(p.guide[i]));
        let [lo, hi] = p.stroke[i];
        margin = margin.min(q - lo).min(hi - q);
    }
    if margin < 0.0 {
        return (Some(Reason::Stroke), margin);
    }
    let env = &d.envelopes;
    let mut angle = 0f64;
    for i in 0..6 {
        let n = (c[i] - a[i]) / p.rod[i];
        let m = r.transpose() * n;
        for (v, h) in [(n, home.0[i]), (m, home.1[i])] {
            angle = angle.max(v.cross(&h).norm().atan2(v.dot(&h)).to_degrees());
        }
    }
    if angle > env.max_joint_angle_deg {
        return (Some(Reason::JointAngle), angle - env.max_joint_angle_deg);
    }
    let guide = |j: usize| {
        let (b, u) = (Vector3::from(p.base[j]), Vector3::from(p.guide[j]));
        (b + p.stroke[j][0] * u, b + p.stroke[j][1] * u)
    };
    let mut clearance = f64::INFINITY;
    for i in 0..6 {
        for j in 0..6 {
            if i < j {
                clearance = clearance
                    .min((a[i] - a[j]).norm() - 2.0 * env.slider_radius)
                    .min(
                        segments(a[i], c[i], a[j], c[j])
                            - 0.5 * (env.rod_diameter[i] + env.rod_diameter[j]),
                    );
            }
            if i != j {
                let (g0, g1) = guide(j);
                clearance = clearance.min(
                    segments(a[i], c[i], g0, g1) - 0.5 * env.rod_diameter[i] - env.guide_radius,
                );
            }
        }
    }
    if clearance < 0.0 {
        return (Some(Reason::Clearance), clearance);
    }
    let j = reference.twist_jacobian(x).expect("regular");
    let sv = j.singular_values();
    let ic = sv.min() / sv.max();
    if ic < threshold {
        return (Some(Reason::Conditioning), ic - threshold);
    }
    (None, (ic - threshold).min(clearance))
}

/// A random design of the default robot's shape: rods, radii, tilts, joint limit and
/// parts' sizes drawn so that every reason occurs somewhere.
fn design(rng: &mut pgk_testkit::Rng) -> RobotDescription {
    let text = format!(
        "{}\n",
        robot_file::DEFAULT_TOML
            .replace(
                "radius = 0.5 ",
                &format!("radius = {} ", rng.range(0.42, 0.6))
            )
            .replace(
                "tilt_deg = 0.0",
                &format!("tilt_deg = {}", rng.range(-15.0, 15.0))
            )
            .replace(
                "radius = 0.3 ",
                &format!("radius = {} ", rng.range(0.2, 0.32))
            )
            .replace(
                "length = 0.75",
                &format!(
                    "length = {}\ndiameter = {}",
                    rng.range(0.6, 0.9),
                    rng.range(0.01, 0.04)
                )
            )
            .replace(
                "mass = 1.5 ",
                &format!("mass = 1.5\nradius = {} ", rng.range(0.02, 0.06))
            )
    ) + &format!("\n[joints]\nmax_angle_deg = {}\n", rng.range(25.0, 60.0));
    robot_file::parse(&text, "random.toml").expect("a valid design")
}

#[test]
fn every_point_agrees_with_an_independent_evaluation() {
    let mut rng = pgk_testkit::Rng::new(13);
    let mut seen = std::collections::BTreeSet::new();
    for case in 0..6 {
        let d = design(&mut rng);
        let p = d.design.params();
        let orientation = [
            rng.range(-0.15, 0.15),
            rng.range(-0.15, 0.15),
            rng.range(-0.3, 0.3),
        ];
        let step = 0.03;
        let Some(bounds) = WorkspaceGrid::default_bounds(&p, Convention::Rpy, orientation, step)
        else {
            continue;
        };
        let grid = WorkspaceGrid {
            orientation,
            bounds,
            step,
        };
        let threshold = if case % 2 == 0 { 0.0 } else { 0.02 };
        let flag = |f: Field| f.flag().to_owned();
        let w = Workspace::new(
            &p,
            Convention::Rpy,
            &d.envelopes,
            &d.stiffness,
            &grid,
            threshold,
            &flag,
        )
        .expect("valid");
        let reference = pgk_reference::Reference::new(&p, Convention::Rpy);
        let hx = Vector6::from(d.envelopes.home);
        let rh = reference.rotation(&hx);
        let home_c: Vec<Vector3<f64>> = (0..6)
            .map(|i| {
                Vector3::new(hx[0], hx[1], hx[2])
                    + rh * (Vector3::from(p.joint[i]) - Vector3::from(p.tool))
            })
            .collect();
        let qh = reference.actuator_positions(&hx).expect("home");
        let n_h: [Vector3<f64>; 6] = core::array::from_fn(|i| {
            let a = Vector3::from(p.base[i]) + qh[i] * Vector3::from(p.guide[i]);
            (home_c[i] - a) / p.rod[i]
        });
        let home = (n_h, n_h.map(|n| rh.transpose() * n));
        let (mut differ, mut counts) = (0u64, [0u64; 6]);
        let summary = w
            .scan(
                |first, points| -> Result<(), String> {
                    for (k, pt) in (first..).zip(points) {
                        let x = Vector6::new(
                            pt.position[0],
                            pt.position[1],
                            pt.position[2],
                            orientation[0],
                            orientation[1],
                            orientation[2],
                        );
                        let (want, margin) = independent(&d, &reference, &home, &x, threshold);
                        counts[want.map_or(5, |r| r as usize)] += 1;
                        if want != pt.reason {
                            assert!(
                                margin.abs() < NEAR,
                                "point {k}: {pt:?} against {want:?} ({margin})"
                            );
                            differ += 1;
                        }
                    }
                    Ok(())
                },
                |_| {},
            )
            .expect("scan");
        assert!(
            differ as f64 <= 1e-4 * summary.points as f64,
            "{differ} of {}",
            summary.points
        );
        let o = summary.outside;
        let got = [
            o.reach,
            o.stroke,
            o.joint_angle,
            o.clearance,
            o.conditioning,
            summary.inside,
        ];
        for (g, c) in got.iter().zip(&counts) {
            assert!(g.abs_diff(*c) <= differ, "{got:?} {counts:?}");
        }
        // The count times the cell's volume, written as the decimal it is (to rounding).
        let volume = summary.inside as f64 * (step * step * step);
        assert!(
            (summary.volume_m3 - volume).abs() <= 1e-12 * volume,
            "{} {volume}",
            summary.volume_m3
        );
        for (k, c) in counts.iter().enumerate() {
            if *c > 0 {
                seen.insert(k);
            }
        }
    }
    assert_eq!(seen.len(), 6, "every reason and the inside occur: {seen:?}");
}

/// A small box of the default robot, a whole number of 4 cm steps.
const BOX: &str = "-0.4,0.4,-0.4,0.4,-0.4,0.8";

#[test]
fn the_command_writes_the_same_bytes_for_one_and_two_threads() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = dir.path().join("robot.toml");
    std::fs::write(&robot, robot_file::DEFAULT_TOML).expect("write");
    let run = |name: &str, threads: &str| {
        let out = dir.path().join(name);
        let o = pgk(
            &[
                "workspace",
                &s(&robot),
                "--out",
                &s(&out),
                "--box",
                BOX,
                "--step",
                "0.04",
                "--orientation",
                "2,-3,10",
                "--min-inverse-condition",
                "0.03",
            ],
            Some(threads),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stdout).starts_with("workspace: "));
        out
    };
    let (a, b, c) = (run("one", "1"), run("two", "2"), run("again", "2"));
    for f in [
        "workspace.csv",
        "workspace.parquet",
        "summary.json",
        "slices.svg",
        "section.svg",
        "inside_3d.svg",
        "slices.png",
    ] {
        let bytes = std::fs::read(a.join(f)).expect(f);
        assert_eq!(bytes, std::fs::read(b.join(f)).expect(f), "{f}");
        assert_eq!(bytes, std::fs::read(c.join(f)).expect(f), "{f}");
    }
    // One row per point, in grid order; the summary's counts are the rows'.
    let csv = std::fs::read_to_string(a.join("workspace.csv")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "x,y,z,inside,reason,inverse_condition,max_joint_angle_deg,min_clearance_m,min_translational_stiffness_N_per_m"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 20 * 20 * 30);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).expect("json"))
            .expect("json");
    let inside = rows.iter().filter(|r| r[3] == "true").count() as u64;
    assert_eq!(summary["inside"].as_u64(), Some(inside));
    for reason in [
        "reach",
        "stroke",
        "joint_angle",
        "clearance",
        "conditioning",
    ] {
        let n = rows.iter().filter(|r| r[4] == reason).count() as u64;
        assert_eq!(summary["outside"][reason].as_u64(), Some(n), "{reason}");
    }
    assert!(summary["outside"]["conditioning"].as_u64() > Some(0));
    // Inside rows carry every quantity; the conditioning's threshold holds.
    for r in rows.iter().filter(|r| r[3] == "true") {
        assert!(r[5].parse::<f64>().expect("1/cond") >= 0.03, "{r:?}");
        assert!(r[8].parse::<f64>().expect("stiffness") > 0.0, "{r:?}");
    }
    assert!(summary["largest_ball"]["radius_m"].as_f64() > Some(0.0));
}

#[test]
fn bad_inputs_are_refused_naming_the_flag() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = dir.path().join("robot.toml");
    std::fs::write(&robot, robot_file::DEFAULT_TOML).expect("write");
    let out = dir.path().join("out");
    for (args, flag) in [
        (vec!["--step", "0"], "--step"),
        (vec!["--step", "-0.01"], "--step"),
        (vec!["--step", "0.0001"], "--step"),
        (vec!["--box", "0.2,0.1,0,0.1,0,0.1"], "--box"),
        (vec!["--box", "0,0,0,0.1,0,0.1"], "--box"),
        (vec!["--box", "0,0.105,0,0.1,0,0.1"], "--box"),
        (
            vec!["--min-inverse-condition", "2"],
            "--min-inverse-condition",
        ),
    ] {
        let mut all = vec![
            "workspace",
            robot.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ];
        all.extend(&args);
        let o = pgk(&all, None);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(flag), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{args:?}: nothing written");
    }
}

#[test]
fn a_study_ranks_designs_by_their_workspace_volume() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("robot.toml"), robot_file::DEFAULT_TOML).expect("write");
    let study = dir.path().join("study.toml");
    std::fs::write(
        &study,
        "robot = \"robot.toml\"\n\n[[axis]]\nkey = \"rod.length\"\nvalues = [0.6, 0.75, 0.9]\n\n\
         [[axis]]\nkey = \"platform.radius\"\nvalues = [0.22, 0.3]\n\n\
         [[task]]\nname = \"reach\"\n[task.workspace]\nbox = [-0.6, 0.6, -0.6, 0.6, -0.7, 1.3]\nstep = 0.05\n\
         orientation_deg = [0, 0, 5]\n\n[rank]\nobjective = \"workspace_volume_m3\"\n",
    )
    .expect("write");
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let loaded = pgk_sim::study::Study::load(&study).expect("study");
    // The independent volumes, design by design.
    let mut volumes: Vec<(f64, u64)> = (0..loaded.designs())
        .map(|d| {
            let robot = loaded.design(d).expect("valid");
            let p = robot.design.params();
            let reference = pgk_reference::Reference::new(&p, Convention::Rpy);
            let hx = Vector6::from(robot.envelopes.home);
            let rh = reference.rotation(&hx);
            let qh = reference.actuator_positions(&hx).expect("home");
            let n_h: [Vector3<f64>; 6] = core::array::from_fn(|i| {
                let c = Vector3::new(hx[0], hx[1], hx[2])
                    + rh * (Vector3::from(p.joint[i]) - Vector3::from(p.tool));
                (c - (Vector3::from(p.base[i]) + qh[i] * Vector3::from(p.guide[i]))) / p.rod[i]
            });
            let home = (n_h, n_h.map(|n| rh.transpose() * n));
            let mut inside = 0u64;
            for k in 0..24 * 24 * 40 {
                let (i, j, l) = (k % 24, (k / 24) % 24, k / 576);
                let x = Vector6::new(
                    -0.6 + (i as f64 + 0.5) * 0.05,
                    -0.6 + (j as f64 + 0.5) * 0.05,
                    -0.7 + (l as f64 + 0.5) * 0.05,
                    0.0,
                    0.0,
                    5f64.to_radians(),
                );
                inside += u64::from(independent(&robot, &reference, &home, &x, 0.0).0.is_none());
            }
            (inside as f64 * 0.05f64.powi(3), d)
        })
        .collect();
    volumes.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let ranking = std::fs::read_to_string(out.join("ranking.csv")).expect("ranking");
    let mut lines = ranking.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let design = header
        .iter()
        .position(|h| *h == "design")
        .expect("design column");
    let ranked: Vec<u64> = lines
        .map(|l| {
            l.split(',')
                .nth(design)
                .expect("design")
                .parse()
                .expect("number")
        })
        .collect();
    let want: Vec<u64> = volumes.iter().map(|v| v.1).collect();
    assert_eq!(ranked, want, "{volumes:?}");
    assert!(volumes[0].0 > volumes[volumes.len() - 1].0, "{volumes:?}");
}

#[test]
fn a_bad_workspace_task_is_refused_naming_its_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("robot.toml"), robot_file::DEFAULT_TOML).expect("write");
    for (table, key) in [
        (
            "box = [0, 1, 0, 1, 0, 1]\nstep = 0",
            "task[1].workspace.step",
        ),
        (
            "box = [0, 1, 0, 1, 1, 0]\nstep = 0.1",
            "task[1].workspace.box",
        ),
        ("step = 0.1", "task[1].workspace.box"),
        (
            "box = [0, 1, 0, 1, 0, 1]\nstep = 0.1\nmin_inverse_condition = -1",
            "task[1].workspace.min_inverse_condition",
        ),
        (
            "box = [0, 1, 0, 1, 0, 1]\nstep = 0.1\nspeed = 1",
            "task[1].workspace.speed",
        ),
    ] {
        let study = dir.path().join("study.toml");
        std::fs::write(
            &study,
            format!(
                "robot = \"robot.toml\"\n\n[[task]]\nname = \"w\"\n[task.workspace]\n{table}\n"
            ),
        )
        .expect("write");
        let e = pgk_sim::study::Study::load(&study)
            .expect_err(table)
            .to_string();
        assert!(e.contains(key), "{table}: {e}");
    }
}

#[test]
fn a_failed_write_leaves_no_output_and_no_staging_directory() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = dir.path().join("robot.toml");
    std::fs::write(&robot, robot_file::DEFAULT_TOML).expect("write");
    let out = dir.path().join("out");
    // The second write of the process is workspace.parquet's creation, after workspace.csv's.
    let o = Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args([
            "workspace",
            &s(&robot),
            "--out",
            &s(&out),
            "--box",
            BOX,
            "--step",
            "0.04",
        ])
        .env("PGK_INJECT_WRITE_FAILURE", "2")
        .output()
        .expect("runs");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no space left on device"), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("robot.toml")],
        "{left:?}"
    );
}
