//! Times identification (docs/identification.md, "Speed"): the regressor `Y` and the base
//! regressor `W` (into one reused matrix, as `identify` forms it) per sample against the
//! actuator forces at the same states, and `pgk_sim::identify::identify` on
//! 10⁶ synthetic samples of the default robot (a five-harmonic motion about the home
//! pose). `cargo run --release --example identify_timing`.

use std::time::Instant;

use nalgebra::DMatrix;
use pgk_generated::{Convention, Params, Robot, Vector6};
use pgk_sim::identify::{self, Data, base_parameters, base_regressor_into};

#[expect(
    clippy::needless_range_loop,
    reason = "pose, rate and acceleration indexed alike"
)]
fn state(k: usize) -> [[f64; 6]; 3] {
    let t = k as f64 * 1e-3;
    let mut s = [[0.0; 6]; 3];
    s[0][2] = 0.5;
    for c in 0..6 {
        let a = if c < 3 { 0.02 } else { 0.04 };
        for l in 1..=5 {
            let w = 2.5 * l as f64 + 0.3 * c as f64;
            let ph = 0.7 * (c * l) as f64;
            s[0][c] += a / l as f64 * (w * t + ph).sin();
            s[1][c] += a / l as f64 * w * (w * t + ph).cos();
            s[2][c] -= a / l as f64 * w * w * (w * t + ph).sin();
        }
    }
    s
}

fn main() {
    let robot = Robot::new(Params::default(), Convention::Rpy).expect("the default robot");
    let n = 1_000_000;
    let states: Vec<[[f64; 6]; 3]> = (0..n).map(state).collect();
    let zero = Vector6::zeros();
    let per_call = |f: &dyn Fn(&[[f64; 6]; 3]) -> f64| {
        let t0 = Instant::now();
        let mut acc = 0.0;
        for s in &states[..200_000] {
            acc += f(s);
        }
        (t0.elapsed().as_secs_f64() / 200_000.0 * 1e9, acc)
    };
    let (forces_ns, a) = per_call(&|s| {
        robot
            .actuator_forces(&s[0].into(), &s[1].into(), &s[2].into(), &zero)
            .map_or(0.0, |t| t[0])
    });
    let (regressor_ns, b) = per_call(&|s| {
        robot
            .regressor(&s[0].into(), &s[1].into(), &s[2].into())
            .map_or(0.0, |y| y[(0, 0)])
    });
    let base = base_parameters(&robot, &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0]).expect("base parameters");
    let w = std::cell::RefCell::new(DMatrix::zeros(6, base.len()));
    let (base_ns, c) = per_call(&|s| {
        let mut w = w.borrow_mut();
        base_regressor_into(&robot, &base, &s[0], &s[1], &s[2], &mut w).map_or(0.0, |()| w[(0, 0)])
    });
    println!(
        "actuator_forces {forces_ns:.0} ns/sample, regressor Y {regressor_ns:.0} ns/sample \
         (ratio {:.2}), base regressor W {base_ns:.0} ns/sample (ratio {:.2}) ({a:.3} {b:.3} {c:.3})",
        regressor_ns / forces_ns,
        base_ns / forces_ns
    );
    let pi = pgk_params::standard::from_params(robot.params());
    let values = base.values(&pi);
    let data = Data {
        file: "synthetic".into(),
        t: (0..n).map(|k| k as f64 * 1e-3).collect(),
        x: states.iter().map(|s| s[0]).collect(),
        xd: states.iter().map(|s| s[1]).collect(),
        xdd: states.iter().map(|s| s[2]).collect(),
        tau: Vec::new(),
        rates_given: true,
        poses_from_actuators: false,
    };
    let tau = identify::predict(&robot, &base, &values, &data).expect("forces");
    let data = Data { tau, ..data };
    let t0 = Instant::now();
    let id = identify::identify(&robot, &base, &data).expect("identification");
    println!(
        "identify: {} samples, {} base parameters in {:.2} s (threads: {}), cond(W) {:.3e}",
        data.len(),
        base.len(),
        t0.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        id.condition
    );
}
