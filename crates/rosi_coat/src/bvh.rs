//! A small bounding-volume hierarchy over the part's triangles for occlusion tests (segment
//! any-hit). Built by median splits along the longest axis of the centroid box; leaves hold up
//! to four triangles. Only ray casts are needed here, so no general collision library is pulled in.

use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::TriMesh;

const LEAF: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    min: [f64; 3],
    max: [f64; 3],
    /// Leaf: first triangle index in `order`; inner: index of the right child (left is next).
    start_or_right: u32,
    /// Leaf: triangle count (> 0); inner: 0.
    count: u32,
}

/// The triangles of a mesh in a BVH.
#[derive(Clone, Debug, Default)]
pub struct TriangleBvh {
    nodes: Vec<Node>,
    /// Triangle vertices in leaf order.
    tris: Vec<[Point3; 3]>,
    /// The face index of each entry of `tris`.
    face: Vec<u32>,
}

impl TriangleBvh {
    /// Build the hierarchy over every face of `mesh`.
    #[must_use]
    pub fn build(mesh: &TriMesh) -> Self {
        let n = mesh.face_count();
        if n == 0 {
            return Self::default();
        }
        let tris: Vec<[Point3; 3]> = mesh.face_ids().map(|f| mesh.triangle(f)).collect();
        let centroids: Vec<Point3> = tris
            .iter()
            .map(|t| Point3::from((t[0].coords + t[1].coords + t[2].coords) / 3.0))
            .collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut nodes = Vec::with_capacity(2 * n / LEAF + 1);
        build_rec(&tris, &centroids, &mut order, 0, n, &mut nodes);
        Self {
            nodes,
            tris: order.iter().map(|&i| tris[i as usize]).collect(),
            face: order,
        }
    }

    /// Whether the open segment from `a` to `b` hits any triangle other than face `skip`
    /// (hits within `eps` of either end are ignored).
    #[must_use]
    pub fn segment_hits(&self, a: &Point3, b: &Point3, skip: Option<u32>, eps: f64) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let d = b - a;
        let len = d.norm();
        if len <= 2.0 * eps {
            return false;
        }
        let dir = d / len;
        let inv = [1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z];
        let (t0, t1) = (eps, len - eps);
        let mut stack = [0_u32; 64];
        let mut sp = 1;
        stack[0] = 0;
        while sp > 0 {
            sp -= 1;
            let idx = stack[sp];
            let node = &self.nodes[idx as usize];
            if !slab(node, a, &inv, t0, t1) {
                continue;
            }
            if node.count > 0 {
                let s = node.start_or_right as usize;
                for i in s..s + node.count as usize {
                    if Some(self.face[i]) == skip {
                        continue;
                    }
                    if let Some(t) = ray_triangle(a, &dir, &self.tris[i]) {
                        if t > t0 && t < t1 {
                            return true;
                        }
                    }
                }
            } else if sp + 2 <= stack.len() {
                // The left child is stored right after its parent.
                stack[sp] = node.start_or_right;
                stack[sp + 1] = idx + 1;
                sp += 2;
            }
        }
        false
    }
}

fn build_rec(
    tris: &[[Point3; 3]],
    centroids: &[Point3],
    order: &mut [u32],
    start: usize,
    end: usize,
    nodes: &mut Vec<Node>,
) -> u32 {
    let me = nodes.len();
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    let mut cmin = [f64::INFINITY; 3];
    let mut cmax = [f64::NEG_INFINITY; 3];
    for &i in &order[start..end] {
        for p in &tris[i as usize] {
            for k in 0..3 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }
        let c = &centroids[i as usize];
        for k in 0..3 {
            cmin[k] = cmin[k].min(c[k]);
            cmax[k] = cmax[k].max(c[k]);
        }
    }
    nodes.push(Node {
        min,
        max,
        start_or_right: start as u32,
        count: (end - start) as u32,
    });
    if end - start <= LEAF {
        return me as u32;
    }
    let axis = (0..3)
        .max_by(|&a, &b| (cmax[a] - cmin[a]).total_cmp(&(cmax[b] - cmin[b])))
        .unwrap_or(0);
    let mid = (start + end) / 2;
    order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
        centroids[a as usize][axis]
            .total_cmp(&centroids[b as usize][axis])
            .then(a.cmp(&b))
    });
    let _left = build_rec(tris, centroids, order, start, mid, nodes);
    let right = build_rec(tris, centroids, order, mid, end, nodes);
    nodes[me].start_or_right = right;
    nodes[me].count = 0;
    me as u32
}

#[inline]
fn slab(n: &Node, o: &Point3, inv: &[f64; 3], mut t0: f64, mut t1: f64) -> bool {
    for k in 0..3 {
        let a = (n.min[k] - o[k]) * inv[k];
        let b = (n.max[k] - o[k]) * inv[k];
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        // NaN (0·∞ when the ray lies in a slab plane) keeps the old bound.
        if lo > t0 {
            t0 = lo;
        }
        if hi < t1 {
            t1 = hi;
        }
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Möller–Trumbore; the ray parameter of a hit (either side of the triangle).
#[inline]
fn ray_triangle(o: &Point3, d: &Vector3, t: &[Point3; 3]) -> Option<f64> {
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let p = d.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() < 1e-18 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - t[0];
    let u = s.dot(&p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let v = d.dot(&q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(&q) * inv)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use rosi_shapes::{generate, ShapeKind, ShapeOptions};

    fn brute(mesh: &TriMesh, a: &Point3, b: &Point3, eps: f64) -> bool {
        let d = b - a;
        let len = d.norm();
        let dir = d / len;
        mesh.face_ids().any(|f| {
            ray_triangle(a, &dir, &mesh.triangle(f)).is_some_and(|t| t > eps && t < len - eps)
        })
    }

    #[test]
    fn matches_brute_force_on_a_torus() {
        let mesh = generate(
            ShapeKind::Torus,
            &ShapeOptions::default().with_target_triangles(3000),
        );
        let bvh = TriangleBvh::build(&mesh);
        let bb = mesh.bounding_box().unwrap();
        let c = bb.center();
        let ext = bb.extent();
        // Deterministic pseudo-random segments through the box.
        let mut s = 12_345_u64;
        let mut rnd = || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            ((s >> 11) as f64 / (1_u64 << 53) as f64) - 0.5
        };
        let mut hits = 0;
        for _ in 0..2000 {
            let a = c + Vector3::new(
                rnd() * ext.x * 1.5,
                rnd() * ext.y * 1.5,
                rnd() * ext.z * 1.5,
            );
            let b = c + Vector3::new(
                rnd() * ext.x * 1.5,
                rnd() * ext.y * 1.5,
                rnd() * ext.z * 1.5,
            );
            let want = brute(&mesh, &a, &b, 1e-9);
            assert_eq!(bvh.segment_hits(&a, &b, None, 1e-9), want, "{a} {b}");
            hits += usize::from(want);
        }
        assert!(hits > 200 && hits < 1900, "{hits}");
    }
}
