//! What a workspace scan adds up to: the volume, the count of each reason, the inside's
//! bounding box, and the largest ball about the box's vertical axis holding only inside
//! points.

use serde::Serialize;

use super::check::{Point, Reason};
use super::grid::WorkspaceGrid;

/// How many points failed each check first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ReasonCounts {
    /// Out of some leg's reach.
    pub reach: u64,
    /// Outside some actuator's stroke.
    pub stroke: u64,
    /// A joint past its limit.
    pub joint_angle: u64,
    /// Parts overlapping.
    pub clearance: u64,
    /// Conditioned below the threshold.
    pub conditioning: u64,
}

impl ReasonCounts {
    /// The count of `reason`.
    pub fn get(&self, reason: Reason) -> u64 {
        match reason {
            Reason::Reach => self.reach,
            Reason::Stroke => self.stroke,
            Reason::JointAngle => self.joint_angle,
            Reason::Clearance => self.clearance,
            Reason::Conditioning => self.conditioning,
        }
    }

    fn add(&mut self, reason: Reason) {
        *match reason {
            Reason::Reach => &mut self.reach,
            Reason::Stroke => &mut self.stroke,
            Reason::JointAngle => &mut self.joint_angle,
            Reason::Clearance => &mut self.clearance,
            Reason::Conditioning => &mut self.conditioning,
        } += 1;
    }
}

/// The largest ball centred on the box's vertical axis that holds only inside points.
///
/// Its centre is `((X0 + X1)/2, (Y0 + Y1)/2, z)` with `z` the height of a layer of cell
/// centres, its radius the largest `r` such that no outside cell centre lies closer than
/// `r` to it and the ball stays within the box (so it says nothing about positions the
/// grid did not check). The layer with the largest radius is taken, the lowest on ties.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Ball {
    /// Its centre (m, OXYZ).
    pub centre_m: [f64; 3],
    /// Its radius (m).
    pub radius_m: f64,
}

/// A scan's totals (docs/model.md section 13).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Points on the grid.
    pub points: u64,
    /// Points inside the workspace.
    pub inside: u64,
    /// `inside / points`.
    pub inside_fraction: f64,
    /// `inside × step³` (m³).
    pub volume_m3: f64,
    /// `step³` (m³).
    pub cell_volume_m3: f64,
    /// How many points failed each check first.
    pub outside: ReasonCounts,
    /// `[[x0, x1], [y0, y1], [z0, z1]]` of the inside cell centres (m), `None` when no
    /// point is inside.
    pub inside_bounds_m: Option<[[f64; 2]; 3]>,
    /// The largest ball on the box's vertical axis ([`Ball`]), `None` when no point is
    /// inside.
    pub largest_ball: Option<Ball>,
    /// The guide–guide clearance (m, docs/model.md section 11): the geometry alone, the
    /// same at every point.
    pub guide_guide_clearance_m: f64,
}

/// The running totals of a scan, fed its points in grid order.
#[derive(Clone, Debug)]
pub(crate) struct Tally {
    grid: WorkspaceGrid,
    counts: [usize; 3],
    points: u64,
    inside: u64,
    outside: ReasonCounts,
    bounds: [[f64; 2]; 3],
    /// Per layer of Z: the smallest squared horizontal distance from the axis of an
    /// outside point (∞ for none).
    nearest_outside: Vec<f64>,
}

impl Tally {
    pub(crate) fn new(grid: &WorkspaceGrid, counts: [usize; 3]) -> Tally {
        Tally {
            grid: *grid,
            counts,
            points: 0,
            inside: 0,
            outside: ReasonCounts::default(),
            bounds: [[f64::INFINITY, f64::NEG_INFINITY]; 3],
            nearest_outside: vec![f64::INFINITY; counts[2]],
        }
    }

    /// The axis `(x, y)` of the box (m).
    fn axis(&self) -> [f64; 2] {
        let b = &self.grid.bounds;
        [0.5 * (b[0][0] + b[0][1]), 0.5 * (b[1][0] + b[1][1])]
    }

    /// Adds point `k` (in grid order).
    pub(crate) fn add(&mut self, k: u64, p: &Point) {
        self.points += 1;
        match p.reason {
            None => {
                self.inside += 1;
                for (b, &x) in self.bounds.iter_mut().zip(&p.position) {
                    b[0] = b[0].min(x);
                    b[1] = b[1].max(x);
                }
            }
            Some(r) => {
                self.outside.add(r);
                let layer = (k / (self.counts[0] * self.counts[1]) as u64) as usize;
                let [ax, ay] = self.axis();
                let (dx, dy) = (p.position[0] - ax, p.position[1] - ay);
                let h = dx * dx + dy * dy;
                let m = &mut self.nearest_outside[layer];
                *m = m.min(h);
            }
        }
    }

    /// The totals.
    pub(crate) fn finish(self, guide_guide_clearance_m: f64) -> Summary {
        let any = self.inside > 0;
        Summary {
            points: self.points,
            inside: self.inside,
            inside_fraction: self.inside as f64 / self.points as f64,
            // The decimal it is (0.840232 m³, not 0.8402320000000001).
            volume_m3: crate::points::snapped(self.inside as f64 * self.grid.cell_volume()),
            cell_volume_m3: self.grid.cell_volume(),
            outside: self.outside,
            inside_bounds_m: any.then_some(self.bounds),
            largest_ball: any.then(|| self.ball()),
            guide_guide_clearance_m,
        }
    }

    /// The largest ball ([`Ball`]): at each layer `k`, the squared distance to the
    /// nearest outside point is `min_l (h_l + (z_k − z_l)²)`, `h_l` the layer's nearest
    /// squared horizontal distance, by the lower envelope of those parabolas in `O(n_z)`
    /// (Felzenszwalb and Huttenlocher's distance transform, in units of a step).
    fn ball(&self) -> Ball {
        let step = self.grid.step;
        let h: Vec<f64> = self
            .nearest_outside
            .iter()
            .map(|&d| d / (step * step))
            .collect();
        let d = lower_envelope(&h);
        let [ax, ay] = self.axis();
        let b = &self.grid.bounds;
        let across = (ax - b[0][0])
            .min(b[0][1] - ax)
            .min(ay - b[1][0])
            .min(b[1][1] - ay);
        let mut best = Ball {
            centre_m: [ax, ay, self.grid.centre(2, 0)],
            radius_m: -1.0,
        };
        for (k, &dk) in d.iter().enumerate() {
            let z = self.grid.centre(2, k);
            let r = (dk.sqrt() * step)
                .min(across)
                .min(z - b[2][0])
                .min(b[2][1] - z);
            if r > best.radius_m {
                best = Ball {
                    centre_m: [ax, ay, z],
                    radius_m: r,
                };
            }
        }
        best
    }
}

/// `d_k = min_l (f_l + (k − l)²)` for every `k` (∞ where every `f_l` is), by the lower
/// envelope of the parabolas `f_l + (k − l)²` (infinite `f_l` take no part).
fn lower_envelope(f: &[f64]) -> Vec<f64> {
    let n = f.len();
    let mut d = vec![f64::INFINITY; n];
    // The parabolas of the envelope (their vertices) and where each begins.
    let mut v: Vec<usize> = Vec::with_capacity(n);
    let mut from: Vec<f64> = Vec::with_capacity(n);
    let cross = |q: usize, p: usize| {
        let (q, p) = (q as f64, p as f64);
        ((f[q as usize] + q * q) - (f[p as usize] + p * p)) / (2.0 * (q - p))
    };
    for q in (0..n).filter(|&q| f[q].is_finite()) {
        let mut s = f64::NEG_INFINITY;
        while let Some(&p) = v.last() {
            s = cross(q, p);
            if s <= *from.last().unwrap_or(&f64::NEG_INFINITY) {
                v.pop();
                from.pop();
                s = f64::NEG_INFINITY;
            } else {
                break;
            }
        }
        v.push(q);
        from.push(s);
    }
    if v.is_empty() {
        return d;
    }
    let mut j = 0;
    for (k, dk) in d.iter_mut().enumerate() {
        while j + 1 < v.len() && from[j + 1] < k as f64 {
            j += 1;
        }
        let l = v[j];
        let t = k as f64 - l as f64;
        *dk = f[l] + t * t;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::lower_envelope;

    #[test]
    fn envelope_is_the_brute_force_minimum() {
        let mut rng = pgk_testkit::Rng::new(5);
        for n in [1usize, 2, 3, 7, 40] {
            for _ in 0..50 {
                let f: Vec<f64> = (0..n)
                    .map(|_| {
                        if rng.range(0.0, 1.0) < 0.3 {
                            f64::INFINITY
                        } else {
                            rng.range(0.0, 30.0)
                        }
                    })
                    .collect();
                let d = lower_envelope(&f);
                for (k, &dk) in d.iter().enumerate() {
                    let want = f
                        .iter()
                        .enumerate()
                        .map(|(l, &fl)| fl + (k as f64 - l as f64).powi(2))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        (dk - want).abs() <= 1e-9 * want.max(1.0) || dk == want,
                        "{f:?} {k}"
                    );
                }
            }
        }
    }
}
