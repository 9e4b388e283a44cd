//! Generated analytic fixtures (`tests/fixtures`): units, sewing, IGES solids, exact areas and
//! volumes.

use std::f64::consts::PI;
use std::path::PathBuf;

use rosi_cad::{import_path, CadFormat, SurfaceType};

use crate::util::opts;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures")).join(name)
}

struct Case {
    file: &'static str,
    format: CadFormat,
    area_m2: f64,
    volume_m3: f64,
    types: &'static [(SurfaceType, usize)],
    sewn: usize,
}

fn cases() -> Vec<Case> {
    let mm2 = 1e-6;
    let mm3 = 1e-9;
    let (r1, r2, h) = (20.0f64, 10.0f64, 30.0f64);
    let slant = (h * h + (r1 - r2).powi(2)).sqrt();
    vec![
        Case {
            file: "plate_holes_inch.step",
            format: CadFormat::Step,
            area_m2: (2.0 * (6000.0 - 2.0 * PI * 25.0)
                + 2.0 * (1000.0 + 600.0)
                + 2.0 * (2.0 * PI * 5.0 * 10.0))
                * mm2,
            volume_m3: (60_000.0 - 2.0 * PI * 25.0 * 10.0) * mm3,
            types: &[(SurfaceType::Plane, 6), (SurfaceType::Cylinder, 2)],
            sewn: 0,
        },
        Case {
            file: "torus_metre.step",
            format: CadFormat::Step,
            area_m2: 4.0 * PI * PI * 50.0 * 10.0 * mm2,
            volume_m3: 2.0 * PI * PI * 50.0 * 100.0 * mm3,
            types: &[(SurfaceType::Torus, 1)],
            sewn: 0,
        },
        Case {
            file: "frustum_faces.igs",
            format: CadFormat::Iges,
            area_m2: (PI * (r1 * r1 + r2 * r2) + PI * (r1 + r2) * slant) * mm2,
            volume_m3: PI * h / 3.0 * (r1 * r1 + r1 * r2 + r2 * r2) * mm3,
            types: &[(SurfaceType::Plane, 2), (SurfaceType::Revolution, 1)],
            sewn: 1,
        },
        Case {
            file: "sphere_brep.igs",
            format: CadFormat::Iges,
            area_m2: 4.0 * PI * 625.0 * mm2,
            volume_m3: 4.0 / 3.0 * PI * 15_625.0 * mm3,
            types: &[(SurfaceType::Sphere, 1)],
            sewn: 0,
        },
    ]
}

#[test]
fn analytic_fixtures_import_exactly() {
    for c in cases() {
        let cad =
            import_path(&fixture(c.file), &opts()).unwrap_or_else(|e| panic!("{}: {e}", c.file));
        let r = &cad.report;
        assert_eq!(r.format, c.format, "{}", c.file);
        assert_eq!(r.solids, 1, "{}", c.file);
        assert_eq!(r.sewn_solids, c.sewn, "{}", c.file);
        let types: Vec<(SurfaceType, usize)> = r
            .faces_by_surface_type
            .iter()
            .map(|(t, n)| (*t, *n))
            .collect();
        assert_eq!(types, c.types, "{}", c.file);
        // The B-rep itself, in metres whatever the file unit.
        assert!(
            (r.brep_area_m2 / c.area_m2 - 1.0).abs() < 1e-6,
            "{}: B-rep area {}",
            c.file,
            r.brep_area_m2
        );
        assert!(
            (r.brep_volume_m3 / c.volume_m3 - 1.0).abs() < 1e-6,
            "{}: B-rep volume",
            c.file
        );
        // The mesh: area within 0.5 %, outward with the volume within 1 %.
        let m = &cad.mesh;
        assert!(
            (m.area() / c.area_m2 - 1.0).abs() < 5e-3,
            "{}: mesh area {}",
            c.file,
            m.area()
        );
        assert!(
            (m.signed_volume() / c.volume_m3 - 1.0).abs() < 1e-2,
            "{}: mesh volume {}",
            c.file,
            m.signed_volume()
        );
        assert_eq!(r.mesh_components, 1, "{}", c.file);
    }
}

#[test]
fn plate_holes_are_feature_edges_and_normals_point_out() {
    let cad = import_path(&fixture("plate_holes_inch.step"), &opts()).expect("import");
    let m = &cad.mesh;
    // Every hole rim (plane ↔ cylinder at 90°) and every box edge is a feature edge; the
    // cylinder's seam (same face) is not.
    let on_rim = |p: &rosi_core::math::Point3| {
        [0.025, 0.075]
            .iter()
            .any(|&x| ((p.x - x).hypot(p.y - 0.03) - 0.005).abs() < 1e-6)
            && (p.z.abs() < 1e-9 || (p.z - 0.01).abs() < 1e-9)
    };
    let rim: Vec<_> = m
        .feature_edges()
        .iter()
        .filter(|e| on_rim(m.position(e.a)) && on_rim(m.position(e.b)))
        .collect();
    assert!(rim.len() >= 4 * 8, "only {} rim feature edges", rim.len());
    // Hole walls: triangle winding and stored normals point into the hole (out of the material).
    let normals = m.stored_vertex_normals().expect("normals");
    let ids = m.cad_faces().expect("ids");
    let types = &cad.report.face_surface_types;
    let mut checked = 0;
    for (t, id) in ids.iter().enumerate() {
        if types[id.idx()] != SurfaceType::Cylinder {
            continue;
        }
        let f = rosi_core::FaceId::from_idx(t);
        let c = m.face_centroid(f);
        let cx = if c.x < 0.05 { 0.025 } else { 0.075 };
        let radial = rosi_core::math::Vector3::new(c.x - cx, c.y - 0.03, 0.0);
        assert!(
            m.face_normal_scaled(f).dot(&radial) < 0.0,
            "hole wall wound into the material at {c:?}"
        );
        for v in m.face(f) {
            let p = m.position(v);
            let radial = rosi_core::math::Vector3::new(p.x - cx, p.y - 0.03, 0.0);
            assert!(
                normals[v.idx()].dot(&radial) < 0.0,
                "hole normal points into the material at {p:?}"
            );
        }
        checked += 1;
    }
    assert!(checked > 0);
}
