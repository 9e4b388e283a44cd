//! The sink the readers write into.

use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::units::LengthUnit;
use rosi_core::VertexId;

use super::MeshIoError;

/// Collects vertices (in file units), optional per-vertex normals and triangles while a file is
/// read; [`MeshBuilder::build`] converts to metres and checks the [`TriMesh`] invariants.
///
/// Readers only append; they have already checked indices and finiteness with file locations,
/// so `build` failing means a reader bug.
///
/// # Examples
/// ```
/// use rosi_core::units::LengthUnit;
/// use rosi_io::mesh::MeshBuilder;
///
/// let mut b = MeshBuilder::new();
/// b.push_vertex([0.0, 0.0, 0.0]);
/// b.push_vertex([1000.0, 0.0, 0.0]);
/// b.push_vertex([0.0, 1000.0, 0.0]);
/// b.push_triangle([0, 1, 2]);
/// let mesh = b.build(LengthUnit::Mm)?;
/// assert_eq!(mesh.positions()[1].x, 1.0); // metres
/// # Ok::<(), rosi_io::mesh::MeshIoError>(())
/// ```
#[derive(Clone, Debug, Default)]
pub struct MeshBuilder {
    pub(crate) positions: Vec<Point3>,
    pub(crate) normals: Option<Vec<Vector3>>,
    pub(crate) faces: Vec<[VertexId; 3]>,
}

impl MeshBuilder {
    /// An empty builder.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Reserve room for `vertices` more vertices and `triangles` more triangles.
    pub fn reserve(&mut self, vertices: usize, triangles: usize) {
        self.positions.reserve(vertices);
        self.faces.reserve(triangles);
    }

    /// Append a vertex (file units); returns its index.
    pub fn push_vertex(&mut self, p: [f64; 3]) -> usize {
        self.positions.push(Point3::new(p[0], p[1], p[2]));
        self.positions.len() - 1
    }

    /// Append a triangle of vertex indices.
    pub fn push_triangle(&mut self, f: [u32; 3]) {
        self.faces.push(f.map(VertexId));
    }

    /// Set per-vertex normals (one per vertex at [`MeshBuilder::build`] time, or it fails).
    pub fn set_normals(&mut self, normals: Option<Vec<[f64; 3]>>) {
        self.normals = normals.map(|n| n.into_iter().map(Vector3::from).collect());
    }

    /// Vertices so far.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Triangles so far.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.faces.len()
    }

    /// The mesh in metres, with coordinates given in `units`.
    ///
    /// # Errors
    /// [`MeshIoError::Mesh`] if an index is out of range, a coordinate is not finite, the mesh
    /// is too large for `u32` ids or the normals do not match the vertices.
    pub fn build(self, units: LengthUnit) -> Result<TriMesh, MeshIoError> {
        let Self {
            mut positions,
            normals,
            faces,
        } = self;
        let s = units.metres_per_unit();
        if s != 1.0 {
            for p in &mut positions {
                p.coords *= s;
            }
        }
        let mut mesh = TriMesh::new(positions, faces)
            .map_err(|source| MeshIoError::Mesh { path: None, source })?;
        if normals.is_some() {
            mesh.set_vertex_normals(normals)
                .map_err(|source| MeshIoError::Mesh { path: None, source })?;
        }
        Ok(mesh)
    }
}
