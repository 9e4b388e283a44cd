//! Golden values from shared/reference/robots.md.

use rosi_core::math::{quat_to_wxyz, Vector3};
use rosi_robot::{ConfData, IkError, Joints, RobotModel, RobotModelId};

#[test]
fn tool0_at_zero_pose() {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    for (id, mm) in [
        (RobotModelId::IRB2400_16, [940.0, 0.0, 1455.0]),
        (RobotModelId::IRB4400_60, [1220.0, 0.0, 1720.0]),
        (RobotModelId::IRB6620, [1407.0, 0.0, 1855.0]),
    ] {
        let m = RobotModel::from_id(id);
        let p = m.forward(&Joints::ZERO);
        assert!(
            (p.translation.vector * 1e3 - Vector3::from(mm)).norm() < 1e-9,
            "{id}"
        );
        let q = quat_to_wxyz(&p.rotation);
        assert!(
            (q[0] - h).abs() < 1e-12
                && q[1].abs() < 1e-12
                && (q[2] - h).abs() < 1e-12
                && q[3].abs() < 1e-12,
            "{id}"
        );
        // The chain of link frames gives the same flange.
        let c = m.link_poses(&Joints::ZERO);
        assert!(
            (c.tool0().translation.vector * 1e3 - Vector3::from(mm)).norm() < 1e-9,
            "{id}"
        );
    }
}

#[test]
fn home_pose_and_its_confdata() {
    for id in RobotModelId::ALL {
        let m = RobotModel::from_id(id);
        assert_eq!(
            m.home().to_degrees().map(|d| (d * 1e9).round() / 1e9),
            [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]
        );
        assert_eq!(m.confdata(&m.home()), ConfData::new(0, 0, 0, 0));
        let sols = m.inverse(&m.forward(&m.home())).unwrap();
        let home = sols
            .iter()
            .find(|s| s.joints.max_abs_diff(&m.home()) < 1e-9)
            .unwrap();
        assert_eq!(home.conf, ConfData::new(0, 0, 0, 0));
        assert!(!home.singularity.any());
    }
}

#[test]
fn wrist_centre_reach_matches_published_reach() {
    // robots.md §3: with −60° ≤ J3 − J2 the maximal wrist-centre reach is 1.550 m (2400) and
    // 1.955 m (4400); without the coupled limit 1.572 / 1.983 m.
    for (id, with, without) in [
        (RobotModelId::IRB2400_16, 1.550, 1.572),
        (RobotModelId::IRB4400_60, 1.955, 1.983),
    ] {
        let m = RobotModel::from_id(id);
        let free = m.clone().with_coupled_limit(None).unwrap();
        let l = *m.joint_limits();
        let (mut best, mut best_free) = (0.0f64, 0.0f64);
        let n = 300;
        for i in 0..=n {
            for k in 0..=n {
                let j2 = l[1].min + l[1].width() * f64::from(i) / f64::from(n);
                let j3 = l[2].min + l[2].width() * f64::from(k) / f64::from(n);
                let j = Joints([0.0, j2, j3, 0.0, 0.0, 0.0]);
                let x = m.wrist_centre(&j).x;
                if m.within_limits(&j, 0.0) {
                    best = best.max(x);
                }
                if free.within_limits(&j, 0.0) {
                    best_free = best_free.max(x);
                }
            }
        }
        assert!((best - with).abs() < 2e-3, "{id}: {best}");
        assert!((best_free - without).abs() < 2e-3, "{id}: {best_free}");
    }
}

#[test]
fn elbow_stretch_angle_matches_reference() {
    // robots.md §6: the elbow-stretch line at θ3,serial ≈ −79.9° (2400), −80.3° (4400), −77.3° (6620).
    for (id, deg) in [
        (RobotModelId::IRB2400_16, -79.9),
        (RobotModelId::IRB4400_60, -80.3),
        (RobotModelId::IRB6620, -77.3),
    ] {
        let m = RobotModel::from_id(id);
        let o = m.opw();
        let stretch = -90.0 - o.a2.atan2(o.c3).to_degrees();
        assert!((stretch - deg).abs() < 0.05, "{id}: {stretch}");
        // Just in front of / behind that line the cfx elbow bit flips (A2 = 0, serial = ABB+0).
        let j = |t3: f64| Joints::from_degrees([0.0, 0.0, t3, 0.0, 30.0, 0.0]);
        if m.joint_limits()[2].contains((stretch - 0.5).to_radians(), 0.0) {
            assert_eq!(m.confdata(&j(stretch + 0.5)).cfx & 2, 0, "{id}");
            assert_eq!(m.confdata(&j(stretch - 0.5)).cfx & 2, 2, "{id}");
        }
    }
}

#[test]
fn coupled_limit_is_reported_and_configurable() {
    let m = RobotModel::irb2400_16();
    // J3 − J2 = −70° violates the default −60° bound; both axes are inside their own ranges.
    let q = Joints::from_degrees([0.0, 50.0, -20.0, 0.0, 40.0, 0.0]);
    assert!(!m.within_limits(&q, 0.0));
    let pose = m.forward(&q);
    match m.inverse(&pose) {
        Err(IkError::CoupledLimit {
            j3_minus_j2_rad, ..
        }) => {
            assert!((j3_minus_j2_rad.to_degrees() + 70.0).abs() < 1e-6);
        }
        Ok(s) => assert!(s.iter().all(|s| s.joints.max_abs_diff(&q) > 1e-6)),
        Err(e) => panic!("{e}"),
    }
    let relaxed = m
        .with_coupled_limit(Some(rosi_robot::CoupledLimit::from_degrees(-80.0, 70.0)))
        .unwrap();
    let sols = relaxed.inverse(&pose).unwrap();
    assert!(sols.iter().any(|s| s.joints.max_abs_diff(&q) < 1e-9));
}

#[test]
fn joint_limit_is_reported() {
    // A1 = 175° is beyond the IRB 6620's ±170°; the rear branches need even more.
    let m = RobotModel::irb6620();
    let pose = m.forward(&Joints::from_degrees([175.0, 0.0, 0.0, 0.0, 40.0, 0.0]));
    match m.inverse(&pose) {
        Err(IkError::JointLimit {
            axis, value_rad, ..
        }) => {
            assert_eq!(axis, 1);
            assert!((value_rad.to_degrees() - 175.0).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn errors_explain_themselves() {
    let e = IkError::OutOfReach { excess_m: 0.1234 };
    assert_eq!(
        e.to_string(),
        "out of reach: the wrist centre is 123.400 mm outside the workspace"
    );
}

#[test]
fn far_pose_behind_the_robot_is_out_of_reach_not_a_joint_limit() {
    // 3 m behind the IRB 4400: the rear shoulder branch would need A1 = 180° (outside ±165°),
    // but the real reason is the reach.
    let m = RobotModel::irb4400_60();
    let p = rosi_core::math::Pose::translation(-3.0, 0.0, 1.0);
    assert!(matches!(m.inverse(&p), Err(IkError::OutOfReach { .. })));
}
