use thiserror::Error;

/// A mesh that violates the [`TriMesh`](super::TriMesh) invariants.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MeshError {
    /// A face refers to a vertex that does not exist.
    #[error(
        "face {face} refers to vertex {vertex}, but the mesh has only {vertex_count} vertices"
    )]
    IndexOutOfRange {
        /// The face index.
        face: usize,
        /// The offending vertex index.
        vertex: u64,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFinite {
        /// The vertex index.
        vertex: usize,
        /// x
        x: f64,
        /// y
        y: f64,
        /// z
        z: f64,
    },
    /// More elements than `u32` ids can address.
    #[error("too many {what}: {count} (at most 4294967295)")]
    TooLarge {
        /// `vertices` or `faces`.
        what: &'static str,
        /// How many there were.
        count: usize,
    },
    /// A per-face attribute has the wrong length.
    #[error("{what} has {got} entries but the mesh has {faces} faces")]
    AttributeLength {
        /// Name of the attribute.
        what: &'static str,
        /// Entries given.
        got: usize,
        /// Faces in the mesh.
        faces: usize,
    },
}
