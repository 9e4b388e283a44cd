//! A signed distance grid around the workpiece: an exact-or-undecided pre-test for capsules.
//!
//! The grid stores the exact distance from each node to the mesh (negative inside a closed
//! mesh). The signed distance φ is 1-Lipschitz, so for a point `p` whose nearest node is `n`,
//! `φ(n) − |p − n| ≤ φ(p) ≤ φ(n) + |p − n|`. A capsule (segment, radius r) comes closer than
//! `t` to the part exactly when `min φ` over its segment is below `r + t`; sampling the segment
//! at most one grid step apart gives a lower bound of that minimum (each sample minus half the
//! sample spacing) and an upper bound (the smallest sample). When neither decides, the caller
//! runs the exact BVH test. Outside the grid the distance to the part's box is a lower bound.

use parry3d_f64::bounding_volume::Aabb;
use rayon::prelude::*;
use rosi_core::math::{Point3, Vector3};

/// Signed distances at the nodes of a regular grid.
#[derive(Clone, Debug)]
pub(crate) struct DistanceGrid {
    origin: Point3,
    step: f64,
    n: [usize; 3],
    /// Node values (m), x fastest; values ≥ `cap` mean "at least `cap`".
    phi: Vec<f32>,
    cap: f64,
    part_box: Aabb,
}

/// Rounding allowance of the `f32` node values and the sampling (m).
const SLACK: f64 = 1e-6;

impl DistanceGrid {
    /// Build the grid over `part_box` grown by `pad` with node spacing `step`; `distance(p)`
    /// gives the exact signed distance (it may stop searching beyond `cap`).
    pub(crate) fn build(
        part_box: &Aabb,
        pad: f64,
        step: f64,
        distance: impl Fn(&Point3, f64) -> f64 + Sync,
    ) -> Self {
        let origin = part_box.mins - Vector3::repeat(pad);
        let ext = part_box.maxs - part_box.mins + Vector3::repeat(2.0 * pad);
        // Node counts of a few hundred per axis at most (step ≥ 1 mm is validated).
        let n = [0, 1, 2].map(|k| ((ext[k] / step).ceil() as usize + 1).max(2));
        let cap = pad + 2.0 * step;
        let total = n[0] * n[1] * n[2];
        let phi = (0..total)
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                let (x, rest) = (i % n[0], i / n[0]);
                let (y, z) = (rest % n[1], rest / n[1]);
                let p = origin + Vector3::new(x as f64, y as f64, z as f64) * step;
                distance(&p, cap) as f32
            })
            .collect();
        Self {
            origin,
            step,
            n,
            phi,
            cap,
            part_box: *part_box,
        }
    }

    /// Lower and upper bounds of φ at `p` (the upper bound is `f64::MAX` when unknown).
    #[inline]
    fn bounds(&self, p: &Point3) -> (f64, f64) {
        let rel = (p - self.origin) / self.step;
        let mut idx = [0usize; 3];
        for k in 0..3 {
            let max = (self.n[k] - 1) as f64;
            // Clamped to the grid, so the cast is in range.
            idx[k] = rel[k].round().clamp(0.0, max) as usize;
        }
        let node =
            self.origin + Vector3::new(idx[0] as f64, idx[1] as f64, idx[2] as f64) * self.step;
        let e = (p - node).norm() + SLACK;
        let v = f64::from(self.phi[idx[0] + self.n[0] * (idx[1] + self.n[1] * idx[2])]);
        let mut lo = v - e;
        let d_box = {
            let d = (self.part_box.mins - p)
                .sup(&(p - self.part_box.maxs))
                .sup(&Vector3::zeros());
            d.norm()
        };
        if d_box > 0.0 {
            lo = lo.max(d_box - SLACK);
        }
        let hi = if v < self.cap - SLACK {
            v + e
        } else {
            f64::MAX
        };
        (lo, hi)
    }

    /// `Some(true)` when the capsule `a`–`b` of radius `r` certainly comes closer than `t` to
    /// the part (or overlaps it), `Some(false)` when it certainly does not, `None` otherwise.
    #[inline]
    pub(crate) fn classify_capsule(&self, a: &Point3, b: &Point3, r: f64, t: f64) -> Option<bool> {
        let thr = r + t;
        let d = b - a;
        let len = d.norm();
        let k = (len / self.step).ceil().max(1.0);
        let spacing = len / k;
        let mut all_clear = true;
        // k + 1 samples, spacing ≤ step; every segment point is within spacing/2 of one.
        let count = k as usize;
        for i in 0..=count {
            let p = a + d * (i as f64 / k);
            let (lo, hi) = self.bounds(&p);
            if hi < thr {
                return Some(true);
            }
            if lo - 0.5 * spacing < thr {
                all_clear = false;
            }
        }
        all_clear.then_some(false)
    }
}
