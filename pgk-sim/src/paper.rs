//! The paper's six test sets (docs/model.md section 6; the paper's Fig. 3–8), and the tilt
//! sets again with mirrored guides (`fig5_mirrored`, `fig6_mirrored`); three variants
//! each, in the order section 6 lists them:
//!
//! | set | path | varied | values | fixed |
//! |---|---|---|---|---|
//! | `fig3` | rectilinear | Z_p | 0.3, 0.5, 0.7 m | λ = 0, T = 20 s |
//! | `fig4` | curvilinear | Z_p | 0.3, 0.5, 0.7 m | λ = 0, T = 20 s |
//! | `fig5` | rectilinear | λ (all legs) | 0°, 30°, 60° | Z_p = 0.3 m, T = 20 s |
//! | `fig6` | curvilinear | λ (all legs) | 0°, 30°, 60° | Z_p = 0.3 m, T = 20 s |
//! | `fig7` | rectilinear | T | 20, 10, 1 s | Z_p = 0.3 m, λ = 0 |
//! | `fig8` | curvilinear | T | 20, 10, 1 s | Z_p = 0.3 m, λ = 0 |
//!
//! Everything else is section 6's default (quintic law, 401 samples, F_c = 50 N, α = 30°,
//! ΔS = 0.2 m, r = 0.1 m, rise 0.05 m) on the given robot, `rpy` convention.

use pgk_params::Design;

use crate::error::Result;
use crate::motion::{MotionConfig, PathKind, TiltPattern};
use crate::robot_file::RobotDescription;
use crate::simulate::{Job, Run, sweep};

/// One variant of a test set.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Its label, e.g. `Z_p = 0.5 m`.
    pub label: String,
    /// The motion's parameters (the robot's tilt in `tilt_deg` where varied).
    pub config: MotionConfig,
}

/// A test set: one figure of the paper.
#[derive(Clone, Debug, PartialEq)]
pub struct TestSet {
    /// `fig3` … `fig8`.
    pub id: &'static str,
    /// What the figure shows.
    pub title: &'static str,
    /// Its three variants.
    pub variants: Vec<Variant>,
}

/// The six test sets, in docs/model.md section 6's order, then the tilt sets with the
/// mirrored pattern (`fig5_mirrored`, `fig6_mirrored`) beside the paper's uniform one.
pub fn test_sets() -> Vec<TestSet> {
    // The robot as given, except where a set varies its tilt.
    let base = |path: PathKind| MotionConfig {
        path: Some(path),
        height: Some(0.3),
        period: Some(20.0),
        ..MotionConfig::default()
    };
    let heights = |path| {
        [0.3, 0.5, 0.7]
            .map(|z| Variant {
                label: format!("Z_p = {z} m"),
                config: MotionConfig {
                    height: Some(z),
                    ..base(path)
                },
            })
            .to_vec()
    };
    let tilts = |path, pattern: TiltPattern| {
        [0.0, 30.0, 60.0]
            .map(|l| Variant {
                label: match pattern {
                    TiltPattern::Uniform => format!("λ = {l}°"),
                    TiltPattern::Mirrored => format!("λ = ±{l}°"),
                },
                config: MotionConfig {
                    tilt_deg: Some(l),
                    tilt_pattern: Some(pattern),
                    ..base(path)
                },
            })
            .to_vec()
    };
    let periods = |path| {
        [20.0, 10.0, 1.0]
            .map(|t| Variant {
                label: format!("T = {t} s"),
                config: MotionConfig {
                    period: Some(t),
                    ..base(path)
                },
            })
            .to_vec()
    };
    use PathKind::{Curvilinear as C, Rectilinear as R};
    vec![
        TestSet {
            id: "fig3",
            title: "Fig. 3: platform height, rectilinear motion",
            variants: heights(R),
        },
        TestSet {
            id: "fig4",
            title: "Fig. 4: platform height, curvilinear motion",
            variants: heights(C),
        },
        TestSet {
            id: "fig5",
            title: "Fig. 5: guide tilt λ on every leg (replacing the robot's), rectilinear motion",
            variants: tilts(R, TiltPattern::Uniform),
        },
        TestSet {
            id: "fig6",
            title: "Fig. 6: guide tilt λ on every leg (replacing the robot's), curvilinear motion",
            variants: tilts(C, TiltPattern::Uniform),
        },
        TestSet {
            id: "fig7",
            title: "Fig. 7: period T, rectilinear motion",
            variants: periods(R),
        },
        TestSet {
            id: "fig8",
            title: "Fig. 8: period T, curvilinear motion",
            variants: periods(C),
        },
        TestSet {
            id: "fig5_mirrored",
            title: "Fig. 5, mirrored: paired guides tilted ±λ (replacing the robot's), rectilinear motion",
            variants: tilts(R, TiltPattern::Mirrored),
        },
        TestSet {
            id: "fig6_mirrored",
            title: "Fig. 6, mirrored: paired guides tilted ±λ (replacing the robot's), curvilinear motion",
            variants: tilts(C, TiltPattern::Mirrored),
        },
    ]
}

/// `design` with the guide tilt of `config` (`tilt_deg` laid on the legs by
/// `tilt_pattern`), or unchanged when `config` sets no tilt.
pub fn with_tilt(design: &Design, config: &MotionConfig) -> Design {
    let mut d = *design;
    if let Some(t) = config.tilt_deg {
        let pattern = config.tilt_pattern.unwrap_or(TiltPattern::Uniform);
        d.tilt = pattern
            .tilts_deg(t)
            .map(|t| t * (core::f64::consts::PI / 180.0));
    }
    d
}

/// The robot (`rpy` convention), its actuators' capacities and the motion of a variant.
pub fn job(robot: &RobotDescription, label: &str, config: &MotionConfig) -> Result<Job> {
    job_with(robot, label, config, config.motion()?)
}

/// [`job`] with the motion already made from `config` (`MotionConfig::motion`, which
/// validates it by sampling 101 of its states): a study makes each task's motion once for
/// all its designs.
pub fn job_with(
    robot: &RobotDescription,
    label: &str,
    config: &MotionConfig,
    motion: crate::motion::Motion,
) -> Result<Job> {
    let mut job = Job::new(
        robot,
        &with_tilt(&robot.design, config),
        label,
        motion.into(),
    )?;
    job.max_deflection = config.max_deflection_m;
    Ok(job)
}

/// A test set's results.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// `fig3` … `fig8`.
    pub id: &'static str,
    /// What it shows.
    pub title: &'static str,
    /// One run per variant, in the set's order.
    pub runs: Vec<Run>,
}

/// Runs every test set on `robot` (the six of the paper and the two mirrored tilt sets,
/// 24 runs, in parallel).
pub fn run(robot: &RobotDescription) -> Result<Vec<Figure>> {
    let sets = test_sets();
    let mut jobs = Vec::new();
    for set in &sets {
        for v in &set.variants {
            jobs.push(job(robot, &format!("{} {}", set.id, v.label), &v.config)?);
        }
    }
    let mut results = sweep(&jobs).into_iter();
    let mut figures = Vec::with_capacity(sets.len());
    for set in &sets {
        // `sweep` returns one result per job, in order: the variants of each set in turn.
        let runs = set
            .variants
            .iter()
            .zip(results.by_ref())
            .map(|(v, r)| {
                r.map(|mut r| {
                    r.label.clone_from(&v.label);
                    r
                })
            })
            .collect::<Result<Vec<Run>>>()?;
        figures.push(Figure {
            id: set.id,
            title: set.title,
            runs,
        });
    }
    Ok(figures)
}
