//! The sizing metrics by name: the one table that a study's columns, its ranking and its
//! constraints read, so a metric is named, valued and judged in one place.
//!
//! Each metric has its key (the `summary.json` key of docs/model.md section 9, e.g.
//! `peak_force_N`), its value on an actuator or a run, and the direction in which it is
//! *worse* for a design: a larger peak force is worse, a smaller force index is worse.
//! A design's value of a per-actuator metric over its tasks is the worst over every task
//! and actuator; the same holds for the run-level ones over the tasks.

use crate::sizing::{ActuatorSizing, RunSizing};

/// Which direction of a metric is worse for a design.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Worse {
    /// Larger is worse (forces, speeds, power, work, time over capacity).
    Higher,
    /// Smaller is worse (force indices, stroke margin, inverse condition, workspace).
    Lower,
    /// Neither: a time or a capacity, reported but not ranked.
    Neither,
}

/// A sizing metric.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Metric {
    /// `max_t |τ_i|` (N).
    PeakForce,
    /// When the peak force first occurs (s).
    PeakForceTime,
    /// RMS force (N).
    RmsForce,
    /// `max_t |q̇_i|` (m/s).
    PeakSpeed,
    /// `max_t |τ_i·q̇_i|` (W).
    PeakPower,
    /// `∫ max(τ_i·q̇_i, 0) dt` (J).
    PositiveWork,
    /// `C_i(|q̇_i|)` at the peak force's sample, the first where `|τ_i|` is largest (N;
    /// docs/model.md section 9).
    Capacity,
    /// Time with `|τ_i| > C_i` (s).
    TimeOverCapacity,
    /// `min_t AFI_i` (%).
    MinAfi,
    /// When the minimum force index first occurs (s).
    MinAfiTime,
    /// Distance to the nearer stroke end (m).
    StrokeMargin,
    /// The rod's smallest axial force (N, tension positive).
    RodForceMin,
    /// The rod's largest axial force (N, tension positive).
    RodForceMax,
    /// Whether any actuator saturates (1 or 0).
    Saturated,
    /// `min_t min_i AFI_i(t)` (%).
    AllActuatorMinAfi,
    /// `min_t 1/cond₂(J)`.
    MinInverseCondition,
    /// The smallest clearance between the parts (m; docs/model.md section 11).
    MinClearance,
    /// The largest joint angle, slider or platform, from the mounting pose (degrees;
    /// docs/model.md section 11).
    MaxJointAngle,
    /// The largest translational deflection of P under the run's wrench (m; docs/model.md
    /// section 12).
    MaxDeflection,
    /// The smallest translational stiffness of P (N/m; docs/model.md section 12).
    MinTranslationalStiffness,
    /// The volume of a constant-orientation workspace (m³; docs/model.md section 13).
    WorkspaceVolume,
    /// The fraction of a workspace grid's points inside (docs/model.md section 13).
    WorkspaceInsideFraction,
}

impl Metric {
    /// The per-actuator metrics, in the order of `summary.json`'s actuator objects.
    pub const ACTUATOR: [Metric; 13] = [
        Metric::PeakForce,
        Metric::PeakForceTime,
        Metric::RmsForce,
        Metric::PeakSpeed,
        Metric::PeakPower,
        Metric::PositiveWork,
        Metric::Capacity,
        Metric::TimeOverCapacity,
        Metric::MinAfi,
        Metric::MinAfiTime,
        Metric::StrokeMargin,
        Metric::RodForceMin,
        Metric::RodForceMax,
    ];

    /// The run-level metrics, in the order of a study's columns.
    pub const RUN: [Metric; 9] = [
        Metric::Saturated,
        Metric::AllActuatorMinAfi,
        Metric::MinInverseCondition,
        Metric::MinClearance,
        Metric::MaxJointAngle,
        Metric::MaxDeflection,
        Metric::MinTranslationalStiffness,
        Metric::WorkspaceVolume,
        Metric::WorkspaceInsideFraction,
    ];

    /// Every metric: the per-actuator ones, then the run-level ones.
    pub fn all() -> impl Iterator<Item = Metric> {
        Metric::ACTUATOR.into_iter().chain(Metric::RUN)
    }

    /// Its key, with its unit: `peak_force_N`, `min_afi_percent`, ….
    pub fn key(self) -> &'static str {
        match self {
            Metric::PeakForce => "peak_force_N",
            Metric::PeakForceTime => "peak_force_time_s",
            Metric::RmsForce => "rms_force_N",
            Metric::PeakSpeed => "peak_speed_m_s",
            Metric::PeakPower => "peak_power_W",
            Metric::PositiveWork => "positive_work_J",
            Metric::Capacity => "capacity_N",
            Metric::TimeOverCapacity => "time_over_capacity_s",
            Metric::MinAfi => "min_afi_percent",
            Metric::MinAfiTime => "min_afi_time_s",
            Metric::StrokeMargin => "stroke_margin_m",
            Metric::RodForceMin => "rod_force_min_N",
            Metric::RodForceMax => "rod_force_max_N",
            Metric::Saturated => "saturated",
            Metric::AllActuatorMinAfi => "all_actuator_min_afi_percent",
            Metric::MinInverseCondition => "min_inverse_condition",
            Metric::MinClearance => "min_clearance_m",
            Metric::MaxJointAngle => "max_joint_angle_deg",
            Metric::MaxDeflection => "max_deflection_m",
            Metric::MinTranslationalStiffness => "min_translational_stiffness_N_per_m",
            Metric::WorkspaceVolume => "workspace_volume_m3",
            Metric::WorkspaceInsideFraction => "workspace_inside_fraction",
        }
    }

    /// Its unit, for an axis label (`1` for a ratio, `–` for a yes/no).
    pub fn unit(self) -> &'static str {
        match self {
            Metric::PeakForce
            | Metric::RmsForce
            | Metric::Capacity
            | Metric::RodForceMin
            | Metric::RodForceMax => "N",
            Metric::PeakForceTime | Metric::TimeOverCapacity | Metric::MinAfiTime => "s",
            Metric::PeakSpeed => "m/s",
            Metric::PeakPower => "W",
            Metric::PositiveWork => "J",
            Metric::MinAfi | Metric::AllActuatorMinAfi => "%",
            Metric::StrokeMargin | Metric::MinClearance | Metric::MaxDeflection => "m",
            Metric::MinTranslationalStiffness => "N/m",
            Metric::MaxJointAngle => "°",
            Metric::MinInverseCondition | Metric::WorkspaceInsideFraction => "1",
            Metric::WorkspaceVolume => "m³",
            Metric::Saturated => "–",
        }
    }

    /// The metric with key `key`.
    pub fn from_key(key: &str) -> Option<Metric> {
        Metric::all().find(|m| m.key() == key)
    }

    /// Whether it is measured per actuator.
    pub fn per_actuator(self) -> bool {
        Metric::ACTUATOR.contains(&self)
    }

    /// Which direction is worse.
    pub fn worse(self) -> Worse {
        match self {
            Metric::PeakForce
            | Metric::RmsForce
            | Metric::PeakSpeed
            | Metric::PeakPower
            | Metric::PositiveWork
            | Metric::TimeOverCapacity
            | Metric::RodForceMax
            | Metric::Saturated
            | Metric::MaxJointAngle
            | Metric::MaxDeflection => Worse::Higher,
            Metric::MinAfi
            | Metric::StrokeMargin
            | Metric::RodForceMin
            | Metric::AllActuatorMinAfi
            | Metric::MinInverseCondition
            | Metric::MinClearance
            | Metric::MinTranslationalStiffness
            | Metric::WorkspaceVolume
            | Metric::WorkspaceInsideFraction => Worse::Lower,
            Metric::PeakForceTime | Metric::Capacity | Metric::MinAfiTime => Worse::Neither,
        }
    }

    /// Its value on actuator `a` (NaN for a run-level metric).
    pub fn of_actuator(self, a: &ActuatorSizing) -> f64 {
        match self {
            Metric::PeakForce => a.peak_force,
            Metric::PeakForceTime => a.peak_force_time,
            Metric::RmsForce => a.rms_force,
            Metric::PeakSpeed => a.peak_speed,
            Metric::PeakPower => a.peak_power,
            Metric::PositiveWork => a.positive_work,
            Metric::Capacity => a.capacity,
            Metric::TimeOverCapacity => a.time_over_capacity,
            Metric::MinAfi => a.min_afi,
            Metric::MinAfiTime => a.min_afi_time,
            Metric::StrokeMargin => a.stroke_margin,
            Metric::RodForceMin => a.rod_force_min,
            Metric::RodForceMax => a.rod_force_max,
            Metric::Saturated
            | Metric::AllActuatorMinAfi
            | Metric::MinInverseCondition
            | Metric::MinClearance
            | Metric::MaxJointAngle
            | Metric::MaxDeflection
            | Metric::MinTranslationalStiffness
            | Metric::WorkspaceVolume
            | Metric::WorkspaceInsideFraction => f64::NAN,
        }
    }

    /// Sets its value on actuator `a` (a run-level metric is ignored).
    pub fn set_actuator(self, a: &mut ActuatorSizing, v: f64) {
        let field = match self {
            Metric::PeakForce => &mut a.peak_force,
            Metric::PeakForceTime => &mut a.peak_force_time,
            Metric::RmsForce => &mut a.rms_force,
            Metric::PeakSpeed => &mut a.peak_speed,
            Metric::PeakPower => &mut a.peak_power,
            Metric::PositiveWork => &mut a.positive_work,
            Metric::Capacity => &mut a.capacity,
            Metric::TimeOverCapacity => &mut a.time_over_capacity,
            Metric::MinAfi => &mut a.min_afi,
            Metric::MinAfiTime => &mut a.min_afi_time,
            Metric::StrokeMargin => &mut a.stroke_margin,
            Metric::RodForceMin => &mut a.rod_force_min,
            Metric::RodForceMax => &mut a.rod_force_max,
            Metric::Saturated
            | Metric::AllActuatorMinAfi
            | Metric::MinInverseCondition
            | Metric::MinClearance
            | Metric::MaxJointAngle
            | Metric::MaxDeflection
            | Metric::MinTranslationalStiffness
            | Metric::WorkspaceVolume
            | Metric::WorkspaceInsideFraction => {
                return;
            }
        };
        *field = v;
    }

    /// The worst value of the metric in run `z`: over its actuators for a per-actuator
    /// metric (the larger or the smaller by [`Metric::worse`]; the largest for a metric
    /// that is neither), the run's value otherwise (`saturated` as 1 or 0).
    pub fn worst_in(self, z: &RunSizing) -> f64 {
        match self {
            Metric::Saturated => f64::from(u8::from(z.saturated)),
            Metric::AllActuatorMinAfi => z.all_actuator_min_afi,
            Metric::MinInverseCondition => z.min_inverse_condition,
            Metric::MinClearance => z.min_clearance,
            Metric::MaxJointAngle => z.max_joint_angle,
            Metric::MaxDeflection => z.max_deflection,
            Metric::MinTranslationalStiffness => z.min_translational_stiffness,
            Metric::WorkspaceVolume => z.workspace_volume_m3,
            Metric::WorkspaceInsideFraction => z.workspace_inside_fraction,
            m => {
                let values = z.actuators.iter().map(|a| m.of_actuator(a));
                match m.worse() {
                    Worse::Lower => values.fold(f64::INFINITY, f64::min),
                    Worse::Higher | Worse::Neither => values.fold(f64::NEG_INFINITY, f64::max),
                }
            }
        }
    }

    /// Sets the value of a run-level metric other than `saturated` on `z` (a
    /// per-actuator metric and `saturated` are ignored): what reads a results row back.
    pub fn set_run(self, z: &mut RunSizing, v: f64) {
        let field = match self {
            Metric::AllActuatorMinAfi => &mut z.all_actuator_min_afi,
            Metric::MinInverseCondition => &mut z.min_inverse_condition,
            Metric::MinClearance => &mut z.min_clearance,
            Metric::MaxJointAngle => &mut z.max_joint_angle,
            Metric::MaxDeflection => &mut z.max_deflection,
            Metric::MinTranslationalStiffness => &mut z.min_translational_stiffness,
            Metric::WorkspaceVolume => &mut z.workspace_volume_m3,
            Metric::WorkspaceInsideFraction => &mut z.workspace_inside_fraction,
            _ => return,
        };
        *field = v;
    }

    /// The worse of two values.
    pub fn worse_of(self, a: f64, b: f64) -> f64 {
        match self.worse() {
            Worse::Lower => a.min(b),
            Worse::Higher | Worse::Neither => a.max(b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Metric;

    #[test]
    fn keys_are_unique_and_read_back() {
        let keys: std::collections::BTreeSet<&str> = Metric::all().map(Metric::key).collect();
        assert_eq!(keys.len(), Metric::all().count());
        for m in Metric::all() {
            assert_eq!(Metric::from_key(m.key()), Some(m));
        }
    }
}
