//! The generator's operation counts against the engine's, on the tiny models.

use pgk_codegen::op_counts;

#[test]
fn op_counts_never_exceed_the_engines() {
    // The engine counts the DAG with every shared node once; the generator counts its
    // emitted program, which uses the same cost model and then extracts common pairs of
    // terms and factors, so it can only be cheaper.
    for model in [pgk_models::pendulum::model(), pgk_models::two_link::model()] {
        let model = model.unwrap();
        for (f, (name, ops)) in model
            .functions
            .iter()
            .zip(op_counts(&model.graph, &model.functions))
        {
            let roots: Vec<_> = f.outputs.iter().flat_map(|o| o.values.clone()).collect();
            let dag = model.graph.count_ops(&roots);
            assert!(
                ops.total() <= dag.total(),
                "{name}: program {ops} > DAG {dag}"
            );
        }
    }
}
