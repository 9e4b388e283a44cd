//! Checks shared by the tests.

use rosi_core::math::Point3;
use rosi_core::mesh::{MeshStats, Topology, TriMesh};

/// Closest point on segment ab to p.
fn seg_dist(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (a + d * t - p).norm()
}

/// The largest distance of a boundary vertex of `out` from the boundary of `input`.
pub fn boundary_deviation(input: &TriMesh, out: &TriMesh) -> f64 {
    let ti = Topology::build(input);
    let segs: Vec<(Point3, Point3)> = ti
        .boundary_edges()
        .iter()
        .map(|&e| {
            let k = ti.edge(e);
            (*input.position(k.a), *input.position(k.b))
        })
        .collect();
    let to = Topology::build(out);
    let mut worst: f64 = 0.0;
    for e in to.boundary_edges() {
        let k = to.edge(e);
        for v in [k.a, k.b] {
            let p = out.position(v);
            let d = segs
                .iter()
                .map(|(a, b)| seg_dist(p, a, b))
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    worst
}

/// Manifold, consistently oriented (every interior edge used once in each direction), no
/// degenerate faces.
pub fn assert_clean(out: &TriMesh, closed: bool) {
    let s = MeshStats::compute(out);
    assert_eq!(s.non_manifold_edges, 0, "non-manifold edges");
    assert_eq!(s.non_manifold_vertices, 0, "non-manifold vertices");
    assert_eq!(s.degenerate_faces, 0, "degenerate faces");
    assert_eq!(s.unreferenced_vertices, 0);
    assert_eq!(s.closed, closed);
    let mut directed: Vec<(u32, u32)> = out
        .faces()
        .iter()
        .flat_map(|f| (0..3).map(move |i| (f[i].0, f[(i + 1) % 3].0)))
        .collect();
    directed.sort_unstable();
    let n = directed.len();
    directed.dedup();
    assert_eq!(
        directed.len(),
        n,
        "a directed edge appears twice: inconsistent orientation"
    );
}
