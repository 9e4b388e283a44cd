//! The default cell must let both robots reach the whole top and sides of the demonstrator.
use rosi_cell::reach::{frame_along, reach_check, ReachOptions};
use rosi_cell::Project;
use rosi_core::math::{Point3, Pose, Translation3, Vector3};

fn placed(kind: rosi_shapes::ShapeKind, p: &Project) -> rosi_core::mesh::TriMesh {
    let mut m = rosi_shapes::generate(
        kind,
        &rosi_shapes::ShapeOptions::default().with_target_triangles(4000),
    );
    let pose: Pose = p.holder.pose * Translation3::new(0.0, 0.0, 0.0);
    m.transform(|q| pose * q, |n| pose.rotation * n);
    m
}

#[test]
fn frame_along_points_z_where_asked() {
    let z = Vector3::new(0.0, -0.6, -0.8);
    let f = frame_along(&Point3::new(1.0, 2.0, 3.0), &z, 0.7);
    assert!((f.rotation * Vector3::z() - z).norm() < 1e-12);
    assert!((f.translation.vector - Vector3::new(1.0, 2.0, 3.0)).norm() < 1e-12);
}

#[test]
fn default_cell_reaches_the_whole_demonstrator() {
    let p = Project::default();
    let m = placed(rosi_shapes::ShapeKind::Demonstrator, &p);
    let r = reach_check(&p, &m, &ReachOptions::default());
    assert_eq!(r.len(), 2);
    for rr in &r {
        assert_eq!(rr.reachable, rr.samples, "{}: {:?}", rr.task, rr);
    }
}

#[test]
fn a_far_away_part_is_not_reachable() {
    let p = Project::default();
    let mut m = placed(rosi_shapes::ShapeKind::Cube, &p);
    m.transform(|q| q + Vector3::new(0.0, 5.0, 0.0), |n| *n);
    for rr in reach_check(&p, &m, &ReachOptions::default()) {
        assert_eq!(rr.reachable, 0, "{rr:?}");
        assert!(rr.area_fraction < 1e-12);
    }
}
