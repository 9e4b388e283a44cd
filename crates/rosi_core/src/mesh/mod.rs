//! The triangle mesh and everything computed from it.
//!
//! - [`TriMesh`]: positions (metres), triangles, optional per-face [`CadFaceId`](crate::CadFaceId)
//!   and [`PatchId`](crate::PatchId), optional per-vertex normals, the set of feature edges.
//! - [`Topology`]: undirected edges, edge → faces, face → neighbours, vertex → faces; boundary
//!   loops, connected components, non-manifold edges and vertices.
//! - [`repair`]: welding, degenerate and duplicate face removal, consistent orientation.
//! - [`MeshStats`]: counts, area, box, valence and triangle quality.

pub mod edits;
mod error;
pub mod repair;
mod stats;
mod topology;
mod trimesh;

pub use error::MeshError;
pub use stats::{radius_ratio, EdgeLengthStats, MeshStats, QualityStats, ValenceStats};
pub use topology::{BoundaryLoop, Topology};
pub use trimesh::{EdgeKey, TriMesh};
