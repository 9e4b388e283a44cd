#![doc = include_str!("../README.md")]

mod confdata;
mod error;
mod fk;
mod ik;
mod joints;
mod links;
mod model;

pub use confdata::{quadrant, ConfData};
pub use error::{IkError, ModelError};
pub use ik::{find_conf, IkOptions, IkSolution, IkSolutions, Singularity, MAX_IK_SOLUTIONS};
pub use joints::{AxisRange, CoupledLimit, JointLimits, Joints};
pub use links::{LinkCollider, LinkId, LinkPoses, LinkShape, PlacedCollider};
pub use model::{OpwParams, RobotModel, RobotModelId, DEFAULT_CLEARANCE_M, HOME_DEG};
