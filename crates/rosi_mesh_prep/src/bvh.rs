//! A small bounding-volume hierarchy for closest-point queries (median split on the longest
//! axis of the centroid box, leaves of up to [`LEAF`] primitives), and the closest-point
//! routines for triangles and segments.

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
        let mut prims: Vec<u32> = (0..u32::try_from(boxes.len()).unwrap_or(u32::MAX)).collect();
        let mut nodes = Vec::with_capacity(2 * boxes.len() / LEAF + 1);
        if !prims.is_empty() {
            build_rec(boxes, &mut prims, 0, &mut nodes);
        }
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

fn build_rec(boxes: &[(Point3, Point3)], prims: &mut [u32], offset: usize, nodes: &mut Vec<Node>) {
    let (mut lo, mut hi) = (
        Point3::from([f64::INFINITY; 3]),
        Point3::from([f64::NEG_INFINITY; 3]),
    );
    let (mut clo, mut chi) = (lo, hi);
    for &i in prims.iter() {
        let (a, b) = &boxes[i as usize];
        lo = lo.inf(a);
        hi = hi.sup(b);
        let c = Point3::from((a.coords + b.coords) * 0.5);
        clo = clo.inf(&c);
        chi = chi.sup(&c);
    }
    let me = nodes.len();
    #[expect(
        clippy::cast_possible_truncation,
        reason = "primitive counts fit in u32"
    )]
    nodes.push(Node {
        lo,
        hi,
        start: offset as u32,
        count: prims.len() as u32,
    });
    if prims.len() <= LEAF {
        return;
    }
    let ext = chi - clo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = prims.len() / 2;
    prims.select_nth_unstable_by(mid, |&a, &b| {
        let ca = boxes[a as usize].0[axis] + boxes[a as usize].1[axis];
        let cb = boxes[b as usize].0[axis] + boxes[b as usize].1[axis];
        ca.total_cmp(&cb).then(a.cmp(&b))
    });
    let (left, right) = prims.split_at_mut(mid);
    build_rec(boxes, left, offset, nodes);
    let r = nodes.len();
    build_rec(boxes, right, offset + mid, nodes);
    #[expect(clippy::cast_possible_truncation, reason = "node counts fit in u32")]
    {
        nodes[me].start = r as u32;
    }
    nodes[me].count = 0;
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
