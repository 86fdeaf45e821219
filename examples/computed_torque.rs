//! Computed-torque control of the simulated 6-PGK tracking the paper's curvilinear
//! machining motion (docs/model.md section 6), with the controller's model given masses and
//! inertias 10 % too large.
//!
//! Run: `cargo run --release --example computed_torque [-- OUT_DIR]` (default
//! `target/computed_torque`). Writes `computed_torque.csv` (time, tracking error, actuator
//! forces), a plot of both (`.svg`, `.png`), and prints the tracking error and the
//! control loop rate.
//!
//! The loop, at 1 kHz: the sensors give the actuator positions q and velocities q̇ of the
//! plant; the controller recovers the pose by forward kinematics (from its previous
//! estimate) and ẋ = L⁻¹·q̇, computes ẍ_cmd = ẍ_ref + K_d(ẋ_ref − ẋ) + K_p(x_ref − x), and
//! the actuator forces τ from its (wrong) model; the plant integrates its true forward
//! dynamics over the step with a fourth-order Runge–Kutta step.

use std::io::Write;
use std::time::Instant;

use pgk::plot::{Panel, time_series};
use pgk_generated::{Convention, FkOptions, Params, Robot, State};
use pgk_sim::motion::{Law, Motion, Path};

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let out_dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/computed_torque".into());
    std::fs::create_dir_all(&out_dir)?;

    let truth = Params::default();
    let mut model = truth;
    model.platform_mass *= 1.1;
    model.payload_mass *= 1.1;
    model.inertia = model.inertia.map(|j| j * 1.1);
    model.slider_mass = model.slider_mass.map(|m| m * 1.1);
    let plant = Robot::new(truth, Convention::Rpy)?;
    let controller = Robot::new(model, Convention::Rpy)?;

    // The paper's curvilinear motion, made faster (T = 2 s) so that the dynamics matter.
    let motion = Motion {
        path: Path::Curvilinear {
            radius: 0.1,
            z_start: 0.3,
            z_stop: 0.35,
        },
        law: Law::Quintic,
        period: 2.0,
        samples: 401,
        cutting_force: 50.0,
    };
    motion.validate()?;
    let dt = 1e-3;
    let steps = (motion.period / dt).round() as usize;
    // Gains: critically damped, 15 Hz bandwidth.
    let wn = 2.0 * std::f64::consts::PI * 15.0;
    let (kp, kd) = (wn * wn, 2.0 * wn);

    let start = motion.state(0.0);
    let mut plant_state = State {
        x: start.x,
        xd: start.xd,
    };
    let mut estimate = start.x;
    let fk = FkOptions::default();

    let mut csv = std::io::BufWriter::new(std::fs::File::create(format!(
        "{out_dir}/computed_torque.csv"
    ))?);
    writeln!(
        csv,
        "t_s,error_mm,tau1_N,tau2_N,tau3_N,tau4_N,tau5_N,tau6_N"
    )?;
    let (mut max_err, mut sum_sq, mut control_time, mut max_fk_iter) = (0.0_f64, 0.0, 0.0, 0);
    let mut err_curve = Vec::new();
    let mut tau_curves: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 6];
    for k in 0..=steps {
        let t = k as f64 * dt;
        let r = motion.state(t);
        // Sensors.
        let q = plant.actuator_positions(&plant_state.x)?;
        let qd = plant.actuator_velocities(&plant_state.x, &plant_state.xd)?;
        // Controller.
        let t0 = Instant::now();
        let sol = controller.forward_kinematics(&q, &estimate, &fk)?;
        estimate = sol.pose;
        max_fk_iter = max_fk_iter.max(sol.iterations);
        let l = controller.inverse_jacobian(&estimate)?;
        let xd = l.lu().solve(&qd).ok_or("singular inverse Jacobian")?;
        let xdd_cmd = r.xdd + (r.xd - xd) * kd + (r.x - estimate) * kp;
        let tau = controller.actuator_forces(&estimate, &xd, &xdd_cmd, &r.wrench)?;
        control_time += t0.elapsed().as_secs_f64();
        // Tracking error of P (m).
        let err = (plant_state.x.fixed_rows::<3>(0) - r.x.fixed_rows::<3>(0)).norm();
        max_err = max_err.max(err);
        sum_sq += err * err;
        if k % 10 == 0 {
            err_curve.push((t, err * 1e3));
            for (c, v) in tau_curves.iter_mut().zip(tau.iter()) {
                c.push((t, *v));
            }
            write!(csv, "{t:.3},{:.6}", err * 1e3)?;
            for v in tau.iter() {
                write!(csv, ",{v:.4}")?;
            }
            writeln!(csv)?;
        }
        if k < steps {
            plant_state = plant.rk4_step(&plant_state, &tau, &r.wrench, dt)?;
        }
    }
    csv.flush()?;
    let panels = [
        Panel {
            y_label: "tracking error |P − P_ref| (mm)".into(),
            series: vec![("error".into(), err_curve)],
        },
        Panel {
            y_label: "actuator force τ (N)".into(),
            series: tau_curves
                .into_iter()
                .enumerate()
                .map(|(i, c)| (format!("τ{}", i + 1), c))
                .collect(),
        },
    ];
    let title = "computed-torque control, curvilinear motion (T = 2 s), model masses +10 %";
    time_series(
        std::path::Path::new(&format!("{out_dir}/computed_torque")),
        title,
        &panels,
    )?;
    let n = (steps + 1) as f64;
    println!(
        "computed-torque control, curvilinear motion, T = {} s, 1 kHz, model masses +10 %",
        motion.period
    );
    println!(
        "  max tracking error of P: {:.4} mm, RMS {:.4} mm",
        max_err * 1e3,
        (sum_sq / n).sqrt() * 1e3
    );
    println!("  forward kinematics: at most {max_fk_iter} Newton iterations per step");
    println!(
        "  controller (FK + L + ẋ + τ): {:.2} µs per step, {:.0} control steps per second",
        control_time / n * 1e6,
        n / control_time
    );
    println!("  wrote {out_dir}/computed_torque.csv, .svg and .png");
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
