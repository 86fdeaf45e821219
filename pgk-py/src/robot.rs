//! `pgk.Robot`: a robot file and the model's checked API over arrays of states.

use std::path::PathBuf;

use nalgebra::{Matrix6, Vector3, Vector6};
use numpy::PyArrayMethods;
use pgk_generated::{
    Convention, DynamicState, Error as ModelErr, ForwardDynamicsDerivatives,
    InverseDynamicsDerivatives,
};
use pgk_sim::robot_file::{self, RobotDescription};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{self, States, check_errors, finish, output, states, states_like};
use crate::errors;

/// A robot (a robot file's design, drive, part sizes and stiffness) and the orientation
/// convention of the poses it is given.
#[pyclass(module = "pgk", frozen)]
pub struct Robot {
    model: pgk_generated::Robot,
    desc: RobotDescription,
}

/// The convention named `name`.
pub fn convention(name: &str) -> PyResult<Convention> {
    Convention::ALL
        .into_iter()
        .find(|c| c.name() == name)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "convention: expected \"rpy\" or \"zxz\", got {name:?}"
            ))
        })
}

impl Robot {
    fn of(desc: RobotDescription, conv: &str) -> PyResult<Robot> {
        let model = pgk_generated::Robot::new(desc.design.params(), convention(conv)?)
            .map_err(|e| errors::from_sim(&pgk_sim::Error::model("the robot", e)))?;
        Ok(Robot { model, desc })
    }

    /// Runs `f` (a batch API over poses) over the poses `x`, the results of shape
    /// `shape_of(N)` (`width` values per state).
    #[allow(clippy::too_many_arguments)]
    fn over<'py, T: Send>(
        &self,
        py: Python<'py>,
        xs: &States<'py>,
        width: usize,
        tail: &[usize],
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
        compute: impl Fn(std::ops::Range<usize>, &mut Vec<Result<T, ModelErr>>) + Sync,
        write: impl Fn(&T, &mut [f64]) + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut shape = if xs.single { vec![] } else { vec![xs.n] };
        shape.extend_from_slice(tail);
        let result = output(py, out, &shape)?;
        let outcome = {
            let mut rw = result
                .try_readwrite()
                .map_err(|e| PyValueError::new_err(format!("out: {e}")))?;
            let slice = rw
                .as_slice_mut()
                .map_err(|e| PyValueError::new_err(format!("out: {e}")))?;
            arrays::run(py, xs.n, width, slice, compute, write)
        };
        finish(py, result, outcome, xs.single, errors)
    }
}

fn vec6(v: &[f64]) -> Vector6<f64> {
    Vector6::from_column_slice(v)
}

fn write_vec(v: &Vector6<f64>, o: &mut [f64]) {
    o.copy_from_slice(v.as_slice());
}

/// Row-major, as numpy's C order.
fn write_matrix(m: &Matrix6<f64>, o: &mut [f64]) {
    for i in 0..6 {
        for j in 0..6 {
            o[6 * i + j] = m[(i, j)];
        }
    }
}

/// Three 6×6 blocks, each row-major, one after the other (numpy's C order of (3, 6, 6)).
fn write_blocks(blocks: [&Matrix6<f64>; 3], o: &mut [f64]) {
    for (b, o) in blocks.into_iter().zip(o.chunks_exact_mut(36)) {
        write_matrix(b, o);
    }
}

/// The arguments of forward dynamics besides `x`: `xd` and `tau` (shaped like `x`), and
/// `wrench` (the same, or zero where not given).
fn forward_inputs<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    xd: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    wrench: Option<&Bound<'py, PyAny>>,
) -> PyResult<(States<'py>, [Option<States<'py>>; 3])> {
    let xs = states(py, "x", x, 6)?;
    let rest = [
        states_like(py, "xd", Some(xd), &xs, 6)?,
        states_like(py, "tau", Some(tau), &xs, 6)?,
        states_like(py, "wrench", wrench, &xs, 6)?,
    ];
    Ok((xs, rest))
}

/// Forward dynamics' arguments, the values of (N, 6) each in C order.
struct ForwardInputs<'a> {
    x: &'a [f64],
    xd: &'a [f64],
    tau: &'a [f64],
    wrench: Option<&'a [f64]>,
}

impl<'a> ForwardInputs<'a> {
    /// The values of `forward_inputs`' states.
    fn of(xs: &'a States<'_>, rest: &'a [Option<States<'_>>; 3]) -> ForwardInputs<'a> {
        let [xd, tau, w] = rest.each_ref().map(values);
        ForwardInputs {
            x: xs.input.values(),
            xd: xd.unwrap_or_default(),
            tau: tau.unwrap_or_default(),
            wrench: w,
        }
    }

    /// The states, forces and wrenches of rows `r`.
    fn range(&self, r: std::ops::Range<usize>) -> ForwardRows {
        let row = |a: &[f64], k: usize| vec6(&a[6 * k..6 * k + 6]);
        let states = r
            .clone()
            .map(|k| pgk_generated::State {
                x: row(self.x, k),
                xd: row(self.xd, k),
            })
            .collect();
        let tau = r.clone().map(|k| row(self.tau, k)).collect();
        let wrench = r
            .map(|k| self.wrench.map_or_else(Vector6::zeros, |w| row(w, k)))
            .collect();
        (states, tau, wrench)
    }
}

/// Rows of forward dynamics' arguments: states, forces (N), wrenches.
type ForwardRows = (
    Vec<pgk_generated::State>,
    Vec<Vector6<f64>>,
    Vec<Vector6<f64>>,
);

fn poses(x: &[f64], r: std::ops::Range<usize>) -> Vec<Vector6<f64>> {
    r.map(|k| vec6(&x[6 * k..6 * k + 6])).collect()
}

/// The states of rows `r` of `x` with `xd`, `xdd`, `wrench` (zero where not given).
fn dynamic(
    x: &[f64],
    xd: Option<&[f64]>,
    xdd: Option<&[f64]>,
    w: Option<&[f64]>,
    r: std::ops::Range<usize>,
) -> Vec<DynamicState> {
    let row =
        |a: Option<&[f64]>, k: usize| a.map_or_else(Vector6::zeros, |a| vec6(&a[6 * k..6 * k + 6]));
    r.map(|k| DynamicState {
        x: vec6(&x[6 * k..6 * k + 6]),
        xd: row(xd, k),
        xdd: row(xdd, k),
        wrench: row(w, k),
    })
    .collect()
}

/// The values of an optional argument.
fn values<'a>(s: &'a Option<States<'_>>) -> Option<&'a [f64]> {
    s.as_ref().map(|s| s.input.values())
}

fn placeholder<T>(n: usize) -> Vec<Result<T, ModelErr>> {
    (0..n).map(|_| Err(ModelErr::NonFiniteResult)).collect()
}

#[pymethods]
impl Robot {
    /// The robot of the robot file at `path` (TOML, docs/model.md section 8).
    #[staticmethod]
    #[pyo3(signature = (path, *, convention = "rpy"))]
    fn from_file(path: PathBuf, convention: &str) -> PyResult<Robot> {
        let desc = robot_file::load(&path).map_err(|e| errors::from_sim(&e))?;
        Robot::of(desc, convention)
    }

    /// The built-in default robot (robots/default.toml, docs/model.md section 7).
    #[staticmethod]
    #[pyo3(signature = (*, convention = "rpy"))]
    fn default(convention: &str) -> PyResult<Robot> {
        Robot::of(RobotDescription::default_robot(), convention)
    }

    /// The robot whose robot file is the dict `params` (as [`Robot.params`] gives it).
    #[staticmethod]
    #[pyo3(signature = (params, *, convention = "rpy"))]
    fn from_params(params: &Bound<'_, PyDict>, convention: &str) -> PyResult<Robot> {
        let text = crate::params::to_toml(params)?;
        let desc = robot_file::parse(&text, "params").map_err(|e| errors::from_sim(&e))?;
        Robot::of(desc, convention)
    }

    /// The robot file's name.
    #[getter]
    fn name(&self) -> &str {
        &self.desc.name
    }

    /// The orientation convention of the poses: "rpy" or "zxz".
    #[getter]
    fn convention(&self) -> &'static str {
        self.model.convention().name()
    }

    /// The robot file, every key explicit, as nested dicts (`Robot.from_params` reads it
    /// back; `to_toml` writes the same file as text).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::params::to_dict(py, &robot_file::to_toml(&self.desc))
    }

    /// The robot file (TOML), as `pgk simulate` writes it to `robot.toml`.
    fn to_toml(&self) -> String {
        robot_file::to_toml(&self.desc)
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, convention={:?})",
            self.desc.name,
            self.model.convention().name()
        )
    }

    /// Actuator positions q (m) of the poses x.
    #[pyo3(signature = (x, *, out = None, errors = "raise"))]
    fn q<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let xv = xs.input.values();
        let m = &self.model;
        self.over(
            py,
            &xs,
            6,
            &[6],
            out,
            errors,
            |r, res| {
                let v = poses(xv, r);
                *res = placeholder(v.len());
                m.actuator_positions_batch(&v, res);
            },
            write_vec,
        )
    }

    /// The inverse Jacobian L (q̇ = L·ẋ) at the poses x: row i is leg i.
    #[pyo3(signature = (x, *, out = None, errors = "raise"))]
    fn inverse_jacobian<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let xv = xs.input.values();
        let m = &self.model;
        self.over(
            py,
            &xs,
            36,
            &[6, 6],
            out,
            errors,
            |r, res| {
                *res = poses(xv, r).iter().map(|x| m.inverse_jacobian(x)).collect();
            },
            write_matrix,
        )
    }

    /// The mass matrix M(x) (kg, kg·m, kg·m²) at the poses x.
    #[pyo3(signature = (x, *, out = None, errors = "raise"))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let xv = xs.input.values();
        let m = &self.model;
        self.over(
            py,
            &xs,
            36,
            &[6, 6],
            out,
            errors,
            |r, res| {
                let v = poses(xv, r);
                *res = placeholder(v.len());
                m.mass_matrix_batch(&v, res);
            },
            write_matrix,
        )
    }

    /// The generalized forces Q = M·ẍ + C·ẋ + G − W_ext (N, N·m) at the states (x, xd,
    /// xdd, wrench; xd, xdd, wrench zero where not given, else shaped like x).
    #[pyo3(signature = (x, xd = None, xdd = None, wrench = None, *, out = None, errors = "raise"))]
    #[allow(clippy::too_many_arguments)]
    fn generalized_forces<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xd: Option<&Bound<'py, PyAny>>,
        xdd: Option<&Bound<'py, PyAny>>,
        wrench: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let (xd, xdd, w) = (
            states_like(py, "xd", xd, &xs, 6)?,
            states_like(py, "xdd", xdd, &xs, 6)?,
            states_like(py, "wrench", wrench, &xs, 6)?,
        );
        let (xv, xdv, xddv, wv) = (xs.input.values(), values(&xd), values(&xdd), values(&w));
        let m = &self.model;
        self.over(
            py,
            &xs,
            6,
            &[6],
            out,
            errors,
            |r, res| {
                let v = dynamic(xv, xdv, xddv, wv, r);
                *res = placeholder(v.len());
                m.generalized_forces_batch(&v, res);
            },
            write_vec,
        )
    }

    /// The actuator forces τ (N) at the states (x, xd, xdd, wrench; xd, xdd, wrench zero
    /// where not given, else shaped like x), as `pgk eval` prints them.
    #[pyo3(signature = (x, xd = None, xdd = None, wrench = None, *, out = None, errors = "raise"))]
    #[allow(clippy::too_many_arguments)]
    fn actuator_forces<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xd: Option<&Bound<'py, PyAny>>,
        xdd: Option<&Bound<'py, PyAny>>,
        wrench: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let (xd, xdd, w) = (
            states_like(py, "xd", xd, &xs, 6)?,
            states_like(py, "xdd", xdd, &xs, 6)?,
            states_like(py, "wrench", wrench, &xs, 6)?,
        );
        let (xv, xdv, xddv, wv) = (xs.input.values(), values(&xd), values(&xdd), values(&w));
        let m = &self.model;
        if xs.n == 1 {
            // One state: the scalar call, without gathering a batch.
            let s = &dynamic(xv, xdv, xddv, wv, 0..1)[0];
            return self.over(
                py,
                &xs,
                6,
                &[6],
                out,
                errors,
                |_, res| {
                    *res = vec![m.actuator_forces(&s.x, &s.xd, &s.xdd, &s.wrench)];
                },
                write_vec,
            );
        }
        self.over(
            py,
            &xs,
            6,
            &[6],
            out,
            errors,
            |r, res| {
                let v = dynamic(xv, xdv, xddv, wv, r);
                *res = placeholder(v.len());
                m.actuator_forces_batch(&v, res);
            },
            write_vec,
        )
    }

    /// The derivatives of the actuator forces τ of `actuator_forces` (the drive's friction
    /// included; docs/model.md section 14) at the states (x, xd, xdd, wrench as there):
    /// shape (…, 3, 6, 6), the blocks ∂τ/∂x (N/m, N/rad), ∂τ/∂ẋ (N·s/m, N·s/rad) and
    /// ∂τ/∂ẍ (N·s²/m, N·s²/rad), as `pgk eval --derivatives` prints them.
    #[pyo3(signature = (x, xd = None, xdd = None, wrench = None, *, out = None, errors = "raise"))]
    #[allow(clippy::too_many_arguments)]
    fn actuator_force_derivatives<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xd: Option<&Bound<'py, PyAny>>,
        xdd: Option<&Bound<'py, PyAny>>,
        wrench: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let (xd, xdd, w) = (
            states_like(py, "xd", xd, &xs, 6)?,
            states_like(py, "xdd", xdd, &xs, 6)?,
            states_like(py, "wrench", wrench, &xs, 6)?,
        );
        let (xv, xdv, xddv, wv) = (xs.input.values(), values(&xd), values(&xdd), values(&w));
        let m = &self.model;
        self.over(
            py,
            &xs,
            108,
            &[3, 6, 6],
            out,
            errors,
            |r, res| {
                let v = dynamic(xv, xdv, xddv, wv, r);
                *res = placeholder(v.len());
                m.inverse_dynamics_derivatives_batch(&v, res);
            },
            |d: &InverseDynamicsDerivatives, o: &mut [f64]| {
                write_blocks([&d.d_pose, &d.d_vel, &d.d_acc], o);
            },
        )
    }

    /// Forward dynamics: the accelerations ẍ (m/s², rad/s²) at the states (x, xd) under
    /// the drives' forces tau (N, the friction of the robot's drive subtracted, so that
    /// `forward_dynamics(x, xd, actuator_forces(x, xd, xdd, w), w)` gives xdd back) and
    /// the wrench (zero where not given); xd, tau and wrench shaped like x.
    #[pyo3(signature = (x, xd, tau, wrench = None, *, out = None, errors = "raise"))]
    #[allow(clippy::too_many_arguments)]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        wrench: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let (xs, rest) = forward_inputs(py, x, xd, tau, wrench)?;
        let f = ForwardInputs::of(&xs, &rest);
        let m = &self.model;
        self.over(
            py,
            &xs,
            6,
            &[6],
            out,
            errors,
            |r, res| {
                let (s, t, w) = f.range(r);
                *res = (0..s.len())
                    .map(|k| m.forward_dynamics_with_friction(&s[k], &t[k], &w[k]))
                    .collect();
            },
            write_vec,
        )
    }

    /// The derivatives of `forward_dynamics` at the same arguments: shape (…, 3, 6, 6),
    /// the blocks ∂ẍ/∂x (1/s², …), ∂ẍ/∂ẋ (1/s) and ∂ẍ/∂τ (m/(N·s²), rad/(N·s²)), as
    /// `pgk eval --derivatives` prints them at its actuator forces.
    #[pyo3(signature = (x, xd, tau, wrench = None, *, out = None, errors = "raise"))]
    #[allow(clippy::too_many_arguments)]
    fn forward_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        wrench: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let (xs, rest) = forward_inputs(py, x, xd, tau, wrench)?;
        let f = ForwardInputs::of(&xs, &rest);
        let m = &self.model;
        self.over(
            py,
            &xs,
            108,
            &[3, 6, 6],
            out,
            errors,
            |r, res| {
                let (s, t, w) = f.range(r);
                *res = placeholder(s.len());
                m.forward_dynamics_derivatives_with_friction_batch(&s, &t, &w, res);
            },
            |d: &ForwardDynamicsDerivatives, o: &mut [f64]| {
                write_blocks([&d.d_pose, &d.d_vel, &d.d_force], o);
            },
        )
    }

    /// The benchmark's Rust side: seconds that `Robot::actuator_forces_batch` takes over
    /// the states (x, xd, xdd, wrench: (N, 6) each), gathered beforehand into the API's
    /// states and run in the same blocks on the same pool as `actuator_forces`, without
    /// numpy or the GIL (scripts/bench.py pairs it with `actuator_forces`).
    fn time_actuator_forces_batch<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xd: &Bound<'py, PyAny>,
        xdd: &Bound<'py, PyAny>,
        wrench: &Bound<'py, PyAny>,
    ) -> PyResult<f64> {
        use rayon::prelude::*;
        let xs = states(py, "x", x, 6)?;
        let rest = [
            states_like(py, "xd", Some(xd), &xs, 6)?,
            states_like(py, "xdd", Some(xdd), &xs, 6)?,
            states_like(py, "wrench", Some(wrench), &xs, 6)?,
        ];
        let [xd, xdd, w] = rest
            .each_ref()
            .map(|s| s.as_ref().map(|s| s.input.values()));
        let all = dynamic(xs.input.values(), xd, xdd, w, 0..xs.n);
        let mut out: Vec<Result<Vector6<f64>, ModelErr>> = placeholder(all.len());
        let m = &self.model;
        Ok(py.detach(|| {
            arrays::pool().install(|| {
                let start = std::time::Instant::now();
                all.par_chunks(arrays::BLOCK)
                    .zip(out.par_chunks_mut(arrays::BLOCK))
                    .for_each(|(s, o)| m.actuator_forces_batch(s, o));
                start.elapsed().as_secs_f64()
            })
        }))
    }

    /// Forward kinematics: the poses (m, rad) whose actuator positions are q (m), by
    /// Newton–Raphson from `guess` (shaped like q) [default: the home pose], as `pgk fk`.
    #[pyo3(signature = (q, guess = None, *, out = None, errors = "raise"))]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        guess: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let qs = states(py, "q", q, 6)?;
        let g = states_like(py, "guess", guess, &qs, 6)?;
        let (qv, gv) = (qs.input.values(), g.as_ref().map(|g| g.input.values()));
        let m = &self.model;
        let home = m.home_pose();
        let options = pgk_generated::FkOptions::default();
        self.over(
            py,
            &qs,
            6,
            &[6],
            out,
            errors,
            |r, res| {
                *res = r
                    .map(|k| {
                        let guess = gv.map_or(home, |g| vec6(&g[6 * k..6 * k + 6]));
                        m.forward_kinematics(&vec6(&qv[6 * k..6 * k + 6]), &guess, &options)
                            .map(|s| s.pose)
                    })
                    .collect();
            },
            write_vec,
        )
    }

    /// The stiffness matrix at P (docs/model.md section 12; for the twist at P: N/m,
    /// N/rad, N·m/rad) at the poses x, as `pgk eval`'s `stiffness_matrix`.
    #[pyo3(signature = (x, *, out = None, errors = "raise"))]
    fn stiffness_matrix<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let xv = xs.input.values();
        self.over(
            py,
            &xs,
            36,
            &[6, 6],
            out,
            errors,
            |r, res| {
                *res = r
                    .map(|k| self.stiffness_at(&xv[6 * k..6 * k + 6]).map(|s| s.matrix))
                    .collect();
            },
            write_matrix,
        )
    }

    /// The smallest translational stiffness at P (N/m) at the poses x, as `pgk eval`'s
    /// `min_translational_stiffness_N_per_m`.
    #[pyo3(signature = (x, *, out = None, errors = "raise"))]
    fn min_translational_stiffness<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let xv = xs.input.values();
        self.over(
            py,
            &xs,
            1,
            &[],
            out,
            errors,
            |r, res| {
                *res = r
                    .map(|k| {
                        self.stiffness_at(&xv[6 * k..6 * k + 6])
                            .map(|s| s.min_translational())
                    })
                    .collect();
            },
            |v: &f64, o: &mut [f64]| o[0] = *v,
        )
    }

    /// The clearances (m) at the poses x, four per pose: guide–guide, slider–slider,
    /// rod–rod and rod–guide, each the smallest over its pairs of parts (docs/model.md
    /// section 11; negative where parts overlap).
    #[pyo3(signature = (x, *, out = None, errors = "raise"))]
    fn clearances<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        use pgk_sim::clearance as c;
        check_errors(errors)?;
        let xs = states(py, "x", x, 6)?;
        let xv = xs.input.values();
        let (p, env) = (self.model.params(), &self.desc.envelopes);
        let guides = c::guide_guide(p, env).value_m;
        self.over(
            py,
            &xs,
            4,
            &[4],
            out,
            errors,
            |r, res| {
                *res = r
                    .map(|k| {
                        self.geometry_at(&xv[6 * k..6 * k + 6]).map(|g| {
                            [
                                guides,
                                c::slider_slider(env, &g).value_m,
                                c::rod_rod(env, &g).value_m,
                                c::rod_guide(p, env, &g).value_m,
                            ]
                        })
                    })
                    .collect();
            },
            |v: &[f64; 4], o: &mut [f64]| o.copy_from_slice(v),
        )
    }
}

impl Robot {
    /// The legs at pose `x` (with the inverse kinematics' actuator positions).
    fn geometry_at(&self, x: &[f64]) -> Result<pgk_sim::clearance::PoseGeometry, ModelErr> {
        let pose = vec6(x);
        let q = self.model.actuator_positions(&pose)?;
        let pose: [f64; 6] = pose.into();
        Ok(pgk_sim::clearance::PoseGeometry::new(
            self.model.params(),
            self.model.convention(),
            &q.into(),
            &pose,
        ))
    }

    /// The stiffness at P at pose `x`, as `pgk eval` computes it.
    fn stiffness_at(&self, x: &[f64]) -> Result<pgk_sim::stiffness::PoseStiffness, ModelErr> {
        let g = self.geometry_at(x)?;
        Ok(pgk_sim::stiffness::PoseStiffness::new(
            self.model.params(),
            &self.desc.envelopes.rod_diameter,
            &self.desc.stiffness,
            &g,
            &Vector3::new(x[0], x[1], x[2]),
        ))
    }
}
