//! Shared helpers: a deterministic RNG, random joints within limits, pose comparison.

use rosi_core::math::Pose;
use rosi_robot::{Joints, RobotModel};

/// SplitMix64: small, seeded, deterministic.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// Random joints inside every axis limit and the coupled limit, kept 1e-6 rad away from the
/// bounds and with |A5| > 1e-3 (away from the wrist singularity, where A4/A6 are not unique).
pub fn random_joints_in_limits(m: &RobotModel, rng: &mut Rng) -> Joints {
    loop {
        let l = m.joint_limits();
        let j = Joints(std::array::from_fn(|i| {
            rng.uniform(l[i].min + 1e-6, l[i].max - 1e-6)
        }));
        let coupled_ok = m.coupled_limit().is_none_or(|c| {
            let d = j.0[2] - j.0[1];
            d > c.min + 1e-6 && d < c.max - 1e-6
        });
        if coupled_ok && j.0[4].abs() > 1e-3 {
            return j;
        }
    }
}

/// (position error in metres, rotation angle error in radians).
pub fn pose_error(a: &Pose, b: &Pose) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

/// Largest per-axis difference modulo 2π.
pub fn wrapped_diff(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| {
            let d = (x - y).rem_euclid(std::f64::consts::TAU);
            d.min(std::f64::consts::TAU - d)
        })
        .fold(0.0, f64::max)
}
