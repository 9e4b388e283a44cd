//! Edge adjacency (placeholder signatures; implementation follows).
use super::TriMesh;

/// A closed chain of boundary edges, as vertex ids in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoundaryLoop {
    /// The vertices of the loop, in boundary order (the mesh interior on the left).
    pub vertices: Vec<crate::VertexId>,
}

/// Edge adjacency of a [`TriMesh`].
#[derive(Clone, Debug)]
pub struct Topology {
    edge_count: usize,
}

impl Topology {
    /// Build the adjacency of `mesh`.
    #[must_use]
    pub fn build(mesh: &TriMesh) -> Self {
        let _ = mesh;
        todo!()
    }
    /// Number of undirected edges.
    #[must_use]
    pub fn edge_count(&self) -> usize {
        self.edge_count
    }
    /// Boundary loops.
    #[must_use]
    pub fn boundary_loops(&self) -> Vec<BoundaryLoop> {
        todo!()
    }
}
