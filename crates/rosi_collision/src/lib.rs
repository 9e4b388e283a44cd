#![doc = include_str!("../README.md")]

mod geometry;
mod grid;
mod motion;
mod options;
mod scene;

pub use motion::{lerp, MotionCheck, MotionFault};
pub use options::CollisionOptions;
pub use scene::{
    Body, BodyShape, Collision, Obstacle, PlacedBody, PoseCheck, RobotIndex, Scene, MAX_BODIES,
};

/// Why a scene cannot be built.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SceneError {
    /// An option outside its range.
    #[error("collision option {field} = {value} is out of range")]
    InvalidOption {
        /// The field of [`CollisionOptions`].
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// Geometry with non-finite numbers or negative sizes.
    #[error("invalid collision geometry: {what}")]
    InvalidGeometry {
        /// What is wrong, naming the task and body.
        what: String,
    },
    /// A robot with more bodies than [`MAX_BODIES`].
    #[error(
        "{task}: {count} collision bodies (links and tool solids), at most {max} are supported"
    )]
    TooManyBodies {
        /// The task.
        task: String,
        /// Bodies requested.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A link shape kind this crate does not know.
    #[error("{task}: unsupported collision shape of link {link}")]
    UnsupportedShape {
        /// The task.
        task: String,
        /// The link.
        link: String,
    },
}
