//! Study files that cannot mean what they say are refused by `Study::load`, before any
//! value is made, in one line naming the file, the key (and its line where it is written)
//! and why: duplicate and malformed axes, axes over keys that are not one number or one
//! per leg, names that would break the files they go into, counts beyond the limits
//! (counted without overflow), keys that do nothing where they are written, and the base
//! robot file's path.

use std::path::{Path, PathBuf};

use pgk_sim::study::Study;

/// A fresh directory holding `robot.toml` (the default robot).
fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("pgk-sim-study-files-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    std::fs::write(dir.join("robot.toml"), pgk_sim::robot_file::DEFAULT_TOML).expect("write");
    dir
}

/// `study` loaded from `dir/study.toml`.
fn load(dir: &Path, study: &str) -> Result<Study, pgk_sim::Error> {
    let path = dir.join("study.toml");
    std::fs::write(&path, study).expect("write");
    Study::load(&path)
}

const ROBOT: &str = "robot = \"robot.toml\"\n";
const TASK: &str = "[[task]]\nname = \"line\"\nsamples = 11\n";

/// A study of the default robot with one motion task and `axes` (text after the task).
fn with_axes(axes: &str) -> String {
    format!("{ROBOT}{TASK}{axes}")
}

/// Each case: the study, then what its one-line error must contain (the key, as
/// `` key `…` ``, and the reason).
fn cases() -> Vec<(String, Vec<&'static str>)> {
    let axis = |body: &str| with_axes(&format!("[[axis]]\n{body}\n"));
    vec![
        // Duplicate and malformed axes.
        (
            with_axes(
                "[[axis]]\nkey = \"rod.length\"\nvalues = [0.7]\n[[axis]]\nkey = \"rod.length\"\nvalues = [0.8]\n",
            ),
            vec!["line 9: key `axis[2].key`", "also the key of axis[1]"],
        ),
        (
            axis("key = \"rod.length\"\nrange = [0.7, 0.8, 0.9]\nsteps = 3"),
            vec!["line 7: key `axis[1].range`", "two numbers", "got 3"],
        ),
        (
            axis("key = \"rod.length\"\nrange = [0.7]\nsteps = 3"),
            vec!["key `axis[1].range`", "two numbers", "got 1"],
        ),
        (
            axis("key = \"rod.length\"\nrange = [0.7, 0.7]\nsteps = 3"),
            vec!["key `axis[1].range`", "ends are equal"],
        ),
        (
            axis("key = \"rod.length\"\nrange = [0.7, 0.8]\nsteps = 1"),
            vec!["line 8: key `axis[1].steps`", "≥ 2"],
        ),
        (
            axis("key = \"rod.length\"\nvalues = [0.7, 0.8]\nsteps = 3"),
            vec!["key `axis[1].steps`", "applies to a `range`"],
        ),
        (
            axis("key = \"rod.length\"\nvalues = [0.7, 0.8]\nscale = \"log\""),
            vec!["key `axis[1].scale`", "applies to a `range`"],
        ),
        (
            axis("key = \"rod.length\"\nvalues = [0.7, 0.8, 0.7]"),
            vec!["key `axis[1].values`", "value 3 repeats value 1"],
        ),
        (
            axis("key = \"platform.mass\"\nvalues = [8, [1, 2, 3, 4, 5, 6]]"),
            vec![
                "key `axis[1].values`",
                "value 2",
                "one number, not one per leg",
            ],
        ),
        // Keys whose value is not one number or one per leg.
        (
            axis("key = \"payload.point\"\nvalues = [[0, 0, 0.1], [0, 0, 0.2]]"),
            vec!["key `axis[1].key`", "`payload.point` is a 3-vector"],
        ),
        (
            axis("key = \"platform.inertia\"\nvalues = [0.3]"),
            vec!["key `axis[1].key`", "`platform.inertia` is a 3-vector"],
        ),
        (
            axis("key = \"guide.stroke\"\nvalues = [0.1]"),
            vec!["key `axis[1].key`", "a pair [q_min, q_max] per leg"],
        ),
        (
            axis("key = \"drive.capacity\"\nvalues = [400]"),
            vec!["key `axis[1].key`", "a capacity curve"],
        ),
        (
            axis("key = \"name\"\nvalues = [1]"),
            vec!["key `axis[1].key`", "the robot's name"],
        ),
        // Counts: checked before anything is made, without overflow.
        (
            axis("key = \"rod.length\"\nrange = [0.7, 0.8]\nsteps = 1000000000"),
            vec!["key `max_designs`", "1000000000 designs, more than 100000"],
        ),
        (
            axis("key = \"rod.length\"\nrange = [0.7, 0.8]\nsteps = 18446744073709551615"),
            vec!["key `max_designs`", "18446744073709551615 designs"],
        ),
        (
            with_axes(
                "[[axis]]\nkey = \"rod.length\"\nrange = [0.7, 0.8]\nsteps = 4294967296\n\
                 [[axis]]\nkey = \"base.radius\"\nrange = [0.4, 0.6]\nsteps = 4294967296\n",
            ),
            vec!["key `max_designs`", "overflows"],
        ),
        (
            format!("{ROBOT}max_designs = 100000000000\n{TASK}"),
            vec!["line 2: key `max_designs`", "at most 10000000"],
        ),
        (
            format!("{ROBOT}{TASK}").replace("samples = 11", "samples = 1000000000000"),
            vec!["line 4: key `task[1].samples`", "≤ 1000000"],
        ),
        (
            format!(
                "{ROBOT}[[task]]\nname = \"box\"\n[task.poses]\nx = {{ range = [-0.1, 0.1], steps = 100000 }}\n\
                 y = {{ range = [-0.1, 0.1], steps = 100000 }}\nz = {{ range = [0.3, 0.4], steps = 100000 }}\n\
                 roll_deg = {{ range = [-1, 1], steps = 100000 }}\npitch_deg = {{ range = [-1, 1], steps = 100000 }}\n"
            ),
            vec!["key `task[1].poses`", "more than 1000000 poses"],
        ),
        // Pose grids: the forms accepted, and lists of the right length.
        (
            format!(
                "{ROBOT}[[task]]\nname = \"box\"\n[task.poses]\nz = {{ values = [0.3, 0.4] }}\n"
            ),
            vec![
                "line 5: key `task[1].poses.z`",
                "`values` is not accepted",
                "a number (fixed), or `{ range = [lo, hi], steps = n }`",
            ],
        ),
        (
            format!(
                "{ROBOT}[[task]]\nname = \"box\"\n[task.poses]\nz = {{ range = [0.3, 0.4, 0.5], steps = 3 }}\n"
            ),
            vec!["key `task[1].poses.z`", "expected 2 numbers", "got 3"],
        ),
        (
            format!(
                "{ROBOT}[[task]]\nname = \"box\"\n[task.poses]\nz = {{ range = [0.3, 0.3], steps = 3 }}\n"
            ),
            vec!["key `task[1].poses.z`", "equal ends"],
        ),
        (
            format!(
                "{ROBOT}[[task]]\nname = \"box\"\n[task.poses]\nz = 0.3\nwrench = [0, 0, -200, 0, 0, 0, 5]\n"
            ),
            vec![
                "line 6: key `task[1].poses.wrench`",
                "expected 6 numbers",
                "got 7",
            ],
        ),
        (
            format!("{ROBOT}[[task]]\nname = \"line\"\nsamples = 11\nstart = [0, 0, 0.3, 1]\n"),
            vec!["line 5: key `task[1].start`", "expected 3 numbers", "got 4"],
        ),
        // Names that would break the files they go into.
        (
            format!("{ROBOT}[[task]]\nname = \"line\\nbreak\"\nsamples = 11\n"),
            vec!["line 3: key `task[1].name`", "control character (U+000A)"],
        ),
        (
            format!("{ROBOT}[[task]]\nname = \"red\\u001b[31m\"\nsamples = 11\n"),
            vec!["key `task[1].name`", "control character (U+001B)"],
        ),
        (
            format!("{ROBOT}[[task]]\nname = \"cr\\r\"\nsamples = 11\n"),
            vec!["key `task[1].name`", "control character (U+000D)"],
        ),
        (
            format!("{ROBOT}[[task]]\nname = \"nul\\u0000\"\npaper = true\n"),
            vec!["key `task[1].name`", "control character (U+0000)"],
        ),
        (
            format!("{ROBOT}[[task]]\nname = \"\"\nsamples = 11\n"),
            vec!["line 3: key `task[1].name`", "empty"],
        ),
        (
            format!("{ROBOT}[[task]]\nname = \" \\t \"\nsamples = 11\n"),
            vec!["key `task[1].name`", "control character (U+0009)"],
        ),
        (
            format!("{ROBOT}[[task]]\nname = \"   \"\nsamples = 11\n"),
            vec!["key `task[1].name`", "empty"],
        ),
        (
            format!(
                "{ROBOT}[[task]]\nname = \"{}\"\nsamples = 11\n",
                "n".repeat(201)
            ),
            vec!["key `task[1].name`", "longer than 200 characters"],
        ),
        (
            format!("{ROBOT}{TASK}[rank]\nobjective = \"peak\\u0007\"\n"),
            vec!["key `rank.objective`", "control character (U+0007)"],
        ),
        (
            format!("{ROBOT}{TASK}[\"odd\\u001bkey\"]\nx = 1\n"),
            vec![
                "key `odd\\u{001b}key`",
                "the key contains a control character",
            ],
        ),
        // Keys that do nothing where they are written.
        (
            format!("{ROBOT}seed = 7\n{TASK}"),
            vec!["line 2: key `seed`", "applies to `random` and `latin`"],
        ),
        (
            format!("{ROBOT}[[task]]\nname = \"line\"\nlabel = \"other\"\nsamples = 11\n"),
            vec!["line 4: key `task[1].label`", "named by `name`"],
        ),
        (
            format!(
                "{ROBOT}[[task]]\nname = \"line\"\nsamples = 11\ntilt_deg = 10\n\
                 [[axis]]\nkey = \"guide.tilt_deg\"\nvalues = [0, 20]\n"
            ),
            vec!["line 7: key `axis[1].key`", "would change nothing"],
        ),
        // The ranking's bounds name their own key.
        (
            format!("{ROBOT}{TASK}[[rank.constraint]]\nmetric = \"saturated\"\nat_most = nan\n"),
            vec!["line 7: key `rank.constraint[1].at_most`", "finite"],
        ),
        (
            format!("{ROBOT}{TASK}[[rank.constraint]]\nmetric = \"saturated\"\nat_least = inf\n"),
            vec!["key `rank.constraint[1].at_least`", "finite"],
        ),
        // The base robot file.
        (
            format!("robot = \"\"\n{TASK}"),
            vec!["line 1: key `robot`", "empty"],
        ),
        (
            format!("robot = \"absent.toml\"\n{TASK}"),
            vec!["line 1: key `robot`", "absent.toml: No such file"],
        ),
        (
            format!("robot = \".\"\n{TASK}"),
            vec!["line 1: key `robot`", "not a regular file (a directory)"],
        ),
    ]
}

#[test]
fn every_hostile_study_is_refused_naming_file_and_key() {
    let dir = scratch("cases");
    for (study, wanted) in cases() {
        let e = match load(&dir, &study) {
            Ok(_) => panic!("accepted:\n{study}"),
            Err(e) => e.to_string(),
        };
        assert_eq!(e.lines().count(), 1, "{e:?}");
        assert!(e.contains("study.toml"), "{e:?} does not name the file");
        for w in wanted {
            assert!(e.contains(w), "{e:?} lacks {w:?}\nfor\n{study}");
        }
    }
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// The forms that stay: a descending range, a log range, six values for a per-leg key, a
/// sampled study with its seed, a pose grid with fixed coordinates and ranges.
#[test]
fn what_is_meant_is_still_accepted() {
    let dir = scratch("accepted");
    let study = format!(
        "{ROBOT}sampling = \"latin\"\nsamples = 4\nseed = 3\n\
         [[axis]]\nkey = \"rod.length\"\nrange = [0.8, 0.7]\n\
         [[axis]]\nkey = \"drive.viscous\"\nrange = [1, 100]\nscale = \"log\"\n\
         [[axis]]\nkey = \"guide.tilt_deg\"\nvalues = [0, [10, -10, 10, -10, 10, -10]]\n\
         [[task]]\nname = \"line\"\nsamples = 11\n\
         [[task]]\nname = \"box\"\n[task.poses]\nx = {{ range = [-0.05, 0.05], steps = 3 }}\nz = 0.3\nwrench = [0, 0, -200, 0, 0, 0]\n"
    );
    let st = load(&dir, &study).expect("a valid study");
    assert_eq!(st.designs(), 4);
    assert_eq!(st.axes.len(), 3);
    assert_eq!(st.tasks.len(), 2);
    assert_eq!(st.text, study, "the text as read");
    for d in 0..4 {
        st.design(d).expect("a valid design");
    }
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// A value repeated among a hundred thousand is found at once (by value, not by
/// comparing every pair), `0` and `-0` alike.
#[test]
fn a_repeated_value_among_many_is_found_at_once() {
    let dir = scratch("many");
    let values: Vec<String> = (0..100_000).map(|i| i.to_string()).collect();
    for (last, repeats) in [
        ("7", "value 100001 repeats value 8"),
        ("-0.0", "value 100001 repeats value 1"),
    ] {
        let study = format!(
            "{ROBOT}max_designs = 1000000\n{TASK}[[axis]]\nkey = \"guide.tilt_deg\"\nvalues = [{}, {last}]\n",
            values.join(", ")
        );
        let t = std::time::Instant::now();
        let e = load(&dir, &study)
            .map(|_| ())
            .expect_err("refused")
            .to_string();
        assert!(
            e.contains("key `axis[1].values`") && e.contains(repeats),
            "{e}"
        );
        assert!(
            t.elapsed() < std::time::Duration::from_secs(1),
            "{:?}",
            t.elapsed()
        );
    }
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// `tilt_pattern = "mirrored"` makes each tilt λ of a `guide.tilt_deg` axis the pattern
/// (+λ, −λ, +λ, −λ, +λ, −λ), on a grid and on a range; it is refused on another key, with
/// six-value lists, or spelled otherwise.
#[test]
fn a_mirrored_tilt_is_one_number_per_value() {
    use pgk_sim::study::AxisValue;
    let dir = scratch("mirrored");
    let axis = |body: &str| with_axes(&format!("[[axis]]\n{body}\n"));
    let s = load(
        &dir,
        &axis("key = \"guide.tilt_deg\"\nvalues = [0, 15, 30]\ntilt_pattern = \"mirrored\""),
    )
    .expect("valid");
    assert_eq!(
        s.axes[0].values,
        [0.0, 15.0, 30.0]
            .map(|x| AxisValue::Legs([x, -x, x, -x, x, -x]))
            .to_vec()
    );
    // The design's robot has the mirrored tilts.
    let r = s.design(1).expect("design");
    for (i, t) in r.design.tilt.iter().enumerate() {
        let want = if i % 2 == 0 { 15f64 } else { -15.0 };
        assert!((t - want.to_radians()).abs() < 1e-15, "leg {}: {t}", i + 1);
    }
    let s = load(
        &dir,
        &axis("key = \"guide.tilt_deg\"\nrange = [10, 20]\nsteps = 2\ntilt_pattern = \"uniform\""),
    )
    .expect("valid");
    assert_eq!(
        s.axes[0].values,
        vec![AxisValue::One(10.0), AxisValue::One(20.0)]
    );
    for (body, wanted) in [
        (
            "key = \"rod.length\"\nvalues = [0.7]\ntilt_pattern = \"mirrored\"",
            "applies to a `guide.tilt_deg` axis",
        ),
        (
            "key = \"guide.tilt_deg\"\nvalues = [[1, 2, 3, 4, 5, 6]]\ntilt_pattern = \"mirrored\"",
            "one angle per value",
        ),
        (
            "key = \"guide.tilt_deg\"\nvalues = [10]\ntilt_pattern = \"alternate\"",
            "expected `uniform` or `mirrored`",
        ),
    ] {
        let e = load(&dir, &axis(body)).expect_err("refused").to_string();
        assert!(
            e.contains("axis[1].tilt_pattern") && e.contains(wanted),
            "{e}"
        );
    }
}
