//! The standard parameters `π` of identification (docs/model.md section 15): the inertial,
//! friction and offset parameters that the actuator forces are linear in,
//! `τ = Y(x, ẋ, ẍ)·π`, in one fixed order.
//!
//! The platform has a parametrisation of its own, not [`Params`]'s: mass `m`, first moment
//! `h = m·(o − P)` about the tool point P and the inertia tensor `I` about P, both in
//! oxyz. [`from_params`] gives `π` of a [`Params`] exactly; [`to_params`] writes back what a
//! [`Params`] can hold and names the rest.

use crate::{LEGS, Params};

/// Number of standard parameters: the platform's 10, the payload, and per leg the slider,
/// rotor and rod masses, viscous and Coulomb friction and a force offset.
pub const STANDARD: usize = 11 + 6 * LEGS;

/// Index of the first of each group of `π`.
pub mod index {
    /// The platform's mass (kg).
    pub const PLATFORM_MASS: usize = 0;
    /// The platform's first moment about P, oxyz (kg·m), three entries.
    pub const FIRST_MOMENT: usize = 1;
    /// The platform's inertia tensor about P, oxyz, `xx, xy, xz, yy, yz, zz` (kg·m²).
    pub const INERTIA: usize = 4;
    /// The payload's mass at P (kg).
    pub const PAYLOAD: usize = 10;
    /// The sliders' masses `m_i` (kg), six entries.
    pub const SLIDER: usize = 11;
    /// The rotors' reflected masses `m_r,i` (kg).
    pub const ROTOR: usize = 17;
    /// The rods' masses `m_rod,i` (kg).
    pub const ROD: usize = 23;
    /// The viscous friction coefficients `c_v,i` (N·s/m).
    pub const VISCOUS: usize = 29;
    /// The Coulomb friction forces `F_c,i` (N).
    pub const COULOMB: usize = 35;
    /// The force offsets `f_0,i` (N): a constant force along each guide.
    pub const OFFSET: usize = 41;
}

/// One standard parameter's name (as `pgk identify` prints it) and unit.
pub fn name(k: usize) -> (&'static str, &'static str) {
    const PLATFORM: [(&str, &str); 11] = [
        ("m", "kg"),
        ("hx", "kg·m"),
        ("hy", "kg·m"),
        ("hz", "kg·m"),
        ("Ixx", "kg·m²"),
        ("Ixy", "kg·m²"),
        ("Ixz", "kg·m²"),
        ("Iyy", "kg·m²"),
        ("Iyz", "kg·m²"),
        ("Izz", "kg·m²"),
        ("m_p", "kg"),
    ];
    const LEG: [(&str, &str); 6] = [
        ("m_s", "kg"),
        ("m_r", "kg"),
        ("m_rod", "kg"),
        ("c_v", "N·s/m"),
        ("F_c", "N"),
        ("f_0", "N"),
    ];
    if k < PLATFORM.len() {
        PLATFORM[k]
    } else {
        LEG[((k - PLATFORM.len()) / LEGS).min(LEG.len() - 1)]
    }
}

/// The leg (0-based) of a per-leg standard parameter, `None` for the platform's and the
/// payload's.
pub fn leg(k: usize) -> Option<usize> {
    (k >= index::SLIDER).then(|| (k - index::SLIDER) % LEGS)
}

/// `π` of `p`: the platform's mass at `o = P − R·p` with its principal inertia `J` about `o`
/// moved to P, `h = −m_o·p`, `I = diag(J) + m_o·(|p|²·1 − p·pᵀ)` (parallel axes); the
/// masses, friction as given; every offset zero.
pub fn from_params(p: &Params) -> [f64; STANDARD] {
    let mut pi = [0.0; STANDARD];
    let m = p.platform_mass;
    let t = p.tool;
    pi[index::PLATFORM_MASS] = m;
    for k in 0..3 {
        pi[index::FIRST_MOMENT + k] = -m * t[k];
    }
    let t2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    let pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
    for (n, &(a, b)) in pairs.iter().enumerate() {
        let diag = if a == b { p.inertia[a] + m * t2 } else { 0.0 };
        pi[index::INERTIA + n] = diag - m * t[a] * t[b];
    }
    pi[index::PAYLOAD] = p.payload_mass;
    for (at, v) in [
        (index::SLIDER, &p.slider_mass),
        (index::ROTOR, &p.rotor_mass),
        (index::ROD, &p.rod_mass),
        (index::VISCOUS, &p.viscous),
        (index::COULOMB, &p.coulomb),
    ] {
        pi[at..at + LEGS].copy_from_slice(v);
    }
    pi
}

/// What [`to_params`] could not write into a [`Params`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Unrepresented {
    /// The mass centre `o = P + h/m` off the tool point's line as `Params` puts it: `Params`
    /// keeps `p` (the tool point in oxyz, which is also the geometry of the joints) fixed,
    /// so a first moment other than `−m·p` has no place (kg·m, the difference).
    pub first_moment: [f64; 3],
    /// The products of inertia about `o` (`xy, xz, yz`, kg·m²): `Params` holds principal
    /// moments along oxyz only.
    pub products: [f64; 3],
    /// The force offsets (N), which have no `Params` field.
    pub offsets: [f64; LEGS],
}

/// Writes `pi` into `p` where a [`Params`] can hold it: the platform's mass, the diagonal
/// of its inertia moved back to `o = P − p` (with `p`'s first moment), the payload, slider,
/// rotor and rod masses, friction. Returns what it could not write.
pub fn to_params(pi: &[f64; STANDARD], p: &mut Params) -> Unrepresented {
    let m = pi[index::PLATFORM_MASS];
    let t = p.tool;
    let mut un = Unrepresented::default();
    for k in 0..3 {
        un.first_moment[k] = pi[index::FIRST_MOMENT + k] + m * t[k];
    }
    let t2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    let at = |a: usize, b: usize| -> usize {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        index::INERTIA + [[0, 1, 2], [1, 3, 4], [2, 4, 5]][a][b]
    };
    for k in 0..3 {
        p.inertia[k] = pi[at(k, k)] - m * (t2 - t[k] * t[k]);
    }
    for (n, &(a, b)) in [(0, 1), (0, 2), (1, 2)].iter().enumerate() {
        un.products[n] = pi[at(a, b)] + m * t[a] * t[b];
    }
    p.platform_mass = m;
    p.payload_mass = pi[index::PAYLOAD];
    for (at, v) in [
        (index::SLIDER, &mut p.slider_mass),
        (index::ROTOR, &mut p.rotor_mass),
        (index::ROD, &mut p.rod_mass),
        (index::VISCOUS, &mut p.viscous),
        (index::COULOMB, &mut p.coulomb),
        (index::OFFSET, &mut un.offsets),
    ] {
        v.copy_from_slice(&pi[at..at + LEGS]);
    }
    un
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_round_trip_and_names() {
        let mut p = Params {
            tool: [0.01, -0.02, 0.05],
            viscous: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            ..Params::default()
        };
        p.rod_mass[2] = 0.4;
        let pi = from_params(&p);
        // Ixy about P = −m·x_p·y_p.
        assert!((pi[index::INERTIA + 1] - 8.0 * 0.01 * 0.02).abs() < 1e-15);
        let mut q = Params {
            tool: p.tool,
            ..Params::default()
        };
        let un = to_params(&pi, &mut q);
        for k in 0..3 {
            assert!((q.inertia[k] - p.inertia[k]).abs() < 1e-15);
            assert!(un.first_moment[k].abs() < 1e-15 && un.products[k].abs() < 1e-15);
        }
        assert_eq!((q.viscous, q.rod_mass), (p.viscous, p.rod_mass));
        assert_eq!(name(index::COULOMB + 3), ("F_c", "N"));
        assert_eq!(leg(index::COULOMB + 3), Some(3));
        assert_eq!(leg(index::PAYLOAD), None);
    }
}
