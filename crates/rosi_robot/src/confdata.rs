//! ABB `confdata` `[cf1, cf4, cf6, cfx]`.

use serde::{Deserialize, Serialize};

use crate::joints::Joints;
use crate::model::RobotModel;

/// ABB robot configuration `robconf := [cf1, cf4, cf6, cfx]` of a 6-axis robot.
///
/// * `cf1`, `cf4`, `cf6`: quadrant of axes 1, 4, 6, `floor(angle_deg / 90)` (0 = [0°, 90°),
///   −1 = [−90°, 0°), …). An angle within 1e-9° of a quadrant boundary counts as on it.
/// * `cfx = 4·(wrist centre behind axis 1) + 2·(wrist centre behind the lower arm) + (A5 < 0)`.
///   "Behind axis 1": the wrist centre's x in the frame turned by A1 is negative; "behind the
///   lower arm": the wrist centre is on the rear side of the line through axes 2 and 3 (serial
///   elbow angle, so the parallel-bar coupling is accounted for).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct ConfData {
    /// Quadrant of axis 1.
    pub cf1: i8,
    /// Quadrant of axis 4.
    pub cf4: i8,
    /// Quadrant of axis 6.
    pub cf6: i8,
    /// Arm configuration 0–7.
    pub cfx: u8,
}

impl ConfData {
    /// A confdata from its four numbers.
    #[must_use]
    pub fn new(cf1: i8, cf4: i8, cf6: i8, cfx: u8) -> Self {
        Self { cf1, cf4, cf6, cfx }
    }

    /// The four numbers as RAPID writes them.
    #[must_use]
    pub fn to_array(&self) -> [i32; 4] {
        [
            i32::from(self.cf1),
            i32::from(self.cf4),
            i32::from(self.cf6),
            i32::from(self.cfx),
        ]
    }
}

/// The quadrant `floor(angle / 90°)`, snapping angles within 1e-9° of a boundary onto it.
#[must_use]
pub fn quadrant(angle_rad: f64) -> i8 {
    let q = angle_rad.to_degrees() / 90.0;
    let r = fast_floor(q + 0.5);
    let f = if (q - r).abs() < 1e-9 / 90.0 {
        r
    } else {
        fast_floor(q)
    };
    f.clamp(f64::from(i8::MIN), f64::from(i8::MAX)) as i8
}

/// `floor` without a libm call (baseline x86-64 has no rounding instruction); exact for
/// |x| < 2⁶³, saturating beyond, 0 for NaN.
#[inline]
pub(crate) fn fast_floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

impl RobotModel {
    /// The ABB confdata of ABB joints `joints`.
    ///
    /// # Examples
    /// ```
    /// use rosi_robot::{ConfData, RobotModel};
    /// let m = RobotModel::irb4400_60();
    /// assert_eq!(m.confdata(&m.home()), ConfData::new(0, 0, 0, 0));
    /// ```
    #[must_use]
    pub fn confdata(&self, joints: &Joints) -> ConfData {
        let s = self.to_serial(joints);
        let (r, _) = self.planar_wrist(s[1], s[2]);
        let behind_lower = (s[2] + self.psi).cos() < 0.0;
        self.confdata_from_parts(joints, r < 0.0, behind_lower)
    }

    pub(crate) fn confdata_from_parts(
        &self,
        j: &Joints,
        behind_axis1: bool,
        behind_lower: bool,
    ) -> ConfData {
        let cfx = 4 * u8::from(behind_axis1) + 2 * u8::from(behind_lower) + u8::from(j.0[4] < 0.0);
        ConfData {
            cf1: quadrant(j.0[0]),
            cf4: quadrant(j.0[3]),
            cf6: quadrant(j.0[5]),
            cfx,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_floor_matches_floor() {
        for x in [-3.5, -3.0, -0.5, -0.0, 0.0, 0.3, 1.0, 2.999, 1e15, -1e15] {
            assert_eq!(fast_floor(x), x.floor(), "{x}");
        }
    }

    #[test]
    fn quadrants() {
        let q = |d: f64| quadrant(d.to_radians());
        assert_eq!(q(0.0), 0);
        assert_eq!(q(89.9), 0);
        assert_eq!(q(90.0), 1);
        assert_eq!(q(-0.1), -1);
        assert_eq!(q(-90.0), -1);
        assert_eq!(q(-90.1), -2);
        assert_eq!(q(-180.0), -2);
        assert_eq!(q(400.0), 4);
        assert_eq!(q(-400.0), -5);
    }

    #[test]
    fn cfx_bits() {
        let m = RobotModel::irb6620();
        assert_eq!(
            m.confdata(&Joints::from_degrees([0.0, 0.0, 0.0, 0.0, -30.0, 0.0]))
                .cfx,
            1
        );
        // Upper arm folded far back: wrist behind the lower arm.
        assert_eq!(
            m.confdata(&Joints::from_degrees([0.0, 0.0, -90.0, 0.0, 30.0, 0.0]))
                .cfx,
            2
        );
        // Leaning far back with A2: wrist behind axis 1.
        assert_eq!(
            m.confdata(&Joints::from_degrees([0.0, -60.0, -100.0, 0.0, 30.0, 0.0]))
                .cfx,
            6
        );
        assert_eq!(
            m.confdata(&Joints::from_degrees([
                120.0, 0.0, 0.0, -100.0, 30.0, 200.0
            ])),
            ConfData::new(1, -2, 2, 0)
        );
    }
}
