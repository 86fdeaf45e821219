//! A shim, in cranelift's manner: pgk-models derives the 6-PGK functions, pgk-codegen
//! writes them into OUT_DIR through the same `Config` a user's build script would use.
//! One file per orientation convention with every robot parameter symbolic, plus (with the
//! `specialised` feature) an `rpy` build with the default robot's numbers folded in; with the `f32`
//! feature each also in single precision (`*_f32.rs`), printed from the same lowering as
//! its `f64` file; with the `batch` feature the parametric builds' simulation functions
//! also over lanes (`*_lanes.rs`), from the same lowering. Set
//! `PGK_GENERATED_DIR` to also write a copy there for people to read. Errors are reported
//! as one line and a non-zero exit, never a panic.

use pgk_codegen::{Config, LaneOptions, Scalar};
use pgk_models::pgk::{Convention, leg_kernels, model};

/// The functions printed over lanes with the `batch` feature: what a simulation evaluates
/// at every sample (`simulation_terms`, and the functions it gathers), the mass
/// matrix, the `…_massless_rods` variants of these that pgk-models makes, the
/// regressor's terms (`Robot::regressor_batch`) and the residual derivatives' pieces
/// (`leg_kernels::NAMES`, for the batched derivatives of `derivatives_batch.rs`).
const BATCHED: [&str; 16] = [
    "actuator_positions",
    "actuator_velocities",
    "actuator_accelerations",
    "mass_matrix",
    "generalized_forces",
    "inverse_dynamics",
    "simulation_terms",
    "mass_matrix_massless_rods",
    "generalized_forces_massless_rods",
    "inverse_dynamics_massless_rods",
    "simulation_terms_massless_rods",
    "regressor_terms",
    leg_kernels::NAMES[0],
    leg_kernels::NAMES[1],
    leg_kernels::NAMES[2],
    leg_kernels::NAMES[3],
];

fn run() -> Result<(), String> {
    let mut config = Config::new();
    config.mirror_dir_from_env("PGK_GENERATED_DIR");
    let default_robot = pgk_params::Params::default();
    // Cargo sets this for the build script when the package's `f32` feature is on.
    let single = std::env::var_os("CARGO_FEATURE_F32").is_some();
    // And this when `batch` is on: the parametric builds also over lanes.
    let batch = std::env::var_os("CARGO_FEATURE_BATCH").is_some();
    // And this when `specialised` is on: the default robot's numbers folded in too.
    let specialised = std::env::var_os("CARGO_FEATURE_SPECIALISED").is_some();
    let builds = [
        (Convention::Rpy, None, "rpy"),
        (Convention::Zxz, None, "zxz"),
        (Convention::Rpy, Some(&default_robot), "rpy_default"),
    ];
    let builds = &builds[..if specialised { 3 } else { 2 }];
    for &(conv, fold, name) in builds {
        let mut m = model(conv, fold).map_err(|e| format!("deriving the {name} model: {e}"))?;
        if fold.is_some() {
            // The checked API never runs the folded build's derivatives (the single
            // function or the leg kernels); `pgk generate` emits them for a user's robot.
            // Its regressor terms stay (1,268 operations), so that tests/specialised.rs
            // checks the folded regressor in Rust too.
            m.functions.retain(|f| {
                f.name != "residual_derivatives" && !leg_kernels::NAMES.contains(&f.name.as_str())
            });
        }
        let what = match fold {
            None => "all robot parameters symbolic",
            Some(_) => "the default robot's numbers (docs/model.md section 7) folded in",
        };
        let (double, float) = (format!("{name}.rs"), format!("{name}_f32.rs"));
        let files = [
            (Scalar::F64, double.as_str()),
            (Scalar::F32, float.as_str()),
        ];
        let mut config = config.clone();
        config.header_line(format!(
            "6-PGK dynamics, `{}` convention, {what}.",
            conv.name()
        ));
        let files = &files[..if single { 2 } else { 1 }];
        let written = if batch && fold.is_none() {
            let lanes = LaneOptions {
                functions: BATCHED.map(str::to_owned).to_vec(),
                header: Vec::new(),
            };
            config.compile_with_lanes(&m, files, &lanes, &format!("{name}_lanes.rs"))
        } else {
            config.compile_scalars(&m, files)
        };
        written.map_err(|e| format!("generating {name}.rs: {e}"))?;
    }
    Ok(())
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
