//! Move durations: TCP speed, axis speed limits and simple acceleration limits.

use rosi_core::math::{Pose, Vector3};
use rosi_robot::Joints;

/// Rest-to-rest time of a move of length `d` at speed `v` with acceleration `a` (trapezoid or
/// triangle profile).
#[must_use]
pub(crate) fn trapezoid(d: f64, v: f64, a: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    if a <= 0.0 || !a.is_finite() {
        return d / v;
    }
    if d * a >= v * v {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

/// Length of the TCP polyline of `poses`.
#[must_use]
pub(crate) fn tcp_length(poses: &[Pose]) -> f64 {
    poses
        .windows(2)
        .map(|w| (w[1].translation.vector - w[0].translation.vector).norm())
        .sum()
}

/// Time of the axes along the samples at full axis speed (`Σ max_i |Δq_i| / v_i`).
#[must_use]
pub(crate) fn axis_time(samples: &[Joints], inv_speed: &[f64; 6]) -> f64 {
    samples
        .windows(2)
        .map(|w| {
            (0..6)
                .map(|i| (w[1].0[i] - w[0].0[i]).abs() * inv_speed[i])
                .fold(0.0, f64::max)
        })
        .sum()
}

/// A joint move from rest to rest: the slowest axis under its speed and acceleration limits,
/// and the TCP speed bound.
#[must_use]
pub(crate) fn joint_move_time(
    a: &Joints,
    b: &Joints,
    speeds: &[f64; 6],
    fraction: f64,
    accel: f64,
    tcp_len: f64,
    tcp_speed: f64,
) -> f64 {
    let axes = (0..6)
        .map(|i| trapezoid((b.0[i] - a.0[i]).abs(), speeds[i] * fraction, accel))
        .fold(0.0, f64::max);
    axes.max(tcp_len / tcp_speed)
}

/// Direction of travel at the start and the end of a polyline (unit, or zero).
#[must_use]
pub(crate) fn end_directions(poses: &[Pose]) -> (Vector3, Vector3) {
    let n = poses.len();
    if n < 2 {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let d = |a: &Pose, b: &Pose| {
        (b.translation.vector - a.translation.vector)
            .try_normalize(1e-12)
            .unwrap_or_else(Vector3::zeros)
    };
    (d(&poses[0], &poses[1]), d(&poses[n - 2], &poses[n - 1]))
}

/// Extra time for slowing down through a corner of angle θ between `incoming` and `outgoing`
/// at speed `v` and acceleration `a`: `v/a · (1 − cos θ)/2` (0 straight on, `v/a` when
/// reversing).
#[must_use]
pub(crate) fn corner_penalty(incoming: &Vector3, outgoing: &Vector3, v: f64, a: f64) -> f64 {
    if a <= 0.0 {
        return 0.0;
    }
    let c = incoming.dot(outgoing).clamp(-1.0, 1.0);
    v / a * (1.0 - c) / 2.0
}

/// Time from the start of a Cartesian move of length `len` to the point `c` along it: the
/// cruise time `base` in proportion to the distance, the start allowance `start` over the first
/// `ramp` metres and the end allowance `end` over the last `ramp` metres (both at most half the
/// move), so that the extra time of slowing down is spent where the robot is slow.
#[must_use]
pub(crate) fn ramp_time(c: f64, len: f64, base: f64, start: f64, end: f64, ramp: f64) -> f64 {
    if len <= 0.0 {
        return base + start + end;
    }
    let c = c.clamp(0.0, len);
    let d = ramp.min(0.5 * len);
    let (into, out) = if d > 0.0 {
        ((c / d).min(1.0), ((c - (len - d)) / d).max(0.0))
    } else {
        (
            if c > 0.0 { 1.0 } else { 0.0 },
            if c >= len { 1.0 } else { 0.0 },
        )
    };
    base * c / len + start * into + end * out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_and_triangle() {
        // 1 m at 1 m/s, 2 m/s²: accelerate 0.25 m in 0.5 s each end → 0.5 m cruise 0.5 s.
        assert!((trapezoid(1.0, 1.0, 2.0) - 1.5).abs() < 1e-12);
        // Short: 0.1 m, never reaches 1 m/s: 2·sqrt(0.05) s.
        assert!((trapezoid(0.1, 1.0, 2.0) - 2.0 * 0.05f64.sqrt()).abs() < 1e-12);
        assert_eq!(trapezoid(0.0, 1.0, 2.0), 0.0);
    }

    #[test]
    fn ramp_time_spends_the_allowances_near_the_ends() {
        // 1 m at 1 s cruise, 0.2 s at the start and 0.1 s at the end, ramps of 0.1 m.
        let f = |c| ramp_time(c, 1.0, 1.0, 0.2, 0.1, 0.1);
        assert_eq!(f(0.0), 0.0);
        assert!((f(0.05) - (0.05 + 0.1)).abs() < 1e-12);
        assert!((f(0.5) - (0.5 + 0.2)).abs() < 1e-12);
        assert!((f(0.95) - (0.95 + 0.2 + 0.05)).abs() < 1e-12);
        assert!((f(1.0) - 1.3).abs() < 1e-12);
        // Monotone, also with ramps longer than half the move.
        let g = |c| ramp_time(c, 0.1, 0.5, 0.2, 0.3, 1.0);
        let mut last = 0.0;
        for i in 0..=100 {
            let v = g(f64::from(i) / 1000.0);
            assert!(v >= last);
            last = v;
        }
        assert!((last - 1.0).abs() < 1e-12);
    }

    #[test]
    fn corner_penalty_grows_with_angle() {
        let x = Vector3::x();
        assert_eq!(corner_penalty(&x, &x, 0.2, 2.0), 0.0);
        assert!((corner_penalty(&x, &-x, 0.2, 2.0) - 0.1).abs() < 1e-12);
        assert!((corner_penalty(&x, &Vector3::y(), 0.2, 2.0) - 0.05).abs() < 1e-12);
    }
}
