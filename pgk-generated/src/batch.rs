//! The checked API over slices of states (feature `batch`): every full group of [`LANES`]
//! states goes through one call of the batched generated functions ([`crate::rpy_lanes`],
//! [`crate::zxz_lanes`]), the remaining fewer than [`LANES`] through the scalar API.
//!
//! Each state gets the scalar API's checks (finiteness of each input, reachability
//! naming the leg, strokes, the orientation singularity, the conditioning of `Jᵀ`,
//! finiteness of each result) on its own lane's outputs, and each lane's outputs are
//! bit-identical to the scalar generated function's on that state. The forces and the
//! evaluation first test every check of a group's lanes at once; a lane that passes them
//! all takes its values straight from the lanes, and any other goes through the same
//! functions of `robot.rs` as the scalar call, in its order, for its first failure. The
//! solve of `Jᵀ` for the forces runs over lanes too (`lu_lanes.rs`, with and without row
//! exchanges), and every state it cannot solve as the scalar code would goes through the
//! scalar solve. So `out[k]` is exactly what the scalar call on `states[k]`
//! returns, value or error, and a failing state does not disturb the others (a NaN in one
//! lane stays in that lane). Nothing allocates.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::lanes::{LANES, Lane};
use crate::robot::{Forces, TwistForces, actuator_from, arr, by_rods, finite_solution, solve_rows};
use crate::{DynamicState, Error, Evaluation, Robot};

/// Calls the batched generated function `$f` of the robot's convention.
macro_rules! lanes_impl {
    ($self:ident, $f:ident($($arg:expr),* $(,)?)) => {
        match $self.convention() {
            pgk_params::Convention::Rpy => crate::rpy_lanes::$f($($arg),*),
            pgk_params::Convention::Zxz => crate::zxz_lanes::$f($($arg),*),
        }
    };
}
pub(crate) use lanes_impl as lanes;

/// `D` lane values, each zero.
fn zeros<const D: usize>() -> [Lane; D] {
    [Lane::splat(0.0); D]
}

/// Lane `k` of each of `v`: one state's output.
fn lane<const D: usize>(v: &[Lane; D], k: usize) -> [f64; D] {
    core::array::from_fn(|i| v[i].0[k])
}

/// The vectors `f(state)` of a group of [`LANES`] states, one state per lane.
fn gather<S>(group: &[S], f: impl Fn(&S) -> &Vector6<f64>) -> [Lane; 6] {
    let mut out = zeros();
    for (k, s) in group.iter().enumerate() {
        let v = f(s);
        for (i, o) in out.iter_mut().enumerate() {
            o.0[k] = v[i];
        }
    }
    out
}

/// Runs `block` on the states in blocks of [`BLOCK`] full groups of [`LANES`] (the last
/// block possibly with fewer groups) and `one` on each of the fewer than [`LANES`] states
/// left.
///
/// # Panics
/// If `states` and `out` differ in length (as `copy_from_slice` does).
fn batched<S, T>(
    states: &[S],
    out: &mut [Result<T, Error>],
    mut block: impl FnMut(&[S], &mut [Result<T, Error>]),
    mut one: impl FnMut(&S) -> Result<T, Error>,
) {
    one_output_each(states.len(), out.len());
    let full = states.len() / LANES * LANES;
    let (s, s_tail) = states.split_at(full);
    let (o, o_tail) = out.split_at_mut(full);
    for (s, o) in s.chunks(BLOCK * LANES).zip(o.chunks_mut(BLOCK * LANES)) {
        block(s, o);
    }
    for (s, o) in s_tail.iter().zip(o_tail) {
        *o = one(s);
    }
}

/// Panics unless a batched call has one output per state (as `copy_from_slice` does):
/// the check of every `Robot::…_batch`.
pub(crate) fn one_output_each(states: usize, out: usize) {
    assert_eq!(states, out, "a batched call needs one output per state");
}

/// Runs `group` on every group of [`LANES`] states of a block, with their outputs.
fn groups<S, T>(
    s: &[S],
    o: &mut [Result<T, Error>],
    mut group: impl FnMut(&[S], &mut [Result<T, Error>]),
) {
    for (s, o) in s.chunks_exact(LANES).zip(o.chunks_exact_mut(LANES)) {
        group(s, o);
    }
}

/// The four inputs of a group of [`LANES`] dynamic states, one state per lane.
fn gather_dynamic(s: &[DynamicState]) -> [[Lane; 6]; 4] {
    let mut out = [zeros(); 4];
    gather_dynamic_into(s, &mut out);
    out
}

/// [`gather_dynamic`] into `out`.
fn gather_dynamic_into(s: &[DynamicState], out: &mut [[Lane; 6]; 4]) {
    for (k, s) in s.iter().enumerate() {
        for (o, v) in out.iter_mut().zip([&s.x, &s.xd, &s.xdd, &s.wrench]) {
            for (i, o) in o.iter_mut().enumerate() {
                o.0[k] = v[i];
            }
        }
    }
}

/// The inputs of a dynamic state, checked for finiteness in the scalar API's order.
fn inputs(s: &DynamicState) -> Result<[f64; 6], Error> {
    let x = arr("x", &s.x)?;
    arr("xd", &s.xd)?;
    arr("xdd", &s.xdd)?;
    arr("wrench", &s.wrench)?;
    Ok(x)
}

/// Full groups of [`LANES`] states per block: each batched function runs over every group
/// of a block before the next function starts. The batched functions are long
/// straight-line code (`inverse_dynamics` about 24 kB at four lanes, the four of
/// [`Robot::evaluation_batch`] about 60 kB), more than a 32 kB instruction cache holds, so
/// group after group through all of them would fetch the code anew every time; one
/// function over the four groups of a block reuses it (BENCHMARKS.md, "Batched
/// evaluation").
const BLOCK: usize = 4;

/// The outputs of the batched `inverse_dynamics` of one group, and the lane solve of
/// `Jᵀ·y = W − W_ext`.
#[derive(Clone, Copy)]
struct DynamicsLanes {
    q: [Lane; 6],
    j: [Lane; 36],
    w: [Lane; 6],
    fs: [Lane; 6],
    reach: [Lane; 6],
    /// `Jᵀ`, row-major: the matrix solved.
    jt: [[Lane; 6]; 6],
    /// `y` of each lane ([`crate::lu_lanes::solve`]).
    y: [Lane; 6],
    /// Whether lane `k`'s `y` is the scalar solve's; otherwise its state is solved by
    /// the scalar code.
    solved: [bool; LANES],
}

impl DynamicsLanes {
    fn new() -> DynamicsLanes {
        DynamicsLanes {
            q: zeros(),
            j: zeros(),
            w: zeros(),
            fs: zeros(),
            reach: zeros(),
            jt: [zeros(); 6],
            y: zeros(),
            solved: [false; LANES],
        }
    }

    /// Solves `Jᵀ·y = W − W_ext` over the lanes: without row exchanges
    /// ([`crate::lu_lanes::solve`]), then, if the scalar solve would pivot some lane, with
    /// them ([`crate::lu_lanes::solve_pivoted`]) for those lanes.
    fn solve(&mut self) {
        // Jᵀ, row-major, from J row-major.
        for (i, row) in self.jt.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = self.j[6 * c + i];
            }
        }
        let direct = crate::lu_lanes::solve(&self.jt, &self.w, &mut self.y);
        self.solved = direct.solved;
        if direct.accepted.contains(&false) {
            let mut y = zeros();
            let pivoted = crate::lu_lanes::solve_pivoted(&self.jt, &self.w, &mut y);
            let lanes = direct.accepted.iter().zip(pivoted).enumerate();
            for (k, (&accepted, pivoted)) in lanes {
                if !accepted && pivoted {
                    for (to, from) in self.y.iter_mut().zip(&y) {
                        to.0[k] = from.0[k];
                    }
                    self.solved[k] = true;
                }
            }
        }
    }

    /// Lane `k`'s terms `(q, J, W − W_ext, f_s)` and reach margins.
    fn at(&self, k: usize) -> (crate::robot::Terms, [f64; 6]) {
        (
            (
                lane(&self.q, k),
                lane(&self.j, k),
                lane(&self.w, k),
                lane(&self.fs, k),
            ),
            lane(&self.reach, k),
        )
    }
}

/// Sets `o` to [`Robot::evaluation`] of lane `k` of a group whose checks it passes, with
/// its rods' tensions (the values the checks would pass on), written in place: a slot
/// that holds no evaluation yet gets a zero one first, and one that does (a caller's
/// buffer reused from run to run) is overwritten field by field, so that the values are
/// not built and then copied (`memmove` took 3 % of a study).
#[inline(always)]
fn set_evaluation_lane(
    o: &mut Result<Evaluation, Error>,
    RatesLanes { qd, qdd, r, s }: &RatesLanes,
    d: &DynamicsLanes,
    tension: [f64; 6],
    k: usize,
) {
    if o.is_err() {
        *o = Ok(Evaluation {
            q: Vector6::zeros(),
            qd: Vector6::zeros(),
            qdd: Vector6::zeros(),
            forces: Forces {
                actuator: Vector6::zeros(),
                rod: Vector6::zeros(),
                twist_jacobian: Matrix6::zeros(),
            },
            rotation: Matrix3::zeros(),
            joints: [Vector3::zeros(); 6],
        });
    }
    if let Ok(e) = o {
        for (i, r) in r.iter().enumerate() {
            e.rotation[(i / 3, i % 3)] = r.0[k];
        }
        for (i, s) in s.iter().enumerate() {
            e.joints[i / 3][i % 3] = s.0[k];
        }
        for i in 0..6 {
            e.q[i] = d.q[i].0[k];
            e.qd[i] = qd[i].0[k];
            e.qdd[i] = qdd[i].0[k];
            e.forces.actuator[i] = d.y[i].0[k] + d.fs[i].0[k];
            e.forces.rod[i] = tension[i];
            for c in 0..6 {
                e.forces.twist_jacobian[(i, c)] = d.j[6 * i + c].0[k];
            }
        }
    }
}

/// What the batched `simulation_terms` of a group gives besides the inverse dynamics:
/// the actuator rates `q̇`, `q̈`, and the rotation `R` and platform joints `s_i`.
#[derive(Clone, Copy)]
struct RatesLanes {
    qd: [Lane; 6],
    qdd: [Lane; 6],
    r: [Lane; 9],
    s: [Lane; 18],
}

impl RatesLanes {
    fn new() -> RatesLanes {
        RatesLanes {
            qd: zeros(),
            qdd: zeros(),
            r: zeros(),
            s: zeros(),
        }
    }
}

/// The gathered inputs of the groups of a block.
type BlockInput = [[[Lane; 6]; 4]; BLOCK];

/// What the batched forces of a block work in: its gathered inputs, and the batched
/// inverse dynamics and lane solve of each group. One per batched call, reused block
/// after block (about 11 kB: made once, so not cleared or copied for every block).
struct ForcesScratch {
    input: BlockInput,
    dynamics: [DynamicsLanes; BLOCK],
}

impl ForcesScratch {
    fn new() -> ForcesScratch {
        ForcesScratch {
            input: [[zeros(); 4]; BLOCK],
            dynamics: [DynamicsLanes::new(); BLOCK],
        }
    }

    /// Gathers the inputs of a block's groups; returns the number of its groups.
    fn gather(&mut self, s: &[DynamicState]) -> usize {
        for (i, s) in self.input.iter_mut().zip(s.chunks_exact(LANES)) {
            gather_dynamic_into(s, i);
        }
        s.len() / LANES
    }
}

impl Robot {
    /// [`Robot::actuator_positions`] of every pose of `x`, into `out` (one result per
    /// pose, equal to the scalar call's).
    ///
    /// # Panics
    /// If `x` and `out` differ in length.
    pub fn actuator_positions_batch(
        &self,
        x: &[Vector6<f64>],
        out: &mut [Result<Vector6<f64>, Error>],
    ) {
        let group = |s: &[Vector6<f64>], o: &mut [Result<Vector6<f64>, Error>]| {
            let (mut q, mut reach) = (zeros(), zeros());
            let x = gather(s, |v| v);
            lanes!(
                self,
                actuator_positions(self.params(), &x, &mut q, &mut reach)
            );
            for (k, (x, o)) in s.iter().zip(o).enumerate() {
                *o = arr("x", x).and_then(|_| self.positions_from(lane(&q, k), lane(&reach, k)));
            }
        };
        batched(
            x,
            out,
            |s, o| groups(s, o, group),
            |x| self.actuator_positions(x),
        );
    }

    /// [`Robot::mass_matrix`] of every pose of `x`, into `out` (one result per pose, equal
    /// to the scalar call's).
    ///
    /// # Panics
    /// If `x` and `out` differ in length.
    pub fn mass_matrix_batch(&self, x: &[Vector6<f64>], out: &mut [Result<Matrix6<f64>, Error>]) {
        let group = |s: &[Vector6<f64>], o: &mut [Result<Matrix6<f64>, Error>]| {
            let (mut m, mut reach) = (zeros(), zeros());
            let x = gather(s, |v| v);
            by_rods!(
                lanes,
                self,
                mass_matrix | mass_matrix_massless_rods(self.params(), &x, &mut m, &mut reach)
            );
            for (k, (x, o)) in s.iter().zip(o).enumerate() {
                *o = arr("x", x).and_then(|_| self.matrix_from(lane(&m, k), lane(&reach, k)));
            }
        };
        batched(x, out, |s, o| groups(s, o, group), |x| self.mass_matrix(x));
    }

    /// [`Robot::generalized_forces`] of every state of `states`, into `out` (one result
    /// per state, equal to the scalar call's).
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn generalized_forces_batch(
        &self,
        states: &[DynamicState],
        out: &mut [Result<Vector6<f64>, Error>],
    ) {
        let group = |s: &[DynamicState], o: &mut [Result<Vector6<f64>, Error>]| {
            let (mut gf, mut reach) = (zeros(), zeros());
            let [x, xd, xdd, w] = gather_dynamic(s);
            by_rods!(
                lanes,
                self,
                generalized_forces
                    | generalized_forces_massless_rods(
                        self.params(),
                        &x,
                        &xd,
                        &xdd,
                        &w,
                        &mut gf,
                        &mut reach
                    )
            );
            for (k, (st, o)) in s.iter().zip(o).enumerate() {
                *o = inputs(st).and_then(|_| self.vector_from(lane(&gf, k), lane(&reach, k)));
            }
        };
        batched(
            states,
            out,
            |s, o| groups(s, o, group),
            |s| self.generalized_forces(&s.x, &s.xd, &s.xdd, &s.wrench),
        );
    }

    /// [`Robot::actuator_forces`] of every state of `states`, into `out` (one result per
    /// state, equal to the scalar call's). The generated terms and the solve of `Jᵀ` run
    /// over lanes; a state whose solve needs pivoting or the condition estimate is solved
    /// by the scalar code. For a robot with friction the terms are
    /// [`Robot::evaluation_batch`]'s (the scalar call's `simulation_terms`, with `q̇`),
    /// a block at a time into a buffer on the stack, the friction added by
    /// [`Robot::with_friction`]; a state the evaluation refuses goes through the scalar
    /// call, for its own first error.
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn actuator_forces_batch(
        &self,
        states: &[DynamicState],
        out: &mut [Result<Vector6<f64>, Error>],
    ) {
        if self.has_friction() {
            return self.actuator_forces_with_friction_batch(states, out);
        }
        let mut scratch = ForcesScratch::new();
        batched(
            states,
            out,
            |s, o| self.forces_block(&mut scratch, s, o, actuator_from),
            |s| self.actuator_forces(&s.x, &s.xd, &s.xdd, &s.wrench),
        );
    }

    /// [`Robot::actuator_forces_batch`] of a robot with friction.
    fn actuator_forces_with_friction_batch(
        &self,
        states: &[DynamicState],
        out: &mut [Result<Vector6<f64>, Error>],
    ) {
        one_output_each(states.len(), out.len());
        let mut eval = [Err(Error::NonFiniteResult); BLOCK * LANES];
        for (s, o) in states
            .chunks(BLOCK * LANES)
            .zip(out.chunks_mut(BLOCK * LANES))
        {
            let eval = &mut eval[..s.len()];
            self.evaluation_batch(s, eval);
            for ((st, e), o) in s.iter().zip(eval.iter()).zip(o) {
                *o = match e {
                    // Every check of the scalar call passed in the evaluation, on the
                    // same generated terms; what is left is the sum's.
                    Ok(e) => {
                        let tau = self.with_friction(&e.forces.actuator.into(), &e.qd.into());
                        finite_solution(tau).map(Vector6::from)
                    }
                    Err(_) => self.actuator_forces(&st.x, &st.xd, &st.xdd, &st.wrench),
                };
            }
        }
    }

    /// [`Robot::forces`] (actuator forces, rod forces, twist Jacobian) of every state of
    /// `states`, into `out` (one result per state, equal to the scalar call's).
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn forces_batch(&self, states: &[DynamicState], out: &mut [Result<Forces, Error>]) {
        let mut scratch = ForcesScratch::new();
        batched(
            states,
            out,
            |s, o| self.forces_block(&mut scratch, s, o, |t| self.forces_from(t)),
            |s| self.forces(&s.x, &s.xd, &s.xdd, &s.wrench),
        );
    }

    /// [`Robot::evaluation`] of every state of `states`, into `out` (one result per state,
    /// equal to the scalar call's): what `pgk_sim::simulate` computes at every sample,
    /// four batched generated functions and the lane solve per group of [`LANES`] states.
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn evaluation_batch(&self, states: &[DynamicState], out: &mut [Result<Evaluation, Error>]) {
        let mut scratch = ForcesScratch::new();
        let mut rates: [RatesLanes; BLOCK] = [RatesLanes::new(); BLOCK];
        batched(
            states,
            out,
            |s, o| self.evaluation_block(&mut scratch, &mut rates, s, o),
            |s| self.evaluation(s),
        );
    }

    /// The twist forces of a block's states, finished by `f` (the last step of the
    /// scalar [`Robot::actuator_forces`] or [`Robot::forces`]).
    fn forces_block<T>(
        &self,
        scratch: &mut ForcesScratch,
        s: &[DynamicState],
        o: &mut [Result<T, Error>],
        f: impl Fn(&TwistForces) -> Result<T, Error>,
    ) {
        let groups = scratch.gather(s);
        self.dynamics_of(scratch, groups);
        let per_group = s.chunks_exact(LANES).zip(o.chunks_exact_mut(LANES));
        for ((d, i), (s, o)) in scratch.dynamics.iter().zip(&scratch.input).zip(per_group) {
            let clean = self.clean_twist(i, d);
            for (k, (st, o)) in s.iter().zip(o).enumerate() {
                *o = if clean[k] {
                    f(&TwistForces::new(
                        lane(&d.j, k),
                        lane(&d.y, k),
                        lane(&d.fs, k),
                    ))
                } else {
                    self.twist_at(st, d, k).and_then(|t| f(&t))
                };
            }
        }
    }

    /// [`Robot::evaluation`] of a block's states: the batched `simulation_terms` over
    /// each group, then the lane solve.
    fn evaluation_block(
        &self,
        scratch: &mut ForcesScratch,
        rates: &mut [RatesLanes; BLOCK],
        s: &[DynamicState],
        o: &mut [Result<Evaluation, Error>],
    ) {
        let groups = scratch.gather(s);
        let ForcesScratch { input, dynamics } = scratch;
        let p = self.params();
        for ((i, d), RatesLanes { qd, qdd, r, s }) in input
            .iter()
            .zip(dynamics.iter_mut())
            .zip(rates.iter_mut())
            .take(groups)
        {
            by_rods!(
                lanes,
                self,
                simulation_terms
                    | simulation_terms_massless_rods(
                        p,
                        &i[0],
                        &i[1],
                        &i[2],
                        &i[3],
                        &mut d.q,
                        qd,
                        qdd,
                        &mut d.j,
                        &mut d.w,
                        &mut d.fs,
                        r,
                        s,
                        &mut d.reach
                    )
            );
        }
        for d in dynamics.iter_mut().take(groups) {
            d.solve();
        }
        let per_group = s.chunks_exact(LANES).zip(o.chunks_exact_mut(LANES));
        for (((rates, d), i), (s, o)) in rates.iter().zip(dynamics.iter()).zip(input).zip(per_group)
        {
            let clean = self.clean_lanes(i, rates, d);
            for (k, (st, o)) in s.iter().zip(o).enumerate() {
                match clean[k] {
                    Some(tension) => set_evaluation_lane(o, rates, d, tension, k),
                    None => *o = self.evaluation_at(st, rates, d, k),
                }
            }
        }
    }

    /// Which lanes of a group pass every check of [`Robot::actuator_forces`] up to its
    /// last step (finite inputs, the orientation, reach, strokes, finite terms, a lane
    /// solve with a finite result): the twist forces of the scalar call. Every check at
    /// once, in no order: a lane passes them all or is not decided here, and its state
    /// goes through the checks one by one ([`Robot::twist_at`]) for the first failure in
    /// their order, or through the scalar solve.
    #[inline(always)]
    fn clean_twist(&self, input: &[[Lane; 6]; 4], d: &DynamicsLanes) -> [bool; LANES] {
        let mut ok = d.solved;
        let mut finite = |v: &[Lane]| {
            for l in v {
                for (ok, x) in ok.iter_mut().zip(l.0) {
                    *ok &= x.is_finite();
                }
            }
        };
        for v in input {
            finite(v);
        }
        for v in [&d.q, &d.w, &d.fs, &d.y] {
            finite(v);
        }
        finite(&d.j);
        let p = self.params();
        for i in 0..6 {
            let [min, max] = p.stroke[i];
            for (k, ok) in ok.iter_mut().enumerate() {
                let (q, reach) = (d.q[i].0[k], d.reach[i].0[k]);
                // The reach margin is not NaN and not negative; the slider within its
                // stroke.
                *ok &= reach >= 0.0 && min <= q && q <= max;
            }
        }
        core::array::from_fn(|k| ok[k] && !self.orientation_singular(&lane(&input[0], k)))
    }

    /// Which lanes of a group pass every check of [`Robot::evaluation`], each with its
    /// rods' tensions ([`Robot::rod_forces`]): [`Robot::clean_twist`], finite rates and
    /// finite actuator and rod forces; `None` for the others, whose states go through the
    /// checks one by one ([`Robot::evaluation_at`]).
    #[inline(always)]
    fn clean_lanes(
        &self,
        input: &[[Lane; 6]; 4],
        RatesLanes { qd, qdd, .. }: &RatesLanes,
        d: &DynamicsLanes,
    ) -> [Option<[f64; 6]>; LANES] {
        let mut ok = self.clean_twist(input, d);
        for v in [qd, qdd] {
            for l in v {
                for (ok, x) in ok.iter_mut().zip(l.0) {
                    *ok &= x.is_finite();
                }
            }
        }
        for i in 0..6 {
            for (k, ok) in ok.iter_mut().enumerate() {
                // τ = (τ − f_s) + f_s, finite.
                *ok &= (d.y[i].0[k] + d.fs[i].0[k]).is_finite();
            }
        }
        let tensions = self.tension_lanes(&d.j, &d.y);
        core::array::from_fn(|k| {
            let tension = lane(&tensions, k);
            (ok[k] && tension.iter().all(|t| t.is_finite())).then_some(tension)
        })
    }

    /// [`Robot::tension_of`] of every lane at once: its operations, in its order, lane by
    /// lane (so each lane's tensions are its to the bit).
    #[inline(always)]
    fn tension_lanes(&self, j: &[Lane; 36], rods: &[Lane; 6]) -> [Lane; 6] {
        core::array::from_fn(|i| {
            let jv = &j[6 * i..6 * i + 3];
            let norm = (jv[0] * jv[0] + jv[1] * jv[1] + jv[2] * jv[2]).sqrt();
            // `σ_i·r_i`, as `r_i·σ_i` (a product is the same either way round).
            rods[i] * self.params().branch[i] * norm
        })
    }

    /// The batched generated `inverse_dynamics` and the lane solve of the first `groups`
    /// groups of a block (gathered in `scratch`), each function over every group before
    /// the next, into `scratch.dynamics` (every output overwritten).
    fn dynamics_of(&self, scratch: &mut ForcesScratch, groups: usize) {
        let ForcesScratch { input, dynamics } = scratch;
        let p = self.params();
        for (i, d) in input.iter().zip(dynamics.iter_mut()).take(groups) {
            by_rods!(
                lanes,
                self,
                inverse_dynamics
                    | inverse_dynamics_massless_rods(
                        p,
                        &i[0],
                        &i[1],
                        &i[2],
                        &i[3],
                        &mut d.q,
                        &mut d.j,
                        &mut d.w,
                        &mut d.fs,
                        &mut d.reach
                    )
            );
        }
        for d in dynamics.iter_mut().take(groups) {
            d.solve();
        }
    }

    /// The twist forces of lane `k`'s state `s` from the batched terms and solve: the
    /// checks of the scalar `Robot::twist_forces` in its order.
    #[inline(always)]
    fn twist_at(
        &self,
        s: &DynamicState,
        d: &DynamicsLanes,
        k: usize,
    ) -> Result<TwistForces, Error> {
        let x = inputs(s)?;
        self.check_orientation(&x)?;
        let (terms, reach) = d.at(k);
        self.twist_forces_solved(&terms, reach, |jt, pw| {
            if d.solved[k] {
                finite_solution(lane(&d.y, k))
            } else {
                solve_rows(jt, pw)
            }
        })
    }

    /// [`Robot::evaluation`] of lane `k`'s state `s` from the batched outputs: its checks
    /// in its order.
    #[inline(always)]
    fn evaluation_at(
        &self,
        s: &DynamicState,
        RatesLanes { qd, qdd, r, s: sj }: &RatesLanes,
        d: &DynamicsLanes,
        k: usize,
    ) -> Result<Evaluation, Error> {
        let kinematics = [lane(&d.q, k), lane(qd, k), lane(qdd, k)];
        let legs = crate::evaluation::legs_from(&lane(r, k), &lane(sj, k));
        self.evaluation_checked(s, kinematics, lane(&d.reach, k), legs, || {
            self.twist_at(s, d, k)
        })
    }
}
