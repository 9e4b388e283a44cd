//! Cross-check against the independent crate `rs-opw-kinematics` (BSD-3, default features off),
//! with its `Parallelogram` wrapper (driven J2, coupled J3, scaling 1) for the IRB 2400/4400.

use std::sync::Arc;

use rosi_core::math::{Pose, Translation3, UnitQuaternion, Vector3};
use rosi_robot::{Joints, RobotModel, RobotModelId};
use rs_opw_kinematics::glam::{DQuat, DVec3};
use rs_opw_kinematics::kinematic_traits::{Kinematics, Pose as OpwPose, J2, J3};
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parallelogram::Parallelogram;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

use crate::support::{random_joints_in_limits, Rng};

/// The reference solver for a model, built from the same OPW numbers (robots.md §0).
fn reference(m: &RobotModel) -> Arc<dyn Kinematics> {
    let o = m.opw();
    let p = Parameters {
        a1: o.a1,
        a2: o.a2,
        b: o.b,
        c1: o.c1,
        c2: o.c2,
        c3: o.c3,
        c4: o.c4,
        offsets: [0.0, 0.0, -std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0],
        sign_corrections: [1; 6],
        dof: 6,
    };
    let serial: Arc<dyn Kinematics> = Arc::new(OPWKinematics::new(p));
    if m.has_parallel_bar() {
        Arc::new(Parallelogram {
            robot: serial,
            scaling: 1.0,
            driven: J2,
            coupled: J3,
        })
    } else {
        serial
    }
}

fn to_opw(p: &Pose) -> OpwPose {
    let t = p.translation.vector;
    let q = p.rotation;
    OpwPose::from_parts(
        DVec3::new(t.x, t.y, t.z),
        DQuat::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

fn from_opw(p: &OpwPose) -> Pose {
    let t = p.translation;
    let r = p.rotation;
    Pose::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

/// Every whole-turn variant of `j` inside the model's limits (test-side, brute force).
fn variants_in_limits(m: &RobotModel, j: &[f64; 6], out: &mut Vec<Joints>) {
    let tau = std::f64::consts::TAU;
    let per_axis: Vec<Vec<f64>> = (0..6)
        .map(|i| {
            (-3..=3)
                .map(|k| j[i] + f64::from(k) * tau)
                .filter(|v| m.joint_limits()[i].contains(*v, 1e-9))
                .collect()
        })
        .collect();
    for &a in &per_axis[0] {
        for &b in &per_axis[1] {
            for &c in &per_axis[2] {
                for &d in &per_axis[3] {
                    for &e in &per_axis[4] {
                        for &f in &per_axis[5] {
                            let q = Joints([a, b, c, d, e, f]);
                            if m.within_limits(&q, 1e-9) {
                                out.push(q);
                            }
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn forward_kinematics_agrees_with_rs_opw() {
    let mut rng = Rng::new(7);
    for id in RobotModelId::ALL {
        let m = RobotModel::from_id(id);
        let r = reference(&m);
        for _ in 0..2000 {
            let q = Joints(std::array::from_fn(|_| {
                rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
            }));
            let a = m.forward(&q);
            let b = from_opw(&r.forward(&q.0));
            assert!(
                (a.translation.vector - b.translation.vector).norm() < 1e-9,
                "{id} {q:?}"
            );
            assert!(a.rotation.angle_to(&b.rotation) < 1e-9, "{id} {q:?}");
        }
    }
}

#[test]
fn inverse_kinematics_agrees_with_rs_opw_on_random_poses() {
    let mut rng = Rng::new(11);
    let mut compared = 0usize;
    for id in RobotModelId::ALL {
        let m = RobotModel::from_id(id);
        let r = reference(&m);
        for _ in 0..1500 {
            let q = random_joints_in_limits(&m, &mut rng);
            let pose = m.forward(&q);
            let ours = m.inverse(&pose).unwrap();
            let mut theirs = Vec::new();
            for s in r.inverse(&to_opw(&pose)) {
                // Their solution must reproduce the pose in our FK too.
                let back = m.forward(&Joints(s));
                assert!(
                    (back.translation.vector - pose.translation.vector).norm() < 1e-7,
                    "{id}"
                );
                variants_in_limits(&m, &s, &mut theirs);
            }
            assert_eq!(ours.len(), theirs.len(), "{id} q={:?}", q.to_degrees());
            for t in &theirs {
                assert!(
                    ours.iter().any(|s| s.joints.max_abs_diff(t) < 1e-7),
                    "{id}: rs-opw solution {:?} missing",
                    t.to_degrees()
                );
            }
            compared += theirs.len();
        }
    }
    assert!(compared > 3 * 1500);
}

#[test]
fn unreachable_for_both() {
    for id in RobotModelId::ALL {
        let m = RobotModel::from_id(id);
        let r = reference(&m);
        let far = Pose::from_parts(
            Translation3::from(Vector3::new(3.5, 0.0, 1.0)),
            UnitQuaternion::identity(),
        );
        assert!(m.inverse(&far).is_err());
        assert!(r.inverse(&to_opw(&far)).is_empty());
    }
}
