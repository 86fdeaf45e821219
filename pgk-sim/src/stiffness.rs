//! Stiffness and tool-point deflection (docs/model.md section 12): each leg a rod and an
//! actuator in series, the platform and the guides rigid.
//!
//! **Key design decision:** every function takes a pose's geometry ([`PoseGeometry`]: the
//! sliders `A_i`, the joints `C_i`) and the robot's numbers, so the stiffness at a pose is
//! usable without a run, and a run or a grid that has the geometry already computes only
//! the 6×6 sum and its factorisation.
//!
//! - rod axial stiffness `k_rod,i = E_i·π·d_i²/(4·ρ_i)` (N/m);
//! - leg stiffness along its rod, rod and actuator in series:
//!   `k_i = 1/(1/k_rod,i + (n_i·u_i)²/k_act,i)` with `n_i = (C_i − A_i)/ρ_i` (the actuator
//!   moves the joint along `n_i` by `(n_i·u_i)·δq_i` and holds `τ_i = (n_i·u_i)·f_i` of the
//!   rod's force `f_i`);
//! - Cartesian stiffness at P, `K = Σ_i k_i·a_i·a_iᵀ`, `a_i = (n_i, r_i × n_i)`,
//!   `r_i = C_i − P`, for the twist `(δp, δθ)` at P (OXYZ): `w = K·(δp, δθ)` for a wrench
//!   `w = (F, M)` at P;
//! - deflection under `w`: `(δp, δθ) = K⁻¹·w`;
//! - the smallest translational stiffness, `1/λ_max(C_tt)` with `C_tt` the upper-left 3×3
//!   block of `K⁻¹` (N/m): the stiffness of P in its softest direction with the rotation
//!   free.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use pgk_params::{LEGS, Params};

use crate::clearance::PoseGeometry;

/// The default Young's modulus of a rod, steel (Pa, docs/model.md section 12).
pub const DEFAULT_YOUNGS_MODULUS: f64 = 210e9;

/// The default axial stiffness of an actuator along its guide (N/m, docs/model.md
/// section 12).
pub const DEFAULT_ACTUATOR_STIFFNESS: f64 = 2e8;

/// What the legs' stiffness is made of (docs/model.md section 12), per leg (legs 1–6 at
/// indices 0–5); the rods' diameters are section 11's `[rod] diameter`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stiffness {
    /// The rods' Young's modulus `E_i` (Pa), `[rod] youngs_modulus`.
    pub youngs_modulus: [f64; LEGS],
    /// The actuators' axial stiffness along their guides `k_act,i` (N/m),
    /// `[actuator] stiffness`.
    pub actuator: [f64; LEGS],
}

impl Default for Stiffness {
    /// Steel rods, actuators of 2e8 N/m.
    fn default() -> Stiffness {
        Stiffness {
            youngs_modulus: [DEFAULT_YOUNGS_MODULUS; LEGS],
            actuator: [DEFAULT_ACTUATOR_STIFFNESS; LEGS],
        }
    }
}

/// A rod's axial stiffness `E·π·d²/(4·ρ)` (N/m) from its Young's modulus (Pa), diameter
/// and length (m).
pub fn rod_stiffness(youngs_modulus: f64, diameter: f64, length: f64) -> f64 {
    youngs_modulus * core::f64::consts::PI * diameter * diameter / (4.0 * length)
}

/// The stiffness of P at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseStiffness {
    /// The legs' stiffnesses along their rods `k_i` (N/m).
    pub legs: [f64; LEGS],
    /// `K`, for the twist `(δp, δθ)` at P in OXYZ (N/m, N/rad, N·m/m, N·m/rad by block).
    pub matrix: Matrix6<f64>,
    /// `K⁻¹`, or `None` where `K` is singular (a parallel singularity: the legs' lines do
    /// not span every twist).
    pub compliance: Option<Matrix6<f64>>,
}

impl PoseStiffness {
    /// The stiffness of the robot `params` (rods of diameters `diameter`, m, and the
    /// moduli and actuators of `stiffness`) at the pose whose geometry is `g`, with P at
    /// `p` (m, OXYZ).
    pub fn new(
        params: &Params,
        diameter: &[f64; LEGS],
        stiffness: &Stiffness,
        g: &PoseGeometry,
        p: &Vector3<f64>,
    ) -> PoseStiffness {
        let constants = Legs::new(params, diameter, stiffness);
        let mut legs = [0.0; LEGS];
        let mut matrix = Matrix6::zeros();
        for (i, leg) in legs.iter_mut().enumerate() {
            let (n, k) = constants.along_rod(i, g);
            *leg = k;
            let m = (g.c[i] - p).cross(&n);
            let a = Vector6::new(n[0], n[1], n[2], m[0], m[1], m[2]);
            matrix += k * a * a.transpose();
        }
        let compliance = matrix
            .cholesky()
            .map(|c| c.inverse())
            .filter(|c| c.iter().all(|v| v.is_finite()));
        PoseStiffness {
            legs,
            matrix,
            compliance,
        }
    }

    /// The deflection `(δp, δθ) = K⁻¹·w` (m, rad) of P under the wrench `w = (F, M)` at P
    /// (N, N·m, OXYZ); `None` where `K` is singular.
    pub fn deflection(&self, w: &Vector6<f64>) -> Option<Vector6<f64>> {
        self.compliance.map(|c| c * w)
    }

    /// `|δp|` (m) of [`PoseStiffness::deflection`].
    pub fn translation(&self, w: &Vector6<f64>) -> Option<f64> {
        self.deflection(w).map(|d| d.fixed_rows::<3>(0).norm())
    }

    /// The smallest translational stiffness `1/λ_max(C_tt)` (N/m), `C_tt` the upper-left
    /// 3×3 block of `K⁻¹`; zero where `K` is singular.
    pub fn min_translational(&self) -> f64 {
        let Some(c) = self.compliance else {
            return 0.0;
        };
        let ctt: Matrix3<f64> = c.fixed_view::<3, 3>(0, 0).into_owned();
        let ctt = (ctt + ctt.transpose()) * 0.5;
        let largest = ctt.symmetric_eigenvalues().max();
        if largest > 0.0 && largest.is_finite() {
            1.0 / largest
        } else {
            0.0
        }
    }
}

/// What a run or a grid needs of the stiffness at a pose, by the cheap route: the
/// translational block of `K⁻¹` from the Schur complement of `K`'s rotational block,
/// with no 6×6 factorisation (the same quantities as [`PoseStiffness`] to rounding;
/// tested).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Translational {
    /// `|δp|` (m) under the wrench given; `+∞` where `K` is singular.
    pub deflection: f64,
    /// The smallest translational stiffness `1/λ_max(C_tt)` (N/m); zero where `K` is
    /// singular.
    pub stiffness: f64,
}

impl Translational {
    /// The translational deflection under the wrench `w = (F, M)` at P (N, N·m, OXYZ) and
    /// the smallest translational stiffness of the robot `params` (rods of diameters
    /// `diameter`, m, moduli and actuators of `stiffness`) at the pose of geometry `g`,
    /// P at `p` (m, OXYZ).
    ///
    /// With `K = [[K_tt, K_tr], [K_trᵀ, K_rr]]` (translation, rotation blocks), the
    /// translational block of `K⁻¹` is `C_tt = S⁻¹`, `S = K_tt − K_tr·K_rr⁻¹·K_trᵀ`, and
    /// `δp = C_tt·(F − K_tr·K_rr⁻¹·M)`, and `λ_max(C_tt)` by [`largest_eigenvalue`].
    #[inline]
    pub fn new(
        params: &Params,
        diameter: &[f64; LEGS],
        stiffness: &Stiffness,
        g: &PoseGeometry,
        p: &Vector3<f64>,
        w: &Vector6<f64>,
    ) -> Translational {
        Translational::of_legs(&Legs::new(params, diameter, stiffness), g, p, w)
    }

    /// [`Translational::new`] with the legs' constants computed once for a run.
    #[inline]
    pub fn of_legs(
        legs: &Legs,
        g: &PoseGeometry,
        p: &Vector3<f64>,
        w: &Vector6<f64>,
    ) -> Translational {
        // The blocks, the symmetric ones as their upper triangles [00, 01, 02, 11, 12, 22].
        let mut ktt = [0.0; 6];
        let mut krr = [0.0; 6];
        let mut ktr = [[0.0; 3]; 3];
        for i in 0..LEGS {
            let (n, k) = legs.along_rod(i, g);
            let m = (g.c[i] - p).cross(&n);
            let (kn, km) = (k * n, k * m);
            add_outer(&mut ktt, &kn, &n);
            add_outer(&mut krr, &km, &m);
            for (row, &kna) in ktr.iter_mut().zip(kn.iter()) {
                for (x, &mb) in row.iter_mut().zip(m.iter()) {
                    *x += kna * mb;
                }
            }
        }
        const SINGULAR: Translational = Translational {
            deflection: f64::INFINITY,
            stiffness: 0.0,
        };
        let Some(rr) = spd_inverse(&krr) else {
            return SINGULAR;
        };
        // X = K_rr⁻¹·K_trᵀ (column b of X is K_rr⁻¹ times row b of K_tr).
        let x: [[f64; 3]; 3] = core::array::from_fn(|a| sym_times(&rr, &ktr[a]));
        // S = K_tt − K_tr·X, symmetric: its upper triangle.
        let dot = |a: usize, b: usize| -> f64 { (0..3).map(|c| ktr[a][c] * x[b][c]).sum() };
        let schur = [
            ktt[0] - dot(0, 0),
            ktt[1] - dot(0, 1),
            ktt[2] - dot(0, 2),
            ktt[3] - dot(1, 1),
            ktt[4] - dot(1, 2),
            ktt[5] - dot(2, 2),
        ];
        let Some(ctt) = spd_inverse(&schur) else {
            return SINGULAR;
        };
        // δp = C_tt·(F − K_tr·K_rr⁻¹·M).
        let y = sym_times(&rr, &[w[3], w[4], w[5]]);
        let f: [f64; 3] =
            core::array::from_fn(|a| w[a] - (0..3).map(|c| ktr[a][c] * y[c]).sum::<f64>());
        let dp = sym_times(&ctt, &f);
        let deflection = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]).sqrt();
        let largest = largest_of_upper(&ctt);
        if !(largest > 0.0 && largest.is_finite() && deflection.is_finite()) {
            return SINGULAR;
        }
        Translational {
            deflection,
            stiffness: 1.0 / largest,
        }
    }
}

/// What of a robot's legs its stiffness needs, computed once for a run: per leg the
/// guide's direction `u_i`, `1/ρ_i` (1/m), the rod's compliance `1/k_rod,i` and the
/// actuator's `1/k_act,i` (m/N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Legs {
    guide: [Vector3<f64>; LEGS],
    inverse_length: [f64; LEGS],
    rod_compliance: [f64; LEGS],
    actuator_compliance: [f64; LEGS],
}

impl Legs {
    /// The legs of the robot `params` with rods of diameters `diameter` (m) and the
    /// moduli and actuators of `stiffness`.
    pub fn new(params: &Params, diameter: &[f64; LEGS], stiffness: &Stiffness) -> Legs {
        Legs {
            guide: core::array::from_fn(|i| Vector3::from(params.guide[i])),
            inverse_length: core::array::from_fn(|i| 1.0 / params.rod[i]),
            rod_compliance: core::array::from_fn(|i| {
                1.0 / rod_stiffness(stiffness.youngs_modulus[i], diameter[i], params.rod[i])
            }),
            actuator_compliance: core::array::from_fn(|i| 1.0 / stiffness.actuator[i]),
        }
    }

    /// Leg `i`'s rod direction `n_i = (C_i − A_i)/ρ_i` at the geometry `g` and its
    /// stiffness along it, rod and actuator in series,
    /// `k_i = 1/(1/k_rod,i + (n_i·u_i)²/k_act,i)` (N/m).
    #[inline(always)]
    fn along_rod(&self, i: usize, g: &PoseGeometry) -> (Vector3<f64>, f64) {
        let n = (g.c[i] - g.a[i]) * self.inverse_length[i];
        let nu = n.dot(&self.guide[i]);
        let k = 1.0 / (self.rod_compliance[i] + nu * nu * self.actuator_compliance[i]);
        (n, k)
    }
}

/// `s += u·vᵀ`, `s` a symmetric 3×3 matrix as its upper triangle `[00, 01, 02, 11, 12, 22]`
/// (for `u` parallel to `v`, as each leg's terms are).
#[inline(always)]
fn add_outer(s: &mut [f64; 6], u: &Vector3<f64>, v: &Vector3<f64>) {
    s[0] += u[0] * v[0];
    s[1] += u[0] * v[1];
    s[2] += u[0] * v[2];
    s[3] += u[1] * v[1];
    s[4] += u[1] * v[2];
    s[5] += u[2] * v[2];
}

/// `s·v` for the symmetric `s` given as its upper triangle.
#[inline(always)]
fn sym_times(s: &[f64; 6], v: &[f64; 3]) -> [f64; 3] {
    [
        s[0] * v[0] + s[1] * v[1] + s[2] * v[2],
        s[1] * v[0] + s[3] * v[1] + s[4] * v[2],
        s[2] * v[0] + s[4] * v[1] + s[5] * v[2],
    ]
}

/// The inverse of the symmetric 3×3 matrix `s` (upper triangle) by its adjugate, or
/// `None` unless it is positive definite (its leading minors positive, Sylvester).
#[inline(always)]
fn spd_inverse(s: &[f64; 6]) -> Option<[f64; 6]> {
    let [a00, a01, a02, a11, a12, a22] = *s;
    let c00 = a11 * a22 - a12 * a12;
    let c01 = a02 * a12 - a01 * a22;
    let c02 = a01 * a12 - a02 * a11;
    let c11 = a00 * a22 - a02 * a02;
    let c12 = a01 * a02 - a00 * a12;
    let c22 = a00 * a11 - a01 * a01;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    if !(a00 > 0.0 && c22 > 0.0 && det > 0.0 && det.is_finite()) {
        return None;
    }
    let r = 1.0 / det;
    Some([c00 * r, c01 * r, c02 * r, c11 * r, c12 * r, c22 * r])
}

/// The largest eigenvalue of the symmetric 3×3 matrix `a` (only its upper triangle is
/// read), accurate to rounding whether or not eigenvalues coincide.
pub fn largest_eigenvalue(a: &Matrix3<f64>) -> f64 {
    largest_of_upper(&[
        a[(0, 0)],
        a[(0, 1)],
        a[(0, 2)],
        a[(1, 1)],
        a[(1, 2)],
        a[(2, 2)],
    ])
}

/// [`largest_eigenvalue`] of the upper triangle `s`. The trigonometric solution of the
/// characteristic cubic (`q = tr/3`, `p = sqrt(tr((a − qI)²)/6)`, `r = det((a − qI)/p)/2`,
/// eigenvalues `q + 2p·cos((acos r + 2πk)/3)`) gives the largest root to rounding where
/// `r ≥ −1/2`; towards `r = −1` the two largest coincide and it loses half its digits, but
/// the smallest is then well apart and accurate: its eigenvector (the largest cross
/// product of two rows of `a − λ₃I`) is split off, and the largest is that of the 2×2
/// restriction to the plane normal to it, in the closed form that has no cancellation.
fn largest_of_upper(s: &[f64; 6]) -> f64 {
    let [a00, a01, a02, a11, a12, a22] = *s;
    let q = (a00 + a11 + a22) / 3.0;
    let (b00, b11, b22) = (a00 - q, a11 - q, a22 - q);
    let p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12);
    if p2 == 0.0 {
        return q;
    }
    let p = (p2 / 6.0).sqrt();
    let det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02)
        + a02 * (a01 * a12 - b11 * a02);
    let r = (det / (2.0 * p * p * p)).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    if r >= -0.5 {
        return q + 2.0 * p * phi.cos();
    }
    let l3 = q + 2.0 * p * (phi + 2.0 * core::f64::consts::FRAC_PI_3).cos();
    let rows = [
        Vector3::new(a00 - l3, a01, a02),
        Vector3::new(a01, a11 - l3, a12),
        Vector3::new(a02, a12, a22 - l3),
    ];
    let v = [
        rows[0].cross(&rows[1]),
        rows[0].cross(&rows[2]),
        rows[1].cross(&rows[2]),
    ]
    .into_iter()
    .max_by(|x, y| x.norm_squared().total_cmp(&y.norm_squared()))
    .unwrap_or_else(Vector3::zeros);
    let norm = v.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return q + 2.0 * p * phi.cos();
    }
    let v = v / norm;
    // A unit vector normal to v: across the axis v leans on least.
    let axis = match v.iamin() {
        0 => Vector3::x(),
        1 => Vector3::y(),
        _ => Vector3::z(),
    };
    let e1 = v.cross(&axis).normalize();
    let e2 = v.cross(&e1);
    let at = |u: &Vector3<f64>| -> [f64; 3] {
        let m = sym_times(s, &[u[0], u[1], u[2]]);
        [m[0], m[1], m[2]]
    };
    let (ae1, ae2) = (at(&e1), at(&e2));
    let d11 = e1[0] * ae1[0] + e1[1] * ae1[1] + e1[2] * ae1[2];
    let d12 = e1[0] * ae2[0] + e1[1] * ae2[1] + e1[2] * ae2[2];
    let d22 = e2[0] * ae2[0] + e2[1] * ae2[1] + e2[2] * ae2[2];
    let h = 0.5 * (d11 - d22);
    0.5 * (d11 + d22) + (h * h + d12 * d12).sqrt()
}

/// A value of a run's stiffness extreme, with when it first occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremum {
    /// The value (m for a deflection, N/m for a stiffness).
    pub value: f64,
    /// When it first occurs (s); none at a single pose.
    pub t: Option<f64>,
}

/// A run's stiffness over its samples (docs/model.md section 12): the largest
/// translational deflection of P under the run's wrench (the cutting force and any
/// external wrench, not gravity), the smallest translational stiffness, each with its
/// time, and the tolerance on the deflection the task gives, if any.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffnessReport {
    /// `max_t |δp(t)|` (m).
    pub max_deflection: Extremum,
    /// `min_t 1/λ_max(C_tt(t))` (N/m).
    pub min_translational_stiffness: Extremum,
    /// The task's `max_deflection_m` (m), if it gives one.
    pub limit: Option<f64>,
}

impl StiffnessReport {
    /// Whether the deflection exceeds the task's tolerance somewhere.
    pub fn exceeds_limit(&self) -> bool {
        self.limit.is_some_and(|l| self.max_deflection.value > l)
    }

    /// Why the run fails its tolerance (`deflection: 12.3 µm > 10 µm at t = 0.41 s`), or
    /// `None` when it holds it or has none. Deflections in µm to 0.1 µm, times to 1 ms.
    pub fn reason(&self) -> Option<String> {
        let limit = self.limit.filter(|_| self.exceeds_limit())?;
        Some(format!(
            "deflection: {} µm > {} µm (max_deflection_m = {}){}",
            crate::clearance::short(self.max_deflection.value * 1e6, 1),
            crate::clearance::short(limit * 1e6, 3),
            crate::motion::compact(limit),
            self.max_deflection
                .t
                .map(|t| format!(" at t = {} s", crate::clearance::short(t, 3)))
                .unwrap_or_default()
        ))
    }
}

/// The running extremes of a run's stiffness, sample by sample, in time order (the first
/// occurrence of an extreme is kept).
#[derive(Clone, Copy, Debug)]
pub struct StiffnessTracker {
    legs: Legs,
    limit: Option<f64>,
    max_deflection: Extremum,
    min_stiffness: Extremum,
    samples: usize,
}

impl StiffnessTracker {
    /// A tracker for the robot `params` with rods of diameters `diameter` (m), the moduli
    /// and actuators of `stiffness`, and the tolerance `limit` (m) on the deflection, if
    /// any.
    pub fn new(
        params: &Params,
        diameter: &[f64; LEGS],
        stiffness: &Stiffness,
        limit: Option<f64>,
    ) -> StiffnessTracker {
        StiffnessTracker {
            legs: Legs::new(params, diameter, stiffness),
            limit,
            max_deflection: Extremum {
                value: f64::NEG_INFINITY,
                t: None,
            },
            min_stiffness: Extremum {
                value: f64::INFINITY,
                t: None,
            },
            samples: 0,
        }
    }

    /// The stiffness at the pose of geometry `g` with P at `p`, under `w`
    /// ([`Translational::new`]), taken into the extremes at time `t` (`None` at a single
    /// pose), and returned.
    #[inline]
    pub fn add(
        &mut self,
        t: Option<f64>,
        g: &PoseGeometry,
        p: &Vector3<f64>,
        w: &Vector6<f64>,
    ) -> Translational {
        let s = Translational::of_legs(&self.legs, g, p, w);
        self.samples += 1;
        if s.deflection > self.max_deflection.value {
            self.max_deflection = Extremum {
                value: s.deflection,
                t,
            };
        }
        if s.stiffness < self.min_stiffness.value {
            self.min_stiffness = Extremum {
                value: s.stiffness,
                t,
            };
        }
        s
    }

    /// The extremes, or `None` before any sample.
    pub fn report(&self) -> Option<StiffnessReport> {
        (self.samples > 0).then_some(StiffnessReport {
            max_deflection: self.max_deflection,
            min_translational_stiffness: self.min_stiffness,
            limit: self.limit,
        })
    }
}
