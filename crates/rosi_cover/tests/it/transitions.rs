//! Transition methods between two points over a cube.

use rosi_cell::TransitionStrategy;
use rosi_core::math::{Point3, Vector3};
use rosi_core::path::PathPoint;
use rosi_cover::TransitionPlanner;
use rosi_shapes::ShapeKind;

use crate::shape;

fn at(surface: Point3, n: Vector3, standoff: f64) -> PathPoint {
    PathPoint {
        tcp: surface + n * standoff,
        dir: -n,
        surface,
        on_part: true,
    }
}

#[test]
fn every_method_keeps_clear_of_the_cube_and_auto_is_shortest() {
    let cube = shape(ShapeKind::Cube, 1_200); // 200 mm, on z = 0, centred in x/y
    let s = 0.15;
    let planner = TransitionPlanner::new(&cube, s, 0.1, Vector3::z());
    // From over the top to the +x side and to the -x side.
    let a = at(Point3::new(0.05, 0.0, 0.2), Vector3::z(), s);
    for b in [
        at(Point3::new(0.1, 0.0, 0.1), Vector3::x(), s),
        at(Point3::new(-0.1, 0.05, 0.05), -Vector3::x(), s),
    ] {
        let mut lengths = Vec::new();
        for m in [
            TransitionStrategy::BoundingBox,
            TransitionStrategy::Hemisphere,
            TransitionStrategy::Auto,
        ] {
            let t = planner.plan(&a, &b, m);
            assert!(t.clear, "{m:?}");
            assert_eq!(t.points.first().unwrap().tcp, a.tcp);
            assert_eq!(t.points.last().unwrap().tcp, b.tcp);
            // Independent check of the clearance along the whole path.
            for w in t.points.windows(2) {
                for k in 0..=20 {
                    let p = w[0].tcp + (w[1].tcp - w[0].tcp) * (f64::from(k) / 20.0);
                    assert!(planner.clearance(&p) >= 0.9 * s - 1e-9, "{m:?} at {p:?}");
                }
            }
            let len: f64 = t
                .points
                .windows(2)
                .map(|w| (w[1].tcp - w[0].tcp).norm())
                .sum();
            lengths.push(len);
        }
        assert!(
            lengths[2] <= lengths[0] + 1e-12 && lengths[2] <= lengths[1] + 1e-12,
            "{lengths:?}"
        );
    }
    // A straight move through the part is refused by `direct` (it falls back to a clear one).
    let b = at(Point3::new(-0.1, 0.0, 0.1), -Vector3::x(), s);
    let t = planner.plan(&a, &b, TransitionStrategy::Direct);
    assert!(t.clear);
    assert!(t.points.len() > 2);
}

/// The patch order's cost of a hop is the planned transition's length: across the cube from
/// side to side that is the way over the top, not the straight line through it; a clear hop
/// costs its straight length; a point that is not a chain end costs the straight line.
#[test]
fn the_planned_cost_of_a_hop_through_the_part_is_its_detour() {
    use rosi_cover::order::TravelCost;
    use rosi_cover::transition::PlannedCost;
    let cube = shape(ShapeKind::Cube, 1_200);
    let s = 0.1;
    let planner = TransitionPlanner::new(&cube, s, 0.1, Vector3::z());
    let east = at(Point3::new(0.1, 0.0, 0.1), Vector3::x(), s);
    let west = at(Point3::new(-0.1, 0.0, 0.1), -Vector3::x(), s);
    let east_high = at(Point3::new(0.1, 0.0, 0.15), Vector3::x(), s);
    let cost = PlannedCost::new(&planner, TransitionStrategy::Auto, [east, west, east_high]);
    let straight = (west.tcp - east.tcp).norm();
    let across = cost.cost(&east.tcp, &west.tcp);
    assert!(across > 1.3 * straight, "{across} vs {straight}");
    let planned = planner.plan(&east, &west, TransitionStrategy::Auto);
    let len: f64 = planned
        .points
        .windows(2)
        .map(|w| (w[1].tcp - w[0].tcp).norm())
        .sum();
    assert!((across - len).abs() < 1e-12, "{across} vs {len}");
    let near = cost.cost(&east.tcp, &east_high.tcp);
    assert!((near - 0.05).abs() < 1e-9, "{near}");
    let other = Point3::new(0.5, 0.5, 0.5);
    assert!((cost.cost(&east.tcp, &other) - (other - east.tcp).norm()).abs() < 1e-12);
}
