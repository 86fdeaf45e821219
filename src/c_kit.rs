//! The controller's kit of `pgk generate --lang c`: the checked actuator forces, forward
//! kinematics, friction, limits and state check in C (`c_kit/kit.h`, `c_kit/kit.c`), the
//! derivatives of inverse and forward dynamics over the generated
//! `residual_derivatives` (`c_kit/derivatives.h`, `c_kit/derivatives.c`), and the
//! regressor of the standard parameters over the generated `regressor_terms`
//! (`c_kit/regressor.h`, `c_kit/regressor.c`), added to the generated header and source.
//!
//! **Key design decision:** this is hand-written runtime around the generated functions,
//! the C of `pgk_generated::Robot`'s checks, LU solve and Newton iteration (as robot.rs
//! is around the generated Rust), not formulas of the model. It is specific to the
//! 6-PGK, so it lives with the command that writes it: pgk-codegen knows no robot, and
//! pgk-models knows no C. The robot's numbers (strokes, capacities, friction) and
//! convention are written into it as constants, as the generated functions fold the
//! robot in. The templates hold `@name@` placeholders, each replaced here; a template
//! that keeps one after the replacement is refused, so none reaches a file.

use pgk_codegen::{CFiles, Scalar};
use pgk_generated::standard::{self, STANDARD, index};
use pgk_generated::{Convention, Params};
use pgk_sim::identify::base::parameter_name;

/// The declarations, inserted before the header's closing `extern "C"` block, in this
/// order.
const HEADERS: [&str; 3] = [
    include_str!("c_kit/kit.h"),
    include_str!("c_kit/derivatives.h"),
    include_str!("c_kit/regressor.h"),
];
/// The definitions, appended to the source in this order (the derivatives and the
/// regressor call the kit's static functions).
const SOURCES: [&str; 3] = [
    include_str!("c_kit/kit.c"),
    include_str!("c_kit/derivatives.c"),
    include_str!("c_kit/regressor.c"),
];
/// How the generated header ends (pgk-codegen's `generate_c`).
const HEADER_END: &str = "#ifdef __cplusplus\n}\n#endif\n\n#endif\n";

/// What differs between the `double` and the `float` kit: its types, math functions and
/// thresholds.
struct Kind {
    real: &'static str,
    literal: &'static str,
    math: [(&'static str, &'static str); 5],
    /// `MAX_CONDITION`.
    max_condition: &'static str,
    /// The orientation singularity's threshold on `|cos a2|` or `|sin a3|`.
    orientation_eps: &'static str,
    /// Forward kinematics' default tolerance (m).
    fk_tolerance: &'static str,
    /// The residual (m) below which Newton stalled at a singularity (the square root
    /// of the tolerance).
    stalled: &'static str,
    /// What the header says of the thresholds.
    note: &'static str,
}

const F64: Kind = Kind {
    real: "double",
    literal: "v",
    math: [
        ("fabs", "fabs"),
        ("sqrt", "sqrt"),
        ("cos", "cos"),
        ("sin", "sin"),
        ("fmax", "fmax"),
    ],
    max_condition: "1e8",
    orientation_eps: "1e-12",
    fk_tolerance: "1e-12",
    stalled: "1e-6",
    note: "",
};

/// Single precision (ε = 1.2e-7): the Rust API's thresholds scaled to it. The forces'
/// relative error grows like cond·ε, so at a condition of 1e4 they keep about three
/// digits; a tolerance of 1e-5 m is reached by Newton in `float`; the orientation test
/// at 1e-6 catches the angles that round onto the singularity.
const F32: Kind = Kind {
    real: "float",
    literal: "v##f",
    math: [
        ("fabs", "fabsf"),
        ("sqrt", "sqrtf"),
        ("cos", "cosf"),
        ("sin", "sinf"),
        ("fmax", "fmaxf"),
    ],
    max_condition: "1e4f",
    orientation_eps: "1e-6",
    fk_tolerance: "1e-5",
    stalled: "3e-3",
    note: "; in this single-precision build 1e4, where float's ε = 1.2e-7 leaves the forces about three digits",
};

/// Adds the kit to `files` (from `generate_c` with `prefix` and `scalar`) for the robot
/// `params` in convention `conv`.
pub fn add(
    files: &mut CFiles,
    params: &Params,
    conv: Convention,
    prefix: &str,
    scalar: Scalar,
) -> Result<(), String> {
    let kind = match scalar {
        Scalar::F64 => &F64,
        Scalar::F32 => &F32,
    };
    let number = |v: f64| match scalar {
        Scalar::F64 => format!("{v:?}"),
        // The nearest float, as the generated constants.
        Scalar::F32 => format!("{:?}f", v as f32),
    };
    let list = |v: &[f64; 6]| {
        let items: Vec<String> = v.iter().map(|&x| number(x)).collect();
        format!("{{{}}}", items.join(", "))
    };
    let strokes: Vec<String> = params
        .stroke
        .iter()
        .map(|[lo, hi]| format!("{{{}, {}}}", number(*lo), number(*hi)))
        .collect();
    let limits = format!(
        "{{{}}},\n    {},\n    {},\n    {}",
        strokes.join(", "),
        list(&params.max_force),
        list(&params.viscous),
        list(&params.coulomb)
    );
    let friction = (0..6).any(|i| params.viscous[i] != 0.0 || params.coulomb[i] != 0.0);
    let caps = if prefix.is_empty() {
        "PGK_".to_owned()
    } else {
        prefix.to_ascii_uppercase()
    };
    let fk_defaults = format!(
        "tolerance {} m, 30 iterations, max_distance 0.5",
        kind.fk_tolerance
    );
    let mut pairs: Vec<(&str, String)> = vec![
        ("p", prefix.to_owned()),
        ("P", caps),
        ("real", kind.real.to_owned()),
        ("literal", kind.literal.to_owned()),
        ("max_condition", kind.max_condition.to_owned()),
        ("orientation_eps", kind.orientation_eps.to_owned()),
        ("fk_tolerance", kind.fk_tolerance.to_owned()),
        ("fk_defaults_text", fk_defaults),
        ("stalled", kind.stalled.to_owned()),
        ("kind_note", kind.note.to_owned()),
        ("rpy", u8::from(conv == Convention::Rpy).to_string()),
        ("has_friction", u8::from(friction).to_string()),
        (
            "has_friction_note",
            if friction {
                "This robot's drives have friction."
            } else {
                "This robot has none."
            }
            .to_owned(),
        ),
        (
            "terms_function",
            if friction {
                "simulation_terms"
            } else {
                "inverse_dynamics"
            }
            .to_owned(),
        ),
        ("limits", limits),
    ];
    pairs.extend(standard_pairs(params, &number));
    pairs.extend(leg_pairs(params, &number));
    pairs.extend(kind.math.iter().map(|(k, v)| (*k, (*v).to_owned())));
    let header = HEADERS
        .iter()
        .map(|t| fill(t, &pairs))
        .collect::<Result<String, String>>()?;
    let source = SOURCES
        .iter()
        .map(|t| fill(t, &pairs))
        .collect::<Result<String, String>>()?;
    let Some(start) = files.header.strip_suffix(HEADER_END) else {
        return Err("the generated header does not end as pgk-codegen writes it".into());
    };
    files.header = format!("{start}{header}{HEADER_END}");
    files.source.push('\n');
    files.source.push_str(&source);
    Ok(())
}

/// The regressor's placeholders: the number of standard parameters, the first column of
/// each group, the names (as `pgk identify` prints them) and units as C string literals,
/// and the robot's `π` (each value printed by `number`), one item a line.
fn standard_pairs(params: &Params, number: &dyn Fn(f64) -> String) -> Vec<(&'static str, String)> {
    let strings = |f: &dyn Fn(usize) -> String| -> String {
        // Letters, digits, `_`, `·`, `/` and `²` only, nothing to escape in C (the test
        // below checks).
        let items: Vec<String> = (0..STANDARD).map(|k| format!("\"{}\"", f(k))).collect();
        items.join(",\n    ")
    };
    let pi: Vec<String> = standard::from_params(params)
        .iter()
        .map(|&v| number(v))
        .collect();
    vec![
        ("n_standard", STANDARD.to_string()),
        ("index_payload", index::PAYLOAD.to_string()),
        ("index_slider", index::SLIDER.to_string()),
        ("index_rotor", index::ROTOR.to_string()),
        ("index_rod", index::ROD.to_string()),
        ("index_viscous", index::VISCOUS.to_string()),
        ("index_coulomb", index::COULOMB.to_string()),
        ("index_offset", index::OFFSET.to_string()),
        ("standard_names", strings(&parameter_name)),
        (
            "standard_units",
            strings(&|k| standard::name(k).1.to_owned()),
        ),
        ("robot_standard", pi.join(",\n    ")),
    ]
}

/// The leg kernel's placeholders: how many numbers a leg has, and each leg's numbers in
/// the order of its input `leg` (pgk-models' `leg_elements`), one leg a line.
fn leg_pairs(params: &Params, number: &dyn Fn(f64) -> String) -> Vec<(&'static str, String)> {
    let elements = pgk_models::pgk::leg_kernels::leg_elements();
    let legs: Vec<String> = (0..6)
        .map(|i| {
            let v: Vec<String> = elements
                .iter()
                .map(|e| {
                    let at = pgk_params::Element { leg: Some(i), ..*e };
                    number(at.get(params))
                })
                .collect();
            format!("{{{}}}", v.join(", "))
        })
        .collect();
    vec![
        ("n_leg", elements.len().to_string()),
        ("leg_numbers", legs.join(",\n    ")),
    ]
}

/// `template` with every `@name@` of `pairs` replaced; an error naming any left.
fn fill(template: &str, pairs: &[(&str, String)]) -> Result<String, String> {
    let mut out = String::with_capacity(template.len() * 2);
    let mut rest = template;
    while let Some(at) = rest.find('@') {
        out.push_str(&rest[..at]);
        let after = &rest[at + 1..];
        let end = after
            .find('@')
            .ok_or_else(|| format!("an unclosed placeholder in the C kit: {after:.20}"))?;
        let name = &after[..end];
        let value = pairs
            .iter()
            .find(|(k, _)| *k == name)
            .ok_or_else(|| format!("the C kit's placeholder `@{name}@` has no value"))?;
        out.push_str(&value.1);
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_placeholder_is_filled_and_an_unknown_one_refused() {
        let pairs = [("p", "pgk_".to_owned()), ("P", "PGK_".to_owned())];
        assert_eq!(fill("@p@x @P@Y", &pairs).unwrap(), "pgk_x PGK_Y");
        assert!(fill("@q@", &pairs).unwrap_err().contains("@q@"));
        assert!(fill("a @p", &pairs).is_err());
    }

    #[test]
    fn the_standard_names_need_no_escape_in_c() {
        for k in 0..STANDARD {
            for text in [parameter_name(k), standard::name(k).1.to_owned()] {
                assert!(
                    !text.is_empty() && !text.contains(['\\', '"', '\n', '?']),
                    "{k}: {text:?}"
                );
            }
        }
    }
}
