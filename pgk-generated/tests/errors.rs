//! Bad input gets a typed error naming its cause, never a panic or a silent NaN.

#![allow(clippy::unwrap_used, missing_docs)]

use pgk_generated::{Convention, Error, Params, Robot, Vector6};

fn robot(conv: Convention) -> Robot {
    Robot::new(Params::default(), conv).unwrap()
}

const REST: [f64; 6] = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0];

#[test]
fn unreachable_pose_names_the_leg() {
    let r = robot(Convention::Rpy);
    // Shifted along +X: the legs whose guides are on the −X side lose reach first.
    let x = Vector6::new(0.9, 0.0, 0.3, 0.0, 0.0, 0.0);
    match r.actuator_positions(&x) {
        Err(Error::Unreachable { leg, discriminant }) => {
            assert!((1..=6).contains(&leg) && discriminant < 0.0);
            assert!(format!("{}", r.mass_matrix(&x).unwrap_err()).contains(&format!("leg {leg}")));
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
}

#[test]
fn stroke_violation_names_the_leg_and_limit() {
    let r = robot(Convention::Rpy);
    // Far below the lowest stroke position: every leg's q drops below q_min = 0.1 m.
    let x = Vector6::new(0.0, 0.0, -0.9, 0.0, 0.0, 0.0);
    match r.actuator_positions(&x) {
        Err(Error::Stroke {
            leg: 1,
            q,
            min,
            max,
        }) => {
            assert!(q < min && min == 0.1 && max == 1.6);
        }
        other => panic!("expected Stroke on leg 1, got {other:?}"),
    }
}

#[test]
fn non_finite_inputs_are_named() {
    let r = robot(Convention::Rpy);
    let mut x = Vector6::from(REST);
    x[4] = f64::NAN;
    assert_eq!(
        r.mass_matrix(&x),
        Err(Error::NonFinite {
            argument: "x",
            index: 4
        })
    );
    let mut w = Vector6::zeros();
    w[5] = f64::INFINITY;
    let z = Vector6::zeros();
    assert_eq!(
        r.actuator_forces(&Vector6::from(REST), &z, &z, &w),
        Err(Error::NonFinite {
            argument: "wrench",
            index: 5
        })
    );
}

#[test]
fn zxz_home_orientation_is_singular() {
    // docs/model.md section 1: at θ = 0 the ψ and φ columns of L coincide; the forces are not
    // determined and must not be returned.
    let r = robot(Convention::Zxz);
    let z = Vector6::zeros();
    assert_eq!(
        r.actuator_forces(&Vector6::from(REST), &z, &z, &z),
        Err(Error::OrientationSingular { convention: "zxz" })
    );
    // Close to it τ = L⁻ᵀ·Q is still determined, and since it is computed in twist
    // coordinates (J⁻ᵀ·W + f_s, no H⁻¹) it comes out right: the same forces as the rpy
    // robot in the same physical pose (θ about x ⇔ roll α = θ).
    let rpy = robot(Convention::Rpy);
    for theta in [1e-9, 1e-6, 1e-3] {
        let near = Vector6::new(0.0, 0.0, 0.3, 0.0, 0.0, theta);
        let same = Vector6::new(0.0, 0.0, 0.3, theta, 0.0, 0.0);
        let a = r.actuator_forces(&near, &z, &z, &z).unwrap();
        let b = rpy.actuator_forces(&same, &z, &z, &z).unwrap();
        assert!(
            (a - b).amax() <= 1e-12 * b.amax(),
            "θ = {theta}: zxz {a} vs rpy {b}"
        );
    }
    // The positions themselves are well defined there.
    assert!(r.actuator_positions(&Vector6::from(REST)).is_ok());
}

#[test]
fn rpy_pitch_singularity() {
    let r = robot(Convention::Rpy);
    let z = Vector6::zeros();
    let x = Vector6::new(0.0, 0.0, 0.3, 0.0, std::f64::consts::FRAC_PI_2, 0.0);
    assert!(matches!(
        r.actuator_forces(&x, &z, &z, &z),
        Err(Error::OrientationSingular { convention: "rpy" })
            | Err(Error::Unreachable { .. })
            | Err(Error::Stroke { .. })
    ));
}

#[test]
fn invalid_parameters_name_the_field() {
    let mut p = Params::default();
    p.rod[2] = -1.0;
    assert_eq!(
        Robot::new(p, Convention::Rpy),
        Err(Error::InvalidParams {
            field: "rod",
            leg: Some(3)
        })
    );
    let p = Params {
        inertia: [0.1, 0.1, 0.5],
        ..Params::default()
    };
    assert_eq!(
        Robot::new(p, Convention::Rpy),
        Err(Error::InvalidParams {
            field: "inertia",
            leg: None
        })
    );
    let mut p = Params::default();
    p.guide[0] = [0.0, 0.0, 2.0];
    assert_eq!(
        Robot::new(p, Convention::Rpy),
        Err(Error::InvalidParams {
            field: "guide",
            leg: Some(1)
        })
    );
    let mut p = Params::default();
    p.stroke[5] = [1.0, 0.5];
    assert_eq!(
        Robot::new(p, Convention::Rpy),
        Err(Error::InvalidParams {
            field: "stroke",
            leg: Some(6)
        })
    );
}

#[test]
fn rest_state_of_model_md_section_7() {
    let r = robot(Convention::Rpy);
    let z = Vector6::zeros();
    let q = r.actuator_positions(&Vector6::from(REST)).unwrap();
    let tau = r.actuator_forces(&Vector6::from(REST), &z, &z, &z).unwrap();
    for i in 0..6 {
        assert!((q[i] - 0.966).abs() < 5e-4, "q{} = {}", i + 1, q[i]);
        assert!((tau[i] - 31.1).abs() < 0.05, "τ{} = {}", i + 1, tau[i]);
    }
    let afi = r.afi(&tau);
    assert!((afi[0] - 100.0 * (400.0 - tau[0]) / 400.0).abs() < 1e-12);
}
