#![doc = include_str!("../README.md")]

mod bvh;
mod edit;
mod features;
mod options;
mod remesh;

pub use options::{IterationCounts, RemeshError, RemeshOptions, RemeshReport};
pub use remesh::remesh;
