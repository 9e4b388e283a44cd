//! Shared helpers of the mesh format tests.

use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;

/// A closed octahedron with half-diagonal `r` metres (6 vertices, 8 faces, outward).
pub fn octahedron(r: f64) -> TriMesh {
    let p = vec![
        Point3::new(r, 0.0, 0.0),
        Point3::new(-r, 0.0, 0.0),
        Point3::new(0.0, r, 0.0),
        Point3::new(0.0, -r, 0.0),
        Point3::new(0.0, 0.0, r),
        Point3::new(0.0, 0.0, -r),
    ];
    let f = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    TriMesh::from_arrays(p, f).expect("valid octahedron")
}

/// An irregular closed mesh with non-round coordinates: an octahedron, jittered.
pub fn jittered_octahedron() -> TriMesh {
    let mut m = octahedron(0.1234567);
    m.transform(
        |p| Point3::new(p.x * 1.1 + 0.0123, p.y * 0.97 - 0.2, p.z + 1.0 / 3.0),
        |n| *n,
    );
    m
}

/// Assert two meshes have the same faces and positions within `tol` metres.
pub fn assert_same_mesh(a: &TriMesh, b: &TriMesh, tol: f64) {
    assert_eq!(a.face_count(), b.face_count(), "face count");
    assert_eq!(a.vertex_count(), b.vertex_count(), "vertex count");
    assert_eq!(a.faces(), b.faces(), "faces");
    for (i, (p, q)) in a.positions().iter().zip(b.positions()).enumerate() {
        assert!((p - q).norm() <= tol, "vertex {i}: {p} vs {q}");
    }
}

/// Assert two meshes have the same triangles (as corner positions), in order, within `tol`.
pub fn assert_same_triangles(a: &TriMesh, b: &TriMesh, tol: f64) {
    assert_eq!(a.face_count(), b.face_count(), "face count");
    for f in a.face_ids() {
        let (ta, tb) = (a.triangle(f), b.triangle(f));
        for k in 0..3 {
            assert!(
                (ta[k] - tb[k]).norm() <= tol,
                "face {f} corner {k}: {} vs {}",
                ta[k],
                tb[k]
            );
        }
    }
}
