//! [`Robot::regressor_batch`]: the regressor of many states, the generated
//! `regressor_terms` over lanes ([`crate::rpy_lanes`], [`crate::zxz_lanes`]) and the rest
//! per state by [`Robot::regressor_into`]'s own code, so each result is the scalar call's
//! to the bit.

use crate::batch::one_output_each;
use crate::lanes::{LANES, Lane, lane_of, set_lane};
use crate::regressor::{Regressor, Terms};
use crate::robot::arr;
use crate::{Convention, DynamicState, Error, Robot};

impl Robot {
    /// [`Robot::regressor`] of every state of `states` (their wrenches are not used: the
    /// regressor is of the forces without an external wrench), into `out`, one result
    /// per state, each equal to the scalar call's to the bit, its errors included. Full
    /// groups of [`LANES`] states run the generated terms side by side; the rest, and any
    /// state whose inputs or orientation the scalar call refuses, go through the scalar
    /// call. A `Ok` matrix already in `out` is written over in place.
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn regressor_batch(&self, states: &[DynamicState], out: &mut [Result<Regressor, Error>]) {
        one_output_each(states.len(), out.len());
        let full = states.len() / LANES * LANES;
        let (s, s_tail) = states.split_at(full);
        let (o, o_tail) = out.split_at_mut(full);
        for (s, o) in s.chunks_exact(LANES).zip(o.chunks_exact_mut(LANES)) {
            self.regressor_group(s, o);
        }
        for (s, o) in s_tail.iter().zip(o_tail) {
            into(o, |y| self.regressor_into(&s.x, &s.xd, &s.xdd, y));
        }
    }

    /// One group of [`LANES`] states.
    fn regressor_group(&self, s: &[DynamicState], o: &mut [Result<Regressor, Error>]) {
        let zero = [Lane::splat(0.0); 6];
        let (mut x, mut xd, mut xdd) = (zero, zero, zero);
        let mut clean = [false; LANES];
        for (k, st) in s.iter().enumerate() {
            let inputs = (arr("x", &st.x), arr("xd", &st.xd), arr("xdd", &st.xdd));
            if let (Ok(a), Ok(b), Ok(c)) = inputs {
                clean[k] = self.check_orientation(&a).is_ok();
                set_lane(&mut x, k, &a);
                set_lane(&mut xd, k, &b);
                set_lane(&mut xdd, k, &c);
            }
        }
        let (mut q, mut qd, mut reach) = (zero, zero, zero);
        let mut j = [Lane::splat(0.0); 36];
        let mut yw = [Lane::splat(0.0); 96];
        let mut ys = [Lane::splat(0.0); 18];
        let p = self.params();
        let args = (&mut q, &mut qd, &mut j, &mut yw, &mut ys, &mut reach);
        match self.convention() {
            Convention::Rpy => crate::rpy_lanes::regressor_terms(
                p, &x, &xd, &xdd, args.0, args.1, args.2, args.3, args.4, args.5,
            ),
            Convention::Zxz => crate::zxz_lanes::regressor_terms(
                p, &x, &xd, &xdd, args.0, args.1, args.2, args.3, args.4, args.5,
            ),
        }
        for (k, (st, o)) in s.iter().zip(o).enumerate() {
            if clean[k] {
                let t = Terms {
                    q: lane_of(&q, k),
                    qd: lane_of(&qd, k),
                    j: lane_of(&j, k),
                    yw: lane_of(&yw, k),
                    ys: lane_of(&ys, k),
                    reach: lane_of(&reach, k),
                };
                into(o, |y| self.regressor_from(&t, y));
            } else {
                // The scalar call finds its own first error.
                into(o, |y| self.regressor_into(&st.x, &st.xd, &st.xdd, y));
            }
        }
    }
}

/// Runs `f` on the matrix of `o` (made if `o` holds an error), keeping its error.
fn into(o: &mut Result<Regressor, Error>, f: impl FnOnce(&mut Regressor) -> Result<(), Error>) {
    if o.is_err() {
        *o = Ok(Regressor::zeros());
    }
    if let Ok(y) = o {
        if let Err(e) = f(y) {
            *o = Err(e);
        }
    }
}
