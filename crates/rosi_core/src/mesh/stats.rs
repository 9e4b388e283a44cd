//! Mesh statistics: the figures of `rosi3d mesh-stats`, including the original RoSi3D quality
//! measures (vertex valence and the inradius/circumradius ratio, 0.5 for an equilateral triangle).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Topology, TriMesh};
use crate::math::{Aabb, Point3};
use crate::FaceId;

/// Vertex valence statistics over the vertices used by at least one face.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ValenceStats {
    /// Mean valence.
    pub mean: f64,
    /// Smallest valence.
    pub min: u32,
    /// Largest valence.
    pub max: u32,
    /// Population variance of the valence.
    pub variance: f64,
}

/// Triangle quality: the ratio inradius / circumradius (0 for a degenerate triangle, 0.5 for an
/// equilateral one). Percentiles interpolate linearly between order statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct QualityStats {
    /// Smallest ratio.
    pub min: f64,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub median: f64,
    /// Mean.
    pub mean: f64,
}

/// Edge length statistics (metres).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EdgeLengthStats {
    /// Shortest edge.
    pub min: f64,
    /// Mean edge length.
    pub mean: f64,
    /// Longest edge.
    pub max: f64,
}

/// Counts and quality figures of a mesh (SI units).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshStats {
    /// Number of triangles.
    pub triangles: usize,
    /// Number of vertices used by at least one face.
    pub vertices: usize,
    /// Vertices no face uses.
    pub unreferenced_vertices: usize,
    /// Number of undirected edges.
    pub edges: usize,
    /// Surface area (m²).
    pub area_m2: f64,
    /// Signed volume (m³); meaningful for closed meshes.
    pub signed_volume_m3: f64,
    /// Bounding box of the used vertices (`None` for an empty mesh).
    pub bounding_box: Option<Aabb>,
    /// Edge-connected components.
    pub components: usize,
    /// Boundary loops.
    pub boundary_loops: usize,
    /// Boundary edges (one face).
    pub boundary_edges: usize,
    /// Edges with more than two faces.
    pub non_manifold_edges: usize,
    /// Non-manifold vertices (bow-ties or on non-manifold edges).
    pub non_manifold_vertices: usize,
    /// Whether every edge has exactly two faces (a closed surface).
    pub closed: bool,
    /// Degenerate faces (repeated vertex or zero area).
    pub degenerate_faces: usize,
    /// Feature edges marked on the mesh.
    pub feature_edges: usize,
    /// Vertex valence.
    pub valence: ValenceStats,
    /// Inradius / circumradius ratio.
    pub quality: QualityStats,
    /// Edge lengths.
    pub edge_length: EdgeLengthStats,
}

impl MeshStats {
    /// Compute the statistics of `mesh`.
    #[must_use]
    pub fn compute(mesh: &TriMesh) -> Self {
        let topo = Topology::build(mesh);
        Self::compute_with(mesh, &topo)
    }

    /// Compute the statistics with an already built topology.
    #[must_use]
    pub fn compute_with(mesh: &TriMesh, topo: &Topology) -> Self {
        let mut used = vec![false; mesh.vertex_count()];
        for f in mesh.faces() {
            for v in f {
                used[v.idx()] = true;
            }
        }
        let vertices = used.iter().filter(|u| **u).count();
        let bounding_box = Aabb::from_points(
            mesh.positions()
                .iter()
                .zip(&used)
                .filter(|(_, u)| **u)
                .map(|(p, _)| p),
        );
        let boundary_edges = topo.boundary_edges().len();
        let non_manifold_edges = topo.non_manifold_edges().len();

        let val = topo.valences();
        let used_val: Vec<f64> = val
            .iter()
            .zip(&used)
            .filter(|(_, u)| **u)
            .map(|(v, _)| f64::from(*v))
            .collect();
        let valence = if used_val.is_empty() {
            ValenceStats::default()
        } else {
            let n = used_val.len() as f64;
            let mean = used_val.iter().sum::<f64>() / n;
            let variance = used_val.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
            let (mut min, mut max) = (u32::MAX, 0);
            for (v, u) in val.iter().zip(&used) {
                if *u {
                    min = min.min(*v);
                    max = max.max(*v);
                }
            }
            ValenceStats {
                mean,
                min,
                max,
                variance,
            }
        };

        // One pass over the faces for everything measured per face: quality, area, volume
        // term, degeneracy (the sums run in face order, as TriMesh::area and signed_volume).
        let per_face: Vec<(f64, f64, f64, bool)> = mesh
            .faces()
            .par_iter()
            .map(|f| {
                let [p, q, r] = f.map(|v| mesh.positions()[v.idx()]);
                let n = (q - p).cross(&(r - p));
                let [a, b, c] = *f;
                let degenerate = a == b || b == c || a == c || n.norm_squared() == 0.0;
                (
                    ratio_of(&p, &q, &r),
                    0.5 * n.norm(),
                    p.coords.dot(&q.coords.cross(&r.coords)),
                    degenerate,
                )
            })
            .collect();
        let degenerate_faces = per_face.iter().filter(|x| x.3).count();
        let area_m2: f64 = per_face.iter().map(|x| x.1).sum();
        let signed_volume_m3 = per_face.iter().map(|x| x.2).sum::<f64>() / 6.0;
        let mut ratios: Vec<f64> = per_face.iter().map(|x| x.0).collect();
        drop(per_face);
        let quality = if ratios.is_empty() {
            QualityStats::default()
        } else {
            let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
            QualityStats {
                min: ratios.iter().copied().fold(f64::INFINITY, f64::min),
                p5: percentile(&mut ratios, 0.05),
                median: percentile(&mut ratios, 0.5),
                mean,
            }
        };

        let lengths: Vec<f64> = topo
            .edges()
            .iter()
            .map(|e| (mesh.position(e.b) - mesh.position(e.a)).norm())
            .collect();
        let edge_length = if lengths.is_empty() {
            EdgeLengthStats::default()
        } else {
            EdgeLengthStats {
                min: lengths.iter().copied().fold(f64::INFINITY, f64::min),
                mean: lengths.iter().sum::<f64>() / lengths.len() as f64,
                max: lengths.iter().copied().fold(0.0, f64::max),
            }
        };

        Self {
            triangles: mesh.face_count(),
            vertices,
            unreferenced_vertices: mesh.vertex_count() - vertices,
            edges: topo.edge_count(),
            area_m2,
            signed_volume_m3,
            bounding_box,
            components: topo.components().1,
            boundary_loops: topo.boundary_loops().len(),
            boundary_edges,
            non_manifold_edges,
            non_manifold_vertices: topo.non_manifold_vertices().len(),
            closed: mesh.face_count() > 0 && boundary_edges == 0 && non_manifold_edges == 0,
            degenerate_faces,
            feature_edges: mesh.feature_edges().len(),
            valence,
            quality,
            edge_length,
        }
    }
}

/// The inradius / circumradius ratio of face `f` (0.5 equilateral, 0 degenerate).
#[must_use]
pub fn radius_ratio(mesh: &TriMesh, f: FaceId) -> f64 {
    let [p, q, r] = mesh.triangle(f);
    ratio_of(&p, &q, &r)
}

/// [`radius_ratio`] of the triangle pqr.
fn ratio_of(p: &Point3, q: &Point3, r: &Point3) -> f64 {
    let (a, b, c) = ((q - r).norm(), (r - p).norm(), (p - q).norm());
    let s = 0.5 * (a + b + c);
    // Heron's product, clamped at 0 against round-off: (s-a)(s-b)(s-c) = r² s.
    let prod = ((s - a) * (s - b) * (s - c)).max(0.0);
    let abc = a * b * c;
    if abc <= 0.0 || s <= 0.0 {
        return 0.0;
    }
    // r = sqrt(prod / s), R = abc / (4 A), A = sqrt(s prod) ⇒ r/R = 4 prod / abc.
    (4.0 * prod / abc).clamp(0.0, 0.5)
}

/// Linear-interpolation percentile (as numpy's default) of non-empty `data`, `q` in [0, 1]:
/// the two order statistics around it by selection (the data are reordered), not a sort.
fn percentile(data: &mut [f64], q: f64) -> f64 {
    let pos = q * (data.len() - 1) as f64;
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "0 ≤ pos < len"
    )]
    let lo = pos.floor() as usize;
    let (_, &mut at_lo, above) = data.select_nth_unstable_by(lo, f64::total_cmp);
    let at_hi = above.iter().copied().fold(f64::INFINITY, f64::min);
    let t = pos - lo as f64;
    if t > 0.0 && at_hi.is_finite() {
        at_lo + (at_hi - at_lo) * t
    } else {
        at_lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point3;

    #[test]
    fn equilateral_ratio_is_one_half() {
        let h = 3f64.sqrt() / 2.0;
        let m = TriMesh::from_arrays(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.5, h, 0.0),
            ],
            vec![[0, 1, 2]],
        )
        .unwrap();
        assert!((radius_ratio(&m, FaceId(0)) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn right_isoceles_ratio() {
        // r = (2 - √2)/2 · leg, R = hypotenuse / 2 → r/R = √2 - 1.
        let m = TriMesh::from_arrays(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2]],
        )
        .unwrap();
        assert!((radius_ratio(&m, FaceId(0)) - (2f64.sqrt() - 1.0)).abs() < 1e-12);
    }

    #[test]
    fn percentile_matches_numpy_linear() {
        let mut d = [10.0, 2.0, 4.0, 1.0, 3.0];
        assert_eq!(percentile(&mut d, 0.5), 3.0);
        // numpy.percentile([1,2,3,4,10], 5) = 1.2, 90 → 7.6, 100 → 10
        assert!((percentile(&mut d, 0.05) - 1.2).abs() < 1e-12);
        assert!((percentile(&mut d, 0.9) - 7.6).abs() < 1e-12);
        assert_eq!(percentile(&mut d, 1.0), 10.0);
        assert_eq!(percentile(&mut [5.0], 0.05), 5.0);
    }
}
