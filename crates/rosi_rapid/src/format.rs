//! Number and data formatting for RAPID (mm, deg, quaternions with q1 ≥ 0).

use rosi_core::math::{Pose, UnitQuaternion};

use crate::RapidError;

/// A number with at most `decimals` decimals, trailing zeros removed, no `-0`.
#[must_use]
pub fn num(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    };
    if s == "-0" {
        "0".to_owned()
    } else {
        s
    }
}

/// Millimetres from metres, 3 decimals.
#[must_use]
pub fn mm(x_m: f64) -> String {
    num(x_m * 1e3, 3)
}

/// The quaternion `[w, x, y, z]` with `w ≥ 0`, normalised in f64 and rounded to 9 decimals.
///
/// # Errors
/// [`RapidError::Quaternion`] when the rounded quaternion's norm is off by more than 1e-5.
pub fn quat(q: &UnitQuaternion, what: &str) -> Result<[f64; 4], RapidError> {
    let c = q.coords; // x, y, z, w
    let mut v = [c.w, c.x, c.y, c.z];
    let n = v.iter().map(|a| a * a).sum::<f64>().sqrt();
    if !(n.is_finite() && n > 0.5) {
        return Err(RapidError::Quaternion {
            what: what.to_owned(),
            norm: n,
        });
    }
    let flip = if v[0] < 0.0
        || (v[0] == 0.0
            && v.iter()
                .skip(1)
                .find(|a| **a != 0.0)
                .is_some_and(|a| *a < 0.0))
    {
        -1.0
    } else {
        1.0
    };
    for a in &mut v {
        *a = (flip * *a / n * 1e9).round() / 1e9;
        if *a == 0.0 {
            *a = 0.0; // no negative zero
        }
    }
    let rn = v.iter().map(|a| a * a).sum::<f64>().sqrt();
    if (rn - 1.0).abs() > 1e-5 {
        return Err(RapidError::Quaternion {
            what: what.to_owned(),
            norm: rn,
        });
    }
    Ok(v)
}

/// `[w,x,y,z]` as RAPID text.
#[must_use]
pub fn quat_text(q: &[f64; 4]) -> String {
    format!(
        "[{},{},{},{}]",
        num(q[0], 9),
        num(q[1], 9),
        num(q[2], 9),
        num(q[3], 9)
    )
}

/// `[[x,y,z],[q1,q2,q3,q4]]` (mm) of a pose.
///
/// # Errors
/// As [`quat`].
pub fn pose_text(p: &Pose, what: &str) -> Result<String, RapidError> {
    let t = p.translation.vector;
    Ok(format!(
        "[[{},{},{}],{}]",
        mm(t.x),
        mm(t.y),
        mm(t.z),
        quat_text(&quat(&p.rotation, what)?)
    ))
}

/// The six "not connected" external axes.
pub const EXTAX: &str = "[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]";

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use rosi_core::math::Vector3;

    #[test]
    fn numbers() {
        assert_eq!(num(1.5, 3), "1.5");
        assert_eq!(num(-0.0001, 3), "0");
        assert_eq!(num(2.0, 3), "2");
        assert_eq!(num(-1234.56789, 3), "-1234.568");
        assert_eq!(mm(0.835), "835");
    }

    #[test]
    fn quaternions_have_positive_w_and_unit_norm() {
        let q = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 3.5);
        let v = quat(&q, "t").unwrap();
        assert!(v[0] >= 0.0);
        assert!((v.iter().map(|a| a * a).sum::<f64>() - 1.0).abs() < 1e-8);
        let id = quat(&UnitQuaternion::identity(), "t").unwrap();
        assert_eq!(quat_text(&id), "[1,0,0,0]");
    }
}
