//! Joint vectors and per-axis limits.

use serde::{Deserialize, Serialize};

/// Six joint angles in radians, in the **ABB controller convention** (what `CJointT()` returns,
/// converted to radians). For the parallel-bar robots (IRB 2400, IRB 4400) axis 3 is the
/// upper-arm inclination relative to the base; the kinematics converts it internally.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Joints(pub [f64; 6]);

impl Joints {
    /// All six axes at zero (ABB calibration position).
    pub const ZERO: Self = Self([0.0; 6]);

    /// Joints from degrees.
    ///
    /// # Examples
    /// ```
    /// let j = rosi_robot::Joints::from_degrees([0.0, 0.0, 0.0, 0.0, 90.0, 0.0]);
    /// assert!((j.0[4] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    /// ```
    #[must_use]
    pub fn from_degrees(deg: [f64; 6]) -> Self {
        Self(deg.map(f64::to_radians))
    }

    /// The angles in degrees.
    #[must_use]
    pub fn to_degrees(&self) -> [f64; 6] {
        self.0.map(f64::to_degrees)
    }

    /// `true` when every angle is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|a| a.is_finite())
    }

    /// The largest absolute per-axis difference to `other` (radians), no wrapping.
    #[must_use]
    pub fn max_abs_diff(&self, other: &Self) -> f64 {
        self.0
            .iter()
            .zip(other.0.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }
}

impl From<[f64; 6]> for Joints {
    fn from(v: [f64; 6]) -> Self {
        Self(v)
    }
}

/// The range of one axis in radians (ABB controller angle), `min <= max`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisRange {
    /// Lower bound (radians).
    pub min: f64,
    /// Upper bound (radians).
    pub max: f64,
}

impl AxisRange {
    /// A range from degrees.
    #[must_use]
    pub fn from_degrees(min_deg: f64, max_deg: f64) -> Self {
        Self {
            min: min_deg.to_radians(),
            max: max_deg.to_radians(),
        }
    }

    /// `true` when `a` lies inside the range, widened by `tol` on both sides.
    #[must_use]
    pub fn contains(&self, a: f64, tol: f64) -> bool {
        a >= self.min - tol && a <= self.max + tol
    }

    /// How far `a` lies outside the range (0 inside).
    #[must_use]
    pub fn violation(&self, a: f64) -> f64 {
        if a < self.min {
            self.min - a
        } else if a > self.max {
            a - self.max
        } else {
            0.0
        }
    }

    /// Width of the range (radians).
    #[must_use]
    pub fn width(&self) -> f64 {
        self.max - self.min
    }
}

/// Per-axis limits of the six axes (ABB controller angles).
pub type JointLimits = [AxisRange; 6];

/// The interaction limit of the parallel-bar robots: a bound on `J3 − J2` in ABB angles (the
/// serial elbow angle), as `*_joint_coupl_bound` in the controller's MOC.cfg.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoupledLimit {
    /// Lower bound on `J3 − J2` (radians).
    pub min: f64,
    /// Upper bound on `J3 − J2` (radians).
    pub max: f64,
}

impl CoupledLimit {
    /// The placeholder of the reference (`−60° ≤ J3 − J2 ≤ +70°`); it reproduces ABB's published
    /// reach of the IRB 2400 and IRB 4400. Replace it by the MOC.cfg values when known.
    pub const REFERENCE_DEFAULT: Self = Self {
        min: -60.0 * std::f64::consts::PI / 180.0,
        max: 70.0 * std::f64::consts::PI / 180.0,
    };

    /// A limit from degrees.
    #[must_use]
    pub fn from_degrees(min_deg: f64, max_deg: f64) -> Self {
        Self {
            min: min_deg.to_radians(),
            max: max_deg.to_radians(),
        }
    }

    /// `true` when `j3 − j2` lies inside, widened by `tol`.
    #[must_use]
    pub fn contains(&self, j2: f64, j3: f64, tol: f64) -> bool {
        let d = j3 - j2;
        d >= self.min - tol && d <= self.max + tol
    }
}
