//! Where the operations of the generated `residual_derivatives` go (docs/model.md section
//! 14; BENCHMARKS.md, "Derivatives of the dynamics"): for each output block, its count
//! alone (with everything it needs) and its marginal count (the whole function less the
//! function without it), for `rpy` with and without rod mass:
//! `cargo run --release -p pgk-models --example derivative_ops`.

use pgk_codegen::{Function, op_counts};
use pgk_models::pgk::{Convention, model};

fn main() {
    let m = match model(Convention::Rpy, None) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let count = |f: &Function| op_counts(&m.graph, std::slice::from_ref(f))[0].1.total();
    for name in ["residual_derivatives_massless_rods", "residual_derivatives"] {
        let Some(f) = m.functions.iter().find(|f| f.name == name) else {
            eprintln!("error: no function {name}");
            std::process::exit(1);
        };
        let all = count(f);
        println!("{name}: {all} operations");
        println!("  {:8} {:>7} {:>9}", "output", "alone", "marginal");
        for (i, o) in f.outputs.iter().enumerate() {
            let mut alone = f.clone();
            alone.outputs = vec![o.clone()];
            let mut without = f.clone();
            without.outputs.remove(i);
            println!(
                "  {:8} {:>7} {:>9}",
                o.name,
                count(&alone),
                all - count(&without)
            );
        }
    }
}
