use rosi_core::mesh::MeshStats;

use crate::fixtures::{grid, sphere};

#[test]
fn sphere_stats() {
    let m = sphere(4);
    let s = MeshStats::compute(&m);
    assert_eq!(s.triangles, 8 * 256);
    assert_eq!(s.vertices, 1026);
    assert!(s.closed);
    assert_eq!(s.boundary_loops, 0);
    assert_eq!(s.components, 1);
    // Area and volume converge to the unit sphere's from below.
    assert!((s.area_m2 - 4.0 * std::f64::consts::PI).abs() / (4.0 * std::f64::consts::PI) < 0.02);
    assert!(s.signed_volume_m3 > 0.97 * 4.0 / 3.0 * std::f64::consts::PI);
    // Octahedron subdivision: six valence-4 vertices, the rest valence 6.
    assert_eq!(s.valence.min, 4);
    assert_eq!(s.valence.max, 6);
    let mean = (6.0 * 4.0 + 1020.0 * 6.0) / 1026.0;
    assert!((s.valence.mean - mean).abs() < 1e-12);
    assert!(s.quality.median > 0.45 && s.quality.median <= 0.5);
}

#[test]
fn grid_stats() {
    let s = MeshStats::compute(&grid(4));
    assert_eq!(s.triangles, 32);
    assert_eq!(s.vertices, 25);
    assert_eq!(s.edges, 4 * 5 * 2 + 16);
    assert_eq!(s.boundary_loops, 1);
    assert_eq!(s.boundary_edges, 16);
    assert!(!s.closed);
    assert!((s.area_m2 - 16.0).abs() < 1e-12);
    // Right isoceles triangles everywhere.
    assert!((s.quality.min - (2f64.sqrt() - 1.0)).abs() < 1e-12);
    assert!((s.quality.median - (2f64.sqrt() - 1.0)).abs() < 1e-12);
    let b = s.bounding_box.unwrap();
    assert_eq!(b.max.x, 4.0);
}
