//! The regressor of the standard parameters (docs/model.md section 15):
//! `τ = Y(x, ẋ, ẍ)·π` with `π` in [`pgk_params::standard`]'s order, from the generated
//! `regressor_terms` and one checked solve of `Jᵀ` for the wrench columns.

use nalgebra::{SMatrix, Vector6};
use pgk_params::LEGS;
use pgk_params::standard::{STANDARD, index};

use crate::robot::{arr, checked_lu, generated, out};
use crate::{Error, Robot};

/// The regressor `Y` (6×[`STANDARD`]): column `k` is `∂τ/∂π_k` (N per unit of `π_k`),
/// row `i` actuator `i`.
pub type Regressor = SMatrix<f64, LEGS, STANDARD>;

/// Number of the generated wrench columns: the platform's ten, then the rods' six.
const WRENCH_COLUMNS: usize = 16;

/// The outputs of the generated `regressor_terms` for one state.
#[derive(Clone, Copy)]
pub(crate) struct Terms {
    /// `q_i` (m).
    pub q: [f64; 6],
    /// `q̇_i` (m/s).
    pub qd: [f64; 6],
    /// The twist Jacobian `J`, row-major.
    pub j: [f64; 36],
    /// `∂W/∂π_k`, six values per column.
    pub yw: [f64; 6 * WRENCH_COLUMNS],
    /// `∂f_s,i/∂π` per leg: sliders, rotors, rods.
    pub ys: [f64; 3 * LEGS],
    /// The reach margins (m²).
    pub reach: [f64; 6],
}

impl Terms {
    /// Every value zero.
    pub(crate) fn zeros() -> Terms {
        Terms {
            q: [0.0; 6],
            qd: [0.0; 6],
            j: [0.0; 36],
            yw: [0.0; 6 * WRENCH_COLUMNS],
            ys: [0.0; 3 * LEGS],
            reach: [0.0; 6],
        }
    }
}

impl Robot {
    /// The regressor `Y(x, ẋ, ẍ)` of the standard parameters, so that the actuator forces
    /// without external wrench are `τ = Y·π` (N; docs/model.md section 15), friction
    /// `c_v,i·q̇_i + F_c,i·sign(q̇_i)` and a force offset per leg included:
    ///
    /// - the platform's and rods' columns `J⁻ᵀ·∂W/∂π_k (+ ∂f_s/∂π_k)` from the generated
    ///   twist terms, by one LU factorisation of `Jᵀ`;
    /// - the payload's column equals the platform mass's (both are masses at P);
    /// - the sliders', rotors', friction and offset columns are diagonal:
    ///   `q̈_i + g·u_i,z`, `q̈_i`, `q̇_i`, `sign(q̇_i)` (`sign(0) = 0`), `1`.
    ///
    /// Refuses what [`Robot::actuator_forces`] refuses, in the same order.
    pub fn regressor(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
    ) -> Result<Regressor, Error> {
        let mut y = Regressor::zeros();
        self.regressor_into(x, xd, xdd, &mut y)?;
        Ok(y)
    }

    /// [`Robot::regressor`] written into `y`, every entry, so that a caller evaluating
    /// many states keeps one matrix (6×47, 2.2 kB) instead of receiving one per state by
    /// value. On an error `y` holds nothing meaningful.
    pub fn regressor_into(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        y: &mut Regressor,
    ) -> Result<(), Error> {
        let (x, xd, xdd) = (arr("x", x)?, arr("xd", xd)?, arr("xdd", xdd)?);
        self.check_orientation(&x)?;
        let mut t = Terms::zeros();
        generated!(
            self,
            regressor_terms(
                self.params(),
                &x,
                &xd,
                &xdd,
                &mut t.q,
                &mut t.qd,
                &mut t.j,
                &mut t.yw,
                &mut t.ys,
                &mut t.reach
            )
        );
        self.regressor_from(&t, y)
    }

    /// The regressor from the generated terms `t` of a state whose inputs and orientation
    /// passed their checks, into `y`: the rest of [`Robot::regressor_into`]'s checks in
    /// its order, the solve and the entries.
    pub(crate) fn regressor_from(&self, t: &Terms, y: &mut Regressor) -> Result<(), Error> {
        self.check_reach(&t.reach)?;
        self.check_stroke(&t.q)?;
        let (qd, j, ys, yw) = (out(t.qd)?, out(t.j)?, out(t.ys)?, &t.yw);
        // Jᵀ·y = ∂W/∂π_k for the sixteen columns at once: one LU, one pass over its
        // factors (each column as a single solve would compute it, to the bit).
        let mut jt = [[0.0; 6]; 6];
        let mut rhs = [[0.0; WRENCH_COLUMNS]; 6];
        for r in 0..6 {
            for k in 0..6 {
                jt[r][k] = j[6 * k + r];
            }
            for c in 0..WRENCH_COLUMNS {
                rhs[r][c] = yw[6 * c + r];
            }
        }
        let lu = checked_lu(&jt)?;
        let solved = lu.solve_columns(&rhs);
        if !solved.iter().flatten().all(|v| v.is_finite()) {
            return Err(Error::NonFiniteResult);
        }
        // Column-major: zero the diagonal blocks' columns (sliders and rotors, then
        // friction and offsets); the dense columns are written whole below.
        let entries = y.as_mut_slice();
        entries[LEGS * index::SLIDER..LEGS * index::ROD].fill(0.0);
        entries[LEGS * index::VISCOUS..].fill(0.0);
        for (r, row) in solved.iter().enumerate() {
            for c in 0..10 {
                y[(r, c)] = row[c];
            }
            y[(r, index::PAYLOAD)] = row[index::PLATFORM_MASS];
            for i in 0..LEGS {
                y[(r, index::ROD + i)] = row[10 + i];
            }
        }
        for i in 0..LEGS {
            y[(i, index::SLIDER + i)] = ys[i];
            y[(i, index::ROTOR + i)] = ys[LEGS + i];
            y[(i, index::ROD + i)] += ys[2 * LEGS + i];
            y[(i, index::VISCOUS + i)] = qd[i];
            y[(i, index::COULOMB + i)] = sign(qd[i]);
            y[(i, index::OFFSET + i)] = 1.0;
        }
        // Every other entry is a solved one (checked above), an output checked above or a
        // constant; only the rods' sums with `ys` can still overflow.
        if (0..LEGS).all(|i| y[(i, index::ROD + i)].is_finite()) {
            Ok(())
        } else {
            Err(Error::NonFiniteResult)
        }
    }
}

/// `sign(v)` with `sign(0) = 0`, as [`pgk_params::Params::friction`] has it.
fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}
