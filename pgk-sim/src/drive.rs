//! The drive model of docs/model.md section 9, as far as it is not in the generated
//! dynamics: the actuators' force capacity against speed. (The reflected rotor mass is
//! derived into the generated dynamics, `Params::rotor_mass`; the friction is
//! `Params::friction`.)

use pgk_params::{LEGS, Params};

/// The force index against a capacity (eq. 19), as the checked API computes it.
pub use pgk_params::force_index;

/// One actuator's force capacity against speed: points `(speed m/s, force N)` with the
/// speeds ascending from 0, linear between them, zero beyond the last speed.
#[derive(Clone, Debug, PartialEq)]
pub struct Capacity {
    points: Vec<[f64; 2]>,
}

impl Capacity {
    /// The curve through `points`, or what is wrong with them: at least two points, all
    /// finite, the first speed 0 with a force > 0 (the force held at rest, as
    /// `actuator.max_force` > 0), speeds strictly ascending, forces ≥ 0.
    pub fn new(points: Vec<[f64; 2]>) -> Result<Capacity, String> {
        if points.len() < 2 {
            return Err(format!(
                "expected at least two points [speed m/s, force N], got {}",
                points.len()
            ));
        }
        if let Some(k) = points
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(format!("point {}: must be finite numbers", k + 1));
        }
        if points[0][0] != 0.0 {
            return Err(format!(
                "the first speed must be 0 (m/s), got {}",
                points[0][0]
            ));
        }
        if let Some(k) = points.windows(2).position(|w| w[1][0] <= w[0][0]) {
            return Err(format!(
                "point {}: speeds must ascend, got {} after {} (m/s)",
                k + 2,
                points[k + 1][0],
                points[k][0]
            ));
        }
        if points[0][1] <= 0.0 {
            return Err(format!(
                "the force at speed 0 must be > 0 (N), as `actuator.max_force` must, got {}: \
                 an actuator that holds no force at rest",
                points[0][1]
            ));
        }
        if let Some(k) = points.iter().position(|p| p[1] < 0.0) {
            return Err(format!(
                "point {}: the force must be ≥ 0 (N), got {}",
                k + 1,
                points[k][1]
            ));
        }
        Ok(Capacity { points })
    }

    /// The points, as given.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// The capacity (N) at `speed` (m/s, its magnitude is used): linear between the
    /// points, zero beyond the last speed.
    pub fn at(&self, speed: f64) -> f64 {
        let v = speed.abs();
        match self.points.windows(2).find(|w| v <= w[1][0]) {
            Some(w) => {
                let ([v0, f0], [v1, f1]) = (w[0], w[1]);
                f0 + (f1 - f0) * (v - v0) / (v1 - v0)
            }
            None => 0.0,
        }
    }
}

/// What the force index of each actuator is measured against: a curve per actuator, or
/// the constant `Q_max,i` of the robot's parameters.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Capacities {
    curves: Option<Vec<Capacity>>,
}

impl Capacities {
    /// `Q_max,i` at every speed.
    pub fn constant() -> Capacities {
        Capacities { curves: None }
    }

    /// One curve per actuator, legs 1–6 in order.
    pub fn curves(curves: [Capacity; LEGS]) -> Capacities {
        Capacities {
            curves: Some(curves.into()),
        }
    }

    /// The curves, when the capacity depends on speed.
    pub fn as_curves(&self) -> Option<&[Capacity]> {
        self.curves.as_deref()
    }

    /// Actuator `i`'s (0-based) capacity (N) at speed `qd` (m/s).
    pub fn at(&self, params: &Params, i: usize, qd: f64) -> f64 {
        match &self.curves {
            Some(c) => c.get(i).map_or(0.0, |c| c.at(qd)),
            None => params.max_force[i],
        }
    }
}
