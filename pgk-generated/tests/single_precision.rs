//! The `f32` modules against their `f64` twins: every output of every function, on random
//! robots and random states near the home pose, agrees to single precision. Both sides get
//! the same inputs (the f64 side the f32 inputs widened back), so the difference is the
//! arithmetic's alone; docs/codegen.md ("Single precision") measures the whole error, input
//! rounding included, along the paper's motions and near singular poses.
#![cfg(feature = "f32")]
#![allow(clippy::unwrap_used, missing_docs)]

use pgk_generated::{Params, rpy, rpy_default, rpy_default_f32, rpy_f32, zxz, zxz_f32};
use pgk_testkit::Rng;

/// Norm-wise relative error bound of every output against f64, on these states. Measured
/// (`cargo test --release -p pgk-generated --features f32 --test single_precision --
/// --nocapture`): the worst of all outputs is 4.9e-7 for `rpy` (the sliders' forces f_s),
/// 4.4e-7 for `zxz` (f_s) and 5.5e-7 for `rpy_default` (C·ẋ), about 8 units of f32
/// rounding (2⁻²⁴ ≈ 6e-8). The bound leaves 4× for other libms and states; a wrong
/// constant or a lost digit anywhere shows as 1e-5 or more.
const F32_TOL: f64 = 2e-6;

/// Every output of every function of module `$m` (scalar `$t`), named, widened to f64.
macro_rules! outputs {
    ($m:ident, $t:ty $(, $p:expr)?; $x:expr, $xd:expr, $xdd:expr, $w:expr) => {{
        let (x, xd, xdd, w) = ($x, $xd, $xdd, $w);
        let mut out: Vec<(&'static str, Vec<f64>)> = Vec::new();
        let wide = |v: &[$t]| v.iter().map(|&a| f64::from(a)).collect::<Vec<f64>>();
        let (mut o6, mut o36, mut reach) = ([0.0 as $t; 6], [0.0 as $t; 36], [0.0 as $t; 6]);
        $m::actuator_positions($($p,)? x, &mut o6, &mut reach);
        out.push(("actuator_positions q", wide(&o6)));
        out.push(("reach", wide(&reach)));
        $m::actuator_velocities($($p,)? x, xd, &mut o6, &mut reach);
        out.push(("actuator_velocities", wide(&o6)));
        $m::actuator_accelerations($($p,)? x, xd, xdd, &mut o6, &mut reach);
        out.push(("actuator_accelerations", wide(&o6)));
        $m::inverse_jacobian($($p,)? x, &mut o36, &mut reach);
        out.push(("inverse_jacobian", wide(&o36)));
        let (mut o3, mut o9) = ([0.0 as $t; 3], [0.0 as $t; 9]);
        $m::angular_velocity(x, xd, &mut o3);
        out.push(("angular_velocity", wide(&o3)));
        $m::angular_acceleration(x, xd, xdd, &mut o3);
        out.push(("angular_acceleration", wide(&o3)));
        $m::angular_velocity_matrix(x, &mut o9);
        out.push(("angular_velocity_matrix", wide(&o9)));
        $m::mass_matrix($($p,)? x, &mut o36, &mut reach);
        out.push(("mass_matrix M", wide(&o36)));
        $m::coriolis_matrix($($p,)? x, xd, &mut o36, &mut reach);
        out.push(("coriolis_matrix", wide(&o36)));
        $m::coriolis_vector($($p,)? x, xd, &mut o6, &mut reach);
        out.push(("coriolis_vector", wide(&o6)));
        $m::gravity($($p,)? x, &mut o6, &mut reach);
        out.push(("gravity", wide(&o6)));
        $m::generalized_forces($($p,)? x, xd, xdd, w, &mut o6, &mut reach);
        out.push(("generalized_forces Q", wide(&o6)));
        let (mut q, mut j, mut pw, mut fs) = ([0.0 as $t; 6], [0.0 as $t; 36], [0.0 as $t; 6], [0.0 as $t; 6]);
        $m::inverse_dynamics($($p,)? x, xd, xdd, w, &mut q, &mut j, &mut pw, &mut fs, &mut reach);
        out.push(("inverse_dynamics J", wide(&j)));
        out.push(("inverse_dynamics W", wide(&pw)));
        out.push(("inverse_dynamics f_s", wide(&fs)));
        let mut bias = [0.0 as $t; 6];
        $m::dynamics_terms($($p,)? x, xd, w, &mut o36, &mut j, &mut bias, &mut reach);
        out.push(("dynamics_terms bias", wide(&bias)));
        out
    }};
}

/// `‖a − b‖₂ / ‖b‖₂`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    (d / n).sqrt()
}

/// A random state near the home pose, rounded to f32, and the same widened back.
fn state(rng: &mut Rng, zxz: bool) -> ([[f32; 6]; 4], [[f64; 6]; 4]) {
    let a = |rng: &mut Rng, z: f64| {
        [
            rng.range(-0.05, 0.05),
            rng.range(-0.05, 0.05),
            rng.range(0.25, 0.45),
            rng.range(-0.1, 0.1) + z,
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1) + z,
        ]
    };
    let v = |rng: &mut Rng, s: f64| core::array::from_fn(|_| rng.range(-s, s));
    // zxz: θ (the last angle) away from its singularity sin θ = 0.
    let wide = [
        a(rng, if zxz { 0.3 } else { 0.0 }),
        v(rng, 0.3),
        v(rng, 2.0),
        v(rng, 50.0),
    ];
    let narrow = wide.map(|s| s.map(|x| x as f32));
    (narrow, narrow.map(|s| s.map(f64::from)))
}

/// Compares the two outputs' lists; returns the worst relative error and its output.
fn worst(
    a: Vec<(&'static str, Vec<f64>)>,
    b: Vec<(&'static str, Vec<f64>)>,
) -> (f64, &'static str) {
    a.iter()
        .zip(&b)
        .map(|((name, a), (_, b))| (relative(a, b), *name))
        .fold((0.0, ""), |m, e| if e.0 > m.0 { e } else { m })
}

fn random_params(rng: &mut Rng) -> Params {
    pgk_testkit::robot_near_default(rng).params()
}

#[test]
fn parametric_f32_agrees_with_f64_on_random_robots() {
    let mut rng = Rng::new(151);
    let mut max = [(0.0, ""); 2];
    for _ in 0..400 {
        let p = random_params(&mut rng);
        let p32 = p.to_f32();
        // The f64 side reads the same (rounded) parameters.
        let p64 = Params {
            base: p32.base.map(|v| v.map(f64::from)),
            guide: p32.guide.map(|v| v.map(f64::from)),
            joint: p32.joint.map(|v| v.map(f64::from)),
            rod: p32.rod.map(f64::from),
            branch: p32.branch.map(f64::from),
            slider_mass: p32.slider_mass.map(f64::from),
            tool: p32.tool.map(f64::from),
            platform_mass: f64::from(p32.platform_mass),
            inertia: p32.inertia.map(f64::from),
            payload_mass: f64::from(p32.payload_mass),
            gravity: f64::from(p32.gravity),
            ..p
        };
        for (k, zxz_conv) in [false, true].into_iter().enumerate() {
            let ([x, xd, xdd, w], [xw, xdw, xddw, ww]) = state(&mut rng, zxz_conv);
            let (a, b) = if zxz_conv {
                (
                    outputs!(zxz_f32, f32, &p32; &x, &xd, &xdd, &w),
                    outputs!(zxz, f64, &p64; &xw, &xdw, &xddw, &ww),
                )
            } else {
                (
                    outputs!(rpy_f32, f32, &p32; &x, &xd, &xdd, &w),
                    outputs!(rpy, f64, &p64; &xw, &xdw, &xddw, &ww),
                )
            };
            let e = worst(a, b);
            if e.0 > max[k].0 {
                max[k] = e;
            }
        }
    }
    println!(
        "worst norm-wise relative error: rpy {:?}, zxz {:?}",
        max[0], max[1]
    );
    for (conv, (e, name)) in ["rpy", "zxz"].iter().zip(max) {
        assert!(e < F32_TOL, "{conv} {name}: {e:e}");
    }
}

#[test]
fn folded_f32_agrees_with_f64() {
    let mut rng = Rng::new(152);
    let mut max = (0.0, "");
    for _ in 0..400 {
        let ([x, xd, xdd, w], [xw, xdw, xddw, ww]) = state(&mut rng, false);
        let e = worst(
            outputs!(rpy_default_f32, f32; &x, &xd, &xdd, &w),
            outputs!(rpy_default, f64; &xw, &xdw, &xddw, &ww),
        );
        if e.0 > max.0 {
            max = e;
        }
    }
    println!("worst norm-wise relative error: rpy_default {max:?}");
    // The folded constants are rounded to f32 where the f64 side keeps them exact: that
    // is a relative 6e-8 change of each parameter, inside the same bound.
    assert!(max.0 < F32_TOL, "{}: {:e}", max.1, max.0);
}
