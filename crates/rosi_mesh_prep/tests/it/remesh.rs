//! Properties of `remesh` on closed, open, creased and sliver-rich inputs.

use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;
use rosi_core::Warnings;
use rosi_mesh_prep::{remesh, RemeshError, RemeshOptions, RemeshReport};
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

use crate::checks::{assert_clean, assert_on_cad_faces, boundary_deviation};
use crate::gen::{sliver_strip, uv_sphere};

fn run(mesh: &TriMesh, l: f64) -> (TriMesh, RemeshReport) {
    let mut w = Warnings::new();
    let r = remesh(
        mesh,
        &RemeshOptions::default().with_target_edge_length(l),
        &mut w,
    )
    .unwrap();
    assert!(w.is_empty(), "{:?}", w.items());
    r
}

fn shape(kind: ShapeKind, tris: usize) -> TriMesh {
    generate(kind, &ShapeOptions::default().with_target_triangles(tris))
}

#[test]
fn cube_keeps_corners_and_straight_creases() {
    let cube = shape(ShapeKind::Cube, 600);
    let (out, rep) = run(&cube, 0.02);
    assert_clean(&out, true);
    assert_eq!(rep.corners, 8);
    // All 8 corners exactly.
    for x in [-0.1, 0.1] {
        for y in [-0.1, 0.1] {
            for z in [0.0, 0.2] {
                let c = Point3::new(x, y, z);
                assert!(out.positions().contains(&c), "corner {c:?} lost");
            }
        }
    }
    // Every vertex on a face plane, every feature edge on a cube edge (two coordinates on
    // planes), to 1e-12 of the size.
    let on = |v: f64, planes: [f64; 2]| planes.iter().any(|q| (v - q).abs() < 1e-12 * 0.2);
    for p in out.positions() {
        let n = usize::from(on(p.x, [-0.1, 0.1]))
            + usize::from(on(p.y, [-0.1, 0.1]))
            + usize::from(on(p.z, [0.0, 0.2]));
        assert!(n >= 1, "vertex {p:?} off the cube");
    }
    assert!(!out.feature_edges().is_empty());
    for e in out.feature_edges() {
        for v in [e.a, e.b] {
            let p = out.position(v);
            let n = usize::from(on(p.x, [-0.1, 0.1]))
                + usize::from(on(p.y, [-0.1, 0.1]))
                + usize::from(on(p.z, [0.0, 0.2]));
            assert!(n >= 2, "feature vertex {p:?} off the cube edges");
        }
    }
    // 12 edges of 0.2 m at about L = 0.02 m.
    let fe = out.feature_edges().len();
    assert!((90..=170).contains(&fe), "{fe} feature edges");
    assert!((out.area() - cube.area()).abs() < 1e-9 * cube.area());
    assert!((out.signed_volume() - cube.signed_volume()).abs() < 1e-9 * cube.signed_volume());
    assert!(rep.after.quality.median >= 0.45, "{:?}", rep.after.quality);
}

#[test]
fn uv_sphere_poles_get_regular() {
    let sphere = uv_sphere(0.1, 64, 24);
    assert!(sphere.signed_volume() > 0.0);
    let l = 0.01;
    let (out, rep) = run(&sphere, l);
    assert_clean(&out, true);
    assert_eq!(rep.corners, 0);
    assert!(rep.before.valence.max >= 64);
    assert!(rep.after.valence.max <= 9, "{:?}", rep.after.valence);
    assert!(rep.after.valence.variance < rep.before.valence.variance);
    assert!(rep.after.valence.variance <= 0.6, "{:?}", rep.after.valence);
    assert!(
        (rep.after.valence.mean - 6.0).abs() < 0.05,
        "{:?}",
        rep.after.valence
    );
    assert!(rep.after.quality.median >= 0.45, "{:?}", rep.after.quality);
    assert!(rep.after.quality.p5 >= 0.3, "{:?}", rep.after.quality);
    let da = (out.area() - sphere.area()).abs() / sphere.area();
    assert!(da < 0.01, "area changed by {da}");
    assert!(
        rep.max_vertex_distance_m < 0.01 * l,
        "{}",
        rep.max_vertex_distance_m
    );
    // Constant curvature: the adaptive target is the same everywhere and shorter than L, and
    // the edge lengths are near it.
    let t = rep.min_target_edge_length_m;
    assert!(t < l && t > l / 8.0, "{t}");
    assert!(
        (rep.after.edge_length.mean - t).abs() < 0.25 * t,
        "{:?} vs {t}",
        rep.after.edge_length
    );
    // Without the adaptive sizing the edge lengths are near L.
    let (_, rep) = remesh(
        &sphere,
        &RemeshOptions::default()
            .with_target_edge_length(l)
            .with_adaptive(false),
        &mut Warnings::new(),
    )
    .unwrap();
    assert_eq!(rep.min_target_edge_length_m, l);
    assert!(
        (rep.after.edge_length.mean - l).abs() < 0.25 * l,
        "{:?}",
        rep.after.edge_length
    );
}

#[test]
fn sliver_strip_keeps_boundary_and_improves() {
    let strip = sliver_strip(0.5, 0.05, 200, 4);
    let l = 0.01;
    let (out, rep) = run(&strip, l);
    assert_clean(&out, false);
    assert_eq!(rep.after.boundary_loops, rep.before.boundary_loops);
    assert_eq!(rep.after.components, 1);
    assert!(boundary_deviation(&strip, &out) < 1e-12);
    // The four rectangle corners stay.
    for c in [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(0.5, 0.0, 0.0),
        Point3::new(0.0, 0.05, 0.0),
        Point3::new(0.5, 0.05, 0.0),
    ] {
        assert!(out.positions().contains(&c), "corner {c:?} lost");
    }
    assert!(rep.before.quality.median < 0.1, "{:?}", rep.before.quality);
    assert!(rep.after.quality.median >= 0.45, "{:?}", rep.after.quality);
    assert!(rep.after.valence.variance < rep.before.valence.variance);
    assert!((out.area() - strip.area()).abs() < 1e-9 * strip.area());
    assert!(out.positions().iter().all(|p| p.z == 0.0));
}

#[test]
fn hood_is_open_and_boundary_stays() {
    let hood = shape(ShapeKind::Hood, 3000);
    let l = 0.03;
    let (out, rep) = run(&hood, l);
    assert_clean(&out, false);
    assert_eq!(rep.after.boundary_loops, 1);
    assert_eq!(rep.after.components, 1);
    assert!(boundary_deviation(&hood, &out) < 1e-9);
    let da = (out.area() - hood.area()).abs() / hood.area();
    assert!(da < 0.01, "area changed by {da}");
    assert!(
        rep.max_vertex_distance_m < 0.01 * l,
        "{}",
        rep.max_vertex_distance_m
    );
    assert!(rep.after.quality.median >= 0.45, "{:?}", rep.after.quality);
}

#[test]
fn torus_smooth_area_and_distance() {
    let torus = shape(ShapeKind::Torus, 4000);
    let l = 0.015;
    let (out, rep) = run(&torus, l);
    assert_clean(&out, true);
    let da = (out.area() - torus.area()).abs() / torus.area();
    assert!(da < 0.01, "area changed by {da}");
    assert!(
        rep.max_vertex_distance_m < 0.01 * l,
        "{}",
        rep.max_vertex_distance_m
    );
    assert!(rep.after.quality.median >= 0.45, "{:?}", rep.after.quality);
    assert!(rep.after.valence.variance < 0.6, "{:?}", rep.after.valence);
}

/// The demonstrator's five CAD faces (0 bottom, 1 rim, 2 rounded top edge, 3 top of the disc,
/// 4 dome) survive, and every output face lies on the surface of its CAD face. The recovered
/// test expected four faces (written before the rounded edge was added to the shape).
#[test]
fn demonstrator_keeps_cad_faces() {
    let demo = shape(ShapeKind::Demonstrator, 6000);
    let l = 0.01;
    let (out, rep) = run(&demo, l);
    assert_clean(&out, true);
    assert_eq!(rep.after.components, 1);
    let cad = out.cad_faces().unwrap();
    let mut ids: Vec<u32> = cad.iter().map(|c| c.0).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids, vec![0, 1, 2, 3, 4]);
    assert_on_cad_faces(&demo, &out, 1e-12);
    let th = 0.035;
    for f in out.face_ids() {
        let t = out.triangle(f);
        match cad[f.idx()].0 {
            0 => assert!(t.iter().all(|p| p.z.abs() < 1e-12), "bottom face off z = 0"),
            3 => assert!(
                t.iter().all(|p| (p.z - th).abs() < 1e-12),
                "disc top off plane"
            ),
            4 => assert!(
                t.iter().all(|p| p.z >= th - 1e-12),
                "dome below the disc top"
            ),
            _ => {}
        }
    }
    let da = (out.area() - demo.area()).abs() / demo.area();
    assert!(da < 0.01, "area changed by {da}");
    assert!(rep.after.quality.median >= 0.45, "{:?}", rep.after.quality);
}

#[test]
fn deterministic() {
    let demo = shape(ShapeKind::Demonstrator, 3000);
    let (a, _) = run(&demo, 0.015);
    let (b, _) = run(&demo, 0.015);
    assert_eq!(a, b);
}

#[test]
fn bad_options_are_errors() {
    let cube = shape(ShapeKind::Cube, 100);
    let mut w = Warnings::new();
    for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let r = remesh(
            &cube,
            &RemeshOptions::default().with_target_edge_length(l),
            &mut w,
        );
        assert!(
            matches!(r, Err(RemeshError::InvalidTargetLength { .. })),
            "{l}"
        );
    }
    let r = remesh(
        &cube,
        &RemeshOptions::default().with_target_edge_length(1e-6),
        &mut w,
    );
    assert!(matches!(r, Err(RemeshError::TooManyTriangles { .. })));
    let r = remesh(
        &cube,
        &RemeshOptions::default().with_feature_angle(-1.0),
        &mut w,
    );
    assert!(matches!(r, Err(RemeshError::InvalidFeatureAngle { .. })));
    let empty = TriMesh::default();
    let r = remesh(
        &empty,
        &RemeshOptions::default().with_target_edge_length(0.01),
        &mut w,
    );
    assert!(matches!(r, Err(RemeshError::EmptyMesh)));
}

#[test]
fn default_length_is_one_percent_of_the_diagonal() {
    let torus = shape(ShapeKind::Torus, 2000);
    let d = torus.bounding_box().unwrap().diagonal();
    let (_, rep) = remesh(
        &torus,
        &RemeshOptions::default().with_iterations(1),
        &mut Warnings::new(),
    )
    .unwrap();
    assert!((rep.target_edge_length_m - 0.01 * d).abs() < 1e-15);
    assert_eq!(rep.iterations.len(), 1);
}

mod determinism {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};
    use rosi_core::Warnings;
    use rosi_mesh_prep::{remesh, RemeshOptions};

    use crate::gen::{cad_cylinder, wavy_sheet};

    proptest! {
        #![proptest_config(Config { cases: 6, rng_seed: RngSeed::Fixed(5), ..Config::default() })]

        /// Two runs on the same input give the same mesh, bit for bit, and the same report
        /// (apart from the wall-clock time).
        #[test]
        fn same_output_twice(
            n in 8u32..40,
            l in 0.008f64..0.03,
            iterations in 1u32..6,
            cylinder in any::<bool>(),
        ) {
            let input = if cylinder {
                cad_cylinder(0.1, 0.12, n + 8)
            } else {
                wavy_sheet(0.3, 0.02, n)
            };
            let opts = RemeshOptions::default()
                .with_target_edge_length(l)
                .with_iterations(iterations);
            let (a, mut ra) = remesh(&input, &opts, &mut Warnings::new()).unwrap();
            let (b, mut rb) = remesh(&input, &opts, &mut Warnings::new()).unwrap();
            let bits = |m: &rosi_core::mesh::TriMesh| -> Vec<u64> {
                m.positions().iter().flat_map(|p| p.coords.iter().map(|c| c.to_bits())).collect()
            };
            prop_assert_eq!(bits(&a), bits(&b));
            prop_assert_eq!(a.faces(), b.faces());
            prop_assert_eq!(a.cad_faces(), b.cad_faces());
            prop_assert_eq!(a.feature_edges(), b.feature_edges());
            ra.seconds = 0.0;
            rb.seconds = 0.0;
            prop_assert_eq!(ra, rb);
        }
    }
}

/// With a clock the report gives the remeshing's CPU time, the statistics left out: a clock
/// that counts one second per reading shows how many readings the span between them took.
#[test]
fn a_given_clock_times_the_remeshing_without_the_statistics() {
    use std::sync::atomic::{AtomicU32, Ordering};
    static TICKS: AtomicU32 = AtomicU32::new(0);
    fn clock() -> f64 {
        f64::from(TICKS.fetch_add(1, Ordering::Relaxed))
    }
    let torus = shape(ShapeKind::Torus, 2000);
    let opts = RemeshOptions::default().with_target_edge_length(0.03);
    let (plain_out, plain) = remesh(&torus, &opts, &mut Warnings::new()).unwrap();
    assert_eq!(plain.cpu_seconds, None);
    let (out, timed) =
        rosi_mesh_prep::remesh_with_clock(&torus, &opts, &mut Warnings::new(), Some(clock))
            .unwrap();
    assert_eq!(
        out.faces(),
        plain_out.faces(),
        "the clock changes nothing else"
    );
    // Readings: start, around the input statistics (2), end: 3 − 0 − (2 − 1) = 2.
    assert_eq!(timed.cpu_seconds, Some(2.0));
    assert_eq!(TICKS.load(Ordering::Relaxed), 4);
}
