//! Times derivation and, per function, lowering and emission of the 6-PGK model:
//! `cargo run --release -p pgk-models --example timing`.

use std::time::Instant;

use pgk_codegen::{Options, generate};
use pgk_models::pgk::{Convention, model};

fn main() {
    for conv in Convention::ALL {
        let t0 = Instant::now();
        let m = match model(conv, None) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        };
        let t1 = Instant::now();
        println!(
            "{}: derivation {:.1} ms, {} nodes",
            conv.name(),
            (t1 - t0).as_secs_f64() * 1e3,
            m.graph.len()
        );
        for f in &m.functions {
            let t = Instant::now();
            let r = generate(&m.graph, std::slice::from_ref(f), &Options::default());
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let ops = pgk_codegen::op_counts(&m.graph, std::slice::from_ref(f));
            let lower_ms = t.elapsed().as_secs_f64() * 1e3;
            println!(
                "  {:24} {:8.1} ms (lowering {:6.1} ms)  {}  {}",
                f.name,
                ms,
                lower_ms,
                ops[0].1,
                if r.is_ok() { "ok" } else { "error" }
            );
        }
        let t = Instant::now();
        let all = generate(&m.graph, &m.functions, &Options::default());
        println!(
            "  all functions: {:.1} ms ({} bytes)",
            t.elapsed().as_secs_f64() * 1e3,
            all.map(|s| s.len()).unwrap_or(0)
        );
    }
}
