//! The rods' axial forces (`Robot::rod_forces`) against statics worked out from the
//! geometry by hand: at rest, the six rod forces along the rods hold the platform and
//! payload against gravity, forces and moments.

use nalgebra::{Vector3, Vector6};
use pgk_generated::{Convention, Design, Robot};
use pgk_reference::Reference;

/// Equilibrium residuals relative to the weight (N, N·m per N·m): rounding only, through
/// a 6×6 solve of condition number ≲ 1e2 here.
const STATIC_TOL: f64 = 1e-12;

#[test]
fn rods_hold_the_platform_at_rest() {
    let mut design = Design::default_robot();
    for (tilt_deg, pose) in [
        (0.0, [0.0, 0.0, 0.3, 0.0, 0.0, 0.0]),
        (0.0, [0.05, -0.03, 0.45, 0.1, -0.05, 0.2]),
        (30.0, [-0.04, 0.02, 0.35, -0.08, 0.06, -0.1]),
    ] {
        design.tilt = [f64::to_radians(tilt_deg); 6];
        let p = design.params();
        let robot = Robot::new(p, Convention::Rpy).expect("robot");
        let x = Vector6::from(pose);
        let zero = Vector6::zeros();
        let tension = robot
            .rod_forces(&x, &zero, &zero, &zero)
            .expect("reachable");
        let q = robot.actuator_positions(&x).expect("reachable");
        let r = Reference::new(&p, Convention::Rpy).rotation(&x);
        let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
        let (pos, tool) = (Vector3::new(x[0], x[1], x[2]), v(p.tool));
        let weight = p.gravity * (p.platform_mass + p.payload_mass);
        let mut force = Vector3::new(0.0, 0.0, -weight);
        // The platform's weight acts at o = P − R·p; the payload's at P.
        let o = pos - r * tool;
        let mut moment = (o - pos).cross(&Vector3::new(0.0, 0.0, -p.gravity * p.platform_mass));
        for i in 0..6 {
            let a = v(p.base[i]) + q[i] * v(p.guide[i]);
            let c = pos + r * (v(p.joint[i]) - tool);
            let e = (a - c) / (a - c).norm();
            // A rod in tension pulls the platform towards its slider.
            force += tension[i] * e;
            moment += (c - pos).cross(&(tension[i] * e));
        }
        assert!(
            force.amax() <= STATIC_TOL * weight,
            "λ = {tilt_deg}°, {x:?}: net force {force}"
        );
        assert!(
            moment.amax() <= STATIC_TOL * weight,
            "λ = {tilt_deg}°, {x:?}: net moment {moment}"
        );
        if tilt_deg == 0.0 && pose[3..] == [0.0; 3] {
            // Hanging from sliders above it, the platform puts every rod in tension.
            assert!(tension.iter().all(|&t| t > 0.0), "{tension}");
        }
    }
}
