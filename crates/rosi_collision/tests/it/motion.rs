use proptest::prelude::*;
use rosi_collision::{lerp, MotionFault, Obstacle, RobotIndex, Scene};
use rosi_core::math::Point3;
use rosi_robot::{Joints, LinkShape};

use crate::support::default_scene;

const R1: RobotIndex = RobotIndex(0);

fn random_joints(scene: &Scene, r: RobotIndex, u: [f64; 6]) -> Joints {
    let lim = scene.robot_model(r).joint_limits();
    Joints(std::array::from_fn(|i| {
        lim[i].min + (lim[i].max - lim[i].min) * u[i]
    }))
}

/// Sample points of every link shape (capsule end points) and the TCP in the world.
fn body_points(project: &rosi_cell::Project, r: usize, j: &Joints) -> Vec<Point3> {
    let setup = &project.robots[r];
    let model = rosi_robot::RobotModel::from_id(setup.model);
    let mut pts = Vec::new();
    for c in model.placed_colliders(&setup.base, j) {
        match c.shape {
            LinkShape::Capsule { p0, p1, .. } => {
                pts.push(c.pose * p0);
                pts.push(c.pose * p1);
            }
            LinkShape::Cuboid { min, max } => {
                pts.push(c.pose * min);
                pts.push(c.pose * max);
            }
            _ => unreachable!("unknown link shape"),
        }
    }
    let tool0 = *model.link_poses_world(&setup.base, j).tool0();
    pts.push(tool0 * Point3::from(setup.tool.tcp.translation.vector));
    pts
}

#[test]
fn move_down_through_the_table_collides() {
    let (_p, scene) = default_scene();
    let home = scene.robot_model(R1).home();
    // Axis 1 at +90°: the default 4400 faces −y, the table lies to its +x.
    let down = Joints::from_degrees([90.0, 60.0, 40.0, 0.0, 30.0, 0.0]);
    let m = scene.check_motion(R1, &home, &down);
    let Some(MotionFault::Collision { s, collision, .. }) = m.fault else {
        panic!("{m:?}")
    };
    assert!(s > 0.0 && s <= 1.0);
    assert!(matches!(
        collision.obstacle,
        Obstacle::Workpiece | Obstacle::Table | Obstacle::Floor
    ));
    // A small free move near home is sampled at least every 5 mm of travel.
    let near = Joints::from_degrees([20.0, -10.0, 5.0, 30.0, 40.0, 50.0]);
    let m = scene.check_motion(R1, &home, &near);
    assert!(m.is_free(), "{m:?}");
    let bound = scene.travel_bound(R1, &home, &near);
    assert!(
        m.samples as f64 >= bound / 0.005,
        "{} samples for {bound} m",
        m.samples
    );
}

#[test]
fn path_and_closure_agree() {
    let (_p, scene) = default_scene();
    let home = scene.robot_model(R1).home();
    // Axis 1 at +90°: the default 4400 faces −y, the table lies to its +x.
    let down = Joints::from_degrees([90.0, 60.0, 40.0, 0.0, 30.0, 0.0]);
    let path: Vec<Joints> = (0..=10)
        .map(|k| lerp(&home, &down, f64::from(k) / 10.0))
        .collect();
    let a = scene.check_path(R1, &path);
    let b = scene.check_motion_fn(R1, |s| Some(lerp(&home, &down, s)));
    let (Some(MotionFault::Collision { s: sa, .. }), Some(MotionFault::Collision { s: sb, .. })) =
        (a.fault, b.fault)
    else {
        panic!("{a:?} {b:?}")
    };
    // Both find the first collision within a few steps of each other.
    let travel = scene.travel_bound(R1, &home, &down);
    assert!((sa - sb).abs() * travel < 0.02, "{sa} {sb}");
    let m = scene.check_motion_fn(R1, |s| (s < 0.5).then_some(home));
    assert!(
        matches!(m.fault, Some(MotionFault::Unreachable { .. })),
        "{m:?}"
    );
    let m = scene.check_motion_fn(R1, |s| Some(if s < 0.3 { home } else { down }));
    assert!(
        matches!(m.fault, Some(MotionFault::Discontinuous { .. })),
        "{m:?}"
    );
}

#[test]
fn mid_sample_collisions_are_found_often_enough_to_matter() {
    // Non-vacuity of the property below: many random moves collide at the middle while both
    // ends are free, and the motion check reports every one of them.
    let (_p, scene) = default_scene();
    let mut seed = 99u64;
    let mut u = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut interesting = 0;
    for _ in 0..300 {
        let a = random_joints(&scene, R1, std::array::from_fn(|_| u()));
        let b = random_joints(&scene, R1, std::array::from_fn(|_| u()));
        if !(scene.check_pose(R1, &a).is_free() && scene.check_pose(R1, &b).is_free()) {
            continue;
        }
        if scene.check_pose(R1, &lerp(&a, &b, 0.5)).is_free() {
            continue;
        }
        interesting += 1;
        assert!(!scene.check_motion(R1, &a, &b).is_free());
    }
    assert!(interesting >= 5, "{interesting}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// A collision at a single mid-sample of a joint move is always reported by the motion
    /// check, whichever parameter the mid-sample has.
    #[test]
    fn motion_check_finds_a_colliding_mid_sample(
        ua in prop::array::uniform6(0.0..1.0f64),
        ub in prop::array::uniform6(0.0..1.0f64),
        t in 0.0..1.0f64,
    ) {
        let (_p, scene) = crate::support::shared_scene();
        let a = random_joints(scene, R1, ua);
        let b = random_joints(scene, R1, ub);
        let mid = lerp(&a, &b, t);
        if !scene.check_pose(R1, &mid).is_free() {
            prop_assert!(!scene.check_motion(R1, &a, &b).is_free());
            let path = [a, lerp(&a, &b, 0.37), b];
            prop_assert!(!scene.check_path(R1, &path).is_free());
            prop_assert!(!scene.check_motion_fn(R1, |s| Some(lerp(&a, &b, s))).is_free());
        }
    }

    /// The travel bound covers the real motion of every body point on the joint line.
    #[test]
    fn travel_bound_is_conservative(
        ua in prop::array::uniform6(0.0..1.0f64),
        ub in prop::array::uniform6(0.0..1.0f64),
        r in 0u8..2,
    ) {
        let (project, scene) = crate::support::shared_scene();
        let ri = RobotIndex(r);
        let a = random_joints(scene, ri, ua);
        let b = random_joints(scene, ri, ub);
        let bound = scene.travel_bound(ri, &a, &b);
        let pa = body_points(project, usize::from(r), &a);
        let pb = body_points(project, usize::from(r), &b);
        for (x, y) in pa.iter().zip(&pb) {
            prop_assert!((x - y).norm() <= bound + 1e-12, "{} > {}", (x - y).norm(), bound);
        }
        // ... and over any sub-interval.
        let m = lerp(&a, &b, 0.3);
        let sub = scene.travel_bound(ri, &a, &m);
        for (x, y) in pa.iter().zip(&body_points(project, usize::from(r), &m)) {
            prop_assert!((x - y).norm() <= sub + 1e-12);
        }
    }
}
