//! The smallest Euclidean distance between two segments in space, and between a point
//! and a segment or two points (docs/model.md section 11's `dist`), with the parameters
//! of the closest points.
//!
//! # The method
//!
//! Write the segments as `P(s) = P₀ + s·d₁` and `Q(t) = Q₀ + t·d₂`, `s, t ∈ [0, 1]`. The
//! squared distance `F(s, t) = |P(s) − Q(t)|²` is a convex quadratic on the unit square,
//! so the smallest distance is found by three one-dimensional steps, each a clamped
//! projection (the scheme of Lumelsky and of Ericson's *Real-Time Collision Detection*):
//!
//! 1. `s₀`: the `s ∈ [0, 1]` whose point is nearest to the whole *line* through `Q`,
//!    (any `s`, here 0, when the segments are parallel).
//! 2. `t`: the projection of `P(s₀)` onto `Q`. If it lies in `[0, 1]`, `(s₀, t)` is the
//!    answer.
//! 3. Otherwise `t` is clamped to the end of `Q` it passed, and `s` becomes that end's
//!    projection onto `P`, clamped to `[0, 1]`.
//!
//! Why this is the minimum over the square: `g(s) = min over all t of F(s, t)` is convex,
//! so `s₀` minimises it on `[0, 1]`, and `(s₀, t(s₀))` is optimal whenever `t(s₀)` is
//! admissible (the derivative of `F` in `s` there is `g'(s₀)`, which has the sign that
//! `s₀`'s clamping allows). When `t(s₀) < 0`, the segment of the `(s, t)` plane from the
//! square's minimiser to `(s₀, t(s₀))` crosses the edge `t = 0` inside the square, and `F`
//! is no larger there than at the minimiser (`F` is convex and `(s₀, t(s₀))` minimises it
//! over the strip `0 ≤ s ≤ 1`): the minimum lies on that edge, where step 3 finds it. The
//! same holds for `t(s₀) > 1` and the edge `t = 1`.
//!
//! # Rounding
//!
//! The usual closed form of step 1, `s₀ = (b·f − c·e)/(a·e − b²)` with `a = d₁·d₁`,
//! `b = d₁·d₂`, `c = d₁·(P₀ − Q₀)`, `e = d₂·d₂`, `f = d₂·(P₀ − Q₀)`, loses every digit when
//! the segments are nearly parallel: `a·e − b²` is the difference of two nearly equal
//! numbers. Here step 1 is instead the one-variable least-squares problem it is:
//! `P(s)`'s offset from the line through `Q` is `w⊥ + s·d₁⊥`, the parts of `P₀ − Q₀` and of
//! `d₁` perpendicular to `d₂`, so `s₀ = −(w⊥·d₁⊥)/|d₁⊥|²`, clamped to `[0, 1]`. Both
//! vectors carry an absolute error of a few units of rounding of the data, so the
//! computed `s₀` minimises a distance that differs from the true one by that much at every
//! `s`: whatever the angle between the segments, the distance reached at `s₀` is within
//! rounding of the minimum of `g`, even where `s₀` itself is poorly determined (nearly
//! parallel segments, whose distance hardly changes along them). Steps 2 and 3 are
//! projections of a point onto a segment, which are well conditioned, and the distance
//! returned is that between the two points found, computed from them: it is a distance
//! the segments really reach, within rounding of the smallest.
//!
//! Degenerate segments are points: a segment of zero length takes `s = 0` (or `t = 0`),
//! and the others reduce to point–segment or point–point distances. Parallel and
//! anti-parallel segments take `s₀ = 0` (every `s` is as near to the other line), and
//! steps 2–3 then give the right distance, overlapping or not. No step divides by a
//! number that can be zero, so finite inputs give finite results (provided squared
//! lengths do not overflow, i.e. coordinates below about 1e150 m).

use nalgebra::Vector3;

/// A segment from `start` (parameter 0) to `end` (parameter 1); `start == end` is a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The point at parameter 0.
    pub start: Vector3<f64>,
    /// The point at parameter 1.
    pub end: Vector3<f64>,
}

impl Segment {
    /// The segment from `start` to `end`.
    pub const fn new(start: Vector3<f64>, end: Vector3<f64>) -> Segment {
        Segment { start, end }
    }

    /// The point at parameter `s`: `start + s·(end − start)`.
    pub fn point(&self, s: f64) -> Vector3<f64> {
        self.start + s * (self.end - self.start)
    }

    /// Its length.
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }
}

/// The smallest distance between two sets and where it is reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    /// The distance (same unit as the coordinates).
    pub distance: f64,
    /// The parameter of the closest point on the first segment (0 for a point).
    pub s: f64,
    /// The parameter of the closest point on the second segment.
    pub t: f64,
}

/// The distance between two points.
#[inline]
pub fn point_point(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a - b).norm()
}

/// The distance from point `x` to segment `seg`, with the parameter `t` of the nearest
/// point of `seg` (`s` is 0: the point is a segment of zero length).
#[inline]
pub fn point_segment(x: &Vector3<f64>, seg: &Segment) -> Closest {
    let q = Prepared::new(seg);
    let t = q.project(x);
    Closest {
        distance: (q.at(t) - x).norm(),
        s: 0.0,
        t,
    }
}

/// The smallest distance between segments `p` and `q`, with the parameters `s` (on `p`)
/// and `t` (on `q`) of a pair of closest points. Where several pairs are closest
/// (parallel segments that overlap), one of them.
#[inline]
pub fn segment_segment(p: &Segment, q: &Segment) -> Closest {
    let (distance_sq, s, t) = Prepared::new(p).closest(&Prepared::new(q));
    Closest {
        distance: distance_sq.sqrt(),
        s,
        t,
    }
}

/// A segment in the form the computation uses, for segments met many times (the guides
/// of [`crate::clearance`]): origin, direction, squared length and its reciprocal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Prepared {
    /// `P₀`.
    origin: Vector3<f64>,
    /// `d = P₁ − P₀`.
    dir: Vector3<f64>,
    /// `|d|²`.
    len_sq: f64,
    /// `1/|d|²`, or 0 for a point.
    inv_len_sq: f64,
}

impl Prepared {
    #[inline(always)]
    pub(crate) fn new(seg: &Segment) -> Prepared {
        Prepared::from_origin(seg.start, seg.end - seg.start)
    }

    /// The segment from `origin` to `origin + dir`.
    #[inline(always)]
    pub(crate) fn from_origin(origin: Vector3<f64>, dir: Vector3<f64>) -> Prepared {
        let len_sq = dir.norm_squared();
        Prepared {
            origin,
            dir,
            len_sq,
            inv_len_sq: if len_sq > 0.0 { 1.0 / len_sq } else { 0.0 },
        }
    }

    /// The point at parameter `s`.
    #[inline(always)]
    fn at(&self, s: f64) -> Vector3<f64> {
        self.origin + s * self.dir
    }

    /// The parameter in `[0, 1]` of the point nearest to `x` (0 for a point).
    #[inline(always)]
    fn project(&self, x: &Vector3<f64>) -> f64 {
        ((x - self.origin).dot(&self.dir) * self.inv_len_sq).clamp(0.0, 1.0)
    }

    /// The squared smallest distance to `q` and the parameters `(s, t)` of the closest
    /// points (the module's method).
    #[inline(always)]
    pub(crate) fn closest(&self, q: &Prepared) -> (f64, f64, f64) {
        let p = self;
        let w = p.origin - q.origin;
        // Step 1: s₀, nearest to the line through q; 0 when either is a point or they are
        // parallel (then every s is).
        let mut s = 0.0;
        if q.len_sq > 0.0 && p.len_sq > 0.0 {
            let along = q.dir * q.inv_len_sq;
            let d_perp = p.dir - p.dir.dot(&q.dir) * along;
            let w_perp = w - w.dot(&q.dir) * along;
            let den = d_perp.norm_squared();
            if den > 0.0 {
                s = (-w_perp.dot(&d_perp) / den).clamp(0.0, 1.0);
            }
        } else if q.len_sq == 0.0 {
            // q is a point: its projection onto p.
            s = p.project(&q.origin);
        }
        // Step 2: project P(s₀) onto q.
        let ps = p.at(s);
        let t_line = (ps - q.origin).dot(&q.dir) * q.inv_len_sq;
        let (s, t) = if t_line < 0.0 {
            // Step 3: the edge t = 0.
            (p.project(&q.origin), 0.0)
        } else if t_line > 1.0 {
            // Step 3: the edge t = 1.
            (p.project(&(q.origin + q.dir)), 1.0)
        } else {
            (s, t_line)
        };
        ((p.at(s) - q.at(t)).norm_squared(), s, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn seg(a: [f64; 3], b: [f64; 3]) -> Segment {
        Segment::new(a.into(), b.into())
    }

    #[test]
    fn parallel_at_distance_d_in_any_order() {
        let p = seg([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        for q in [
            seg([0.25, 0.3, 0.0], [0.75, 0.3, 0.0]),
            seg([0.75, 0.3, 0.0], [0.25, 0.3, 0.0]),
            seg([-2.0, 0.0, 0.3], [3.0, 0.0, 0.3]),
        ] {
            let c = segment_segment(&p, &q);
            assert!((c.distance - 0.3).abs() < 1e-15, "{c:?}");
            let r = segment_segment(&q, &p);
            assert!((r.distance - 0.3).abs() < 1e-15, "{r:?}");
            // The parameters name points at that distance.
            assert!(((p.point(c.s) - q.point(c.t)).norm() - 0.3).abs() < 1e-15);
        }
        // Parallel, not overlapping: the distance between the nearest ends.
        let q = seg([2.0, 1.0, 0.0], [3.0, 1.0, 0.0]);
        let c = segment_segment(&p, &q);
        assert!((c.distance - 2f64.sqrt()).abs() < 1e-15, "{c:?}");
        assert_eq!((c.s, c.t), (1.0, 0.0));
    }

    #[test]
    fn crossing_segments_touch() {
        let p = seg([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        let q = seg([0.5, -1.0, 0.0], [0.5, 3.0, 0.0]);
        let c = segment_segment(&p, &q);
        assert_eq!(c.distance, 0.0);
        assert_eq!((c.s, c.t), (0.75, 0.25));
    }

    #[test]
    fn point_cases() {
        let q = seg([0.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
        let c = point_segment(&v(1.0, 1.0, 0.0), &q);
        assert_eq!((c.distance, c.t), (1.0, 0.5));
        let c = point_segment(&v(-3.0, 4.0, 0.0), &q);
        assert_eq!((c.distance, c.t), (5.0, 0.0));
        assert_eq!(point_point(&v(1.0, 2.0, 3.0), &v(1.0, 2.0, 3.0)), 0.0);
        assert_eq!(point_point(&v(0.0, 0.0, 0.0), &v(0.0, 3.0, 4.0)), 5.0);
        // A zero-length segment on either side, and two of them.
        let x = seg([1.0, 1.0, 0.0], [1.0, 1.0, 0.0]);
        for c in [segment_segment(&x, &q), segment_segment(&q, &x)] {
            assert_eq!(c.distance, 1.0, "{c:?}");
        }
        let y = seg([1.0, 1.0, 2.0], [1.0, 1.0, 2.0]);
        let c = segment_segment(&x, &y);
        assert_eq!((c.distance, c.s, c.t), (2.0, 0.0, 0.0));
    }
}
