//! Property tests: the laws of FK and IK, on seeded random joints and poses.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rosi_core::math::{Pose, Translation3, UnitQuaternion, Vector3};
use rosi_robot::{find_conf, IkError, IkOptions, Joints, RobotModel, RobotModelId};

use crate::support::{pose_error, wrapped_diff};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5EED_0003),
        failure_persistence: None,
        ..Config::default()
    }
}

fn model_strategy() -> impl Strategy<Value = RobotModelId> {
    prop::sample::select(RobotModelId::ALL.to_vec())
}

/// Joints as fractions of each axis range; mapped into the model's limits by `in_limits`.
fn unit6() -> impl Strategy<Value = [f64; 6]> {
    prop::array::uniform6(1e-6f64..(1.0 - 1e-6))
}

fn in_limits(m: &RobotModel, u: &[f64; 6]) -> Joints {
    let l = m.joint_limits();
    Joints(std::array::from_fn(|i| l[i].min + u[i] * l[i].width()))
}

fn coupled_ok(m: &RobotModel, q: &Joints) -> bool {
    m.coupled_limit().is_none_or(|c| {
        let d = q.0[2] - q.0[1];
        d > c.min + 1e-6 && d < c.max - 1e-6
    })
}

proptest! {
    #![proptest_config(config(3000))]

    /// IK(FK(q)) contains q; every solution maps back to the pose (both FKs), lies in the
    /// limits, carries its own confdata; the set is closed under whole turns of every axis.
    #[test]
    fn ik_of_fk_contains_q_and_every_solution_is_exact(id in model_strategy(), u in unit6()) {
        let m = RobotModel::from_id(id);
        let q = in_limits(&m, &u);
        prop_assume!(coupled_ok(&m, &q) && q.0[4].abs() > 1e-4);
        let pose = m.forward(&q);
        let sols = m.inverse(&pose).map_err(|e| TestCaseError::fail(format!("{id} {q:?}: {e}")))?;
        let hit = sols.iter().find(|s| s.joints.max_abs_diff(&q) < 1e-9);
        prop_assert!(hit.is_some(), "{id}: q={:?} not among {} solutions", q.to_degrees(), sols.len());
        let hit = hit.copied().unwrap_or_else(|| unreachable!());
        prop_assert_eq!(hit.conf, m.confdata(&q));
        prop_assert_eq!(find_conf(&sols, hit.conf).map(|s| s.joints.max_abs_diff(&q) < 1e-9), Some(true));
        for (i, s) in sols.iter().enumerate() {
            let (dp, dr) = pose_error(&m.forward(&s.joints), &pose);
            prop_assert!(dp < 1e-9 && dr < 1e-6 * 1e-3, "{id}: FK error {dp} m {dr} rad");
            let (dp, dr) = pose_error(m.link_poses(&s.joints).tool0(), &pose);
            prop_assert!(dp < 1e-9 && dr < 1e-9, "{id}: chain FK error {dp} m {dr} rad");
            prop_assert!(m.within_limits(&s.joints, 1e-9));
            prop_assert_eq!(s.conf, m.confdata(&s.joints));
            prop_assert!(s.joints.is_finite());
            for other in &sols[..i] {
                prop_assert!(other.joints.max_abs_diff(&s.joints) > 1e-9, "duplicate solution");
            }
            // Closed under whole turns: any ±2π shift of one axis that stays in the limits is
            // itself among the solutions.
            for axis in 0..6 {
                for turn in [-std::f64::consts::TAU, std::f64::consts::TAU] {
                    let mut v = s.joints;
                    v.0[axis] += turn;
                    if m.within_limits(&v, 0.0) {
                        prop_assert!(sols.iter().any(|t| t.joints.max_abs_diff(&v) < 1e-9), "{id}: turn variant missing");
                    }
                }
            }
        }
        // Deterministic: the same query gives the same answer.
        prop_assert_eq!(m.inverse(&pose).ok(), Some(sols));
    }

    /// Arbitrary poses (mostly unreachable): either every solution is exact, or a reason.
    #[test]
    fn arbitrary_poses_solve_exactly_or_say_why(
        id in model_strategy(),
        p in prop::array::uniform3(-2.5f64..2.5),
        r in prop::array::uniform3(-3.2f64..3.2),
    ) {
        let m = RobotModel::from_id(id);
        let pose = Pose::from_parts(Translation3::new(p[0], p[1], p[2] + 1.0), UnitQuaternion::from_scaled_axis(Vector3::from(r)));
        match m.inverse(&pose) {
            Ok(sols) => {
                prop_assert!(!sols.is_empty());
                for s in &sols {
                    let (dp, dr) = pose_error(m.link_poses(&s.joints).tool0(), &pose);
                    prop_assert!(dp < 1e-9 && dr < 1e-9, "{id}: {dp} {dr}");
                    prop_assert!(m.within_limits(&s.joints, 1e-9));
                }
            }
            Err(IkError::OutOfReach { excess_m }) => prop_assert!(excess_m > 0.0),
            Err(IkError::JointLimit { value_rad, min_rad, max_rad, .. }) => {
                prop_assert!(value_rad < min_rad || value_rad > max_rad);
            }
            Err(IkError::CoupledLimit { j3_minus_j2_rad, min_rad, max_rad }) => {
                prop_assert!(j3_minus_j2_rad < min_rad || j3_minus_j2_rad > max_rad);
            }
            Err(e) => prop_assert!(false, "{id}: unexpected {e}"),
        }
    }

    /// World and tool frames: inverse_world ∘ forward_world is the identity on q.
    #[test]
    fn world_and_tool_frames_round_trip(
        id in model_strategy(),
        u in unit6(),
        base_t in prop::array::uniform3(-3.0f64..3.0),
        base_yaw in -3.2f64..3.2,
        tool_t in prop::array::uniform3(-0.3f64..0.3),
        tool_r in prop::array::uniform3(-1.0f64..1.0),
    ) {
        let m = RobotModel::from_id(id);
        let q = in_limits(&m, &u);
        prop_assume!(coupled_ok(&m, &q) && q.0[4].abs() > 1e-4);
        let base = Pose::from_parts(Translation3::from(Vector3::from(base_t)), UnitQuaternion::from_euler_angles(0.0, 0.0, base_yaw));
        let tool = Pose::from_parts(Translation3::from(Vector3::from(tool_t)), UnitQuaternion::from_scaled_axis(Vector3::from(tool_r)));
        let tcp = m.forward_world(&base, &q, &tool);
        let sols = m.inverse_world(&base, &tcp, &tool, &IkOptions::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(sols.iter().any(|s| s.joints.max_abs_diff(&q) < 1e-8));
        for s in &sols {
            let (dp, dr) = pose_error(&m.forward_world(&base, &s.joints, &tool), &tcp);
            prop_assert!(dp < 1e-9 && dr < 1e-9);
        }
        let tcp_base = m.forward_tcp(&q, &tool);
        let sols = m.inverse_tcp(&tcp_base, &tool, &IkOptions::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(sols.iter().any(|s| s.joints.max_abs_diff(&q) < 1e-8));
    }

    /// The closed-form FK equals the chain of link transforms for any angles.
    #[test]
    fn closed_form_fk_equals_link_chain(id in model_strategy(), a in prop::array::uniform6(-7.0f64..7.0)) {
        let m = RobotModel::from_id(id);
        let q = Joints(a);
        let (dp, dr) = pose_error(&m.forward(&q), m.link_poses(&q).tool0());
        prop_assert!(dp < 1e-12 && dr < 1e-12);
        // The chain's link 5 frame sits on the wrist centre.
        let l5 = m.link_poses(&q).get(rosi_robot::LinkId::Link(5)).copied();
        prop_assert!(l5.is_some_and(|p| (p.translation.vector - m.wrist_centre(&q).coords).norm() < 1e-12));
    }
}

#[test]
fn wrist_singular_pose_keeps_a4_plus_a6() {
    for id in RobotModelId::ALL {
        let m = RobotModel::from_id(id);
        let q = Joints::from_degrees([10.0, 5.0, 20.0, 40.0, 0.0, 60.0]);
        let sols = m.inverse(&m.forward(&q)).unwrap();
        let opts = IkOptions::default();
        let s = sols
            .iter()
            .find(|s| {
                wrapped_diff(
                    &[s.joints.0[0], s.joints.0[1], s.joints.0[2], 0.0, 0.0, 0.0],
                    &[q.0[0], q.0[1], q.0[2], 0.0, 0.0, 0.0],
                ) < 1e-9
                    && s.joints.0[3] == opts.wrist_free_j4_rad
            })
            .unwrap();
        assert!(s.singularity.wrist);
        assert!(s.joints.0[4].abs() < 1e-9);
        assert!(
            (wrapped_diff(
                &[s.joints.0[5], 0.0, 0.0, 0.0, 0.0, 0.0],
                &[100f64.to_radians(), 0.0, 0.0, 0.0, 0.0, 0.0]
            )) < 1e-9
        );
        // A hint moves the free angle.
        let hinted = IkOptions {
            wrist_free_j4_rad: q.0[3],
            ..IkOptions::default()
        };
        let sols = m.inverse_with(&m.forward(&q), &hinted).unwrap();
        assert!(
            sols.iter().any(|s| s.joints.max_abs_diff(&q) < 1e-9),
            "{id}"
        );
    }
}

#[test]
fn shoulder_singular_pose_is_flagged() {
    // Wrist centre on axis 1 (IRB 6620: lower arm back, upper arm up over the base).
    let m = RobotModel::irb6620();
    let o = *m.opw();
    // Find A3 (serial = ABB) for A2 = −(something) so that the wrist centre x is 0.
    let j2 = -20f64.to_radians();
    let mut lo = -170f64.to_radians();
    let mut hi = 60f64.to_radians();
    let x = |j3: f64| m.wrist_centre(&Joints([0.0, j2, j3, 0.0, 0.5, 0.0])).x;
    assert!(x(lo) * x(hi) < 0.0, "{} {}", x(lo), x(hi));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (x(mid) > 0.0) == (x(hi) > 0.0) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let q = Joints([0.3, j2, 0.5 * (lo + hi), 0.2, 0.5, 0.1]);
    assert!(m.wrist_centre(&q).coords.xy().norm() < 1e-12, "{}", o.a1);
    let sols = m.inverse(&m.forward(&q)).unwrap();
    assert!(sols.iter().all(|s| s.singularity.shoulder));
    for s in &sols {
        let (dp, dr) = pose_error(&m.forward(&s.joints), &m.forward(&q));
        assert!(dp < 1e-9 && dr < 1e-9);
    }
}

proptest! {
    #![proptest_config(config(1500))]

    /// Near the wrist singularity (|A5| from 1e-11 to 1e-3 rad): every solution is still exact,
    /// finite and flagged, and one solution is the original up to the ill-conditioned A4/A6
    /// split (their sum is kept).
    #[test]
    fn near_wrist_singularity_stays_exact(
        id in model_strategy(),
        u in unit6(),
        log_a5 in -11.0f64..-3.0,
        neg in any::<bool>(),
    ) {
        let m = RobotModel::from_id(id);
        let mut q = in_limits(&m, &u);
        q.0[4] = if neg { -(10f64.powf(log_a5)) } else { 10f64.powf(log_a5) };
        prop_assume!(coupled_ok(&m, &q));
        let pose = m.forward(&q);
        let sols = m.inverse(&pose).map_err(|e| TestCaseError::fail(e.to_string()))?;
        for s in &sols {
            prop_assert!(s.joints.is_finite());
            let (dp, dr) = pose_error(m.link_poses(&s.joints).tool0(), &pose);
            prop_assert!(dp < 1e-9 && dr < 1e-9, "{id}: {dp} {dr}");
        }
        let close = sols.iter().find(|s| {
            let a = s.joints.0;
            wrapped_diff(&[a[0], a[1], a[2], a[3] + a[5], 0.0, 0.0], &[q.0[0], q.0[1], q.0[2], q.0[3] + q.0[5], 0.0, 0.0]) < 1e-7
                && (a[4] - q.0[4]).abs() < 1e-7
        });
        prop_assert!(close.is_some_and(|s| s.singularity.wrist), "{id}: {:?}", q.to_degrees());
    }
}

#[test]
fn axis1_at_plus_minus_180_gives_both_turns() {
    let m = RobotModel::irb2400_16();
    let q = Joints::from_degrees([180.0, 10.0, 20.0, 30.0, 40.0, 50.0]);
    let sols = m.inverse(&m.forward(&q)).unwrap();
    let mut q2 = q;
    q2.0[0] = -std::f64::consts::PI;
    assert!(sols.iter().any(|s| s.joints.max_abs_diff(&q) < 1e-9));
    assert!(sols.iter().any(|s| s.joints.max_abs_diff(&q2) < 1e-9));
}

#[test]
fn axis6_turn_variants_on_the_2400() {
    // A6 ±400°: a 10° flange angle also appears as −350° and 370°.
    let m = RobotModel::irb2400_16();
    let q = Joints::from_degrees([0.0, 10.0, 20.0, 30.0, 40.0, 10.0]);
    let sols = m.inverse(&m.forward(&q)).unwrap();
    for a6 in [-350.0f64, 10.0, 370.0] {
        let mut v = q;
        v.0[5] = a6.to_radians();
        let s = sols
            .iter()
            .find(|s| s.joints.max_abs_diff(&v) < 1e-9)
            .unwrap();
        assert_eq!(s.conf.cf6, rosi_robot::quadrant(a6.to_radians()));
    }
}

#[test]
fn solution_order_follows_cfx_then_turns() {
    let m = RobotModel::irb6620();
    let sols = m
        .inverse(&m.forward(&Joints::from_degrees([20.0, 10.0, -30.0, 40.0, 50.0, 60.0])))
        .unwrap();
    for w in sols.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        assert!(a.conf.cfx <= b.conf.cfx, "{:?} {:?}", a.conf, b.conf);
        if a.conf.cfx == b.conf.cfx {
            let lex = a
                .joints
                .0
                .iter()
                .zip(b.joints.0.iter())
                .find(|(x, y)| x != y)
                .map(|(x, y)| x < y);
            assert_eq!(lex, Some(true), "{:?} {:?}", a.joints, b.joints);
        }
    }
    assert!(sols.len() >= 4);
}
