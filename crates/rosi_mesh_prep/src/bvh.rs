//! A small bounding-volume hierarchy for closest-point queries (primitives in Morton order of
//! their box centres, halved recursively, leaves of up to [`LEAF`] primitives), and the
//! closest-point routines for triangles and segments.

use rayon::prelude::*;
use rosi_core::math::Point3;

const LEAF: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: Point3,
    hi: Point3,
    /// Leaf: first primitive in `prims`; inner: index of the right child (left is next).
    start: u32,
    /// Number of primitives in a leaf, 0 for an inner node.
    count: u32,
}

/// A BVH over primitives given by their boxes.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    prims: Vec<u32>,
}

impl Bvh {
    /// Build over `boxes[i] = (lo, hi)`; primitive ids are the indices.
    pub(crate) fn build(boxes: &[(Point3, Point3)]) -> Self {
        if boxes.is_empty() {
            return Self::default();
        }
        // Primitives in Morton order of their box centres (ties by id), then halved
        // recursively: neighbours in the order are neighbours in space.
        let centre = |(a, b): &(Point3, Point3)| Point3::from((a.coords + b.coords) * 0.5);
        let (mut lo, mut hi) = (
            Point3::from([f64::INFINITY; 3]),
            Point3::from([f64::NEG_INFINITY; 3]),
        );
        for b in boxes {
            let c = centre(b);
            lo = lo.inf(&c);
            hi = hi.sup(&c);
        }
        let ext = hi - lo;
        let scale = ext.map(|e| if e > 0.0 { MORTON_CELLS / e } else { 0.0 });
        let mut order: Vec<(u64, u32)> = boxes
            .par_iter()
            .enumerate()
            .map(|(i, b)| {
                let c = centre(b) - lo;
                #[expect(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "clamped to the 21-bit grid; ids fit in u32"
                )]
                let cell = |k: usize| (c[k] * scale[k]).clamp(0.0, MORTON_CELLS - 1.0) as u64;
                #[expect(clippy::cast_possible_truncation, reason = "ids fit in u32")]
                (morton(cell(0), cell(1), cell(2)), i as u32)
            })
            .collect();
        order.par_sort_unstable();
        let prims: Vec<u32> = order.into_iter().map(|(_, i)| i).collect();
        let mut nodes = Vec::with_capacity(2 * boxes.len() / LEAF + 1);
        build_rec(boxes, &prims, 0, &mut nodes);
        Self { nodes, prims }
    }

    /// The primitive closest to `p` among those `test` accepts. `test(i)` returns the squared
    /// distance from `p` to primitive `i` and the closest point on it, or `None` to skip it.
    pub(crate) fn closest(
        &self,
        p: &Point3,
        mut test: impl FnMut(u32) -> Option<(f64, Point3)>,
    ) -> Option<(u32, f64, Point3)> {
        let mut best: Option<(u32, f64, Point3)> = None;
        let mut best_d = f64::INFINITY;
        if self.nodes.is_empty() {
            return None;
        }
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        stack.push((0, box_dist2(&self.nodes[0], p)));
        while let Some((ni, d)) = stack.pop() {
            if d >= best_d {
                continue;
            }
            let n = &self.nodes[ni as usize];
            if n.count > 0 {
                let s = n.start as usize;
                for &prim in &self.prims[s..s + n.count as usize] {
                    if let Some((d2, q)) = test(prim) {
                        if d2 < best_d {
                            best_d = d2;
                            best = Some((prim, d2, q));
                        }
                    }
                }
            } else {
                let (l, r) = (ni + 1, n.start);
                let (dl, dr) = (
                    box_dist2(&self.nodes[l as usize], p),
                    box_dist2(&self.nodes[r as usize], p),
                );
                // Push the farther child first so the nearer one is visited first.
                if dl <= dr {
                    stack.push((r, dr));
                    stack.push((l, dl));
                } else {
                    stack.push((l, dl));
                    stack.push((r, dr));
                }
            }
        }
        best
    }
}

/// Cells per axis of the Morton grid (21 bits).
const MORTON_CELLS: f64 = 2_097_152.0;

/// The 63-bit Morton code of grid cell (x, y, z), each below 2²¹.
fn morton(x: u64, y: u64, z: u64) -> u64 {
    fn spread(mut v: u64) -> u64 {
        v &= 0x1f_ffff;
        v = (v | v << 32) & 0x1f_0000_0000_ffff;
        v = (v | v << 16) & 0x1f_0000_ff00_00ff;
        v = (v | v << 8) & 0x100f_00f0_0f00_f00f;
        v = (v | v << 4) & 0x10c3_0c30_c30c_30c3;
        v = (v | v << 2) & 0x1249_2492_4924_9249;
        v
    }
    spread(x) | spread(y) << 1 | spread(z) << 2
}

/// Append the subtree over `prims` (which start at `offset` in the tree's primitive list) in
/// pre-order and return its box.
fn build_rec(
    boxes: &[(Point3, Point3)],
    prims: &[u32],
    offset: usize,
    nodes: &mut Vec<Node>,
) -> (Point3, Point3) {
    let me = nodes.len();
    #[expect(
        clippy::cast_possible_truncation,
        reason = "primitive counts fit in u32"
    )]
    nodes.push(Node {
        lo: Point3::origin(),
        hi: Point3::origin(),
        start: offset as u32,
        count: prims.len() as u32,
    });
    let (lo, hi) = if prims.len() <= LEAF {
        let mut lo = Point3::from([f64::INFINITY; 3]);
        let mut hi = Point3::from([f64::NEG_INFINITY; 3]);
        for &i in prims {
            let (a, b) = &boxes[i as usize];
            lo = lo.inf(a);
            hi = hi.sup(b);
        }
        (lo, hi)
    } else {
        let mid = prims.len() / 2;
        let (left, right) = prims.split_at(mid);
        let (llo, lhi) = build_rec(boxes, left, offset, nodes);
        let r = nodes.len();
        let (rlo, rhi) = build_rec(boxes, right, offset + mid, nodes);
        #[expect(clippy::cast_possible_truncation, reason = "node counts fit in u32")]
        {
            nodes[me].start = r as u32;
        }
        nodes[me].count = 0;
        (llo.inf(&rlo), lhi.sup(&rhi))
    };
    nodes[me].lo = lo;
    nodes[me].hi = hi;
    (lo, hi)
}

fn box_dist2(n: &Node, p: &Point3) -> f64 {
    let mut d = 0.0;
    for k in 0..3 {
        let v = if p[k] < n.lo[k] {
            n.lo[k] - p[k]
        } else if p[k] > n.hi[k] {
            p[k] - n.hi[k]
        } else {
            0.0
        };
        d += v * v;
    }
    d
}

/// The box of a triangle or segment.
pub(crate) fn bounds(pts: &[Point3]) -> (Point3, Point3) {
    let mut lo = pts[0];
    let mut hi = pts[0];
    for p in &pts[1..] {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

pub(crate) use rosi_core::geom::{closest_on_segment, closest_on_triangle};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_regions() {
        let (a, b, c) = (
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        );
        let q = closest_on_triangle(&Point3::new(0.2, 0.2, 3.0), &a, &b, &c);
        assert!((q - Point3::new(0.2, 0.2, 0.0)).norm() < 1e-15);
        let q = closest_on_triangle(&Point3::new(-1.0, -1.0, 0.0), &a, &b, &c);
        assert_eq!(q, a);
        let q = closest_on_triangle(&Point3::new(1.0, 1.0, 0.0), &a, &b, &c);
        assert!((q - Point3::new(0.5, 0.5, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn morton_codes_interleave_x_y_z() {
        assert_eq!(morton(1, 0, 0), 1);
        assert_eq!(morton(0, 1, 0), 2);
        assert_eq!(morton(0, 0, 1), 4);
        assert_eq!(morton(3, 0, 0), 0b1001);
        let top = (1 << 21) - 1;
        assert_eq!(morton(top, top, top), (1 << 63) - 1);
    }

    #[test]
    fn closest_triangle_matches_brute_force_on_a_soup() {
        // Deterministic pseudo-random triangles and query points in a flat box (one axis
        // much shorter, as on a sheet).
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut tris = Vec::new();
        for _ in 0..500 {
            let c = Point3::new(rnd(), rnd(), 0.05 * rnd());
            let mut corner = || c + rosi_core::math::Vector3::new(rnd(), rnd(), rnd()) * 0.08;
            tris.push([corner(), corner(), corner()]);
        }
        let boxes: Vec<_> = tris.iter().map(|t| bounds(t)).collect();
        let bvh = Bvh::build(&boxes);
        for _ in 0..300 {
            let p = Point3::new(1.2 * rnd() - 0.1, 1.2 * rnd() - 0.1, 0.3 * rnd() - 0.1);
            let d2 = |i: usize| {
                let [a, b, c] = &tris[i];
                (closest_on_triangle(&p, a, b, c) - p).norm_squared()
            };
            let brute = (0..tris.len()).map(d2).fold(f64::INFINITY, f64::min);
            let (i, got, _) = bvh
                .closest(&p, |i| {
                    let [a, b, c] = &tris[i as usize];
                    let q = closest_on_triangle(&p, a, b, c);
                    Some(((q - p).norm_squared(), q))
                })
                .unwrap();
            assert_eq!(got, brute);
            assert_eq!(d2(i as usize), brute);
        }
    }

    #[test]
    fn bvh_matches_brute_force() {
        // A line of unit segments along x; the closest to (k + 0.3, 1, 0) is segment k.
        let pts: Vec<Point3> = (0..=40)
            .map(|i| Point3::new(f64::from(i), 0.0, 0.0))
            .collect();
        let boxes: Vec<_> = pts.windows(2).map(bounds).collect();
        let bvh = Bvh::build(&boxes);
        for k in 0..40 {
            let p = Point3::new(f64::from(k) + 0.3, 1.0, 0.0);
            let hit = bvh.closest(&p, |i| {
                let q = closest_on_segment(&p, &pts[i as usize], &pts[i as usize + 1]);
                Some(((q - p).norm_squared(), q))
            });
            let (i, d2, _) = hit.unwrap();
            assert_eq!(i, k);
            assert!((d2 - 1.0).abs() < 1e-12);
        }
    }
}
