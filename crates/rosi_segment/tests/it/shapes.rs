//! Expected patches on particular shapes.

use rosi_core::math::Vector3;
use rosi_core::CadFaceId;
use rosi_segment::SegmentOptions;
use rosi_shapes::ShapeKind;

use crate::{disc_figures, run, shape};

#[test]
fn cube_gives_its_five_upper_faces() {
    let mesh = shape(ShapeKind::Cube, 1_200);
    let (seg, w) = run(&mesh, &SegmentOptions::default());
    assert_eq!(seg.patches.len(), 5);
    assert!(w.is_empty(), "{:?}", w.items());
    let mut normals: Vec<[i64; 3]> = seg
        .patches
        .iter()
        .map(|p| {
            assert!((p.area - 0.04).abs() < 1e-9, "{}", p.area);
            [p.mean_normal.x, p.mean_normal.y, p.mean_normal.z].map(|c| c.round() as i64)
        })
        .collect();
    normals.sort_unstable();
    assert_eq!(
        normals,
        vec![[-1, 0, 0], [0, -1, 0], [0, 0, 1], [0, 1, 0], [1, 0, 0]]
    );
    // The bottom is excluded.
    assert_eq!(seg.excluded.len(), mesh.face_count() / 6);
    for f in &seg.excluded {
        assert!(mesh.face_normal(*f).unwrap().z < -0.99);
    }
}

#[test]
fn cad_face_selection_restricts_the_patches() {
    let mesh = shape(ShapeKind::Cube, 1_200);
    let opts = SegmentOptions {
        cad_faces: Some(vec![CadFaceId(5)]),
        ..SegmentOptions::default()
    };
    let (seg, _) = run(&mesh, &opts);
    assert_eq!(seg.patches.len(), 1);
    assert!((seg.patches[0].mean_normal - Vector3::z()).norm() < 1e-9);
}

#[test]
fn plate_top_is_cut_at_its_holes() {
    let mesh = shape(ShapeKind::PlateHoles, 8_000);
    let (seg, _) = run(&mesh, &SegmentOptions::default());
    let top: Vec<_> = seg
        .patches
        .iter()
        .filter(|p| p.mean_normal.z > 0.99)
        .collect();
    // The top (with five holes on three rows) cannot be one patch; every piece is a disc.
    assert!(top.len() >= 2, "{}", top.len());
    for p in &top {
        assert_eq!(disc_figures(&mesh, &p.faces).0, 1);
    }
    let top_area: f64 = top.iter().map(|p| p.area).sum();
    let holes: f64 = rosi_shapes::dims::PLATE_HOLES
        .iter()
        .map(|h| std::f64::consts::PI * h.2 * h.2 / 4.0)
        .sum();
    let expect = rosi_shapes::dims::PLATE_LENGTH * rosi_shapes::dims::PLATE_WIDTH - holes;
    assert!(
        (top_area - expect).abs() < 0.01 * expect,
        "{top_area} vs {expect}"
    );
}

#[test]
#[ignore = "fails on the recovered work in progress: issue 6 must make it pass"]
fn demonstrator_dome_is_one_patch_centred_on_its_top() {
    let mesh = shape(ShapeKind::Demonstrator, 6_000);
    let (seg, _) = run(&mesh, &SegmentOptions::default());
    let cad = mesh.cad_faces().unwrap();
    let dome: Vec<_> = seg
        .patches
        .iter()
        .filter(|p| cad[p.faces[0].idx()] == CadFaceId(3))
        .collect();
    assert_eq!(dome.len(), 1, "dome patches: {}", dome.len());
    assert!(
        dome[0].reference_normal.z > 0.99,
        "{:?}",
        dome[0].reference_normal
    );
    // The disc top (an annulus) is cut into hole-free pieces.
    let top = seg
        .patches
        .iter()
        .filter(|p| cad[p.faces[0].idx()] == CadFaceId(2))
        .count();
    assert!(top >= 2, "{top}");
}
