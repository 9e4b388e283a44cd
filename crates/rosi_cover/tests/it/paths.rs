//! Coverage, figures and determinism of the task paths on the built-in parts.

use rosi_core::path::SegmentKind;
use rosi_cover::{coverage, PathFigures};
use rosi_shapes::ShapeKind;

use crate::{plan, shape, tools};

#[test]
fn every_builtin_part_is_covered_by_both_tools() {
    for kind in ShapeKind::ALL {
        let mesh = shape(kind, 4_000);
        for tool in tools() {
            let (seg, path, w) = plan(&mesh, &tool);
            let fig = PathFigures::of(&path);
            let cov = coverage(&mesh, &seg, &path, 0.25 * tool.tool_radius);
            eprintln!(
                "{kind} {}: {} patches, {} strokes, {} points, on-part {:.2} m, strokes {:.2} m, links {:.2} m, transitions {:.2} m, share {:.1} %, coverage {}/{} worst {:.1} mm, warnings {:?}",
                tool.task,
                seg.patches.len(),
                fig.strokes,
                fig.points,
                fig.on_part_length,
                fig.stroke_length,
                fig.link_length,
                fig.transition_length,
                100.0 * fig.transition_share,
                cov.samples - cov.uncovered,
                cov.samples,
                cov.worst * 1e3,
                w.items().iter().map(|i| &i.code).collect::<Vec<_>>()
            );
            assert!(cov.samples > 100, "{kind}");
            assert!(
                cov.is_complete(),
                "{kind} {}: {} of {} samples uncovered (worst {:.1} mm, first at {:?})",
                tool.task,
                cov.uncovered,
                cov.samples,
                cov.worst * 1e3,
                cov.first_uncovered
            );
        }
    }
}

#[test]
fn transition_shares_meet_the_targets() {
    // The generator's meshes as they are (the pipeline remeshes first; the demonstrator's
    // 5 % bar for both tools is checked on `rosi3d demo` in rosi_cli). On this raw mesh the
    // shares are 5.1 % (sprayer) and 7.6 % (dryer): the patch count is the same, the rasters
    // of the split disc top end elsewhere.
    let [sprayer, dryer] = tools();
    for (kind, tool, limit) in [
        (ShapeKind::Demonstrator, &sprayer, 0.06),
        (ShapeKind::Demonstrator, &dryer, 0.09),
        (ShapeKind::Cube, &sprayer, 0.10),
        (ShapeKind::Cube, &dryer, 0.10),
    ] {
        let mesh = shape(kind, 6_000);
        let (_, path, _) = plan(&mesh, tool);
        let fig = PathFigures::of(&path);
        assert!(
            fig.transition_share <= limit,
            "{kind} {}: transition share {:.1} % > {:.0} %",
            tool.task,
            100.0 * fig.transition_share,
            100.0 * limit
        );
    }
}

#[test]
fn a_cubes_sides_are_dried_in_rings() {
    // The dryer has two strokes per side: run side by side, each side is left where it was
    // entered and the tour crosses the top once more (15 % transitions). Chained, each stroke
    // height runs round all four sides with three short corner hops.
    let dryer = &tools()[1];
    let mesh = shape(ShapeKind::Cube, 4_000);
    let (_, path, _) = plan(&mesh, dryer);
    let strokes: Vec<_> = path
        .segments
        .iter()
        .enumerate()
        .filter(|(_, s)| s.kind == SegmentKind::Stroke && s.points[0].dir.z.abs() < 0.5)
        .collect();
    assert_eq!(strokes.len(), 8, "two strokes on each of four sides");
    let mut hops = 0;
    for w in strokes.windows(2) {
        let ((i, a), (j, b)) = (w[0], w[1]);
        assert_eq!(j, i + 2, "one segment between consecutive side strokes");
        if a.patch != b.patch {
            let hop = &path.segments[i + 1];
            assert_eq!(hop.kind, SegmentKind::Transition);
            assert!(hop.length() < 0.05, "corner hop {:.3} m", hop.length());
            hops += 1;
        }
    }
    assert_eq!(hops, 6, "three corner hops per ring");
    let with = PathFigures::of(&path);
    let apart = rosi_cover::CoverOptions {
        chain_gap: 0.0,
        ..rosi_cover::CoverOptions::default()
    };
    let mut w = rosi_core::Warnings::new();
    let seg = rosi_segment::segment(&mesh, &rosi_segment::SegmentOptions::default(), &mut w);
    let floor = mesh.bounding_box().map(|b| b.min.z);
    let alone = rosi_cover::cover(&mesh, &seg, dryer, &apart.with_floor(floor), &mut w);
    let without = PathFigures::of(&alone);
    assert!(
        with.transition_length < 0.6 * without.transition_length,
        "{} vs {}",
        with.transition_length,
        without.transition_length
    );
}

#[test]
fn paths_are_deterministic_and_well_formed() {
    let mesh = shape(ShapeKind::PlateHoles, 3_000);
    let tool = &tools()[0];
    let (_, a, _) = plan(&mesh, tool);
    let (_, b, _) = plan(&mesh, tool);
    assert_eq!(a, b);
    assert!(!a.segments.is_empty());
    for (i, s) in a.segments.iter().enumerate() {
        assert!(s.points.len() >= 2, "segment {i}");
        assert_eq!(s.tool_on, s.kind == SegmentKind::Stroke);
        for p in &s.points {
            assert!((p.dir.norm() - 1.0).abs() < 1e-9);
            if s.kind == SegmentKind::Stroke {
                // The TCP sits at the stand-off from the aimed-at surface point.
                assert!(((p.surface - p.tcp).norm() - tool.standoff).abs() < 1e-9);
            }
        }
        // Consecutive segments meet.
        if let Some(next) = a.segments.get(i + 1) {
            let gap = (s.points.last().unwrap().tcp - next.points[0].tcp).norm();
            assert!(gap < 1e-12, "gap {gap} after segment {i}");
        }
    }
}

/// Every stroke of `path` with its patch and its chord: last minus first on-part surface point.
fn stroke_chords(
    path: &rosi_core::path::TaskPath,
) -> Vec<(Option<rosi_core::PatchId>, rosi_core::math::Vector3)> {
    path.segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Stroke)
        .filter_map(|s| {
            let mut on = s.points.iter().filter(|p| p.on_part);
            let first = on.next()?;
            let last = on.next_back()?;
            Some((s.patch, last.surface - first.surface))
        })
        .collect()
}

#[test]
fn a_tapering_twisted_blade_gets_strokes_across_its_span() {
    // Regression (issue 8): strokes along the blade's 500 mm span (the long side) left the
    // wide root's corners 40 mm beyond the outer strokes, which ran off the narrow tip: CV
    // 17.5 %, 96.5 % covered. Strokes across reach both edges everywhere (4.2 %, 100 %).
    let [sprayer, _] = tools();
    let mesh = shape(ShapeKind::Blade, 4_000);
    let (seg, path, _) = plan(&mesh, &sprayer);
    assert_eq!(seg.patches.len(), 1);
    let chords = stroke_chords(&path);
    assert!(chords.len() >= 9, "{} strokes", chords.len());
    for (_, c) in &chords {
        assert!(
            c.y.abs() > 3.0 * c.x.abs(),
            "a stroke along the span: {c:?}"
        );
    }
    assert!(coverage(&mesh, &seg, &path, 0.25 * sprayer.tool_radius).is_complete());
}

#[test]
fn hole_walls_narrower_than_the_spot_keep_strokes_around_them() {
    // The film estimate that picks strokes across a patch leaves out the neighbours' strokes;
    // on a 10 mm hole wall those decide, and strokes down the wall coated the plate around
    // the holes twice (mean 78 µm for 52, CV 29 % instead of 26 %).
    let [sprayer, _] = tools();
    let mesh = shape(ShapeKind::PlateHoles, 6_000);
    let (seg, path, _) = plan(&mesh, &sprayer);
    let walls: Vec<_> = seg
        .patches
        .iter()
        .filter(|p| {
            p.faces.iter().all(|&f| {
                let n = mesh.face_normal(f).unwrap();
                let c = mesh.triangle(f)[0];
                n.z.abs() < 0.1 && c.x.abs() < 0.24 && c.y.abs() < 0.14
            })
        })
        .map(|p| p.id)
        .collect();
    assert!(walls.len() >= 5, "{walls:?}");
    for (patch, c) in stroke_chords(&path) {
        if patch.is_some_and(|p| walls.contains(&p)) {
            assert!(
                c.z.abs() < 0.5 * c.norm(),
                "a stroke down a hole wall: {c:?}"
            );
        }
    }
}
