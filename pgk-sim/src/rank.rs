//! How a study ranks its designs: an objective over the sizing metrics, constraints, and
//! optionally a second objective for a Pareto front (the study file's `[rank]` table,
//! docs/studies.md).
//!
//! A design's value of a metric is its worst over every task and actuator
//! ([`Metric::worst_in`], [`Metric::worse_of`]). A design is *feasible* when every task
//! ran (each sample reachable, within stroke, not singular) and every constraint holds;
//! only feasible designs are ranked, best first, ties by design index.

use serde::Deserialize;

use crate::metric::{Metric, Worse};
use crate::sizing::RunSizing;

/// A bound on a metric's worst value over a design's tasks and actuators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constraint {
    /// The metric.
    pub metric: Metric,
    /// The bound.
    pub bound: Bound,
}

/// Which side of a value a metric must stay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// `worst ≥ value`.
    AtLeast(f64),
    /// `worst ≤ value`.
    AtMost(f64),
}

impl Constraint {
    /// Whether `v` satisfies it.
    pub fn holds(&self, v: f64) -> bool {
        match self.bound {
            Bound::AtLeast(b) => v >= b,
            Bound::AtMost(b) => v <= b,
        }
    }

    /// The constraint in words, e.g. `min_inverse_condition ≥ 0.05`.
    pub fn describe(&self) -> String {
        match self.bound {
            Bound::AtLeast(b) => format!("{} ≥ {b}", self.metric.key()),
            Bound::AtMost(b) => format!("{} ≤ {b}", self.metric.key()),
        }
    }
}

/// The `[rank]` table of a study.
#[derive(Clone, Debug, PartialEq)]
pub struct Rank {
    /// What is ranked by: better is smaller for a metric whose larger values are worse,
    /// larger otherwise.
    pub objective: Metric,
    /// A second objective: the ranking also marks the Pareto front of the two.
    pub second: Option<Metric>,
    /// What a feasible design must satisfy.
    pub constraints: Vec<Constraint>,
    /// How many of the best designs the pictures overlay.
    pub best: usize,
}

impl Default for Rank {
    /// Minimise the largest peak force, no constraints, the best 5 drawn.
    fn default() -> Rank {
        Rank {
            objective: Metric::PeakForce,
            second: None,
            constraints: Vec::new(),
            best: 5,
        }
    }
}

/// The `[rank]` table as written.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRank {
    objective: Option<String>,
    second: Option<String>,
    best: Option<usize>,
    #[serde(default)]
    constraint: Vec<RawConstraint>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstraint {
    metric: String,
    at_least: Option<f64>,
    at_most: Option<f64>,
}

/// The most designs the pictures overlay.
pub const MAX_BEST: usize = 20;

/// A rankable metric named `key`, or what is wrong (`where_` names the key).
fn rankable(key: &str) -> Result<Metric, String> {
    let m = Metric::from_key(key).ok_or_else(|| {
        let keys: Vec<&str> = Metric::all()
            .filter(|m| m.worse() != Worse::Neither)
            .map(Metric::key)
            .collect();
        format!(
            "`{key}` is not a metric; expected one of {}",
            keys.join(", ")
        )
    })?;
    if m.worse() == Worse::Neither {
        return Err(format!(
            "`{key}` is a time or a capacity, neither better nor worse when larger"
        ));
    }
    Ok(m)
}

impl RawRank {
    /// The checked table: errors are `(key, message)`, the key relative to `[rank]`.
    pub(crate) fn check(self) -> Result<Rank, (String, String)> {
        let d = Rank::default();
        let objective = match self.objective {
            Some(k) => rankable(&k).map_err(|e| ("objective".to_owned(), e))?,
            None => d.objective,
        };
        let second = match self.second {
            Some(k) => Some(rankable(&k).map_err(|e| ("second".to_owned(), e))?),
            None => None,
        };
        if second == Some(objective) {
            return Err((
                "second".into(),
                "the second objective must differ from the first".into(),
            ));
        }
        let best = self.best.unwrap_or(d.best);
        if !(1..=MAX_BEST).contains(&best) {
            return Err((
                "best".into(),
                format!("expected 1 to {MAX_BEST} designs, got {best}"),
            ));
        }
        let mut constraints = Vec::new();
        for (k, c) in self.constraint.into_iter().enumerate() {
            let at = |field: &str| format!("constraint[{}].{field}", k + 1);
            let metric = rankable(&c.metric).map_err(|e| (at("metric"), e))?;
            let (bound, field) = match (c.at_least, c.at_most) {
                (Some(b), None) => (Bound::AtLeast(b), "at_least"),
                (None, Some(b)) => (Bound::AtMost(b), "at_most"),
                (Some(_), Some(_)) => {
                    return Err((
                        at("at_most"),
                        "give exactly one of `at_least` and `at_most`, not both".into(),
                    ));
                }
                (None, None) => {
                    return Err((
                        at("metric"),
                        "give exactly one of `at_least` and `at_most`".into(),
                    ));
                }
            };
            let (Bound::AtLeast(b) | Bound::AtMost(b)) = bound;
            if !b.is_finite() {
                return Err((at(field), format!("the bound must be finite, got {b}")));
            }
            constraints.push(Constraint { metric, bound });
        }
        Ok(Rank {
            objective,
            second,
            constraints,
            best,
        })
    }
}

/// What became of a design.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Every task ran and every constraint holds: its objectives.
    Feasible {
        /// The objective's value (the design's worst).
        objective: f64,
        /// The second objective's value, if any.
        second: Option<f64>,
    },
    /// A task failed (its name and the reason, in words).
    Failed(String),
    /// A constraint does not hold (its index in [`Rank::constraints`]).
    Violates(usize),
}

impl Rank {
    /// The verdict on a design from its tasks' results, in the study's task order (the
    /// first failing task is named).
    pub fn judge<'a>(
        &self,
        tasks: impl IntoIterator<Item = (&'a str, &'a Result<RunSizing, String>)>,
    ) -> Verdict {
        let mut runs = Vec::new();
        for (name, r) in tasks {
            match r {
                Ok(z) => runs.push(z),
                Err(e) => return Verdict::Failed(format!("task `{name}`: {e}")),
            }
        }
        let worst = |m: Metric| {
            runs.iter()
                .map(|z| m.worst_in(z))
                .reduce(|a, b| m.worse_of(a, b))
                .unwrap_or(f64::NAN)
        };
        if let Some(k) = self
            .constraints
            .iter()
            .position(|c| !c.holds(worst(c.metric)))
        {
            return Verdict::Violates(k);
        }
        Verdict::Feasible {
            objective: worst(self.objective),
            second: self.second.map(worst),
        }
    }
}

/// `v` as a cost: smaller is better.
fn cost(m: Metric, v: f64) -> f64 {
    match m.worse() {
        Worse::Lower => -v,
        Worse::Higher | Worse::Neither => v,
    }
}

/// One ranked design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// The design's index.
    pub design: u64,
    /// Its objective.
    pub objective: f64,
    /// Its second objective, if the study has one.
    pub second: Option<f64>,
    /// Whether it is on the Pareto front of the two objectives (no other design is at
    /// least as good in both and better in one); `false` without a second objective.
    pub pareto: bool,
}

/// The ranking of a study, built design by design.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ranking {
    entries: Vec<Entry>,
    /// Designs judged.
    pub designs: u64,
    /// Designs whose every task ran.
    pub ran: u64,
    /// Designs that failed a task, per task index (the first failing one).
    pub failed_per_task: Vec<u64>,
    /// Designs that violate each constraint (the first violated one), per constraint.
    pub violating: Vec<u64>,
}

impl Ranking {
    /// An empty ranking for `rank` over `tasks` tasks.
    pub fn new(rank: &Rank, tasks: usize) -> Ranking {
        Ranking {
            failed_per_task: vec![0; tasks],
            violating: vec![0; rank.constraints.len()],
            ..Ranking::default()
        }
    }

    /// Adds design `design`'s verdict; `failed_task` is the index of its first failing
    /// task, if any.
    pub fn push(&mut self, design: u64, verdict: Verdict, failed_task: Option<usize>) {
        self.designs += 1;
        match verdict {
            Verdict::Feasible { objective, second } => {
                self.ran += 1;
                self.entries.push(Entry {
                    design,
                    objective,
                    second,
                    pareto: false,
                });
            }
            Verdict::Failed(_) => {
                if let Some(c) = failed_task.and_then(|t| self.failed_per_task.get_mut(t)) {
                    *c += 1;
                }
            }
            Verdict::Violates(k) => {
                self.ran += 1;
                if let Some(c) = self.violating.get_mut(k) {
                    *c += 1;
                }
            }
        }
    }

    /// The feasible designs, best first (ties by design index), with the Pareto front
    /// marked.
    pub fn finish(mut self, rank: &Rank) -> (Vec<Entry>, Ranking) {
        let o = rank.objective;
        let mut entries = std::mem::take(&mut self.entries);
        entries.sort_by(|a, b| {
            cost(o, a.objective)
                .total_cmp(&cost(o, b.objective))
                .then(a.design.cmp(&b.design))
        });
        if let Some(s) = rank.second {
            // Sorted by the first cost (then the second, then the index), a design is on
            // the front when its second cost is below every earlier one's, or equal to
            // that of the last front design with the same first cost.
            let mut order: Vec<usize> = (0..entries.len()).collect();
            let c2 = |e: &Entry| cost(s, e.second.unwrap_or(f64::NAN));
            order.sort_by(|&a, &b| {
                let (x, y) = (&entries[a], &entries[b]);
                cost(o, x.objective)
                    .total_cmp(&cost(o, y.objective))
                    .then(c2(x).total_cmp(&c2(y)))
                    .then(x.design.cmp(&y.design))
            });
            let mut best: Option<(f64, f64)> = None;
            for i in order {
                let (c1, c2v) = (cost(o, entries[i].objective), c2(&entries[i]));
                let on = match best {
                    None => true,
                    Some((b1, b2)) => c2v < b2 || (c2v == b2 && c1 == b1),
                };
                if on {
                    entries[i].pareto = true;
                    best = Some((c1, c2v));
                }
            }
        }
        (entries, self)
    }
}

#[cfg(test)]
mod tests {
    use super::{Entry, Rank, Ranking, Verdict};
    use crate::metric::Metric;

    fn feasible(o: f64, s: f64) -> Verdict {
        Verdict::Feasible {
            objective: o,
            second: Some(s),
        }
    }

    #[test]
    fn pareto_front_is_the_non_dominated_set() {
        let rank = Rank {
            objective: Metric::PeakForce,
            second: Some(Metric::MinAfi),
            ..Rank::default()
        };
        // (peak force: lower better, min AFI: higher better)
        let points = [
            (100.0, 10.0), // 0: front
            (90.0, 5.0),   // 1: front
            (110.0, 9.0),  // 2: dominated by 0
            (100.0, 10.0), // 3: equal to 0: front too
            (80.0, 1.0),   // 4: front
            (95.0, 5.0),   // 5: dominated by 1
        ];
        let mut r = Ranking::new(&rank, 1);
        for (d, &(o, s)) in points.iter().enumerate() {
            r.push(d as u64, feasible(o, s), None);
        }
        let (entries, _) = r.finish(&rank);
        let order: Vec<u64> = entries.iter().map(|e| e.design).collect();
        assert_eq!(order, [4, 1, 5, 0, 3, 2]);
        let front: Vec<u64> = entries
            .iter()
            .filter(|e| e.pareto)
            .map(|e: &Entry| e.design)
            .collect();
        assert_eq!(front, [4, 1, 0, 3]);
        // Brute force: on the front iff no other point dominates it.
        for e in &entries {
            let (o, s) = points[e.design as usize];
            let dominated = points
                .iter()
                .any(|&(o2, s2)| o2 <= o && s2 >= s && (o2 < o || s2 > s));
            assert_eq!(e.pareto, !dominated, "design {}", e.design);
        }
    }

    #[test]
    fn a_larger_index_is_better_for_min_afi() {
        let rank = Rank {
            objective: Metric::MinAfi,
            ..Rank::default()
        };
        let mut r = Ranking::new(&rank, 1);
        for (d, o) in [(0, 10.0), (1, 30.0), (2, -5.0)] {
            r.push(
                d,
                Verdict::Feasible {
                    objective: o,
                    second: None,
                },
                None,
            );
        }
        let (entries, _) = r.finish(&rank);
        assert_eq!(
            entries.iter().map(|e| e.design).collect::<Vec<_>>(),
            [1, 0, 2]
        );
    }
}
