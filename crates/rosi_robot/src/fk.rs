//! Forward kinematics (closed form, OPW geometry in the ABB convention).

use rosi_core::math::{Matrix3, Point3, Pose, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::joints::Joints;
use crate::model::RobotModel;

/// A rotation matrix and a position: the internal pose form of the hot paths.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    pub(crate) rot: Matrix3,
    pub(crate) pos: Vector3,
}

impl Frame {
    pub(crate) fn from_pose(p: &Pose) -> Self {
        Self {
            rot: *p.rotation.to_rotation_matrix().matrix(),
            pos: p.translation.vector,
        }
    }

    pub(crate) fn to_pose(self) -> Pose {
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rot));
        Pose::from_parts(Translation3::from(self.pos), q)
    }
}

/// `sin`/`cos` of the serial arm angles θ1, θ2 and θ2 + θ3.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ArmTrig {
    pub(crate) s1: f64,
    pub(crate) c1: f64,
    pub(crate) sc2: (f64, f64),
    pub(crate) scp: (f64, f64),
}

impl RobotModel {
    /// Forward kinematics: ABB controller joints → `tool0` (flange frame) in the robot base
    /// frame. The parallel-bar coupling of the IRB 2400/4400 is applied inside.
    ///
    /// # Examples
    /// ```
    /// use rosi_robot::{Joints, RobotModel};
    /// let p = RobotModel::irb2400_16().forward(&Joints::ZERO);
    /// assert!((p.translation.vector - nalgebra::Vector3::new(0.940, 0.0, 1.455)).norm() < 1e-12);
    /// ```
    #[must_use]
    pub fn forward(&self, joints: &Joints) -> Pose {
        self.fk_serial(&self.to_serial(joints)).to_pose()
    }

    /// Forward kinematics to the TCP: `tool` is the TCP frame in the `tool0` frame.
    #[must_use]
    pub fn forward_tcp(&self, joints: &Joints, tool: &Pose) -> Pose {
        self.forward(joints) * tool
    }

    /// Forward kinematics in the world: `base` is the robot base frame in the world, `tool` the
    /// TCP frame in `tool0` (use `Pose::identity()` for `tool0`).
    #[must_use]
    pub fn forward_world(&self, base: &Pose, joints: &Joints, tool: &Pose) -> Pose {
        base * self.forward(joints) * tool
    }

    /// The wrist centre (intersection of axes 4, 5, 6) in the base frame.
    #[must_use]
    pub fn wrist_centre(&self, joints: &Joints) -> Point3 {
        let s = self.to_serial(joints);
        let (r, z) = self.planar_wrist(s[1], s[2]);
        let (s1, c1) = s[0].sin_cos();
        Point3::new(r * c1 - self.opw.b * s1, r * s1 + self.opw.b * c1, z)
    }

    /// Wrist centre in the arm plane: (forward distance from axis 1, height), serial angles.
    pub(crate) fn planar_wrist(&self, t2: f64, t3: f64) -> (f64, f64) {
        let o = &self.opw;
        let (s2, c2) = t2.sin_cos();
        let (sp, cp) = (t2 + t3).sin_cos();
        (
            o.a1 + o.c2 * s2 + o.c3 * cp - o.a2 * sp,
            o.c1 + o.c2 * c2 - o.c3 * sp - o.a2 * cp,
        )
    }

    /// `tool0` in the base frame for serial joint angles.
    #[inline]
    pub(crate) fn fk_serial(&self, s: &[f64; 6]) -> Frame {
        let (s1, c1) = s[0].sin_cos();
        let arm = ArmTrig {
            s1,
            c1,
            sc2: s[1].sin_cos(),
            scp: (s[1] + s[2]).sin_cos(),
        };
        self.fk_serial_arm(s, &arm)
    }

    /// [`Self::fk_serial`] with the sines and cosines of the arm angles (`s[0]`, `s[1]`,
    /// `s[1] + s[2]`) already computed by the caller from the same angle values.
    #[inline]
    pub(crate) fn fk_serial_arm(&self, s: &[f64; 6], arm: &ArmTrig) -> Frame {
        let o = &self.opw;
        let (s1, c1) = (arm.s1, arm.c1);
        let (s2, c2) = arm.sc2;
        let (sp, cp) = arm.scp;
        let (s4, c4) = s[3].sin_cos();
        let (s5, c5) = s[4].sin_cos();
        let (s6, c6) = s[5].sin_cos();
        let px = o.a1 + o.c2 * s2 + o.c3 * cp - o.a2 * sp;
        let pz = o.c1 + o.c2 * c2 - o.c3 * sp - o.a2 * cp;
        #[rustfmt::skip]
        let r0c = Matrix3::new(
            c1 * cp, -s1, c1 * sp,
            s1 * cp,  c1, s1 * sp,
            -sp,     0.0, cp,
        );
        #[rustfmt::skip]
        let rce = Matrix3::new(
            c5,       s5 * s6,                 s5 * c6,
            s4 * s5,  c4 * c6 - s4 * c5 * s6, -c4 * s6 - s4 * c5 * c6,
            -c4 * s5, s4 * c6 + c4 * c5 * s6, -s4 * s6 + c4 * c5 * c6,
        );
        let r0e = r0c * rce;
        let x = r0e.column(0).into_owned();
        let wc = Vector3::new(px * c1 - o.b * s1, px * s1 + o.b * c1, pz);
        let pos = wc + x * o.c4;
        let rot =
            Matrix3::from_columns(&[-r0e.column(2).into_owned(), r0e.column(1).into_owned(), x]);
        Frame { rot, pos }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotModelId;

    #[test]
    fn tool0_at_zero_matches_reference() {
        let expect = [
            (RobotModelId::IRB2400_16, [0.940, 0.0, 1.455]),
            (RobotModelId::IRB4400_60, [1.220, 0.0, 1.720]),
            (RobotModelId::IRB6620, [1.407, 0.0, 1.855]),
        ];
        let h = std::f64::consts::FRAC_1_SQRT_2;
        for (id, p) in expect {
            let m = RobotModel::from_id(id);
            let pose = m.forward(&Joints::ZERO);
            assert!(
                (pose.translation.vector - Vector3::from(p)).norm() < 1e-12,
                "{id}"
            );
            let q = rosi_core::math::quat_to_wxyz(&pose.rotation);
            for (a, b) in q.iter().zip([h, 0.0, h, 0.0]) {
                assert!((a - b).abs() < 1e-12, "{id}: {q:?}");
            }
        }
    }

    #[test]
    fn axis_directions_follow_abb_convention() {
        let m = RobotModel::irb6620();
        let z0 = m.forward(&Joints::ZERO).translation.vector;
        // A2 positive tilts the lower arm forward: the flange moves forward (+x).
        let p = m
            .forward(&Joints::from_degrees([0.0, 10.0, 0.0, 0.0, 0.0, 0.0]))
            .translation
            .vector;
        assert!(p.x > z0.x);
        // A3 positive tilts the upper arm down.
        let p = m
            .forward(&Joints::from_degrees([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]))
            .translation
            .vector;
        assert!(p.z < z0.z);
        // A1 positive turns counter-clockwise seen from above.
        let p = m
            .forward(&Joints::from_degrees([10.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
            .translation
            .vector;
        assert!(p.y > 0.0);
        // A5 positive tilts the flange down.
        let p = m
            .forward(&Joints::from_degrees([0.0, 0.0, 0.0, 0.0, 10.0, 0.0]))
            .translation
            .vector;
        assert!(p.z < z0.z);
    }

    #[test]
    fn parallel_bar_keeps_upper_arm_inclination_when_a2_moves() {
        // On the 2400 a pure A2 move keeps the upper arm (and so the flange orientation) fixed.
        let m = RobotModel::irb2400_16();
        let a = m.forward(&Joints::ZERO);
        let b = m.forward(&Joints::from_degrees([0.0, 20.0, 0.0, 0.0, 0.0, 0.0]));
        assert!(a.rotation.angle_to(&b.rotation) < 1e-12);
        let c =
            RobotModel::irb6620().forward(&Joints::from_degrees([0.0, 20.0, 0.0, 0.0, 0.0, 0.0]));
        assert!((c.rotation.angle_to(&a.rotation) - 20f64.to_radians()).abs() < 1e-12);
    }
}
