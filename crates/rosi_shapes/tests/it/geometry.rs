//! Volume, area, bounding box and triangle shape against the analytic figures.

use rosi_shapes::ShapeKind;

use crate::analytic;
use crate::{shape, TARGETS};

/// Relative tolerance for area and volume at `target` triangles (chords of curved surfaces).
fn tolerance(target: usize) -> f64 {
    if target < 1_000 {
        // A torus tube of ten chords at 500 triangles holds 6.4 % less volume.
        0.07
    } else if target < 10_000 {
        0.02
    } else {
        0.005
    }
}

/// The volume between the surface and z = 0 (the divergence of (0, 0, z)); for a closed shell
/// this is its volume.
fn z_volume(m: &rosi_core::mesh::TriMesh) -> f64 {
    m.face_ids()
        .map(|f| {
            let [a, b, c] = m.triangle(f);
            let nz = m.face_normal_scaled(f).z / 2.0;
            nz * (a.z + b.z + c.z) / 3.0
        })
        .sum()
}

#[test]
fn volume_matches_the_analytic_volume() {
    for kind in ShapeKind::ALL {
        let exact = analytic::volume(kind);
        for t in TARGETS {
            let m = shape(kind, t);
            let v = if kind.is_closed() {
                m.signed_volume()
            } else {
                z_volume(&m)
            };
            let rel = (v - exact) / exact;
            assert!(
                rel.abs() < tolerance(t),
                "{kind} at {t}: volume {v} vs {exact} ({rel:+.4})"
            );
            if kind.is_closed() {
                assert!((z_volume(&m) - v).abs() < 1e-9 * exact.max(1.0), "{kind}");
            }
        }
    }
}

#[test]
fn area_matches_the_analytic_area() {
    for kind in ShapeKind::ALL {
        let exact = analytic::area(kind);
        for t in TARGETS {
            let a = shape(kind, t).area();
            let rel = (a - exact) / exact;
            assert!(
                rel.abs() < tolerance(t),
                "{kind} at {t}: area {a} vs {exact} ({rel:+.4})"
            );
        }
    }
}

#[test]
fn bounding_box_as_specified() {
    for kind in ShapeKind::ALL {
        let (lo, hi) = analytic::bbox(kind);
        for t in TARGETS {
            let b = shape(kind, t).bounding_box().expect("not empty");
            let size = hi[0] - lo[0];
            let tol = tolerance(t) * size;
            for (i, (&l, &h)) in lo.iter().zip(&hi).enumerate() {
                assert!(
                    (b.min[i] - l).abs() <= tol,
                    "{kind} at {t}: min[{i}] {} vs {l}",
                    b.min[i]
                );
                assert!(
                    (b.max[i] - h).abs() <= tol,
                    "{kind} at {t}: max[{i}] {} vs {h}",
                    b.max[i]
                );
            }
            assert!(
                b.min.z.abs() < 1e-12,
                "{kind}: lowest point at z = 0, got {}",
                b.min.z
            );
            // Centred in x and y.
            assert!(
                (b.min.x + b.max.x).abs() <= tol && (b.min.y + b.max.y).abs() <= tol,
                "{kind}"
            );
        }
    }
}

/// 2·inradius / circumradius: 1 for an equilateral triangle, 0 for a degenerate one.
fn quality(m: &rosi_core::mesh::TriMesh, f: rosi_core::FaceId) -> f64 {
    let [a, b, c] = m.triangle(f);
    let (la, lb, lc) = ((b - c).norm(), (c - a).norm(), (a - b).norm());
    let s = (la + lb + lc) / 2.0;
    let area = m.face_area(f);
    let r_in = area / s;
    let r_circ = la * lb * lc / (4.0 * area);
    2.0 * r_in / r_circ
}

#[test]
fn triangles_are_well_shaped() {
    for kind in ShapeKind::ALL {
        for t in [2_000, 20_000, 100_000] {
            let m = shape(kind, t);
            let mut q: Vec<f64> = m.face_ids().map(|f| quality(&m, f)).collect();
            q.sort_by(f64::total_cmp);
            let p05 = q[q.len() / 20];
            let median = q[q.len() / 2];
            let min = q[0];
            // The cube and plate grids are right isosceles triangles (0.83).
            assert!(median > 0.8, "{kind} at {t}: median quality {median}");
            assert!(p05 > 0.6, "{kind} at {t}: 5th percentile quality {p05}");
            let floor = if kind == ShapeKind::Bowl && t < 20_000 {
                0.1
            } else {
                0.3
            };
            assert!(min > floor, "{kind} at {t}: worst quality {min}");
        }
    }
}
