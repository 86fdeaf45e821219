//! Prints the generated source of a built-in model: `cargo run -p pgk-models --example
//! emit -- two_link` (or `pendulum`), and times derivation plus emission.

use std::time::Instant;

use pgk_codegen::{Options, generate};
use pgk_models as models;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "two_link".into());
    let t0 = Instant::now();
    let model = match which.as_str() {
        "pendulum" => models::pendulum::model(),
        "two_link" => models::two_link::model(),
        "rpy" => models::pgk::model(models::pgk::Convention::Rpy, None),
        "zxz" => models::pgk::model(models::pgk::Convention::Zxz, None),
        "rpy-default" => {
            models::pgk::model(models::pgk::Convention::Rpy, Some(&Default::default()))
        }
        other => {
            eprintln!("unknown model `{other}` (pendulum, two_link, rpy, zxz, rpy-default)");
            std::process::exit(2);
        }
    };
    let model = match model {
        Ok(m) => m,
        Err(e) => {
            eprintln!("derivation failed: {e}");
            std::process::exit(1);
        }
    };
    let t1 = Instant::now();
    match generate(&model.graph, &model.functions, &Options::default()) {
        Ok(text) => {
            let t2 = Instant::now();
            print!("{text}");
            eprintln!(
                "derivation {:.3} ms, emission {:.3} ms, {} nodes",
                (t1 - t0).as_secs_f64() * 1e3,
                (t2 - t1).as_secs_f64() * 1e3,
                model.graph.len()
            );
        }
        Err(e) => {
            eprintln!("generation failed: {e}");
            std::process::exit(1);
        }
    }
}
