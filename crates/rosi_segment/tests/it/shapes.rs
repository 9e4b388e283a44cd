//! Expected patches on particular shapes.

use rosi_core::math::Vector3;
use rosi_core::CadFaceId;
use rosi_segment::SegmentOptions;
use rosi_shapes::ShapeKind;

use crate::{disc_figures, max_plane_crossings, run, shape, sheet};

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
fn skipped_cad_faces_are_not_painted() {
    // The cube's top (CAD face 5) skipped: four sides left, none facing up; with the top
    // also the only face allowed, nothing is painted.
    let mesh = shape(ShapeKind::Cube, 1_200);
    let skip = SegmentOptions {
        skip_cad_faces: vec![CadFaceId(5)],
        ..SegmentOptions::default()
    };
    let (seg, _) = run(&mesh, &skip);
    assert_eq!(seg.patches.len(), 4);
    assert!(seg.patches.iter().all(|p| p.mean_normal.z.abs() < 1e-9));
    let cad = mesh.cad_faces().unwrap();
    for (f, p) in seg.patch_of_face.iter().enumerate() {
        if cad[f] == CadFaceId(5) {
            assert!(p.is_none(), "face {f} of the skipped CAD face is painted");
        }
    }
    let both = SegmentOptions {
        cad_faces: Some(vec![CadFaceId(5)]),
        ..skip
    };
    assert!(run(&mesh, &both).0.patches.is_empty());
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

/// The demonstrator's CAD faces are 0 bottom, 1 rim, 2 rounded top edge, 3 disc top, 4 dome
/// (`rosi_shapes`). The recovered test still used the numbering from before the rounded edge got
/// its own CAD face (dome 3, top 2), so it looked at the disc top and failed; the segmentation
/// itself was right.
#[test]
fn demonstrator_dome_is_one_patch_centred_on_its_top() {
    const DOME: CadFaceId = CadFaceId(4);
    const TOP: CadFaceId = CadFaceId(3);
    let mesh = shape(ShapeKind::Demonstrator, 6_000);
    let (seg, _) = run(&mesh, &SegmentOptions::default());
    let cad = mesh.cad_faces().unwrap();
    // Every patch holding a dome face, and nothing but dome faces in it.
    let dome: Vec<_> = seg
        .patches
        .iter()
        .filter(|p| p.faces.iter().any(|f| cad[f.idx()] == DOME))
        .collect();
    assert_eq!(dome.len(), 1, "dome patches: {}", dome.len());
    assert!(dome[0].faces.iter().all(|f| cad[f.idx()] == DOME));
    let dome_faces = cad.iter().filter(|&&c| c == DOME).count();
    assert_eq!(dome[0].faces.len(), dome_faces);
    assert!(
        dome[0].reference_normal.z > 0.99,
        "{:?}",
        dome[0].reference_normal
    );
    // The disc top (an annulus) is cut into hole-free pieces.
    let top = seg
        .patches
        .iter()
        .filter(|p| p.faces.iter().any(|f| cad[f.idx()] == TOP))
        .count();
    assert!(top >= 2, "{top}");
}

#[test]
fn a_c_shaped_sheet_is_cut_until_every_plane_crosses_a_border_at_most_twice() {
    // 300 × 200 mm, a notch 150 mm deep and 80 mm wide opening towards +x (the sweep
    // direction): planes across the arms would cross the border four times.
    let mesh = sheet(0.3, 0.2, 0.01, |x, y| x > 0.15 && (0.06..0.14).contains(&y));
    let opts = SegmentOptions {
        min_patch_area: 0.0,
        ..SegmentOptions::default()
    };
    let (seg, w) = run(&mesh, &opts);
    assert!(seg.patches.len() >= 2, "{}", seg.patches.len());
    assert!(w.is_empty(), "{:?}", w.items());
    for p in &seg.patches {
        let frame = seg.frame(&mesh, p.id).unwrap();
        let n = max_plane_crossings(&mesh, &p.faces, &frame, 64);
        assert!(n <= 2, "patch {} crossed {n} times", p.id);
    }
    // Without the notch: one patch.
    let plain = sheet(0.3, 0.2, 0.01, |_, _| false);
    assert_eq!(run(&plain, &opts).0.patches.len(), 1);
}

#[test]
fn faces_resting_on_the_holder_are_never_painted() {
    let mesh = shape(ShapeKind::Cube, 1_200);
    let opts = SegmentOptions {
        down_facing_limit: None,
        ..SegmentOptions::default()
    };
    let (seg, _) = run(&mesh, &opts);
    assert_eq!(seg.patches.len(), 5);
    assert_eq!(seg.excluded.len(), mesh.face_count() / 6);
    // Lifted off the table (a given table height below the part): the bottom is painted.
    let lifted = SegmentOptions {
        table_height: Some(-0.05),
        ..opts
    };
    let (seg, _) = run(&mesh, &lifted);
    assert_eq!(seg.patches.len(), 6);
    assert!(seg.excluded.is_empty());
}

/// The demonstrator's rounded top edge (5 mm radius, 7.9 mm of arc) is a strip a triangle or
/// two wide that the angle tolerance cuts off from both the rim and the disc top. As its own
/// patches it got rasters across it: strokes of 1 cm and links of 17 cm, 0.5 m of travel per
/// half for the dryer. Narrower than `min_patch_width`, it joins the disc top.
#[test]
fn a_rounded_edge_narrower_than_the_minimum_width_joins_the_disc_top() {
    const EDGE: CadFaceId = CadFaceId(2);
    const TOP: CadFaceId = CadFaceId(3);
    let mesh = shape(ShapeKind::Demonstrator, 6_000);
    let cad = mesh.cad_faces().unwrap();
    let edge_patches = |seg: &rosi_segment::Segmentation| {
        seg.patches
            .iter()
            .filter(|p| p.faces.iter().any(|f| cad[f.idx()] == EDGE))
            .map(|p| p.faces.iter().any(|f| cad[f.idx()] == TOP))
            .collect::<Vec<bool>>()
    };
    let (seg, w) = run(&mesh, &SegmentOptions::default());
    assert!(w.is_empty(), "{:?}", w.items());
    let with_top = edge_patches(&seg);
    assert!(
        !with_top.is_empty() && with_top.iter().all(|&t| t),
        "{with_top:?}"
    );
    // Without the width rule the edge is patches of its own (the regression).
    let (seg, _) = run(
        &mesh,
        &SegmentOptions {
            min_patch_width: 0.0,
            ..SegmentOptions::default()
        },
    );
    assert!(edge_patches(&seg).iter().any(|&t| !t));
}

/// A plate's 10 mm side walls are as narrow as the rounded edge, but they face 90° away from
/// the top: they stay patches of their own. (The hole walls, below the minimum area, are
/// kept with a warning as before.)
#[test]
fn a_plates_narrow_side_walls_stay_patches_of_their_own() {
    let mesh = shape(ShapeKind::PlateHoles, 6_000);
    let (seg, _) = run(&mesh, &SegmentOptions::default());
    let mut walls = 0;
    for p in &seg.patches {
        let vertical = p
            .faces
            .iter()
            .filter(|&&f| mesh.face_normal(f).unwrap().z.abs() < 0.1)
            .count();
        assert!(
            vertical == 0 || vertical == p.faces.len(),
            "patch {} mixes {vertical} wall faces with {} others",
            p.id,
            p.faces.len() - vertical
        );
        walls += usize::from(vertical > 0);
    }
    assert!(walls >= 4, "{walls} wall patches");
}
