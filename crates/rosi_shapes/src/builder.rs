//! A small indexed-mesh builder shared by all shapes, and the "zipper" that stitches two chains
//! of vertices into a strip of triangles.

use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;
use rosi_core::{CadFaceId, VertexId};

/// Positions, triangles, per-triangle CAD face ids and feature edges under construction.
#[derive(Debug, Default)]
pub(crate) struct Builder {
    positions: Vec<Point3>,
    faces: Vec<[VertexId; 3]>,
    cad: Vec<CadFaceId>,
    features: Vec<(u32, u32)>,
}

impl Builder {
    /// An empty builder with room for about `faces` triangles.
    pub(crate) fn with_capacity(faces: usize) -> Self {
        Self {
            positions: Vec::with_capacity(faces / 2 + 16),
            faces: Vec::with_capacity(faces),
            cad: Vec::with_capacity(faces),
            features: Vec::new(),
        }
    }

    /// Add a vertex, returning its index.
    pub(crate) fn vertex(&mut self, p: Point3) -> u32 {
        let i = u32::try_from(self.positions.len()).expect("shape exceeds u32 vertices (bug)");
        self.positions.push(p);
        i
    }

    /// Add the triangle `a, b, c` (counter-clockwise seen from outside) on CAD face `cad`.
    pub(crate) fn tri(&mut self, a: u32, b: u32, c: u32, cad: u32) {
        debug_assert!(
            a != b && b != c && a != c,
            "degenerate triangle {a} {b} {c}"
        );
        self.faces.push([VertexId(a), VertexId(b), VertexId(c)]);
        self.cad.push(CadFaceId(cad));
    }

    /// Add the quad `v00, v10, v11, v01` (counter-clockwise seen from outside) as two triangles;
    /// `alt` picks the other diagonal (alternating diagonals avoid a directional bias).
    pub(crate) fn quad(&mut self, v: [u32; 4], alt: bool, cad: u32) {
        let [v00, v10, v11, v01] = v;
        if alt {
            self.tri(v00, v10, v01, cad);
            self.tri(v10, v11, v01, cad);
        } else {
            self.tri(v00, v10, v11, cad);
            self.tri(v00, v11, v01, cad);
        }
    }

    /// Mark the edge `a`–`b` as a feature edge.
    pub(crate) fn feature(&mut self, a: u32, b: u32) {
        self.features.push((a, b));
    }

    /// Number of triangles so far.
    #[cfg(test)]
    pub(crate) fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// The finished mesh with CAD face ids and feature edges.
    pub(crate) fn finish(self) -> TriMesh {
        let n = self.faces.len();
        let mut mesh = TriMesh::new_unchecked(self.positions, self.faces);
        mesh.set_cad_faces(Some(self.cad))
            .expect("one CAD face id per triangle (bug)");
        debug_assert_eq!(mesh.face_count(), n);
        for (a, b) in self.features {
            mesh.set_feature_edge(VertexId(a), VertexId(b), true);
        }
        mesh
    }
}

/// One side of a zipper strip: a chain of `len` vertices with increasing parameters.
pub(crate) trait Chain {
    /// Number of steps along the chain (edges to walk).
    fn steps(&self) -> usize;
    /// The vertex at step `k` (`0..=steps()`).
    fn id(&self, k: usize) -> u32;
    /// The (unwrapped, increasing) parameter at step `k`.
    fn param(&self, k: usize) -> f64;
}

/// Stitch chain `a` to chain `b` with `a.steps() + b.steps()` triangles. Walking along the
/// chains, the triangles are oriented with normal `(along the chain) × (from a to b)`.
pub(crate) fn zip(bld: &mut Builder, a: &impl Chain, b: &impl Chain, cad: u32) {
    let (sa, sb) = (a.steps(), b.steps());
    let (mut i, mut j) = (0, 0);
    while i < sa || j < sb {
        let advance_a = if i == sa {
            false
        } else if j == sb {
            true
        } else {
            // Advance the side whose next edge midpoint comes first: keeps the diagonals short.
            a.param(i) + a.param(i + 1) <= b.param(j) + b.param(j + 1)
        };
        if advance_a {
            bld.tri(a.id(i), a.id(i + 1), b.id(j), cad);
            i += 1;
        } else {
            bld.tri(a.id(i), b.id(j + 1), b.id(j), cad);
            j += 1;
        }
    }
}

/// A closed ring of `n` vertices `first..first + n` at angles `phase + 2π i / n`, or a single
/// point (`n == 1`, e.g. on the axis of a surface of revolution).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ring {
    pub(crate) first: u32,
    pub(crate) n: u32,
    pub(crate) phase: f64,
}

/// A [`Ring`] walked once around from step `start` (an unwrapped index, may be negative).
pub(crate) struct RingWalk {
    ring: Ring,
    start: i64,
}

impl RingWalk {
    /// Walk `ring` starting at the vertex nearest to angle `angle`.
    pub(crate) fn near(ring: Ring, angle: f64) -> Self {
        let n = f64::from(ring.n);
        #[expect(
            clippy::cast_possible_truncation,
            reason = "a small rounded ring index"
        )]
        let start = ((angle - ring.phase) * n / std::f64::consts::TAU).round() as i64;
        Self { ring, start }
    }
}

impl Chain for RingWalk {
    fn steps(&self) -> usize {
        if self.ring.n == 1 {
            0
        } else {
            self.ring.n as usize
        }
    }

    fn id(&self, k: usize) -> u32 {
        let n = i64::from(self.ring.n);
        #[expect(clippy::cast_possible_wrap, reason = "k ≤ n < 2³²")]
        let i = (self.start + k as i64).rem_euclid(n);
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "0 ≤ i < n"
        )]
        let i = i as u32;
        self.ring.first + i
    }

    fn param(&self, k: usize) -> f64 {
        #[expect(clippy::cast_precision_loss, reason = "ring indices are far below 2⁵²")]
        let i = (self.start + k as i64) as f64;
        self.ring.phase + std::f64::consts::TAU * i / f64::from(self.ring.n)
    }
}

/// An open chain of explicit vertex ids and parameters (same length, parameters increasing).
pub(crate) struct OpenChain<'a> {
    pub(crate) ids: &'a [u32],
    pub(crate) params: &'a [f64],
}

impl Chain for OpenChain<'_> {
    fn steps(&self) -> usize {
        self.ids.len().saturating_sub(1)
    }

    fn id(&self, k: usize) -> u32 {
        self.ids[k]
    }

    fn param(&self, k: usize) -> f64 {
        self.params[k]
    }
}

/// Pick the spacing `h` whose triangle count (by `count`, decreasing in `h`) is closest to
/// `target`, starting from the guess `h0` (deterministic fixed-point iteration on `count ∝ h⁻²`).
pub(crate) fn choose_spacing(target: usize, h0: f64, count: impl Fn(f64) -> usize) -> f64 {
    #[expect(
        clippy::cast_precision_loss,
        reason = "triangle counts are far below 2⁵²"
    )]
    let t = target as f64;
    let mut h = h0;
    let mut best = (f64::INFINITY, h0);
    for _ in 0..12 {
        #[expect(
            clippy::cast_precision_loss,
            reason = "triangle counts are far below 2⁵²"
        )]
        let c = count(h).max(1) as f64;
        let err = (c / t).ln().abs();
        if err < best.0 {
            best = (err, h);
        }
        if err < 0.005 {
            break;
        }
        h *= (c / t).sqrt();
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zip_of_two_equal_rings_gives_2n_triangles() {
        let mut b = Builder::default();
        for i in 0..16 {
            b.vertex(Point3::new(f64::from(i), 0.0, 0.0));
        }
        let ra = Ring {
            first: 0,
            n: 8,
            phase: 0.0,
        };
        let rb = Ring {
            first: 8,
            n: 8,
            phase: 0.3,
        };
        zip(
            &mut b,
            &RingWalk::near(ra, 0.0),
            &RingWalk::near(rb, 0.0),
            0,
        );
        assert_eq!(b.face_count(), 16);
    }

    #[test]
    fn zip_to_a_point_is_a_fan() {
        let mut b = Builder::default();
        for i in 0..7 {
            b.vertex(Point3::new(f64::from(i), 0.0, 0.0));
        }
        let ra = Ring {
            first: 0,
            n: 1,
            phase: 0.0,
        };
        let rb = Ring {
            first: 1,
            n: 6,
            phase: 0.0,
        };
        zip(
            &mut b,
            &RingWalk::near(ra, 0.0),
            &RingWalk::near(rb, 0.0),
            0,
        );
        assert_eq!(b.face_count(), 6);
    }

    #[test]
    fn spacing_search_hits_the_target() {
        let count = |h: f64| {
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "test"
            )]
            let c = (1.0 / (h * h)).round() as usize;
            c
        };
        let h = choose_spacing(10_000, 1.0, count);
        assert!((count(h) as f64 - 10_000.0).abs() < 100.0);
    }
}
