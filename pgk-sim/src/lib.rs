//! pgk-sim: the 6-PGK robot as a designer runs it: robot files, the test motions, and
//! inverse dynamics along them, as a library without a command line or plots.
//!
//! **Key design decision:** this crate takes and returns plain values (a
//! [`robot_file::RobotDescription`], a [`motion::MotionConfig`], [`simulate::Run`]s), so
//! any program can use it; the `pgk` command (the root package) owns the flags, the plots
//! and the files it writes. The dynamics come from pgk-generated's checked [`Robot`]
//! API; nothing here differentiates or solves anything by hand.
//!
//! - [`input`]: reading the files a user names: regular files only, never blocking, with a
//!   size limit.
//! - [`robot_file`]: robot files (TOML, docs/model.md section 8) → [`pgk_params::Design`],
//!   errors naming the file, line, key and leg.
//! - [`drive`]: actuator capacity against speed (docs/model.md section 9).
//! - [`motion`]: the test motions of docs/model.md section 6: paths, laws, cutting force.
//! - [`trajectory`]: trajectories a user brings, CSV files of timed poses and wrenches
//!   (docs/model.md section 6.1), their rates as given or from [`spline`], the
//!   not-a-knot cubic spline.
//! - [`source`]: what a run samples, a test motion or a trajectory.
//! - [`simulate`]: inverse dynamics at every sample, and parallel sweeps (rayon).
//! - [`conditioning`]: `1/cond₂(J)` along a run, warm-started Jacobi.
//! - [`sizing`]: the sizing metrics of a run (peaks, RMS force, time over capacity, …).
//! - [`metric`]: the sizing metrics by name, and which direction of each is worse.
//! - [`poses`]: static pose grids (a box of positions × orientations, held still).
//! - [`paper`]: the six test sets of the paper's Fig. 3–8.
//! - [`study`]: design studies, axes over robot-file keys × tasks (motions, pose grids,
//!   the paper's test sets).
//! - [`rank`]: a study's objective, constraints and Pareto front.
//! - [`export`]: a study's design written out as a complete robot file.
//! - [`stiffness`]: the Cartesian stiffness at P and the tool point's deflection
//!   (docs/model.md section 12).
//! - [`excite`]: an exciting trajectory for identification: a periodic Fourier motion
//!   whose coefficients minimise `cond₂` of the stacked base regressor within the limits.
//! - [`identify`]: the dynamic parameters of a built robot from its measurements: base
//!   parameters, least squares (docs/model.md section 15).
//! - [`workspace`]: the constant-orientation workspace on a grid of positions
//!   (docs/model.md section 13): reach, stroke, joints, clearances, conditioning.
//!
//! Units are SI (m, kg, s, N, rad) unless a name says otherwise; legs are numbered 1–6.
//!
//! [`Robot`]: pgk_generated::Robot
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod clearance;
pub mod conditioning;
pub mod drive;
pub mod error;
pub mod excite;
pub mod export;
pub mod identify;
pub mod input;
pub mod metric;
pub mod motion;
pub mod paper;
pub mod points;
pub mod poses;
pub mod rank;
pub mod robot_file;
mod sample;
pub mod segment;
pub mod simulate;
pub mod sizing;
pub mod source;
pub mod spline;
pub mod stiffness;
pub mod study;
mod tomlio;
pub mod trajectory;
pub mod workspace;

pub use error::{Error, Result};
