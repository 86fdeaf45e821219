//! The drive model (docs/model.md section 9) in the simulations: the reflected rotor mass
//! derived into the generated dynamics against the hand-written reference with the rotor
//! added, the friction law, and the force index against the speed-dependent capacity.

use nalgebra::Vector6;
use pgk_generated::{Convention, DynamicState};
use pgk_reference::Reference;
use pgk_sim::drive::force_index;
use pgk_sim::motion::{MotionConfig, PathKind};
use pgk_sim::paper;
use pgk_sim::robot_file::{self, RobotDescription};
use pgk_sim::simulate::{Run, simulate_with};

const BALLSCREW: &str = include_str!("../../robots/ballscrew.toml");

/// Relative agreement of generated and reference forces: the `tau` entry of the tolerance
/// table in tests/reference_vs_generated.rs (both solve Jᵀ in twist space; rounding
/// ≲ cond(J)·1e-16).
const FORCE_TOL: f64 = 1e-9;

fn run(robot: &RobotDescription, config: &MotionConfig) -> Run {
    let job = paper::job(robot, "drive", config).expect("job");
    simulate_with(&job.robot, &job.capacities, &job.motion, "drive").expect("run")
}

fn curvilinear(period: f64) -> MotionConfig {
    MotionConfig {
        path: Some(PathKind::Curvilinear),
        period: Some(period),
        samples: Some(201),
        ..MotionConfig::default()
    }
}

#[test]
fn rotor_mass_and_friction_add_what_the_drive_model_says() {
    let drive = robot_file::parse(BALLSCREW, "robots/ballscrew.toml").expect("valid");
    let plain = RobotDescription::default_robot();
    let config = curvilinear(2.0);
    let (with, without) = (run(&drive, &config), run(&plain, &config));
    let d = &drive.design;
    let mut largest_rotor_share = 0.0_f64;
    for (a, b) in with.samples.iter().zip(&without.samples) {
        assert_eq!(a.q, b.q, "the drive changes no kinematics");
        assert_eq!(a.qdd, b.qdd);
        for i in 0..6 {
            let v = a.qd[i];
            let sign = if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            };
            let want =
                b.tau[i] + d.rotor_mass[i] * a.qdd[i] + d.viscous[i] * v + d.coulomb[i] * sign;
            let scale = a.tau[i].abs().max(1.0);
            assert!(
                (a.tau[i] - want).abs() <= FORCE_TOL * scale,
                "t = {}, leg {}: {} vs {want}",
                a.state.t,
                i + 1,
                a.tau[i]
            );
            largest_rotor_share = largest_rotor_share.max((d.rotor_mass[i] * a.qdd[i]).abs());
        }
    }
    assert!(
        largest_rotor_share > 1.0,
        "the motion exercises the rotor term: {largest_rotor_share} N"
    );
}

/// The friction is added in one place: every sample's force of a run with a drive is
/// the checked `Robot::actuator_forces` of its state to the bit (and its rigid-body
/// share `Robot::actuator_forces_rigid`, the friction `Robot::friction` at the sample's
/// q̇), per call and batched.
#[test]
fn a_samples_force_is_the_checked_apis_to_the_bit() {
    let drive = robot_file::parse(BALLSCREW, "robots/ballscrew.toml").expect("valid");
    let config = curvilinear(1.0);
    let run = run(&drive, &config);
    let robot = paper::job(&drive, "drive", &config).expect("job").robot;
    assert!(robot.has_friction());
    let states: Vec<DynamicState> = run
        .samples
        .iter()
        .map(|s| DynamicState {
            x: s.state.x,
            xd: s.state.xd,
            xdd: s.state.xdd,
            wrench: s.state.wrench,
        })
        .collect();
    let mut batch = vec![Err(pgk_generated::Error::NonFiniteResult); states.len()];
    robot.actuator_forces_batch(&states, &mut batch);
    let mut moving = 0;
    for ((sample, st), b) in run.samples.iter().zip(&states).zip(&batch) {
        let split = robot
            .actuator_forces_split(&st.x, &st.xd, &st.xdd, &st.wrench)
            .expect("the API");
        assert_eq!(sample.tau.map(f64::to_bits), split.total.map(f64::to_bits));
        assert_eq!(
            b.as_ref().expect("batched").map(f64::to_bits),
            split.total.map(f64::to_bits)
        );
        let rigid = robot
            .actuator_forces_rigid(&st.x, &st.xd, &st.xdd, &st.wrench)
            .expect("the API");
        assert_eq!(rigid, split.rigid);
        assert_eq!(split.friction, robot.friction(&sample.qd));
        for i in 0..6 {
            assert_eq!(split.total[i], split.rigid[i] + split.friction[i]);
        }
        moving += usize::from(sample.qd.iter().any(|v| v.abs() > 1e-3));
    }
    assert!(moving > 100, "{moving} samples with the actuators moving");
}

#[test]
fn generated_rotor_term_matches_the_reference_with_the_rotor_added() {
    // The rigid-body forces of the checked API (the rotor derived into the generated
    // dynamics) against the hand-written reference, which adds m_r·q̈ itself.
    let drive = robot_file::parse(BALLSCREW, "robots/ballscrew.toml").expect("valid");
    let config = curvilinear(1.0);
    let job = paper::job(&drive, "drive", &config).expect("job");
    let reference = Reference::new(job.robot.params(), Convention::Rpy);
    for k in (0..=200).step_by(10) {
        let s = job
            .motion
            .as_motion()
            .expect("a motion")
            .state(k as f64 / 200.0);
        let got = job
            .robot
            .actuator_forces_rigid(&s.x, &s.xd, &s.xdd, &s.wrench)
            .expect("generated");
        let want: Vector6<f64> = reference
            .actuator_forces(&s.x, &s.xd, &s.xdd, &s.wrench)
            .expect("reference");
        let scale = want.amax().max(1.0);
        assert!(
            (got - want).amax() <= FORCE_TOL * scale,
            "t = {}: {got} vs {want}",
            s.t
        );
    }
}

#[test]
fn force_index_uses_the_capacity_at_the_actuators_speed() {
    let drive = robot_file::parse(BALLSCREW, "robots/ballscrew.toml").expect("valid");
    let caps = drive.capacities();
    let curves = caps.as_curves().expect("curves");
    // Fast enough that the speed-dependent capacity falls well below Q_max.
    let r = run(&drive, &curvilinear(0.5));
    let mut fastest = 0.0_f64;
    for s in &r.samples {
        for (i, curve) in curves.iter().enumerate() {
            let c = curve.at(s.qd[i]);
            assert_eq!(s.capacity[i], c);
            assert_eq!(s.afi[i], force_index(s.tau[i], c));
            fastest = fastest.max(s.qd[i].abs());
        }
    }
    assert!(
        fastest > 0.5,
        "the capacity curve is exercised beyond its flat part: {fastest} m/s"
    );
    // The capacity reported with the sizing metrics is the one at the peak force's speed.
    for a in &r.sizing.actuators {
        let peak = r
            .samples
            .iter()
            .find(|s| s.state.t == a.peak_force_time)
            .expect("the peak's sample");
        assert_eq!(a.capacity, peak.capacity[a.leg - 1]);
    }
}

#[test]
fn zero_capacity_is_the_most_negative_index() {
    assert_eq!(force_index(1.0, 0.0), f64::MIN);
    assert_eq!(force_index(0.0, 0.0), f64::MIN);
    assert!(force_index(f64::NAN, 0.0).is_nan());
    assert_eq!(force_index(200.0, 400.0), 50.0);
}
