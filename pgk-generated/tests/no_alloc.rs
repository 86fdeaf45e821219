//! A counting global allocator proves that the generated functions and the API calls
//! allocate nothing. It counts only the allocations of the thread that asked for
//! counting: the test harness's own thread books the test in while the test thread
//! already runs, and on a loaded machine those allocations land inside the window
//! (CI saw 4 of them, none of them ours).

#![allow(
    unsafe_code,
    reason = "a GlobalAlloc implementation is unsafe by definition"
)]
#![allow(clippy::unwrap_used, missing_docs)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use pgk_generated::{Convention, Params, Robot, Vector6, rpy, zxz};

struct Counting;

thread_local! {
    /// Allocations of this thread while `COUNTING` is set; `None` when not counting.
    static ALLOCATIONS: Cell<Option<usize>> = const { Cell::new(None) };
}

/// Adds one to this thread's count if it is counting. `try_with` because the
/// allocator also runs while thread-locals are torn down.
fn count_one() {
    let _ = ALLOCATIONS.try_with(|c| {
        if let Some(n) = c.get() {
            c.set(Some(n + 1));
        }
    });
}

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn nothing_allocates() {
    let p = Params::default();
    let robots = [
        Robot::new(p, Convention::Rpy).unwrap(),
        Robot::new(p, Convention::Zxz).unwrap(),
    ];
    let x = [0.01, -0.02, 0.3, 0.05, -0.04, 0.3];
    let xd = [0.1, 0.2, -0.1, 0.3, -0.2, 0.1];
    let xdd = [0.5, -0.3, 0.2, 0.1, 0.4, -0.2];
    let w = [10.0, -20.0, 5.0, 1.0, -2.0, 0.5];
    let (xv, xdv, xddv, wv) = (
        Vector6::from(x),
        Vector6::from(xd),
        Vector6::from(xdd),
        Vector6::from(w),
    );
    #[cfg(feature = "f32")]
    let p32 = p.to_f32();
    // With `batch`: batches of 7 states (a full group of lanes and a tail), the outputs
    // made before counting.
    #[cfg(feature = "batch")]
    let mut batch_out = batched::Outputs::new();
    let mut sink = 0.0;
    let mut regressor = pgk_generated::Regressor::zeros();
    ALLOCATIONS.with(|c| c.set(Some(0)));
    for _ in 0..3 {
        let (mut o6, mut o36, mut o3, mut o9, mut r) =
            ([0.0; 6], [0.0; 36], [0.0; 3], [0.0; 9], [0.0; 6]);
        let (mut o6b, mut o6c) = ([0.0; 6], [0.0; 6]);
        rpy::actuator_positions(&p, &x, &mut o6, &mut r);
        rpy::actuator_velocities(&p, &x, &xd, &mut o6, &mut r);
        rpy::actuator_accelerations(&p, &x, &xd, &xdd, &mut o6, &mut r);
        rpy::inverse_jacobian(&p, &x, &mut o36, &mut r);
        rpy::angular_velocity(&x, &xd, &mut o3);
        rpy::angular_acceleration(&x, &xd, &xdd, &mut o3);
        rpy::angular_velocity_matrix(&x, &mut o9);
        rpy::mass_matrix(&p, &x, &mut o36, &mut r);
        rpy::coriolis_matrix(&p, &x, &xd, &mut o36, &mut r);
        rpy::coriolis_vector(&p, &x, &xd, &mut o6, &mut r);
        rpy::gravity(&p, &x, &mut o6, &mut r);
        rpy::generalized_forces(&p, &x, &xd, &xdd, &w, &mut o6, &mut r);
        rpy::inverse_dynamics(
            &p, &x, &xd, &xdd, &w, &mut o6, &mut o36, &mut o6b, &mut o6c, &mut r,
        );
        zxz::actuator_positions(&p, &x, &mut o6, &mut r);
        zxz::mass_matrix(&p, &x, &mut o36, &mut r);
        zxz::coriolis_matrix(&p, &x, &xd, &mut o36, &mut r);
        zxz::inverse_dynamics(
            &p, &x, &xd, &xdd, &w, &mut o6, &mut o36, &mut o6b, &mut o6c, &mut r,
        );
        sink += o6[0] + o36[0] + o3[0] + o9[0] + o6b[0] + o6c[0];
        #[cfg(feature = "f32")]
        {
            sink += f64::from(single_precision(&p32));
        }
        #[cfg(feature = "batch")]
        for robot in &robots {
            sink += batch_out.run(robot, &p, &xv, &xdv, &xddv, &wv);
        }
        for robot in &robots {
            sink += robot.actuator_positions(&xv).unwrap()[0];
            sink += robot.actuator_velocities(&xv, &xdv).unwrap()[0];
            sink += robot.actuator_accelerations(&xv, &xdv, &xddv).unwrap()[0];
            sink += robot.inverse_jacobian(&xv).unwrap()[0];
            sink += robot.angular_velocity(&xv, &xdv).unwrap()[0];
            sink += robot.angular_acceleration(&xv, &xdv, &xddv).unwrap()[0];
            sink += robot.angular_velocity_matrix(&xv).unwrap()[0];
            sink += robot.mass_matrix(&xv).unwrap()[0];
            sink += robot.coriolis_matrix(&xv, &xdv).unwrap()[0];
            sink += robot.coriolis_vector(&xv, &xdv).unwrap()[0];
            sink += robot.gravity(&xv).unwrap()[0];
            sink += robot.generalized_forces(&xv, &xdv, &xddv, &wv).unwrap()[0];
            let tau = robot.actuator_forces(&xv, &xdv, &xddv, &wv).unwrap();
            sink += robot.afi(&tau)[0];
            let state = pgk_generated::DynamicState {
                x: xv,
                xd: xdv,
                xdd: xddv,
                wrench: wv,
            };
            sink += robot.evaluation(&state).unwrap().qd[0];
            robot
                .regressor_into(&xv, &xdv, &xddv, &mut regressor)
                .unwrap();
            sink += regressor[(0, 0)] + robot.regressor(&xv, &xdv, &xddv).unwrap()[(1, 0)];
            // Errors allocate nothing either.
            sink += f64::from(u8::from(
                robot
                    .actuator_positions(&Vector6::new(3.0, 0.0, 0.3, 0.0, 0.0, 0.0))
                    .is_err(),
            ));
        }
    }
    let counted = ALLOCATIONS.with(|c| c.replace(None));
    assert!(sink.is_finite());
    assert_eq!(
        counted,
        Some(0),
        "allocations during generated and API calls"
    );
}

/// The `f32` functions (with the `f32` feature): one call of each kind; returns a sum of
/// outputs for the sink.
#[cfg(feature = "f32")]
fn single_precision(p: &pgk_params::Params<f32>) -> f32 {
    use pgk_generated::{rpy_default_f32, rpy_f32, zxz_f32};
    let x = [0.01, -0.02, 0.3, 0.05, -0.04, 0.3];
    let xd = [0.1, 0.2, -0.1, 0.3, -0.2, 0.1];
    let xdd = [0.5, -0.3, 0.2, 0.1, 0.4, -0.2];
    let w = [10.0, -20.0, 5.0, 1.0, -2.0, 0.5];
    let (mut o6, mut o36, mut r) = ([0.0_f32; 6], [0.0_f32; 36], [0.0_f32; 6]);
    let (mut j, mut pw, mut fs) = ([0.0_f32; 36], [0.0_f32; 6], [0.0_f32; 6]);
    rpy_f32::actuator_positions(p, &x, &mut o6, &mut r);
    rpy_f32::mass_matrix(p, &x, &mut o36, &mut r);
    rpy_f32::generalized_forces(p, &x, &xd, &xdd, &w, &mut o6, &mut r);
    rpy_f32::inverse_dynamics(
        p, &x, &xd, &xdd, &w, &mut o6, &mut j, &mut pw, &mut fs, &mut r,
    );
    zxz_f32::inverse_dynamics(
        p, &x, &xd, &xdd, &w, &mut o6, &mut j, &mut pw, &mut fs, &mut r,
    );
    rpy_default_f32::inverse_dynamics(&x, &xd, &xdd, &w, &mut o6, &mut j, &mut pw, &mut fs, &mut r);
    rpy_default_f32::mass_matrix(&x, &mut o36, &mut r);
    o6[0] + o36[0] + j[0] + pw[0] + fs[0]
}

/// The batched functions and API (with the `batch` feature).
#[cfg(feature = "batch")]
mod batched {
    use pgk_generated::{
        DynamicState, Error, Evaluation, Forces, ForwardDynamicsDerivatives,
        InverseDynamicsDerivatives, LANES, Lane, Matrix6, Params, Regressor, Robot, State, Vector6,
        rpy_lanes, zxz_lanes,
    };

    /// States per batch: one full group of lanes and a tail.
    const N: usize = LANES + 3;

    /// Every batched call's outputs, made before the counting starts.
    pub struct Outputs {
        states: Vec<DynamicState>,
        poses: Vec<Vector6<f64>>,
        v: Vec<Result<Vector6<f64>, Error>>,
        m: Vec<Result<Matrix6<f64>, Error>>,
        f: Vec<Result<Forces, Error>>,
        e: Vec<Result<Evaluation, Error>>,
        y: Vec<Result<Regressor, Error>>,
        motion: Vec<State>,
        taus: Vec<Vector6<f64>>,
        wrenches: Vec<Vector6<f64>>,
        inv: Vec<Result<InverseDynamicsDerivatives, Error>>,
        fwd: Vec<Result<ForwardDynamicsDerivatives, Error>>,
    }

    impl Outputs {
        pub fn new() -> Outputs {
            Outputs {
                states: Vec::with_capacity(N),
                poses: Vec::with_capacity(N),
                v: vec![Err(Error::NonFiniteResult); N],
                m: vec![Err(Error::NonFiniteResult); N],
                f: vec![Err(Error::NonFiniteResult); N],
                e: vec![Err(Error::NonFiniteResult); N],
                y: vec![Err(Error::NonFiniteResult); N],
                motion: Vec::with_capacity(N),
                taus: Vec::with_capacity(N),
                wrenches: Vec::with_capacity(N),
                inv: vec![Err(Error::NonFiniteResult); N],
                fwd: vec![Err(Error::NonFiniteResult); N],
            }
        }

        /// One call of each batched function and API method; a sum of outputs.
        pub fn run(
            &mut self,
            robot: &Robot,
            p: &Params,
            x: &Vector6<f64>,
            xd: &Vector6<f64>,
            xdd: &Vector6<f64>,
            w: &Vector6<f64>,
        ) -> f64 {
            let s = DynamicState {
                x: *x,
                xd: *xd,
                xdd: *xdd,
                wrench: *w,
            };
            self.states.clear();
            self.poses.clear();
            for _ in 0..N {
                self.states.push(s);
                self.poses.push(*x);
            }
            robot.actuator_positions_batch(&self.poses, &mut self.v);
            let mut sum = self.v[N - 1].unwrap()[0];
            robot.mass_matrix_batch(&self.poses, &mut self.m);
            sum += self.m[N - 1].unwrap()[0];
            robot.generalized_forces_batch(&self.states, &mut self.v);
            robot.actuator_forces_batch(&self.states, &mut self.v);
            sum += self.v[0].unwrap()[0];
            robot.forces_batch(&self.states, &mut self.f);
            sum += self.f[N - 1].unwrap().rod[0];
            robot.evaluation_batch(&self.states, &mut self.e);
            sum += self.e[0].unwrap().qd[0];
            robot.regressor_batch(&self.states, &mut self.y);
            sum += self.y[0].as_ref().unwrap()[(0, 0)];
            robot.inverse_dynamics_derivatives_batch(&self.states, &mut self.inv);
            let tau = self.inv[0].unwrap().tau;
            sum += self.inv[N - 1].unwrap().d_pose[(0, 0)];
            self.motion.clear();
            self.taus.clear();
            self.wrenches.clear();
            for _ in 0..N {
                self.motion.push(State { x: *x, xd: *xd });
                self.taus.push(tau);
                self.wrenches.push(*w);
            }
            robot.forward_dynamics_derivatives_with_friction_batch(
                &self.motion,
                &self.taus,
                &self.wrenches,
                &mut self.fwd,
            );
            sum += self.fwd[N - 1].unwrap().d_force[(0, 0)];
            let l = |v: &Vector6<f64>| -> [Lane; 6] { core::array::from_fn(|i| Lane::splat(v[i])) };
            let (lx, lxd, lxdd, lw) = (l(x), l(xd), l(xdd), l(w));
            let z6 = || [Lane::splat(0.0); 6];
            let (mut q, mut j, mut pw, mut fs, mut r) =
                (z6(), [Lane::splat(0.0); 36], z6(), z6(), z6());
            rpy_lanes::inverse_dynamics(
                p, &lx, &lxd, &lxdd, &lw, &mut q, &mut j, &mut pw, &mut fs, &mut r,
            );
            zxz_lanes::mass_matrix(p, &lx, &mut j, &mut r);
            sum + q[0].0[0] + j[0].0[0]
        }
    }
}
