//! Robot files (docs/model.md section 8): the shipped default robot, the accepted shapes, and
//! one bad case per rule, each of which must name its key (and leg) in one line.

use pgk_params::Design;
use pgk_sim::robot_file::{self, DEFAULT_TOML, RobotDescription};

const FILE: &str = "robots/x.toml";

fn parse(text: &str) -> Result<RobotDescription, pgk_sim::Error> {
    robot_file::parse(text, FILE)
}

/// The default file with `old` replaced by `new` (which must occur).
fn edited(old: &str, new: &str) -> String {
    assert!(DEFAULT_TOML.contains(old), "default.toml lacks {old:?}");
    DEFAULT_TOML.replacen(old, new, 1)
}

#[test]
fn default_file_is_the_default_robot() {
    let r = parse(DEFAULT_TOML).expect("default.toml is valid");
    assert_eq!(r.design, Design::default_robot());
    assert_eq!(r.name, "6-PGK default");
    // The file on disk is the one compiled in.
    let on_disk = robot_file::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/default.toml"
    )))
    .expect("robots/default.toml loads");
    assert_eq!(on_disk.design, Design::default_robot());
}

#[test]
fn to_toml_round_trips() {
    let d = RobotDescription::default_robot();
    let back = parse(&robot_file::to_toml(&d)).expect("written file parses");
    assert_eq!(back.name, d.name);
    let (a, b) = (back.design, d.design);
    for i in 0..6 {
        assert!((a.base_angle[i] - b.base_angle[i]).abs() < 1e-15);
        assert!((a.platform_angle[i] - b.platform_angle[i]).abs() < 1e-15);
    }
    assert_eq!(a.stroke, b.stroke);
    assert_eq!(a.inertia, b.inertia);
    assert_eq!(a.max_force, b.max_force);
}

#[test]
fn per_leg_arrays_six_pairs_and_integers_are_accepted() {
    let text = edited("radius = 0.5 ", "radius = [0.5, 0.5, 0.5, 0.5, 0.5, 0.6] ");
    let text = text.replacen(
        "stroke = [0.1, 1.6]",
        "stroke = [[0.1, 1.6], [0.1, 1.6], [0.2, 1.5], [0.1, 1.6], [0.1, 1.6], [0, 2]]",
        1,
    );
    // Six branches as an array of integers (a −1 would put its slider outside the stroke
    // at the joints' home pose, which the file must reach).
    let text = text.replacen("branch = 1 ", "branch = [1, 1, 1, 1, 1, 1] ", 1);
    let text = text.replacen("tilt_deg = 0.0", "tilt_deg = [0, 0, 0, 0, 0, 9]", 1);
    let r = parse(&text).expect("valid variations");
    assert_eq!(r.design.base_radius[5], 0.6);
    assert_eq!(r.design.stroke[2], [0.2, 1.5]);
    assert_eq!(r.design.stroke[5], [0.0, 2.0]);
    assert_eq!(r.design.branch, [1.0; 6]);
    assert!((r.design.tilt[5] - 9f64.to_radians()).abs() < 1e-15);
    // Zero masses are allowed as long as the platform and payload are not both massless.
    let r = parse(&edited("mass = 1.5", "mass = 0")).expect("massless sliders");
    assert_eq!(r.design.slider_mass, [0.0; 6]);
}

/// Every bad case: (description, edited text, substrings the one-line error must contain).
fn bad_cases() -> Vec<(&'static str, String, Vec<&'static str>)> {
    let six = |v: &str| format!("[0.75, 0.75, 0.75, 0.75, {v}, 0.75]");
    vec![
        (
            "unknown top-level key",
            format!("{DEFAULT_TOML}\nfoo = 1\n"),
            vec!["key `foo`", "unknown key"],
        ),
        (
            "unknown key in a table",
            edited("[base]\n", "[base]\nbar = 2\n"),
            vec!["key `base.bar`", "unknown key"],
        ),
        (
            "unknown table",
            format!("{DEFAULT_TOML}\n[motor]\nmass = 1\n"),
            vec!["key `motor`"],
        ),
        (
            "missing key",
            edited("length = 0.75", ""),
            vec!["key `rod.length`", "missing"],
        ),
        (
            "missing name",
            edited("name = \"6-PGK default\"", ""),
            vec!["key `name`", "missing"],
        ),
        (
            "missing table",
            edited("[actuator]\nmax_force = 400.0", ""),
            vec!["key `actuator`", "missing"],
        ),
        (
            "wrong length",
            edited(
                "[-5.0, 5.0, 115.0, 125.0, 235.0, 245.0]",
                "[-5.0, 5.0, 115.0, 125.0, 235.0]",
            ),
            vec!["key `base.angles_deg`", "six", "got 5"],
        ),
        (
            "wrong type",
            edited("radius = 0.5 ", "radius = \"big\" "),
            vec!["key `base.radius`", "string"],
        ),
        (
            "wrong type inside a per-leg array",
            edited(
                "[-5.0, 5.0, 115.0, 125.0, 235.0, 245.0]",
                "[-5.0, 5.0, \"x\", 125.0, 235.0, 245.0]",
            ),
            vec!["key `base.angles_deg`", "leg 3"],
        ),
        (
            "non-finite per-leg value",
            edited("radius = 0.3 ", "radius = [0.3, 0.3, nan, 0.3, 0.3, 0.3] "),
            vec!["key `platform.radius`", "leg 3", "finite"],
        ),
        (
            "non-finite scalar",
            edited("gravity = 9.81", "gravity = inf"),
            vec!["key `gravity`", "finite"],
        ),
        (
            "negative gravity",
            edited("gravity = 9.81", "gravity = -9.81"),
            vec!["key `gravity`", "≥ 0"],
        ),
        (
            "negative rod length of one leg",
            edited("length = 0.75", &format!("length = {}", six("-1.0"))),
            vec!["key `rod.length`", "leg 5", "> 0"],
        ),
        (
            "zero rod length",
            edited("length = 0.75", "length = 0"),
            vec!["key `rod.length`", "leg 1", "> 0"],
        ),
        (
            "negative base radius",
            edited("radius = 0.5 ", "radius = -0.5 "),
            vec!["key `base.radius`", "≥ 0"],
        ),
        (
            "reversed stroke of one leg",
            edited(
                "stroke = [0.1, 1.6]",
                "stroke = [[0.1, 1.6], [0.1, 1.6], [1.6, 0.1], [0.1, 1.6], [0.1, 1.6], [0.1, 1.6]]",
            ),
            vec!["key `guide.stroke`: leg 3: q_min must be < q_max"],
        ),
        (
            "reversed stroke for all legs",
            edited("stroke = [0.1, 1.6]", "stroke = [1.6, 1.6]"),
            vec!["key `guide.stroke`", "q_min must be < q_max"],
        ),
        (
            "stroke not a pair",
            edited("stroke = [0.1, 1.6]", "stroke = [0.1]"),
            vec!["key `guide.stroke`", "pair"],
        ),
        (
            "stroke with five pairs",
            edited(
                "stroke = [0.1, 1.6]",
                "stroke = [[0.1, 1.6], [0.1, 1.6], [0.1, 1.6], [0.1, 1.6], [0.1, 1.6]]",
            ),
            vec!["key `guide.stroke`", "six pairs"],
        ),
        (
            "branch not ±1",
            edited("branch = 1 ", "branch = 0 "),
            vec!["key `guide.branch`", "1 or -1"],
        ),
        (
            "branch of one leg not ±1",
            edited("branch = 1 ", "branch = [1, 1, 1, 1, 1, 0.5] "),
            vec!["key `guide.branch`", "leg 6", "1 or -1"],
        ),
        (
            "impossible inertia",
            edited("inertia = [0.25, 0.25, 0.45]", "inertia = [0.1, 0.1, 0.45]"),
            vec!["key `platform.inertia`", "impossible"],
        ),
        (
            "non-positive inertia",
            edited("inertia = [0.25, 0.25, 0.45]", "inertia = [0.25, 0, 0.45]"),
            vec!["key `platform.inertia`", "> 0"],
        ),
        (
            "inertia of two components",
            edited("inertia = [0.25, 0.25, 0.45]", "inertia = [0.25, 0.25]"),
            vec!["key `platform.inertia`", "three"],
        ),
        (
            "negative slider mass",
            edited("mass = 1.5", "mass = [1.5, 1.5, 1.5, -1.5, 1.5, 1.5]"),
            vec!["key `slider.mass`", "leg 4", "≥ 0"],
        ),
        (
            "negative platform mass",
            edited("mass = 8.0", "mass = -8.0"),
            vec!["key `platform.mass`", "≥ 0"],
        ),
        (
            "massless platform and payload",
            edited("mass = 8.0", "mass = 0.0").replacen("mass = 2.0", "mass = 0.0", 1),
            vec!["key `payload.mass`", "> 0"],
        ),
        (
            "zero actuator capacity",
            edited("max_force = 400.0", "max_force = 0"),
            vec!["key `actuator.max_force`", "> 0"],
        ),
        (
            "tool point of two components",
            edited("point = [0.0, 0.0, 0.05]", "point = [0.0, 0.05]"),
            vec!["key `payload.point`", "three"],
        ),
        (
            "per-leg value given as a table",
            edited("radius = 0.5 ", "radius = { a = 1 } "),
            vec!["key `base.radius`"],
        ),
        (
            "not TOML",
            edited("gravity = 9.81", "gravity = 9.81 9"),
            vec!["robots/x.toml: line 5"],
        ),
    ]
}

#[test]
fn every_bad_case_names_its_key() {
    for (what, text, wanted) in bad_cases() {
        let msg = match parse(&text) {
            Ok(_) => panic!("{what}: accepted"),
            Err(e) => e.to_string(),
        };
        assert!(!msg.contains('\n'), "{what}: not one line: {msg}");
        assert!(
            msg.starts_with(FILE),
            "{what}: does not name the file: {msg}"
        );
        for w in wanted {
            assert!(msg.contains(w), "{what}: {msg:?} lacks {w:?}");
        }
    }
}

#[test]
fn missing_file_is_named() {
    let e = robot_file::load(std::path::Path::new("/nonexistent/robot.toml"))
        .expect_err("no such file");
    assert!(
        e.to_string().starts_with("/nonexistent/robot.toml: "),
        "{e}"
    );
}

#[test]
fn valid_file_builds_a_robot() {
    let r = parse(&edited("tilt_deg = 0.0", "tilt_deg = 30")).expect("tilted guides");
    let robot = pgk_generated::Robot::new(r.design.params(), pgk_generated::Convention::Rpy)
        .expect("valid parameters");
    let u = robot.params().guide[0];
    assert!((u[2] - 30f64.to_radians().cos()).abs() < 1e-15);
}

const BALLSCREW: &str = include_str!("../robots/ballscrew.toml");

#[test]
fn a_drive_table_gives_reflected_mass_friction_and_capacity() {
    let r = parse(BALLSCREW).expect("robots/ballscrew.toml is valid");
    let d = &r.design;
    // J_r·(2π/ℓ)² = 5e-5·(2π/0.02)².
    let m_r = 5.0e-5 * (2.0 * std::f64::consts::PI / 0.02_f64).powi(2);
    for i in 0..6 {
        assert!(
            (d.rotor_mass[i] - m_r).abs() <= 1e-12 * m_r,
            "{}",
            d.rotor_mass[i]
        );
        assert_eq!((d.viscous[i], d.coulomb[i]), (20.0, 15.0));
    }
    let caps = r.capacities();
    let c = caps.as_curves().expect("a capacity curve");
    assert_eq!(c.len(), 6);
    let p = d.params();
    for (speed, want) in [
        (0.0, 600.0),
        (0.25, 600.0),
        (0.75, 500.0),
        (1.25, 200.0),
        (1.5, 0.0),
        (2.0, 0.0),
        (-0.75, 500.0),
    ] {
        assert!(
            (caps.at(&p, 2, speed) - want).abs() < 1e-12,
            "C({speed}) = {}",
            caps.at(&p, 2, speed)
        );
    }
    // Everything else is the default robot.
    let mut plain = *d;
    plain.rotor_mass = [0.0; 6];
    plain.viscous = [0.0; 6];
    plain.coulomb = [0.0; 6];
    assert_eq!(plain, Design::default_robot());
}

#[test]
fn a_drive_table_round_trips_through_to_toml() {
    let r = parse(BALLSCREW).expect("valid");
    let back = parse(&robot_file::to_toml(&r)).expect("written file parses");
    assert_eq!(back.drive, r.drive);
    assert_eq!(back.design.rotor_mass, r.design.rotor_mass);
    assert_eq!(back.design.viscous, r.design.viscous);
}

#[test]
fn per_leg_drive_values_and_six_capacity_curves() {
    let text = BALLSCREW.replacen("viscous = 20.0 ", "viscous = [20, 20, 20, 20, 20, 0] ", 1).replacen(
        "capacity = [[0.0, 600.0], [0.5, 600.0], [1.0, 400.0], [1.5, 0.0]]",
        "capacity = [[[0, 600], [1, 300]], [[0, 600], [1, 300]], [[0, 600], [1, 300]], [[0, 600], [1, 300]], [[0, 600], [1, 300]], [[0, 500], [2, 100]]]",
        1,
    );
    let r = parse(&text).expect("valid");
    assert_eq!(r.design.viscous[5], 0.0);
    let caps = r.capacities();
    let p = r.design.params();
    assert!((caps.at(&p, 0, 0.5) - 450.0).abs() < 1e-12);
    assert!((caps.at(&p, 5, 1.0) - 300.0).abs() < 1e-12);
}

#[test]
fn bad_drive_tables_name_key_and_leg() {
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "lead = 0.02 ",
            "lead = [0.02, 0.02, 0.0, 0.02, 0.02, 0.02] ",
            &["drive.lead", "leg 3", "> 0"],
        ),
        (
            "lead = 0.02 ",
            "",
            &["drive.rotor_inertia", "needs `drive.lead`"],
        ),
        (
            "coulomb = 15.0 ",
            "coulomb = -1 ",
            &["drive.coulomb", "leg 1", "≥ 0 (N)"],
        ),
        (
            "capacity = [[0.0, 600.0], [0.5, 600.0], [1.0, 400.0], [1.5, 0.0]]",
            "capacity = [[0.1, 600.0], [1.5, 0.0]]",
            &["drive.capacity", "first speed must be 0"],
        ),
        (
            "capacity = [[0.0, 600.0], [0.5, 600.0], [1.0, 400.0], [1.5, 0.0]]",
            "capacity = [[0.0, 600.0], [1.0, 400.0], [0.5, 300.0]]",
            &["drive.capacity", "point 3", "speeds must ascend"],
        ),
        (
            "viscous = 20.0 ",
            "viscous = 20.0\nspeed = 3 ",
            &["drive", "unknown key", "speed"],
        ),
    ];
    for (old, new, wanted) in cases {
        assert!(BALLSCREW.contains(old), "{old:?}");
        let e = parse(&BALLSCREW.replacen(old, new, 1))
            .expect_err(new)
            .to_string();
        assert!(!e.contains('\n'), "{e}");
        for w in wanted {
            assert!(e.contains(w), "{e:?} lacks {w:?}");
        }
    }
}
