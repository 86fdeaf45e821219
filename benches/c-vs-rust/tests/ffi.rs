//! The generated C, called in-process through FFI, against the generated Rust: every
//! output of the four linked functions, parametric on random robots and folded on the
//! default robot, to 1e-14 relative (the same operations in the same order, both IEEE
//! double; only the C library's sin/cos/sqrt may differ from Rust's in the last bit).

use pgk_cbench::{CParams, folded, parametric};
use pgk_generated::{Params, rpy, rpy_default};
use pgk_testkit::Rng;

/// Relative agreement of C and Rust (as `pgk-generated/tests/c_backend.rs`).
const C_TOL: f64 = 1e-14;

/// `c` and `rust` agree to [`C_TOL`] relative to the larger of the output's largest
/// magnitude and 1.
fn compare(c: &[f64], rust: &[f64], what: &str) {
    let scale = rust.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for (k, (a, b)) in c.iter().zip(rust).enumerate() {
        assert!(
            (a - b).abs() <= C_TOL * scale,
            "{what}: value {k}: C {a} vs Rust {b}"
        );
    }
}

/// Every output of the four functions of module `$m` (with the parameters `$p`, if any)
/// as one list.
macro_rules! outputs {
    ($m:ident $(, $p:expr)?; $x:expr, $xd:expr, $xdd:expr, $w:expr) => {{
        let (x, xd, xdd, w) = ($x, $xd, $xdd, $w);
        let mut out: Vec<f64> = Vec::new();
        let (mut q, mut m, mut gf, mut reach) = ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6]);
        $m::actuator_positions($($p,)? x, &mut q, &mut reach);
        out.extend(q);
        out.extend(reach);
        $m::mass_matrix($($p,)? x, &mut m, &mut reach);
        out.extend(m);
        out.extend(reach);
        $m::generalized_forces($($p,)? x, xd, xdd, w, &mut gf, &mut reach);
        out.extend(gf);
        out.extend(reach);
        let (mut j, mut pw, mut fs) = ([0.0; 36], [0.0; 6], [0.0; 6]);
        $m::inverse_dynamics($($p,)? x, xd, xdd, w, &mut q, &mut j, &mut pw, &mut fs, &mut reach);
        out.extend(q);
        out.extend(j);
        out.extend(pw);
        out.extend(fs);
        out.extend(reach);
        out
    }};
}

#[test]
fn folded_c_equals_the_rust() {
    let mut rng = Rng::new(1501);
    for _ in 0..200 {
        let [x, xd, xdd, w] = pgk_testkit::state_near_home(&mut rng);
        compare(
            &outputs!(folded; &x, &xd, &xdd, &w),
            &outputs!(rpy_default; &x, &xd, &xdd, &w),
            "folded",
        );
    }
}

#[test]
fn parametric_c_equals_the_rust_on_random_robots() {
    let mut rng = Rng::new(1502);
    for _ in 0..200 {
        let d = pgk_testkit::robot_near_default(&mut rng);
        let p: Params = d.params();
        let cp = CParams::from(&p);
        let [x, xd, xdd, w] = pgk_testkit::state_near_home(&mut rng);
        compare(
            &outputs!(parametric, &cp; &x, &xd, &xdd, &w),
            &outputs!(rpy, &p; &x, &xd, &xdd, &w),
            "parametric",
        );
    }
}

#[test]
fn the_c_reads_the_parameters_it_is_given() {
    // The check above is meaningful only if the C reads the parameters where CParams puts
    // them: a robot with a different platform mass gives a different C mass matrix.
    let p = Params::default();
    let mut heavier = p;
    heavier.platform_mass *= 2.0;
    let x = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0];
    let (mut a, mut b, mut r) = ([0.0; 36], [0.0; 36], [0.0; 6]);
    parametric::mass_matrix(&CParams::from(&p), &x, &mut a, &mut r);
    parametric::mass_matrix(&CParams::from(&heavier), &x, &mut b, &mut r);
    assert!(
        a.iter().zip(&b).any(|(u, v)| (u - v).abs() > 1e-3),
        "the C reads platform_mass"
    );
}
