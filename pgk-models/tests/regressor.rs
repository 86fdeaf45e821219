//! The regressor's columns (docs/model.md section 15) against the twist form they come
//! from, with the engine's interpreter: `Σ_k ∂W/∂π_k·π_k = W` and `Σ_k ∂f_s/∂π_k·π_k = f_s`
//! for `π` of random robots (rods with mass, tool point off the axis), in both conventions;
//! and no column mentions a platform symbol.

#![allow(clippy::unwrap_used, missing_docs)]

use pgk_models::pgk::{Convention, derive, eval, param_values, regressor};
use pgk_params::standard::{self, index};
use pgk_params::{LEGS, Params};
use pgk_symbolic::{Env, Symbol};
use pgk_testkit::{Rng, robot_near_default, state_near_home};

/// Interpreter sums of terms of moderate size: a few ulps of the largest.
const TOL: f64 = 1e-12;

fn random_params(rng: &mut Rng) -> Params {
    let mut p = robot_near_default(rng).params();
    p.tool = [
        rng.range(-0.05, 0.05),
        rng.range(-0.05, 0.05),
        rng.range(0.0, 0.1),
    ];
    p.payload_mass = rng.range(0.5, 3.0);
    p
}

#[test]
fn columns_times_parameters_are_the_twist_terms() {
    let mut rng = Rng::new(28);
    for conv in [Convention::Rpy, Convention::Zxz] {
        let (mut g, d) = derive(conv).unwrap();
        let mut lets = d.lets.clone();
        let cols = regressor::derive(&mut g, &d, &mut lets).unwrap();
        let free = g.free_symbols(&[cols.wrench.clone(), cols.slider.clone()].concat());
        for s in cols.symbols {
            assert!(
                !free.contains(&s),
                "{conv:?}: a column mentions {}",
                g.name(s)
            );
        }
        for case in 0..20 {
            let p = random_params(&mut rng);
            let [mut x, xd, xdd, _] = state_near_home(&mut rng);
            if conv == Convention::Zxz {
                x[5] += 0.5; // away from sin θ = 0
            }
            let mut e = Env::new();
            for (s, v) in param_values(&d.inputs, &p) {
                e.set(s, v);
            }
            e.set_all(&d.inputs.x, &x)
                .set_all(&d.inputs.xd, &xd)
                .set_all(&d.inputs.xdd, &xdd)
                .set_all(&d.inputs.wrench, &[0.0; 6]);
            let roots = [
                cols.wrench.clone(),
                cols.slider.clone(),
                d.twist.platform_wrench.clone(),
                d.twist.slider_forces.clone(),
            ]
            .concat();
            let v = eval(&g, &lets, &mut e, &roots).unwrap();
            let (yw, rest) = v.split_at(96);
            let (ys, rest) = rest.split_at(18);
            let (w, fs) = rest.split_at(6);
            let pi = standard::from_params(&p);
            // Platform columns 0..10, the payload's is the mass column, rods 10..16.
            let weight = |c: usize| -> f64 {
                match c {
                    0 => pi[0] + pi[index::PAYLOAD],
                    1..10 => pi[c],
                    _ => pi[index::ROD + c - 10],
                }
            };
            for r in 0..6 {
                let sum: f64 = (0..16).map(|c| yw[6 * c + r] * weight(c)).sum();
                let scale = w.iter().fold(1.0_f64, |a, b| a.max(b.abs()));
                assert!(
                    (sum - w[r]).abs() <= TOL * scale,
                    "{conv:?} case {case}: W[{r}] {sum} vs {}",
                    w[r]
                );
            }
            for i in 0..LEGS {
                let sum = ys[i] * pi[index::SLIDER + i]
                    + ys[6 + i] * pi[index::ROTOR + i]
                    + ys[12 + i] * pi[index::ROD + i];
                assert!(
                    (sum - fs[i]).abs() <= TOL * fs[i].abs().max(1.0),
                    "{conv:?} case {case}: f_s[{i}] {sum} vs {}",
                    fs[i]
                );
            }
        }
    }
}

/// The regroupings of docs/model.md section 15 that hold symbolically: each slider's
/// column is its rotor's plus `g·u_i,z` (the offset's column is 1), as one expression of
/// the engine; and the payload's column `∂W/∂m_p` is the platform mass's (both masses at
/// P), checked with the interpreter.
#[test]
fn slider_and_payload_regroupings() {
    use pgk_params::Field;
    let mut rng = Rng::new(29);
    let (mut g, d) = derive(Convention::Rpy).unwrap();
    let mut lets = d.lets.clone();
    let cols = regressor::derive(&mut g, &d, &mut lets).unwrap();
    let ps = &d.inputs.params;
    let grav = g.sym(ps.scalar(Field::Gravity));
    for i in 0..LEGS {
        let diff = g.sub(cols.slider[i], cols.slider[LEGS + i]);
        let uz = g.sym(ps.leg_vec3(Field::Guide, i)[2]);
        let expected = g.mul(grav, uz);
        assert_eq!(diff, expected, "leg {}: {}", i + 1, g.to_string(diff));
    }
    let payload: Vec<_> = d
        .twist
        .platform_wrench
        .iter()
        .map(|&w| g.diff(w, ps.scalar(Field::PayloadMass)).unwrap())
        .collect();
    let p = random_params(&mut rng);
    let [x, xd, xdd, _] = state_near_home(&mut rng);
    let mut e = Env::new();
    for (s, v) in param_values(&d.inputs, &p) {
        e.set(s, v);
    }
    e.set_all(&d.inputs.x, &x)
        .set_all(&d.inputs.xd, &xd)
        .set_all(&d.inputs.xdd, &xdd)
        .set_all(&d.inputs.wrench, &[0.0; 6]);
    let roots = [payload, cols.wrench[..6].to_vec()].concat();
    let v = eval(&g, &lets, &mut e, &roots).unwrap();
    for r in 0..6 {
        assert!(
            (v[r] - v[6 + r]).abs() <= TOL * v[r].abs().max(1.0),
            "{r}: {} vs {}",
            v[r],
            v[6 + r]
        );
    }
}

/// `regressor_terms` with one robot's numbers folded in (as `pgk generate` emits it) has no
/// parameters input and computes, with the interpreter, what the parametric function
/// computes at that robot's parameters: folding substitutes constants only, so the two
/// differ by rounding alone.
#[test]
fn folded_regressor_terms_are_the_parametric_at_the_robots_parameters() {
    use pgk_codegen::{Function, Input};
    use pgk_models::pgk::model;
    let mut rng = Rng::new(30);
    let find = |fs: &[Function]| -> Function {
        fs.iter()
            .find(|f| f.name == "regressor_terms")
            .expect("regressor_terms")
            .clone()
    };
    let arrays = |f: &Function| -> Vec<Vec<Symbol>> {
        f.inputs
            .iter()
            .filter_map(|i| match i {
                Input::Array { symbols, .. } => Some(symbols.clone()),
                Input::Struct { .. } => None,
            })
            .collect()
    };
    for conv in [Convention::Rpy, Convention::Zxz] {
        let p = random_params(&mut rng);
        // The same derivation as model()'s, so the same parameter symbols.
        let (_, d) = derive(conv).unwrap();
        let parametric = model(conv, None).unwrap();
        let folded = model(conv, Some(&p)).unwrap();
        let (fp, ff) = (find(&parametric.functions), find(&folded.functions));
        assert!(
            ff.inputs.iter().all(|i| matches!(i, Input::Array { .. })),
            "{conv:?}: the folded function takes no parameters"
        );
        assert_eq!(arrays(&ff).len(), 3, "{conv:?}: x, ẋ, ẍ");
        let outs =
            |f: &Function| -> Vec<_> { f.outputs.iter().flat_map(|o| o.values.clone()).collect() };
        for case in 0..10 {
            let [mut x, xd, xdd, _] = state_near_home(&mut rng);
            if conv == Convention::Zxz {
                x[5] += 0.5;
            }
            let run = |m: &pgk_codegen::Model, f: &Function, with_p: bool| -> Vec<f64> {
                let mut e = Env::new();
                if with_p {
                    for (s, v) in param_values(&d.inputs, &p) {
                        e.set(s, v);
                    }
                }
                for (syms, vals) in arrays(f).iter().zip([&x, &xd, &xdd]) {
                    e.set_all(syms, vals);
                }
                eval(&m.graph, &f.lets, &mut e, &outs(f)).unwrap()
            };
            let (a, b) = (run(&parametric, &fp, true), run(&folded, &ff, false));
            assert_eq!(a.len(), 6 + 6 + 36 + 96 + 18 + 6);
            let scale = a.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for (k, (u, v)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (u - v).abs() <= TOL * scale,
                    "{conv:?} case {case}: value {k}: parametric {u}, folded {v}"
                );
            }
        }
    }
}
