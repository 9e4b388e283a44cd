#![doc = include_str!("../README.md")]

mod bvh;
mod edit;
mod features;
mod options;
mod remesh;
mod sizing;

pub use options::{IterationCounts, RemeshError, RemeshOptions, RemeshReport};
pub use remesh::{remesh, remesh_with_clock};
