//! Actuator positions and forces of the default robot at rest at (0, 0, 0.3):
//! `cargo run -p pgk-generated --example rest`.

use pgk_generated::{Convention, Params, Robot, Vector6};

fn main() {
    let robot = match Robot::new(Params::default(), Convention::Rpy) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let x = Vector6::new(0.0, 0.0, 0.3, 0.0, 0.0, 0.0);
    let zero = Vector6::zeros();
    match (
        robot.actuator_positions(&x),
        robot.actuator_forces(&x, &zero, &zero, &zero),
    ) {
        (Ok(q), Ok(tau)) => {
            println!("q   = {:?}", q.as_slice());
            println!("tau = {:?}", tau.as_slice());
        }
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
