//! k-nearest-neighbour lists over points with a static kd-tree (median splits on the widest axis).

use rosi_core::math::Point3;

/// Flat neighbour lists: the neighbours of point `i` are `ids[off[i]..off[i + 1]]`, nearest
/// first (ties broken by index), never a point with the same owner as `i`.
pub(super) struct Neighbours {
    off: Vec<u32>,
    ids: Vec<u32>,
}

impl Neighbours {
    /// The neighbours of point `i`, nearest first.
    pub(super) fn of(&self, i: u32) -> &[u32] {
        &self.ids[self.off[i as usize] as usize..self.off[i as usize + 1] as usize]
    }
}

/// An implicit kd-tree: node `mid` of range `[lo, hi)` is `idx[mid]`, split on `axis[mid]`.
struct KdTree<'a> {
    pts: &'a [Point3],
    idx: Vec<u32>,
    axis: Vec<u8>,
}

impl<'a> KdTree<'a> {
    fn build(pts: &'a [Point3]) -> Self {
        let n = pts.len();
        let mut t = Self {
            pts,
            idx: (0..n as u32).collect(),
            axis: vec![0; n],
        };
        t.build_range(0, n);
        t
    }

    fn build_range(&mut self, lo: usize, hi: usize) {
        if hi - lo <= 1 {
            return;
        }
        let (mut mn, mut mx) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in &self.idx[lo..hi] {
            let p = &self.pts[i as usize];
            for d in 0..3 {
                mn[d] = mn[d].min(p[d]);
                mx[d] = mx[d].max(p[d]);
            }
        }
        let ax = (0..3)
            .max_by(|&a, &b| (mx[a] - mn[a]).total_cmp(&(mx[b] - mn[b])).then(b.cmp(&a)))
            .unwrap_or(0);
        let mid = (lo + hi) / 2;
        let pts = self.pts;
        self.idx[lo..hi].select_nth_unstable_by(mid - lo, |&a, &b| {
            pts[a as usize][ax]
                .total_cmp(&pts[b as usize][ax])
                .then(a.cmp(&b))
        });
        self.axis[mid] = ax as u8;
        self.build_range(lo, mid);
        self.build_range(mid + 1, hi);
    }

    /// Collects into `best` (sorted by (squared distance, index), at most `k`) the nearest points
    /// to `q` for which `keep` holds.
    fn query(
        &self,
        lo: usize,
        hi: usize,
        q: &Point3,
        k: usize,
        keep: &dyn Fn(u32) -> bool,
        best: &mut Vec<(f64, u32)>,
    ) {
        if lo >= hi {
            return;
        }
        let mid = (lo + hi) / 2;
        let i = self.idx[mid];
        let p = &self.pts[i as usize];
        if keep(i) {
            let d2 = (p - q).norm_squared();
            let worse = |e: &(f64, u32)| e.0.total_cmp(&d2).then(e.1.cmp(&i)).is_lt();
            if best.len() < k || best.last().is_some_and(|l| !worse(l)) {
                let at = best.partition_point(worse);
                best.insert(at, (d2, i));
                best.truncate(k);
            }
        }
        let ax = self.axis[mid] as usize;
        let diff = q[ax] - p[ax];
        let (near, far) = if diff < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.query(near.0, near.1, q, k, keep, best);
        if best.len() < k || best.last().is_some_and(|l| diff * diff <= l.0) {
            self.query(far.0, far.1, q, k, keep, best);
        }
    }
}

/// The `k` nearest points of every point, skipping points with the same `owner`.
pub(super) fn k_nearest(pts: &[Point3], owner: &[u32], k: usize) -> Neighbours {
    let tree = KdTree::build(pts);
    let mut off = Vec::with_capacity(pts.len() + 1);
    let mut ids = Vec::with_capacity(pts.len() * k);
    off.push(0);
    let mut best = Vec::with_capacity(k + 1);
    for (i, q) in pts.iter().enumerate() {
        best.clear();
        let me = owner[i];
        tree.query(0, pts.len(), q, k, &|j| owner[j as usize] != me, &mut best);
        ids.extend(best.iter().map(|e| e.1));
        off.push(ids.len() as u32);
    }
    Neighbours { off, ids }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;

    #[test]
    fn matches_brute_force() {
        let mut s = 7_u64;
        let mut r = move || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<Point3> = (0..300).map(|_| Point3::new(r(), r(), r())).collect();
        let owner: Vec<u32> = (0..300).map(|i| i / 2).collect();
        let nb = k_nearest(&pts, &owner, 8);
        for i in 0..300_u32 {
            let mut all: Vec<(f64, u32)> = (0..300_u32)
                .filter(|&j| owner[j as usize] != owner[i as usize])
                .map(|j| ((pts[j as usize] - pts[i as usize]).norm_squared(), j))
                .collect();
            all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let want: Vec<u32> = all.iter().take(8).map(|e| e.1).collect();
            assert_eq!(nb.of(i), &want[..], "point {i}");
        }
    }
}
