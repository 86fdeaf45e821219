//! The C backend against the Rust functions. The same models, generated as C by
//! `pgk_codegen::generate_c`, are compiled by the system C compiler with
//! `-std=c99 -Wall -Wextra -Werror` (and the header as C++ with `-Wall -Werror`), and a
//! driver, written here from the model's function specifications, reads states on stdin
//! and prints every output; they agree with the generated Rust to 1e-14 relative, on
//! random states and, parametric, on random robots. The default robot's folded C needs
//! pgk-generated's feature `specialised` (its Rust twin `rpy_default`). Through a process
//! rather than FFI, so the test needs no `unsafe`.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};

use pgk_codegen::{COptions, Input, Model, Scalar, generate_c};
use pgk_generated::{Params, rpy};
use pgk_models::pgk::{Convention, leg_kernels, model};
use pgk_testkit::{COpt, Rng};

/// Relative agreement of C and Rust: the same operations in the same order, both IEEE
/// double; only the math library's sin/cos/sqrt may differ in the last bit (libm vs std),
/// carried through a few hundred operations.
const C_TOL: f64 = 1e-14;

/// Relative agreement of the `float` C and the `f32` Rust: the same operations in the same
/// order, both IEEE single. Measured: identical to the last bit on these states (Rust's
/// `f32` methods call the same C library's `sinf`/`cosf` as the C does); the tolerance
/// is [`C_TOL`]'s in units of the type's rounding (1e-14 ≈ 45 ulp of f64, 45 ulp of f32 ≈
/// 5e-6), for another C library.
#[cfg(feature = "f32")]
const C_TOL_F32: f64 = 5e-6;

/// Generates `m` as C of `scalar` into `dir` as `NAME.h` and `NAME.c`; returns the files.
fn write_c_of(dir: &Path, m: &Model, name: &str, scalar: Scalar) -> pgk_codegen::CFiles {
    let options = COptions {
        header_name: name.into(),
        scalar,
        ..COptions::default()
    };
    let files = generate_c(&m.graph, &m.functions, &options).expect("generates");
    std::fs::write(dir.join(format!("{name}.h")), &files.header).expect("write");
    std::fs::write(dir.join(format!("{name}.c")), &files.source).expect("write");
    files
}

/// [`write_c_of`] in `double`.
fn write_c(dir: &Path, m: &Model, name: &str) -> pgk_codegen::CFiles {
    write_c_of(dir, m, name, Scalar::F64)
}

/// Compiles `files` at `opt` (and, as C++, the header) and the driver; returns the driver.
fn build(dir: &Path, name: &str, driver: &str, opt: COpt) -> std::path::PathBuf {
    let c = |args: &[&str]| {
        let o = Command::new("cc")
            .args(args)
            .current_dir(dir)
            .output()
            .expect("cc runs");
        assert!(
            o.status.success(),
            "cc {args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    std::fs::write(dir.join("driver.c"), driver).expect("write");
    let (src, hdr) = (format!("{name}.c"), format!("{name}.h"));
    let level = opt.flag();
    c(&[
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-pedantic",
        level,
        "-c",
        &src,
    ]);
    // The header as C++ (extern "C", __restrict).
    std::fs::write(
        dir.join("as_cpp.cpp"),
        format!("#include \"{hdr}\"\nint main() {{ return 0; }}\n"),
    )
    .expect("write");
    let o = Command::new("c++")
        .args(["-Wall", "-Wextra", "-Werror", "-c", "as_cpp.cpp"])
        .current_dir(dir)
        .output()
        .expect("c++ runs");
    assert!(
        o.status.success(),
        "c++: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    c(&[
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-O2",
        "-o",
        "driver",
        "driver.c",
        &format!("{name}.o"),
        "-lm",
    ]);
    dir.join("driver")
}

/// A driver that reads, per case, the parameters (in the struct input's field order, if
/// any) and then each array input, calls every function and prints every output, in
/// `double`.
fn driver(m: &Model, name: &str, prefix: &str) -> String {
    driver_of(m, name, prefix, Scalar::F64)
}

/// [`driver`] for C of `scalar` (`float`: read with `%f`, printed with 9 digits, which
/// round-trip).
fn driver_of(m: &Model, name: &str, prefix: &str, scalar: Scalar) -> String {
    let (ty, read, print) = match scalar {
        Scalar::F64 => ("double", "%lf", "%.17g"),
        Scalar::F32 => ("float", "%f", "%.9g"),
    };
    let mut d = format!("#include <stdio.h>\n#include \"{name}.h\"\n\nint main(void) {{\n");
    let mut arrays: Vec<(String, usize)> = Vec::new();
    let mut structs: Vec<(String, String, Vec<pgk_codegen::FieldPath>)> = Vec::new();
    for f in &m.functions {
        for i in &f.inputs {
            match i {
                Input::Array { name, symbols } => {
                    if !arrays.iter().any(|(n, _)| n == name) {
                        arrays.push((name.clone(), symbols.len()));
                    }
                }
                Input::Struct { name, ty, fields } => {
                    if !structs.iter().any(|(n, ..)| n == name) {
                        structs.push((
                            name.clone(),
                            ty.to_lowercase(),
                            fields.iter().map(|(p, _)| p.clone()).collect(),
                        ));
                    }
                }
            }
        }
    }
    for (n, ty, _) in &structs {
        let _ = writeln!(d, "    {prefix}{ty} {n}_value;");
    }
    for (n, len) in &arrays {
        let _ = writeln!(d, "    {ty} {n}[{len}];");
    }
    let _ = writeln!(d, "    for (;;) {{");
    for (n, _, fields) in &structs {
        for p in fields {
            let idx: String = p.indices.iter().map(|i| format!("[{i}]")).collect();
            let _ = writeln!(
                d,
                "        if (scanf(\"{read}\", &{n}_value.{}{idx}) != 1) return 0;",
                p.field
            );
        }
    }
    for (n, len) in &arrays {
        let _ = writeln!(
            d,
            "        for (int k = 0; k < {len}; ++k) if (scanf(\"{read}\", &{n}[k]) != 1) return 0;"
        );
    }
    for f in &m.functions {
        let mut args = Vec::new();
        for i in &f.inputs {
            match i {
                Input::Array { name, .. } => args.push(name.clone()),
                Input::Struct { name, .. } => args.push(format!("&{name}_value")),
            }
        }
        let _ = writeln!(d, "        {{");
        for (k, o) in f.outputs.iter().enumerate() {
            let _ = writeln!(d, "            {ty} o{k}[{}];", o.values.len());
            args.push(format!("o{k}"));
        }
        let _ = writeln!(d, "            {prefix}{}({});", f.name, args.join(", "));
        for (k, o) in f.outputs.iter().enumerate() {
            let _ = writeln!(
                d,
                "            for (int i = 0; i < {}; ++i) printf(\"{print}\\n\", o{k}[i]);",
                o.values.len()
            );
        }
        let _ = writeln!(d, "        }}");
    }
    d.push_str("    }\n}\n");
    d
}

/// Every output of every function, in the model's order, from the generated Rust module
/// `$m` (with `$p` as its parameters argument, or none).
macro_rules! rust_outputs {
    ($m:ident $(, $p:expr)?; $x:expr, $xd:expr, $xdd:expr, $w:expr) => {{
        let (x, xd, xdd, w) = ($x, $xd, $xdd, $w);
        let mut out: Vec<f64> = Vec::new();
        let (mut q, mut qd, mut qdd, mut l, mut reach) = ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 36], [0.0; 6]);
        $m::actuator_positions($($p,)? x, &mut q, &mut reach); out.extend(q.map(f64::from)); out.extend(reach.map(f64::from));
        $m::actuator_velocities($($p,)? x, xd, &mut qd, &mut reach); out.extend(qd.map(f64::from)); out.extend(reach.map(f64::from));
        $m::actuator_accelerations($($p,)? x, xd, xdd, &mut qdd, &mut reach); out.extend(qdd.map(f64::from)); out.extend(reach.map(f64::from));
        $m::inverse_jacobian($($p,)? x, &mut l, &mut reach); out.extend(l.map(f64::from)); out.extend(reach.map(f64::from));
        let (mut om, mut ep, mut h) = ([0.0; 3], [0.0; 3], [0.0; 9]);
        $m::angular_velocity(x, xd, &mut om); out.extend(om.map(f64::from));
        $m::angular_acceleration(x, xd, xdd, &mut ep); out.extend(ep.map(f64::from));
        $m::angular_velocity_matrix(x, &mut h); out.extend(h.map(f64::from));
        let (mut mm, mut c) = ([0.0; 36], [0.0; 36]);
        $m::mass_matrix($($p,)? x, &mut mm, &mut reach); out.extend(mm.map(f64::from)); out.extend(reach.map(f64::from));
        $m::coriolis_matrix($($p,)? x, xd, &mut c, &mut reach); out.extend(c.map(f64::from)); out.extend(reach.map(f64::from));
        let (mut cv, mut g, mut gf) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        $m::coriolis_vector($($p,)? x, xd, &mut cv, &mut reach); out.extend(cv.map(f64::from)); out.extend(reach.map(f64::from));
        $m::gravity($($p,)? x, &mut g, &mut reach); out.extend(g.map(f64::from)); out.extend(reach.map(f64::from));
        $m::generalized_forces($($p,)? x, xd, xdd, w, &mut gf, &mut reach); out.extend(gf.map(f64::from)); out.extend(reach.map(f64::from));
        let mut en = [0.0; 2];
        $m::energies($($p,)? x, xd, &mut en, &mut reach); out.extend(en.map(f64::from)); out.extend(reach.map(f64::from));
        $m::kinematics($($p,)? x, &mut q, &mut l, &mut reach); out.extend(q.map(f64::from)); out.extend(l.map(f64::from)); out.extend(reach.map(f64::from));
        let mut bias = [0.0; 6];
        $m::dynamics_terms($($p,)? x, xd, w, &mut mm, &mut l, &mut bias, &mut reach);
        out.extend(mm.map(f64::from)); out.extend(l.map(f64::from)); out.extend(bias.map(f64::from)); out.extend(reach.map(f64::from));
        let (mut j, mut pw, mut fs) = ([0.0; 36], [0.0; 6], [0.0; 6]);
        $m::inverse_dynamics($($p,)? x, xd, xdd, w, &mut q, &mut j, &mut pw, &mut fs, &mut reach);
        out.extend(q.map(f64::from)); out.extend(j.map(f64::from)); out.extend(pw.map(f64::from)); out.extend(fs.map(f64::from)); out.extend(reach.map(f64::from));
        let (mut r, mut s) = ([0.0; 9], [0.0; 18]);
        $m::simulation_terms($($p,)? x, xd, xdd, w, &mut q, &mut qd, &mut qdd, &mut j, &mut pw, &mut fs, &mut r, &mut s, &mut reach);
        out.extend(q.map(f64::from)); out.extend(qd.map(f64::from)); out.extend(qdd.map(f64::from)); out.extend(j.map(f64::from)); out.extend(pw.map(f64::from)); out.extend(fs.map(f64::from)); out.extend(r.map(f64::from)); out.extend(s.map(f64::from)); out.extend(reach.map(f64::from));
        out
    }};
}

/// The outputs of the `…_massless_rods` functions of a parametric module, in the model's
/// order (after every other function).
macro_rules! massless_rods_outputs {
    ($m:ident, $p:expr; $x:expr, $xd:expr, $xdd:expr, $w:expr) => {{
        let (p, x, xd, xdd, w) = ($p, $x, $xd, $xdd, $w);
        let mut out: Vec<f64> = Vec::new();
        let (mut q, mut qd, mut qdd, mut l, mut reach) =
            ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 36], [0.0; 6]);
        let (mut mm, mut bias, mut j, mut pw, mut fs) =
            ([0.0; 36], [0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6]);
        $m::mass_matrix_massless_rods(p, x, &mut mm, &mut reach);
        out.extend(mm);
        out.extend(reach);
        let (mut cv, mut g, mut gf) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        $m::coriolis_vector_massless_rods(p, x, xd, &mut cv, &mut reach);
        out.extend(cv);
        out.extend(reach);
        $m::gravity_massless_rods(p, x, &mut g, &mut reach);
        out.extend(g);
        out.extend(reach);
        $m::generalized_forces_massless_rods(p, x, xd, xdd, w, &mut gf, &mut reach);
        out.extend(gf);
        out.extend(reach);
        $m::dynamics_terms_massless_rods(p, x, xd, w, &mut mm, &mut l, &mut bias, &mut reach);
        out.extend(mm);
        out.extend(l);
        out.extend(bias);
        out.extend(reach);
        $m::inverse_dynamics_massless_rods(
            p, x, xd, xdd, w, &mut q, &mut j, &mut pw, &mut fs, &mut reach,
        );
        out.extend(q);
        out.extend(j);
        out.extend(pw);
        out.extend(fs);
        out.extend(reach);
        let (mut r, mut s) = ([0.0; 9], [0.0; 18]);
        $m::simulation_terms_massless_rods(
            p, x, xd, xdd, w, &mut q, &mut qd, &mut qdd, &mut j, &mut pw, &mut fs, &mut r, &mut s,
            &mut reach,
        );
        out.extend(q);
        out.extend(qd);
        out.extend(qdd);
        out.extend(j);
        out.extend(pw);
        out.extend(fs);
        out.extend(r);
        out.extend(s);
        out.extend(reach);
        out
    }};
}

/// The signature of the generated `residual_derivatives` and its `…_massless_rods` twin.
type Residual = fn(
    &Params,
    &[f64; 6],
    &[f64; 6],
    &[f64; 6],
    &[f64; 6],
    &[f64; 6],
    &mut [f64; 6],
    &mut [f64; 36],
    &mut [f64; 36],
    &mut [f64; 36],
    &mut [f64; 36],
    &mut [f64; 36],
    &mut [f64; 6],
);

/// The outputs of `f` (`residual_derivatives` or its twin) in order.
fn residual_outputs(f: Residual, p: &Params, [x, xd, xdd, w, tau]: [&[f64; 6]; 5]) -> Vec<f64> {
    let (mut r, mut reach) = ([0.0; 6], [0.0; 6]);
    let mut m: [[f64; 36]; 5] = [[0.0; 36]; 5];
    let [a, b, c, d, e] = &mut m;
    f(p, x, xd, xdd, w, tau, &mut r, a, b, c, d, e, &mut reach);
    let mut out = r.to_vec();
    out.extend(m.iter().flatten());
    out.extend(reach);
    out
}

/// The outputs of the parametric `rpy::regressor_terms` in order.
fn regressor_outputs(p: &Params, [x, xd, xdd]: [&[f64; 6]; 3]) -> Vec<f64> {
    let (mut q, mut qd, mut j, mut reach) = ([0.0; 6], [0.0; 6], [0.0; 36], [0.0; 6]);
    let (mut yw, mut ys) = ([0.0; 96], [0.0; 18]);
    rpy::regressor_terms(
        p, x, xd, xdd, &mut q, &mut qd, &mut j, &mut yw, &mut ys, &mut reach,
    );
    [&q[..], &qd, &j, &yw, &ys, &reach].concat()
}

/// The outputs of the folded `rpy_default::regressor_terms` in order.
#[cfg(feature = "specialised")]
fn folded_regressor_outputs([x, xd, xdd]: [&[f64; 6]; 3]) -> Vec<f64> {
    let (mut q, mut qd, mut j, mut reach) = ([0.0; 6], [0.0; 6], [0.0; 36], [0.0; 6]);
    let (mut yw, mut ys) = ([0.0; 96], [0.0; 18]);
    pgk_generated::rpy_default::regressor_terms(
        x, xd, xdd, &mut q, &mut qd, &mut j, &mut yw, &mut ys, &mut reach,
    );
    [&q[..], &qd, &j, &yw, &ys, &reach].concat()
}

/// The driver's output for `input`, each line parsed as a double.
fn run(driver: &Path, input: &str) -> Vec<f64> {
    run_lines(driver, input)
        .iter()
        .map(|l| {
            l.parse::<f64>()
                .unwrap_or_else(|_| panic!("a number: {l:?}"))
        })
        .collect()
}

/// The driver's output for `input`, line by line.
fn run_lines(driver: &Path, input: &str) -> Vec<String> {
    let mut child = Command::new(driver)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("driver runs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write");
    let out = child.wait_with_output().expect("driver output");
    assert!(out.status.success());
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_owned)
        .collect()
}

fn compare(c: &[f64], rust: &[f64], what: &str) {
    compare_to(c, rust, what, C_TOL);
}

/// [`compare`] with the tolerance `tol`.
fn compare_to(c: &[f64], rust: &[f64], what: &str, tol: f64) {
    assert_eq!(c.len(), rust.len(), "{what}: output count");
    let scale = rust.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for (k, (a, b)) in c.iter().zip(rust).enumerate() {
        let same_nan = a.is_nan() && b.is_nan();
        assert!(
            same_nan || (a - b).abs() <= tol * scale.max(b.abs()),
            "{what}: value {k}: C {a} vs Rust {b}"
        );
    }
}

fn numbers(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:e}\n")).collect()
}

/// The derivatives, the single function and the leg kernels: the parametric ones' C is
/// checked here (the single function) or through the C kit (tests/c_kit.rs), and
/// pgk-generated's folded build leaves them out.
#[cfg(feature = "specialised")]
fn derivative_kernel(name: &str) -> bool {
    name == "residual_derivatives" || leg_kernels::NAMES.contains(&name)
}

#[cfg(feature = "specialised")]
#[test]
fn c_of_the_default_robot_equals_the_rust() {
    use pgk_generated::rpy_default;
    let mut m = model(Convention::Rpy, Some(&Params::default())).expect("derives");
    // As `pgk generate` emits it but without the derivatives (the parametric test below
    // checks the single function's C, tests/c_kit.rs the leg kernels' through the kit),
    // and regressor_terms last.
    m.functions.retain(|f| !derivative_kernel(&f.name));
    assert_eq!(
        m.functions.last().map(|f| f.name.as_str()),
        Some("regressor_terms")
    );
    let dir = tempfile::tempdir().expect("temp dir");
    write_c(dir.path(), &m, "robot");
    let exe = build(
        dir.path(),
        "robot",
        &driver(&m, "robot", "pgk_"),
        COpt::Release,
    );
    let mut rng = Rng::new(41);
    let (mut input, mut want, mut want_regressor) = (String::new(), Vec::new(), Vec::new());
    for _ in 0..50 {
        let [x, xd, xdd, w] = pgk_testkit::state_near_home(&mut rng);
        input.push_str(&numbers(&[x, xd, xdd, w].concat()));
        want.push(rust_outputs!(rpy_default; &x, &xd, &xdd, &w));
        want_regressor.push(folded_regressor_outputs([&x, &xd, &xdd]));
    }
    let got = run(&exe, &input);
    let per_case = want[0].len() + want_regressor[0].len();
    assert_eq!(got.len(), per_case * want.len(), "output count");
    let (mut folded, mut regressor) = (Vec::new(), Vec::new());
    for case in got.chunks(per_case) {
        let (a, b) = case.split_at(want[0].len());
        folded.extend_from_slice(a);
        regressor.extend_from_slice(b);
    }
    compare(&folded, &want.concat(), "rpy_default");
    compare(
        &regressor,
        &want_regressor.concat(),
        "rpy_default's regressor_terms",
    );
}

#[test]
fn parametric_c_equals_the_rust_on_random_robots() {
    let mut m = model(Convention::Rpy, None).expect("derives");
    // The leg kernels take the partial sums of one another as inputs; their folded C is
    // checked through the C kit's derivatives (tests/c_kit.rs).
    m.functions
        .retain(|f| !leg_kernels::NAMES.contains(&f.name.as_str()));
    let dir = tempfile::tempdir().expect("temp dir");
    let files = write_c(dir.path(), &m, "robot");
    assert!(
        files.header.contains("typedef struct pgk_params"),
        "the parameter struct"
    );
    let exe = build(
        dir.path(),
        "robot",
        &driver(&m, "robot", "pgk_"),
        COpt::Quick,
    );
    let fields: Vec<pgk_params::Element> = pgk_params::Element::all().to_vec();
    let mut rng = Rng::new(43);
    let (mut input, mut want) = (String::new(), Vec::new());
    for _ in 0..30 {
        let d = pgk_testkit::robot_near_default(&mut rng);
        let p = d.params();
        let values: Vec<f64> = fields.iter().map(|e| e.get(&p)).collect();
        input.push_str(&numbers(&values));
        let [x, xd, xdd, w] = pgk_testkit::state_near_home(&mut rng);
        let tau: [f64; 6] = core::array::from_fn(|_| rng.range(-300.0, 300.0));
        input.push_str(&numbers(&[x, xd, xdd, w, tau].concat()));
        want.extend(rust_outputs!(rpy, &p; &x, &xd, &xdd, &w));
        want.extend(residual_outputs(
            rpy::residual_derivatives,
            &p,
            [&x, &xd, &xdd, &w, &tau],
        ));
        want.extend(massless_rods_outputs!(rpy, &p; &x, &xd, &xdd, &w));
        want.extend(residual_outputs(
            rpy::residual_derivatives_massless_rods,
            &p,
            [&x, &xd, &xdd, &w, &tau],
        ));
        // The regressor's terms (docs/model.md section 15), the parametric model's last.
        want.extend(regressor_outputs(&p, [&x, &xd, &xdd]));
    }
    compare(&run(&exe, &input), &want, "rpy");
}

#[cfg(all(feature = "f32", feature = "specialised"))]
#[test]
fn float_c_of_the_default_robot_equals_the_f32_rust() {
    use pgk_generated::rpy_default_f32;
    let mut m = model(Convention::Rpy, Some(&Params::default())).expect("derives");
    // The functions of rpy_default_f32 (the double test above checks the other two's C).
    m.functions
        .retain(|f| !derivative_kernel(&f.name) && f.name != "regressor_terms");
    let dir = tempfile::tempdir().expect("temp dir");
    let files = write_c_of(dir.path(), &m, "robot", Scalar::F32);
    assert!(!files.source.contains("double"), "float throughout");
    assert!(files.source.contains("sqrtf("), "float math");
    let exe = build(
        dir.path(),
        "robot",
        &driver_of(&m, "robot", "pgk_", Scalar::F32),
        COpt::Quick,
    );
    let mut rng = Rng::new(45);
    let (mut input, mut want) = (String::new(), Vec::new());
    let (mut exact, mut total) = (0, 0);
    for _ in 0..50 {
        let [x, xd, xdd, w] = pgk_testkit::state_near_home(&mut rng).map(|v| v.map(|a| a as f32));
        // Printed with 9 digits, read back by scanf as the same floats.
        let widened: Vec<f64> = [x, xd, xdd, w]
            .concat()
            .iter()
            .map(|&a| f64::from(a))
            .collect();
        input.push_str(&numbers(&widened));
        want.extend(rust_outputs!(rpy_default_f32; &x, &xd, &xdd, &w));
    }
    // Parsed as floats (9 digits read back as the float printed), then widened.
    let got: Vec<f64> = run_lines(&exe, &input)
        .iter()
        .map(|l| {
            f64::from(
                l.parse::<f32>()
                    .unwrap_or_else(|_| panic!("a number: {l:?}")),
            )
        })
        .collect();
    for (a, b) in got.iter().zip(&want) {
        total += 1;
        exact += usize::from(a == b || (a.is_nan() && b.is_nan()));
    }
    println!("float C equal to the f32 Rust in {exact} of {total} values");
    compare_to(&got, &want, "rpy_default in float", C_TOL_F32);
}
