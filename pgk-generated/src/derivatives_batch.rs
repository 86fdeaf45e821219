//! The derivatives of many states (feature `batch`): [`Robot::inverse_dynamics_derivatives`],
//! [`Robot::forward_dynamics_derivatives`], their variants and
//! [`Robot::residual_derivatives`] over slices, for a model-predictive controller's
//! horizon or an optimiser's collocation points. Each full
//! group of [`LANES`] states runs the residual's pieces (the platform's share, the leg
//! kernel for each leg, the chain rule; docs/model.md section 14) over lanes
//! ([`crate::rpy_lanes`], [`crate::zxz_lanes`]); the step before them (the forces or the
//! accelerations, with their checks) and the solves after them are the scalar call's own
//! code, per state. Each lane of a batched generated function is bit-identical to the
//! scalar function, and the shares are summed in the scalar call's order, so `out[k]` is
//! exactly what the scalar call on state `k` returns, value or error
//! (`tests/derivatives_batch.rs`). The fewer than [`LANES`] states left over go through
//! the scalar call. Nothing allocates.

use nalgebra::Vector6;
use pgk_params::LEGS;

use crate::batch::{lanes, one_output_each};
use crate::derivatives::{At, Raw, add_leg, inverse_from, residual_from, residual_point};
use crate::lanes::{LANES, Lane, lane_of, set_lane};
use crate::robot::by_rods;
use crate::{
    DynamicState, Error, ForwardDynamicsDerivatives, InverseDynamicsDerivatives,
    ResidualDerivatives, Robot, State,
};

impl Robot {
    /// [`Robot::inverse_dynamics_derivatives`] (the drive's friction included) of every
    /// state of `states` into `out`, each result equal to the scalar call's to the bit,
    /// its errors included.
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn inverse_dynamics_derivatives_batch(
        &self,
        states: &[DynamicState],
        out: &mut [Result<InverseDynamicsDerivatives, Error>],
    ) {
        self.inverse_batch(states, out, true);
    }

    /// [`Robot::inverse_dynamics_derivatives_rigid`] (without the drive's friction) of
    /// every state of `states` into `out`, as
    /// [`Robot::inverse_dynamics_derivatives_batch`].
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn inverse_dynamics_derivatives_rigid_batch(
        &self,
        states: &[DynamicState],
        out: &mut [Result<InverseDynamicsDerivatives, Error>],
    ) {
        self.inverse_batch(states, out, false);
    }

    /// The inverse derivatives over a slice, with or without friction.
    fn inverse_batch(
        &self,
        states: &[DynamicState],
        out: &mut [Result<InverseDynamicsDerivatives, Error>],
        friction: bool,
    ) {
        one_output_each(states.len(), out.len());
        self.derivatives_batch(
            out,
            |k| {
                let s = &states[k];
                self.inverse_at(&s.x, &s.xd, &s.xdd, &s.wrench)
            },
            |a| a,
            |a, o| {
                let d = inverse_from(a, o)?;
                if friction {
                    self.derivatives_with_friction(d, o, &a.xd)
                } else {
                    Ok(d)
                }
            },
        );
    }

    /// [`Robot::residual_derivatives`] at `states[k]` and actuator forces `tau[k]` (N,
    /// what reaches the sliders) for every `k`, into `out[k]`, each equal to the scalar
    /// call's to the bit, its errors included: for collocation over a grid.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn residual_derivatives_batch(
        &self,
        states: &[DynamicState],
        tau: &[Vector6<f64>],
        out: &mut [Result<ResidualDerivatives, Error>],
    ) {
        assert_eq!(
            tau.len(),
            states.len(),
            "a batched call needs one force per state"
        );
        one_output_each(states.len(), out.len());
        self.derivatives_batch(
            out,
            |k| {
                let s = &states[k];
                residual_point(&s.x, &s.xd, &s.xdd, &s.wrench, &tau[k])
            },
            |a| a,
            |_, o| Ok(residual_from(o)),
        );
    }

    /// [`Robot::forward_dynamics_derivatives`] at `states[k]`, actuator forces `tau[k]`
    /// (N) and wrench `wrench[k]` for every `k`, into `out[k]`, each equal to the scalar
    /// call's to the bit, its errors included.
    ///
    /// # Panics
    /// If the four slices differ in length.
    pub fn forward_dynamics_derivatives_batch(
        &self,
        states: &[State],
        tau: &[Vector6<f64>],
        wrench: &[Vector6<f64>],
        out: &mut [Result<ForwardDynamicsDerivatives, Error>],
    ) {
        self.forward_batch(states, tau, wrench, out, false);
    }

    /// [`Robot::forward_dynamics_derivatives_with_friction`] (`tau` the drives' forces,
    /// their friction subtracted) over slices, as
    /// [`Robot::forward_dynamics_derivatives_batch`].
    ///
    /// # Panics
    /// If the four slices differ in length.
    pub fn forward_dynamics_derivatives_with_friction_batch(
        &self,
        states: &[State],
        tau: &[Vector6<f64>],
        wrench: &[Vector6<f64>],
        out: &mut [Result<ForwardDynamicsDerivatives, Error>],
    ) {
        self.forward_batch(states, tau, wrench, out, true);
    }

    /// The forward derivatives over slices, with or without friction.
    fn forward_batch(
        &self,
        states: &[State],
        tau: &[Vector6<f64>],
        wrench: &[Vector6<f64>],
        out: &mut [Result<ForwardDynamicsDerivatives, Error>],
        friction: bool,
    ) {
        assert!(
            tau.len() == states.len() && wrench.len() == states.len(),
            "a batched call needs one force and one wrench per state"
        );
        one_output_each(states.len(), out.len());
        self.derivatives_batch(
            out,
            |k| self.forward_at(&states[k], &tau[k], &wrench[k], friction),
            |f| &f.at,
            |f, o| self.forward_from(f, o, friction),
        );
    }

    /// The batched frame of every derivative call, for the states `0 … out.len()`: `at`
    /// (the scalar call's first step, with its checks) for each state, the residual's
    /// pieces over lanes for each full group of [`LANES`] states at `point` of what `at`
    /// gave (per state for the rest, as the scalar call does), then `finish` (the scalar
    /// call's last step) per state, into `out`.
    fn derivatives_batch<A, T>(
        &self,
        out: &mut [Result<T, Error>],
        at: impl Fn(usize) -> Result<A, Error>,
        point: impl Fn(&A) -> &At,
        finish: impl Fn(&A, &Raw) -> Result<T, Error>,
    ) {
        let full = out.len() / LANES * LANES;
        let (o, o_tail) = out.split_at_mut(full);
        for (g, o) in o.chunks_exact_mut(LANES).enumerate() {
            let first: [Option<A>; LANES] = core::array::from_fn(|k| match at(LANES * g + k) {
                Ok(a) => Some(a),
                Err(e) => {
                    o[k] = Err(e);
                    None
                }
            });
            if first.iter().all(Option::is_none) {
                continue;
            }
            let mut raw: [Raw; LANES] = core::array::from_fn(|_| Raw::ZERO);
            let mut got = [Ok(()); LANES];
            self.residual_lanes(&first, &point, &mut raw, &mut got);
            for (k, a) in first.iter().enumerate() {
                if let Some(a) = a {
                    o[k] = got[k].and_then(|()| finish(a, &raw[k]));
                }
            }
        }
        for (k, o) in o_tail.iter_mut().enumerate() {
            *o = at(full + k).and_then(|a| {
                let mut raw = Raw::ZERO;
                let p = point(&a);
                self.residual_raw(&p.x, &p.xd, &p.xdd, &p.w, &p.tau, &mut raw)?;
                finish(&a, &raw)
            });
        }
    }

    /// [`Robot::residual_raw`] of a group of [`LANES`] points over lanes (a lane without
    /// a point computes on zeros, and its result is not read): into `raw[k]` and
    /// `got[k]` lane `k`'s outputs and checks, those of the scalar call on its point.
    fn residual_lanes<A>(
        &self,
        first: &[Option<A>; LANES],
        point: &impl Fn(&A) -> &At,
        raw: &mut [Raw; LANES],
        got: &mut [Result<(), Error>; LANES],
    ) {
        let z = Lane::splat(0.0);
        let (mut x, mut xd, mut xdd, mut w, mut tau) = ([z; 6], [z; 6], [z; 6], [z; 6], [z; 6]);
        for (k, a) in first.iter().enumerate() {
            if let Some(a) = a {
                let p = point(a);
                set_lane(&mut x, k, &p.x);
                set_lane(&mut xd, k, &p.xd);
                set_lane(&mut xdd, k, &p.xdd);
                set_lane(&mut w, k, &p.w);
                set_lane(&mut tau, k, &p.tau);
            }
        }
        let p = self.params();
        // The platform's share, then each leg's added in the scalar call's order.
        let (mut motion, mut rho, mut tw, mut twq) = ([z; 15], [z; 6], [z; 6 * 18], [z; 6 * 18]);
        lanes!(
            self,
            platform_twist_partials(p, &x, &xd, &xdd, &w, &mut motion, &mut rho, &mut tw)
        );
        let mut leg = *p;
        let mut reach = [z; 6];
        let (mut share, mut d, mut dqd, mut r) = ([z; 6], [z; 6 * 18], [z; 18], [z; 1]);
        for i in 0..LEGS {
            leg.set_first_leg(p, i);
            by_rods!(
                lanes,
                self,
                leg_twist_partials
                    | leg_twist_partials_massless_rods(
                        &leg,
                        &x,
                        &xd,
                        &xdd,
                        &motion,
                        &[tau[i]],
                        &mut share,
                        &mut d,
                        &mut dqd,
                        &mut r
                    )
            );
            reach[i] = r[0];
            add_leg(i, [&mut rho, &mut tw, &mut twq], [&share, &d, &dqd]);
        }
        let (mut r6, mut dr_dx, mut dr_dxd, mut m, mut l, mut dqd_dx) =
            ([z; 6], [z; 36], [z; 36], [z; 36], [z; 36], [z; 36]);
        lanes!(
            self,
            pose_partials(
                &x,
                &xd,
                &xdd,
                &rho,
                &tw,
                &twq,
                &mut r6,
                &mut dr_dx,
                &mut dr_dxd,
                &mut m,
                &mut l,
                &mut dqd_dx
            )
        );
        for (k, a) in first.iter().enumerate() {
            if a.is_some() {
                let o = &mut raw[k];
                o.r = lane_of(&r6, k);
                o.dr_dx = lane_of(&dr_dx, k);
                o.dr_dxd = lane_of(&dr_dxd, k);
                o.m = lane_of(&m, k);
                o.l = lane_of(&l, k);
                o.dqd_dx = lane_of(&dqd_dx, k);
                got[k] = self
                    .check_reach(&lane_of(&reach, k))
                    .and_then(|()| o.check());
            }
        }
    }
}
