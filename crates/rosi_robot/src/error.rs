//! Error types of the robot library.

use crate::confdata::ConfData;
use crate::model::RobotModelId;

/// Errors building or configuring a robot model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The model name is not one of the supported robots.
    #[error("unknown robot model '{name}' (expected IRB2400_16, IRB4400_60, IRB6620 or irb2400, irb4400, irb6620)")]
    UnknownModel {
        /// The name given.
        name: String,
    },
    /// Invalid joint limits.
    #[error("invalid limits for axis {axis}: {reason}")]
    InvalidLimits {
        /// Axis number (1–6).
        axis: u8,
        /// What is wrong.
        reason: &'static str,
    },
    /// A coupled limit was given for a serial robot.
    #[error("{model} has no parallel bar; a coupled axis-2/axis-3 limit does not apply")]
    NoParallelBar {
        /// The model.
        model: RobotModelId,
    },
    /// A negative or non-finite clearance margin.
    #[error("invalid clearance margin {value} m (must be finite and >= 0)")]
    InvalidClearance {
        /// The value given.
        value: f64,
    },
}

/// Why a pose has no inverse-kinematics solution.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IkError {
    /// The pose (or the tool / base frame) contains NaN or infinite values.
    #[error("pose is not finite")]
    NonFinitePose,
    /// The wrist centre lies outside the arm's workspace, by `excess_m` metres.
    #[error("out of reach: the wrist centre is {:.3} mm outside the workspace", excess_m * 1e3)]
    OutOfReach {
        /// Distance of the wrist centre outside the reachable shell (metres, > 0).
        excess_m: f64,
    },
    /// Geometric solutions exist, but each violates an axis limit. Reports the branch that
    /// misses its limits by the least.
    #[error("joint limit: axis {axis} would need {:.3}° (range {:.3}° .. {:.3}°)",
        value_rad.to_degrees(), min_rad.to_degrees(), max_rad.to_degrees())]
    JointLimit {
        /// Axis number (1–6).
        axis: u8,
        /// The angle the closest branch needs (radians).
        value_rad: f64,
        /// Lower bound (radians).
        min_rad: f64,
        /// Upper bound (radians).
        max_rad: f64,
    },
    /// Solutions within the axis limits exist, but each violates the coupled limit on `J3 − J2`.
    #[error("coupled limit: J3 - J2 would be {:.3}° (allowed {:.3}° .. {:.3}°)",
        j3_minus_j2_rad.to_degrees(), min_rad.to_degrees(), max_rad.to_degrees())]
    CoupledLimit {
        /// `J3 − J2` of the closest solution (radians).
        j3_minus_j2_rad: f64,
        /// Lower bound (radians).
        min_rad: f64,
        /// Upper bound (radians).
        max_rad: f64,
    },
    /// Solutions exist but none has the requested confdata.
    #[error("no solution with confdata [{}, {}, {}, {}]", requested.cf1, requested.cf4, requested.cf6, requested.cfx)]
    NoMatchingConf {
        /// The confdata asked for.
        requested: ConfData,
    },
    /// A computed solution failed its forward-kinematics check (a bug; please report the pose).
    #[error("internal error: IK solution failed FK verification by {position_m:e} m / {rotation:e} (please report)")]
    Internal {
        /// Position residual (metres).
        position_m: f64,
        /// Rotation residual (largest matrix entry difference).
        rotation: f64,
    },
}
