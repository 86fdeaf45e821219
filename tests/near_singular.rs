//! Near-singular poses: the actuator forces stay right as the twist Jacobian `J`
//! approaches a singularity, against the independent reference, up to a 2-norm condition
//! number of 1e6; beyond [`MAX_CONDITION`] (a 1-norm estimate, 1e8) they are refused with
//! `Error::Singular` carrying the estimate, never returned wrong.
//!
//! The singular pose: the default robot rolled about X at its home height. Along the roll
//! the condition number of `J` rises from 18 at α = 0 to a singularity near α = 1.56 rad
//! (found here by golden-section search), where the rods' lines of action become
//! linearly dependent and the forces grow like the condition number. Strokes are widened
//! so that only the singularity decides. Run with `--nocapture` for the table.

#![allow(clippy::unwrap_used, missing_docs)]

use nalgebra::{Matrix6, Vector6};
use pgk_generated::{Convention, Design, Error, MAX_CONDITION, Params, Robot};
use pgk_reference::Reference;

/// Relative error allowed per unit of condition number: a backward-stable solve has a
/// forward error of order cond·ε (ε = 2.2e-16); 16ε leaves room for the two codes'
/// different rounding of the right-hand sides (1e-12 floor for well-conditioned poses).
const PER_COND: f64 = 16.0 * f64::EPSILON;
const FLOOR: f64 = 1e-12;

fn params() -> Params {
    let mut p = Design::default_robot().params();
    for s in &mut p.stroke {
        *s = [-10.0, 10.0];
    }
    p
}

fn pose(alpha: f64) -> Vector6<f64> {
    Vector6::new(0.0, 0.0, 0.3, alpha, 0.0, 0.0)
}

/// 2-norm condition number of the reference's twist Jacobian.
fn cond(r: &Reference, alpha: f64) -> f64 {
    let j: Matrix6<f64> = r.twist_jacobian(&pose(alpha)).unwrap();
    let s = j.singular_values();
    s.max() / s.min()
}

/// The roll of largest condition number in `[lo, hi]` (golden-section search on a
/// unimodal peak).
fn peak(r: &Reference, mut lo: f64, mut hi: f64) -> f64 {
    let phi = 0.5 * (5.0_f64.sqrt() - 1.0);
    for _ in 0..200 {
        let a = hi - phi * (hi - lo);
        let b = lo + phi * (hi - lo);
        if cond(r, a) > cond(r, b) {
            hi = b;
        } else {
            lo = a;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// The roll in `[lo, peak]` where the condition number is `target` (bisection; the
/// condition number rises monotonically towards the peak).
fn roll_at(r: &Reference, target: f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cond(r, mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The same physical pose in `zxz`: R = Rx(α) is (ψ, φ, θ) = (0, 0, α).
fn zxz_pose(alpha: f64) -> Vector6<f64> {
    Vector6::new(0.0, 0.0, 0.3, 0.0, 0.0, alpha)
}

#[test]
fn forces_stay_right_up_to_cond_1e6_and_are_refused_beyond_the_threshold() {
    let p = params();
    let r = Reference::new(&p, Convention::Rpy);
    let robot = Robot::new(p, Convention::Rpy).unwrap();
    let robot_zxz = Robot::new(p, Convention::Zxz).unwrap();
    let r_zxz = Reference::new(&p, Convention::Zxz);
    let star = peak(&r, 1.45, 1.62);
    let start = 1.0;
    assert!(cond(&r, start) < 1e2);
    assert!(
        cond(&r, star) > 1e9,
        "no singularity: peak cond {:e}",
        cond(&r, star)
    );
    let xd = Vector6::new(0.05, -0.02, 0.03, 0.1, -0.2, 0.15);
    let xdd = Vector6::new(0.3, 0.1, -0.2, 0.5, 0.4, -0.3);
    let w = Vector6::new(20.0, -10.0, 5.0, 1.0, -2.0, 0.5);
    println!("singular roll α* = {star:.12} rad");
    println!("| cond₂(J) | α (rad) | max |τ| (N) | rel. error vs reference | allowed |");
    for target in [1e2, 1e3, 1e4, 1e5, 1e6] {
        let alpha = roll_at(&r, target, start, star);
        let c = cond(&r, alpha);
        let x = pose(alpha);
        let tau = robot.actuator_forces(&x, &xd, &xdd, &w).unwrap();
        let want = r.actuator_forces(&x, &xd, &xdd, &w).unwrap();
        let err = (tau - want).amax() / want.amax();
        let allowed = FLOOR.max(PER_COND * c);
        println!(
            "| {c:.1e} | {alpha:.9} | {:.3e} | {err:.1e} | {allowed:.1e} |",
            want.amax()
        );
        assert!(err <= allowed, "cond {c:e}: τ off by {err:e}");
        // zxz at the same physical pose (its own rates): against the zxz reference.
        let xz = zxz_pose(alpha);
        let tz = robot_zxz.actuator_forces(&xz, &xd, &xdd, &w).unwrap();
        let wz = r_zxz.actuator_forces(&xz, &xd, &xdd, &w).unwrap();
        let ez = (tz - wz).amax() / wz.amax();
        assert!(ez <= allowed, "zxz, cond {c:e}: τ off by {ez:e}");
    }
    // Beyond the threshold: refused, with the estimate.
    let mut refused = 0;
    for target in [1e9, 1e10] {
        let alpha = roll_at(&r, target, start, star);
        match robot.actuator_forces(&pose(alpha), &xd, &xdd, &w) {
            Err(Error::Singular { condition }) => {
                assert!(condition > MAX_CONDITION, "{condition:e}");
                println!(
                    "cond₂ {:.1e}: Singular {{ condition: {condition:.2e} }}",
                    cond(&r, alpha)
                );
                refused += 1;
            }
            other => panic!("cond {target:e}: expected Singular, got {other:?}"),
        }
        assert!(matches!(
            robot_zxz.actuator_forces(&zxz_pose(alpha), &xd, &xdd, &w),
            Err(Error::Singular { condition }) if condition > MAX_CONDITION
        ));
    }
    assert_eq!(refused, 2);
    // And exactly at the peak.
    assert!(matches!(
        robot.actuator_forces(&pose(star), &xd, &xdd, &w),
        Err(Error::Singular { .. })
    ));
}
