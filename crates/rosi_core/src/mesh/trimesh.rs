use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use super::MeshError;
use crate::math::{Aabb, Point3, Vector3};
use crate::{CadFaceId, FaceId, PatchId, VertexId};

/// An undirected edge given by its two vertices, stored with `a < b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct EdgeKey {
    /// The smaller vertex id.
    pub a: VertexId,
    /// The larger vertex id.
    pub b: VertexId,
}

impl EdgeKey {
    /// The key of the edge between `u` and `v` (in either order).
    #[must_use]
    pub fn new(u: VertexId, v: VertexId) -> Self {
        if u <= v {
            Self { a: u, b: v }
        } else {
            Self { a: v, b: u }
        }
    }

    /// Packed into one `u64` (`a` high, `b` low), ordering as the key does.
    #[must_use]
    pub fn packed(self) -> u64 {
        (u64::from(self.a.0) << 32) | u64::from(self.b.0)
    }

    /// The inverse of [`EdgeKey::packed`].
    #[must_use]
    pub fn from_packed(p: u64) -> Self {
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the low and high halves are u32"
        )]
        Self {
            a: VertexId((p >> 32) as u32),
            b: VertexId(p as u32),
        }
    }
}

/// An indexed triangle mesh in metres.
///
/// Invariants (checked by [`TriMesh::new`]): every face index is in range, every coordinate is
/// finite, per-face attributes have one entry per face. Faces may still be degenerate or
/// non-manifold; [`super::repair`] cleans them and [`super::Topology`] reports them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    positions: Vec<Point3>,
    faces: Vec<[VertexId; 3]>,
    vertex_normals: Option<Vec<Vector3>>,
    cad_faces: Option<Vec<CadFaceId>>,
    patches: Option<Vec<PatchId>>,
    feature_edges: BTreeSet<EdgeKey>,
}

impl TriMesh {
    /// A mesh from positions and faces, validated.
    ///
    /// # Errors
    /// [`MeshError::IndexOutOfRange`], [`MeshError::NonFinite`] or [`MeshError::TooLarge`].
    pub fn new(positions: Vec<Point3>, faces: Vec<[VertexId; 3]>) -> Result<Self, MeshError> {
        if u32::try_from(positions.len()).is_err() {
            return Err(MeshError::TooLarge {
                what: "vertices",
                count: positions.len(),
            });
        }
        if u32::try_from(faces.len()).is_err() {
            return Err(MeshError::TooLarge {
                what: "faces",
                count: faces.len(),
            });
        }
        for (i, p) in positions.iter().enumerate() {
            if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
                return Err(MeshError::NonFinite {
                    vertex: i,
                    x: p.x,
                    y: p.y,
                    z: p.z,
                });
            }
        }
        let n = positions.len();
        for (fi, f) in faces.iter().enumerate() {
            for v in f {
                if v.idx() >= n {
                    return Err(MeshError::IndexOutOfRange {
                        face: fi,
                        vertex: u64::from(v.0),
                        vertex_count: n,
                    });
                }
            }
        }
        Ok(Self::new_unchecked(positions, faces))
    }

    /// Like [`TriMesh::new`] with plain `u32` indices.
    ///
    /// # Errors
    /// As [`TriMesh::new`].
    pub fn from_arrays(positions: Vec<Point3>, faces: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        let faces = faces.into_iter().map(|f| f.map(VertexId)).collect();
        Self::new(positions, faces)
    }

    /// A mesh without validation. The caller guarantees the invariants of [`TriMesh::new`].
    #[must_use]
    pub fn new_unchecked(positions: Vec<Point3>, faces: Vec<[VertexId; 3]>) -> Self {
        Self {
            positions,
            faces,
            vertex_normals: None,
            cad_faces: None,
            patches: None,
            feature_edges: BTreeSet::new(),
        }
    }

    /// A triangle soup: three fresh vertices per triangle (what STL stores). Weld it with
    /// [`super::repair::weld`].
    ///
    /// # Errors
    /// As [`TriMesh::new`].
    pub fn from_soup(triangles: &[[Point3; 3]]) -> Result<Self, MeshError> {
        let positions: Vec<Point3> = triangles.iter().flatten().copied().collect();
        if u32::try_from(positions.len()).is_err() {
            return Err(MeshError::TooLarge {
                what: "vertices",
                count: positions.len(),
            });
        }
        let faces = (0..triangles.len())
            .map(|i| {
                let b = VertexId::from_idx(3 * i);
                [b, VertexId(b.0 + 1), VertexId(b.0 + 2)]
            })
            .collect();
        Self::new(positions, faces)
    }

    /// Number of vertices (including unreferenced ones).
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// Whether the mesh has no triangles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    /// All vertex positions.
    #[must_use]
    pub fn positions(&self) -> &[Point3] {
        &self.positions
    }

    /// All triangles.
    #[must_use]
    pub fn faces(&self) -> &[[VertexId; 3]] {
        &self.faces
    }

    /// The position of vertex `v`.
    #[must_use]
    pub fn position(&self, v: VertexId) -> &Point3 {
        &self.positions[v.idx()]
    }

    /// The vertices of face `f`.
    #[must_use]
    pub fn face(&self, f: FaceId) -> [VertexId; 3] {
        self.faces[f.idx()]
    }

    /// The three corner positions of face `f`.
    #[must_use]
    pub fn triangle(&self, f: FaceId) -> [Point3; 3] {
        self.faces[f.idx()].map(|v| self.positions[v.idx()])
    }

    /// Iterate over face ids.
    pub fn face_ids(&self) -> impl ExactSizeIterator<Item = FaceId> + use<> {
        (0..self.faces.len()).map(FaceId::from_idx)
    }

    /// Iterate over vertex ids.
    pub fn vertex_ids(&self) -> impl ExactSizeIterator<Item = VertexId> + use<> {
        (0..self.positions.len()).map(VertexId::from_idx)
    }

    /// The non-normalised normal of face `f` (length = twice the area), by the right-hand rule.
    #[must_use]
    pub fn face_normal_scaled(&self, f: FaceId) -> Vector3 {
        let [a, b, c] = self.triangle(f);
        (b - a).cross(&(c - a))
    }

    /// The unit normal of face `f`; `None` for a degenerate triangle.
    #[must_use]
    pub fn face_normal(&self, f: FaceId) -> Option<Vector3> {
        self.face_normal_scaled(f).try_normalize(1e-300)
    }

    /// The area of face `f` (m²).
    #[must_use]
    pub fn face_area(&self, f: FaceId) -> f64 {
        0.5 * self.face_normal_scaled(f).norm()
    }

    /// The centroid of face `f`.
    #[must_use]
    pub fn face_centroid(&self, f: FaceId) -> Point3 {
        let [a, b, c] = self.triangle(f);
        Point3::from((a.coords + b.coords + c.coords) / 3.0)
    }

    /// All unit face normals; a degenerate triangle gets the zero vector.
    #[must_use]
    pub fn face_normals(&self) -> Vec<Vector3> {
        self.face_ids()
            .map(|f| self.face_normal(f).unwrap_or_else(Vector3::zeros))
            .collect()
    }

    /// The total surface area (m²).
    #[must_use]
    pub fn area(&self) -> f64 {
        self.face_ids().map(|f| self.face_area(f)).sum()
    }

    /// The signed enclosed volume (m³); positive for a closed, outward-oriented shell.
    #[must_use]
    pub fn signed_volume(&self) -> f64 {
        self.face_ids()
            .map(|f| {
                let [a, b, c] = self.triangle(f);
                a.coords.dot(&b.coords.cross(&c.coords))
            })
            .sum::<f64>()
            / 6.0
    }

    /// The bounding box of all vertices; `None` for a mesh without vertices.
    #[must_use]
    pub fn bounding_box(&self) -> Option<Aabb> {
        Aabb::from_points(&self.positions)
    }

    /// Vertex normals: the stored ones if present, else area-weighted averages of the incident
    /// face normals (zero for isolated vertices).
    #[must_use]
    pub fn vertex_normals(&self) -> Vec<Vector3> {
        if let Some(n) = &self.vertex_normals {
            return n.clone();
        }
        let mut acc = vec![Vector3::zeros(); self.positions.len()];
        for f in self.face_ids() {
            let n = self.face_normal_scaled(f);
            for v in self.face(f) {
                acc[v.idx()] += n;
            }
        }
        acc.into_iter()
            .map(|n| n.try_normalize(1e-300).unwrap_or_else(Vector3::zeros))
            .collect()
    }

    /// The stored per-vertex normals (from a file or the CAD surface), if any.
    #[must_use]
    pub fn stored_vertex_normals(&self) -> Option<&[Vector3]> {
        self.vertex_normals.as_deref()
    }

    /// Store per-vertex normals (normalised here; zero-length normals stay zero).
    ///
    /// # Errors
    /// [`MeshError::AttributeLength`] if the length differs from the vertex count.
    pub fn set_vertex_normals(&mut self, normals: Option<Vec<Vector3>>) -> Result<(), MeshError> {
        if let Some(n) = &normals {
            if n.len() != self.positions.len() {
                return Err(MeshError::AttributeLength {
                    what: "vertex normals",
                    got: n.len(),
                    faces: self.positions.len(),
                });
            }
        }
        self.vertex_normals = normals.map(|n| {
            n.into_iter()
                .map(|v| {
                    if v.iter().all(|c| c.is_finite()) {
                        v.try_normalize(1e-300).unwrap_or_else(Vector3::zeros)
                    } else {
                        Vector3::zeros()
                    }
                })
                .collect()
        });
        Ok(())
    }

    /// The CAD face id of every triangle, if the mesh came from a CAD model.
    #[must_use]
    pub fn cad_faces(&self) -> Option<&[CadFaceId]> {
        self.cad_faces.as_deref()
    }

    /// Per face, whether a CAD face selection keeps it: its CAD face is in `only` (when given)
    /// and not in `skip`. `None` when the mesh carries no CAD face ids.
    #[must_use]
    pub fn cad_selection(
        &self,
        only: Option<&[CadFaceId]>,
        skip: &[CadFaceId],
    ) -> Option<Vec<bool>> {
        let sorted = |v: &[CadFaceId]| {
            let mut v = v.to_vec();
            v.sort_unstable();
            v
        };
        let only = only.map(sorted);
        let skip = sorted(skip);
        let ids = self.cad_faces()?;
        Some(
            ids.iter()
                .map(|id| {
                    only.as_ref().is_none_or(|o| o.binary_search(id).is_ok())
                        && skip.binary_search(id).is_err()
                })
                .collect(),
        )
    }

    /// Set or clear the per-face CAD face ids.
    ///
    /// # Errors
    /// [`MeshError::AttributeLength`] if the length differs from the face count.
    pub fn set_cad_faces(&mut self, ids: Option<Vec<CadFaceId>>) -> Result<(), MeshError> {
        check_len("CAD face ids", ids.as_ref().map(Vec::len), self.faces.len())?;
        self.cad_faces = ids;
        Ok(())
    }

    /// The patch id of every triangle, if segmented.
    #[must_use]
    pub fn patches(&self) -> Option<&[PatchId]> {
        self.patches.as_deref()
    }

    /// Set or clear the per-face patch ids.
    ///
    /// # Errors
    /// [`MeshError::AttributeLength`] if the length differs from the face count.
    pub fn set_patches(&mut self, ids: Option<Vec<PatchId>>) -> Result<(), MeshError> {
        check_len("patch ids", ids.as_ref().map(Vec::len), self.faces.len())?;
        self.patches = ids;
        Ok(())
    }

    /// The feature edges (sharp creases, CAD face borders), sorted.
    #[must_use]
    pub fn feature_edges(&self) -> &BTreeSet<EdgeKey> {
        &self.feature_edges
    }

    /// Whether the edge between `u` and `v` is a feature edge.
    #[must_use]
    pub fn is_feature_edge(&self, u: VertexId, v: VertexId) -> bool {
        self.feature_edges.contains(&EdgeKey::new(u, v))
    }

    /// Mark (`true`) or clear (`false`) the edge between `u` and `v` as a feature edge.
    /// Ignores a degenerate edge `u == v`.
    pub fn set_feature_edge(&mut self, u: VertexId, v: VertexId, feature: bool) {
        if u == v {
            return;
        }
        let k = EdgeKey::new(u, v);
        if feature {
            self.feature_edges.insert(k);
        } else {
            self.feature_edges.remove(&k);
        }
    }

    /// Remove all feature-edge marks.
    pub fn clear_feature_edges(&mut self) {
        self.feature_edges.clear();
    }

    /// Apply `f` to every position (e.g. a unit scale or a rigid transform). Stored vertex
    /// normals are transformed with `normal_map`.
    pub fn transform(
        &mut self,
        mut f: impl FnMut(&Point3) -> Point3,
        mut normal_map: impl FnMut(&Vector3) -> Vector3,
    ) {
        for p in &mut self.positions {
            *p = f(p);
        }
        if let Some(ns) = &mut self.vertex_normals {
            for n in ns {
                *n = normal_map(n)
                    .try_normalize(1e-300)
                    .unwrap_or_else(Vector3::zeros);
            }
        }
    }

    /// Scale all coordinates by `s` (e.g. millimetres → metres with `s = 1e-3`).
    pub fn scale(&mut self, s: f64) {
        self.transform(|p| Point3::from(p.coords * s), |n| *n * s.signum());
    }

    /// Reverse the winding of face `f` (flips its normal).
    pub fn flip_face(&mut self, f: FaceId) {
        self.faces[f.idx()].swap(1, 2);
    }

    /// Replace all faces and per-face attributes at once (used by repair and editing).
    /// The caller guarantees indices are in range and attributes have one entry per face.
    pub(crate) fn replace_faces(
        &mut self,
        faces: Vec<[VertexId; 3]>,
        cad_faces: Option<Vec<CadFaceId>>,
        patches: Option<Vec<PatchId>>,
    ) {
        debug_assert!(cad_faces.as_ref().is_none_or(|c| c.len() == faces.len()));
        debug_assert!(patches.as_ref().is_none_or(|c| c.len() == faces.len()));
        self.faces = faces;
        self.cad_faces = cad_faces;
        self.patches = patches;
    }

    /// Mutable access to faces for in-crate algorithms that keep the invariants.
    pub(crate) fn faces_mut(&mut self) -> &mut [[VertexId; 3]] {
        &mut self.faces
    }

    /// Replace the vertices, feature edges and normals (used by welding and compaction).
    pub(crate) fn replace_vertices(
        &mut self,
        positions: Vec<Point3>,
        normals: Option<Vec<Vector3>>,
        feature_edges: BTreeSet<EdgeKey>,
    ) {
        self.positions = positions;
        self.vertex_normals = normals;
        self.feature_edges = feature_edges;
    }

    /// Append another mesh (its vertices and faces get new ids after ours). Per-face attributes
    /// are kept when both meshes have them or both lack them; otherwise missing entries are
    /// filled with id 0 for CAD faces and patches.
    pub fn append(&mut self, other: &TriMesh) {
        let off = u32::try_from(self.positions.len()).expect("too many vertices");
        let self_faces = self.faces.len();
        self.positions.extend_from_slice(&other.positions);
        self.faces
            .extend(other.faces.iter().map(|f| f.map(|v| VertexId(v.0 + off))));
        self.vertex_normals = match (self.vertex_normals.take(), &other.vertex_normals) {
            (Some(mut a), Some(b)) => {
                a.extend_from_slice(b);
                Some(a)
            }
            _ => None,
        };
        merge_attr(
            &mut self.cad_faces,
            other.cad_faces.as_deref(),
            self_faces,
            other.faces.len(),
        );
        merge_attr(
            &mut self.patches,
            other.patches.as_deref(),
            self_faces,
            other.faces.len(),
        );
        self.feature_edges
            .extend(other.feature_edges.iter().map(|e| EdgeKey {
                a: VertexId(e.a.0 + off),
                b: VertexId(e.b.0 + off),
            }));
    }
}

fn merge_attr<T: Copy + Default>(
    mine: &mut Option<Vec<T>>,
    theirs: Option<&[T]>,
    mine_len: usize,
    theirs_len: usize,
) {
    match (mine.as_mut(), theirs) {
        (None, None) => {}
        (Some(a), Some(b)) => a.extend_from_slice(b),
        (Some(a), None) => a.extend(std::iter::repeat_n(T::default(), theirs_len)),
        (None, Some(b)) => {
            let mut a = vec![T::default(); mine_len];
            a.extend_from_slice(b);
            *mine = Some(a);
        }
    }
}

fn check_len(what: &'static str, got: Option<usize>, faces: usize) -> Result<(), MeshError> {
    match got {
        Some(got) if got != faces => Err(MeshError::AttributeLength { what, got, faces }),
        _ => Ok(()),
    }
}
