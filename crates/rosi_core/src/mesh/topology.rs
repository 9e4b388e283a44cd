//! Edge adjacency of a triangle mesh: undirected edges, edge → faces, face → neighbours,
//! vertex → faces, boundary loops, connected components, non-manifold elements.
//!
//! Built once in O(n) (a counting sort of the 3·F half-edges by vertex); every neighbour query after
//! that is O(1) (compressed index tables).

use rayon::prelude::*;

use super::{EdgeKey, TriMesh};
use crate::{ComponentId, EdgeId, FaceId, VertexId};

/// No face across an edge, in [`Topology`]'s neighbour table.
const NO_FACE: u32 = u32::MAX;

/// A chain of boundary edges, as vertex ids in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoundaryLoop {
    /// The vertices of the loop, in the direction of the faces' winding (the mesh on the left
    /// when seen from the side the normals point to). The first vertex is not repeated.
    pub vertices: Vec<VertexId>,
    /// The boundary edges, in the same order (`edges[i]` joins `vertices[i]` and the next one).
    pub edges: Vec<EdgeId>,
    /// `false` when the chain could not be closed (inconsistently oriented faces or a
    /// non-manifold boundary vertex cut it open).
    pub closed: bool,
}

/// Edge adjacency of a [`TriMesh`] (a snapshot: rebuild after changing the faces).
///
/// Edge `i` of face `f` joins corners `i` and `(i + 1) % 3`.
#[derive(Clone, Debug)]
pub struct Topology {
    vertex_count: usize,
    edges: Vec<EdgeKey>,
    face_edges: Vec<[EdgeId; 3]>,
    edge_face_offsets: Vec<u32>,
    edge_face_list: Vec<FaceId>,
    /// Per face and edge, the face across ([`NO_FACE`]: none).
    face_neighbors: Vec<[u32; 3]>,
    vertex_face_offsets: Vec<u32>,
    vertex_face_list: Vec<FaceId>,
    faces: Vec<[VertexId; 3]>,
}

impl Topology {
    /// Build the adjacency of `mesh`.
    ///
    /// Edge ids are assigned in sorted [`EdgeKey`] order, so the result is deterministic.
    ///
    /// # Panics
    /// If the mesh has more than 2³² / 3 faces (the half-edge index is a `u32`).
    #[must_use]
    pub fn build(mesh: &TriMesh) -> Self {
        let faces = mesh.faces();
        let nf = faces.len();
        assert!(
            nf <= (u32::MAX / 3) as usize,
            "too many faces for the topology"
        );
        // Half-edges bucketed by the key's first (smaller) vertex with a counting sort, in
        // index order, as (second vertex, half-edge index = 3 f + corner); then each bucket's
        // few entries sorted: all half-edges in key order, then index order.
        let nv = mesh.vertex_count();
        let key_of = |f: &[VertexId; 3], i: usize| EdgeKey::new(f[i], f[(i + 1) % 3]);
        let mut start = vec![0u32; nv + 1];
        for f in faces {
            for i in 0..3 {
                start[key_of(f, i).a.idx() + 1] += 1;
            }
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut next = start.clone();
        let mut half: Vec<(u32, u32)> = vec![(0, 0); 3 * nf];
        for (fi, f) in faces.iter().enumerate() {
            #[expect(
                clippy::cast_possible_truncation,
                reason = "nf ≤ u32::MAX / 3 (asserted)"
            )]
            let base = 3 * fi as u32;
            for i in 0..3 {
                let k = key_of(f, i);
                let slot = &mut next[k.a.idx()];
                half[*slot as usize] = (k.b.0, base + i as u32);
                *slot += 1;
            }
        }
        drop(next);
        for v in 0..nv {
            half[start[v] as usize..start[v + 1] as usize].sort_unstable();
        }
        let mut edges = Vec::with_capacity(half.len() / 2 + 1);
        let mut face_edges = vec![[EdgeId(0); 3]; nf];
        let mut edge_face_offsets = Vec::with_capacity(half.len() / 2 + 2);
        let mut edge_face_list = Vec::with_capacity(half.len());
        let mut face_neighbors = vec![[NO_FACE; 3]; nf];
        for v in 0..nv {
            let bucket = &half[start[v] as usize..start[v + 1] as usize];
            let mut i = 0;
            while i < bucket.len() {
                let b = bucket[i].0;
                let mut j = i;
                while j < bucket.len() && bucket[j].0 == b {
                    j += 1;
                }
                let eid = EdgeId::from_idx(edges.len());
                edges.push(EdgeKey {
                    a: VertexId::from_idx(v),
                    b: VertexId(b),
                });
                #[expect(
                    clippy::cast_possible_truncation,
                    reason = "≤ 3·nf half-edges fit in u32"
                )]
                edge_face_offsets.push(edge_face_list.len() as u32);
                for &(_, he) in &bucket[i..j] {
                    let (f, c) = ((he / 3) as usize, (he % 3) as usize);
                    face_edges[f][c] = eid;
                    edge_face_list.push(FaceId(he / 3));
                }
                if j - i == 2 {
                    let (ha, hb) = (bucket[i].1, bucket[i + 1].1);
                    let (fa, fb) = (ha / 3, hb / 3);
                    if fa != fb {
                        face_neighbors[fa as usize][(ha % 3) as usize] = fb;
                        face_neighbors[fb as usize][(hb % 3) as usize] = fa;
                    }
                }
                i = j;
            }
        }
        drop(half);
        #[expect(
            clippy::cast_possible_truncation,
            reason = "≤ 3·nf half-edges fit in u32"
        )]
        edge_face_offsets.push(edge_face_list.len() as u32);

        // vertex → faces by counting sort (faces in increasing order per vertex).
        let mut counts = vec![0u32; nv + 1];
        for f in faces {
            for v in f {
                counts[v.idx() + 1] += 1;
            }
        }
        for k in 0..nv {
            counts[k + 1] += counts[k];
        }
        let vertex_face_offsets = counts.clone();
        let mut fill = counts;
        let mut vertex_face_list = vec![FaceId(0); 3 * nf];
        for (fi, f) in faces.iter().enumerate() {
            for v in f {
                let slot = &mut fill[v.idx()];
                vertex_face_list[*slot as usize] = FaceId::from_idx(fi);
                *slot += 1;
            }
        }

        Self {
            vertex_count: nv,
            edges,
            face_edges,
            edge_face_offsets,
            edge_face_list,
            face_neighbors,
            vertex_face_offsets,
            vertex_face_list,
            faces: faces.to_vec(),
        }
    }

    /// Number of undirected edges.
    #[must_use]
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Number of faces the topology was built for.
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.face_edges.len()
    }

    /// All edges, sorted by key; `EdgeId(i)` is `edges()[i]`.
    #[must_use]
    pub fn edges(&self) -> &[EdgeKey] {
        &self.edges
    }

    /// The two vertices of edge `e`.
    #[must_use]
    pub fn edge(&self, e: EdgeId) -> EdgeKey {
        self.edges[e.idx()]
    }

    /// The id of the edge between `u` and `v`, if there is one (O(log E)).
    #[must_use]
    pub fn find_edge(&self, u: VertexId, v: VertexId) -> Option<EdgeId> {
        self.edges
            .binary_search(&EdgeKey::new(u, v))
            .ok()
            .map(EdgeId::from_idx)
    }

    /// The three edges of face `f` (edge `i` joins corners `i` and `i + 1`).
    #[must_use]
    pub fn face_edges(&self, f: FaceId) -> [EdgeId; 3] {
        self.face_edges[f.idx()]
    }

    /// The faces that contain edge `e` (1 on a boundary, 2 inside, more if non-manifold).
    #[must_use]
    pub fn edge_faces(&self, e: EdgeId) -> &[FaceId] {
        let (s, t) = (
            self.edge_face_offsets[e.idx()] as usize,
            self.edge_face_offsets[e.idx() + 1] as usize,
        );
        &self.edge_face_list[s..t]
    }

    /// The neighbour of face `f` across its edge `i`, if that edge is shared by exactly two
    /// faces (`None` on a boundary or a non-manifold edge).
    #[must_use]
    pub fn neighbor(&self, f: FaceId, i: usize) -> Option<FaceId> {
        let g = self.face_neighbors[f.idx()][i];
        (g != NO_FACE).then_some(FaceId(g))
    }

    /// The neighbours of face `f` across its three edges (see [`Topology::neighbor`]).
    #[must_use]
    pub fn neighbors(&self, f: FaceId) -> [Option<FaceId>; 3] {
        let [x, y, z] = self.face_neighbors[f.idx()];
        [x, y, z].map(|g| (g != NO_FACE).then_some(FaceId(g)))
    }

    /// The faces around vertex `v`, in increasing id order.
    #[must_use]
    pub fn vertex_faces(&self, v: VertexId) -> &[FaceId] {
        let (s, t) = (
            self.vertex_face_offsets[v.idx()] as usize,
            self.vertex_face_offsets[v.idx() + 1] as usize,
        );
        &self.vertex_face_list[s..t]
    }

    /// Whether edge `e` lies on the boundary (exactly one face).
    #[must_use]
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        self.edge_faces(e).len() == 1
    }

    /// Edges with more than two faces, in id order.
    #[must_use]
    pub fn non_manifold_edges(&self) -> Vec<EdgeId> {
        (0..self.edges.len())
            .map(EdgeId::from_idx)
            .filter(|&e| self.edge_faces(e).len() > 2)
            .collect()
    }

    /// Boundary edges (exactly one face), in id order.
    #[must_use]
    pub fn boundary_edges(&self) -> Vec<EdgeId> {
        (0..self.edges.len())
            .map(EdgeId::from_idx)
            .filter(|&e| self.is_boundary_edge(e))
            .collect()
    }

    /// Vertices whose incident faces do not form one edge-connected fan (a "bow-tie"), or that lie
    /// on a non-manifold edge; in id order.
    #[must_use]
    pub fn non_manifold_vertices(&self) -> Vec<VertexId> {
        let mut nm_edge_vertex = vec![false; self.vertex_count];
        for e in self.non_manifold_edges() {
            let k = self.edge(e);
            nm_edge_vertex[k.a.idx()] = true;
            nm_edge_vertex[k.b.idx()] = true;
        }
        let flags: Vec<bool> = (0..self.vertex_count)
            .into_par_iter()
            .map(|vi| nm_edge_vertex[vi] || self.fan_count(VertexId::from_idx(vi)) > 1)
            .collect();
        flags
            .iter()
            .enumerate()
            .filter(|(_, f)| **f)
            .map(|(i, _)| VertexId::from_idx(i))
            .collect()
    }

    /// The number of edge-connected fans of faces around `v` (1 for a manifold vertex, 0 for an
    /// isolated one).
    #[must_use]
    pub fn fan_count(&self, v: VertexId) -> usize {
        let star = self.vertex_faces(v);
        if star.len() <= 1 {
            return star.len();
        }
        if self.fan_walk_covers(v, star) {
            return 1;
        }
        self.fan_count_exact(v)
    }

    /// [`Topology::fan_count`] by a union-find over the star of `v` (the slow path).
    fn fan_count_exact(&self, v: VertexId) -> usize {
        let star = self.vertex_faces(v);
        if star.len() <= 1 {
            return star.len();
        }
        // Local union-find over the faces of the star, joined across edges incident to v.
        let mut parent: Vec<usize> = (0..star.len()).collect();
        fn root(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for (li, &f) in star.iter().enumerate() {
            let fv = self.faces[f.idx()];
            for c in 0..3 {
                if fv[c] != v && fv[(c + 1) % 3] != v {
                    continue;
                }
                let e = self.face_edges[f.idx()][c];
                for &g in self.edge_faces(e) {
                    if g == f {
                        continue;
                    }
                    if let Ok(lj) = star.binary_search(&g) {
                        let (a, b) = (root(&mut parent, li), root(&mut parent, lj));
                        if a != b {
                            parent[a.max(b)] = a.min(b);
                        }
                    }
                }
            }
        }
        (0..star.len())
            .filter(|&i| root(&mut parent, i) == i)
            .count()
    }

    /// Whether a walk around `v` from the first face of its `star`, across the edges at `v`
    /// that join exactly two faces, reaches every face of the star (then they form one fan).
    /// Every face has two edges at `v` and every such edge at most one neighbour, so the walk is
    /// a path or a cycle and counts each face once; `false` sends [`Topology::fan_count`] to
    /// the exact count.
    fn fan_walk_covers(&self, v: VertexId, star: &[FaceId]) -> bool {
        // The neighbours of `f` across its two edges at `v`.
        let across = |f: FaceId| {
            let fv = self.faces[f.idx()];
            let c = (0..3).find(|&c| fv[c] == v)?;
            let nb = self.neighbors(f);
            Some((nb[c], nb[(c + 2) % 3]))
        };
        let f0 = star[0];
        let Some((first, second)) = across(f0) else {
            return false;
        };
        if first.is_some() && first == second {
            return false;
        }
        let mut seen = 1;
        for start in [first, second] {
            let (mut prev, mut cur) = (f0, start);
            while let Some(f) = cur {
                if f == f0 {
                    return seen == star.len();
                }
                seen += 1;
                if seen > star.len() {
                    return false;
                }
                let Some((x, y)) = across(f) else {
                    return false;
                };
                cur = match (x, y) {
                    (Some(x), y) if x == prev => y,
                    (x, Some(y)) if y == prev => x,
                    _ => return false,
                };
                prev = f;
            }
        }
        seen == star.len()
    }

    /// The valence (number of distinct edges) of every vertex.
    #[must_use]
    pub fn valences(&self) -> Vec<u32> {
        let mut val = vec![0u32; self.vertex_count];
        for k in &self.edges {
            if k.a != k.b {
                val[k.a.idx()] += 1;
                val[k.b.idx()] += 1;
            }
        }
        val
    }

    /// Edge-connected components: the component of every face (numbered in order of their
    /// smallest face id) and the number of components.
    #[must_use]
    pub fn components(&self) -> (Vec<ComponentId>, usize) {
        let nf = self.face_count();
        let mut parent: Vec<u32> = (0..nf)
            .map(|i| u32::try_from(i).unwrap_or(u32::MAX))
            .collect();
        fn root(p: &mut [u32], mut i: u32) -> u32 {
            while p[i as usize] != i {
                p[i as usize] = p[p[i as usize] as usize];
                i = p[i as usize];
            }
            i
        }
        for e in 0..self.edges.len() {
            let fs = self.edge_faces(EdgeId::from_idx(e));
            let Some((first, rest)) = fs.split_first() else {
                continue;
            };
            for g in rest {
                let (a, b) = (root(&mut parent, first.0), root(&mut parent, g.0));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        let mut label = vec![u32::MAX; nf];
        let mut out = Vec::with_capacity(nf);
        let mut count = 0u32;
        for fi in 0..nf {
            #[expect(clippy::cast_possible_truncation, reason = "face count fits in u32")]
            let r = root(&mut parent, fi as u32) as usize;
            if label[r] == u32::MAX {
                label[r] = count;
                count += 1;
            }
            out.push(ComponentId(label[r]));
        }
        (out, count as usize)
    }

    /// The boundary loops, deterministic: started at the smallest unused boundary edge, following
    /// the winding of the faces.
    #[must_use]
    pub fn boundary_loops(&self) -> Vec<BoundaryLoop> {
        // Directed boundary half-edges u → v (in face winding), indexed by start vertex.
        let mut starts: Vec<(VertexId, VertexId, EdgeId)> = Vec::new();
        for (ei, _) in self.edges.iter().enumerate() {
            let e = EdgeId::from_idx(ei);
            let fs = self.edge_faces(e);
            if fs.len() != 1 {
                continue;
            }
            let f = fs[0];
            let c = (0..3)
                .find(|&c| self.face_edges[f.idx()][c] == e)
                .unwrap_or(0);
            let fv = self.faces[f.idx()];
            starts.push((fv[c], fv[(c + 1) % 3], e));
        }
        if starts.is_empty() {
            return Vec::new();
        }
        let mut by_start = starts.clone();
        by_start.sort_unstable_by_key(|&(u, _, e)| (u, e));
        let mut used = vec![false; by_start.len()];
        let mut pos_of_edge: Vec<(EdgeId, usize)> = by_start
            .iter()
            .enumerate()
            .map(|(i, &(_, _, e))| (e, i))
            .collect();
        pos_of_edge.sort_unstable();

        let mut loops = Vec::new();
        for &(_, _, e0) in &starts {
            let Ok(k) = pos_of_edge.binary_search_by_key(&e0, |&(e, _)| e) else {
                continue;
            };
            let mut cur = pos_of_edge[k].1;
            if used[cur] {
                continue;
            }
            let start_vertex = by_start[cur].0;
            let mut vertices = Vec::new();
            let mut edges = Vec::new();
            let closed = loop {
                used[cur] = true;
                let (u, v, e) = by_start[cur];
                vertices.push(u);
                edges.push(e);
                if v == start_vertex {
                    break true;
                }
                // Next unused half-edge starting at v.
                let lo = by_start.partition_point(|&(s, _, _)| s < v);
                let next = (lo..by_start.len())
                    .take_while(|&i| by_start[i].0 == v)
                    .find(|&i| !used[i]);
                match next {
                    Some(n) => cur = n,
                    None => {
                        vertices.push(v);
                        break false;
                    }
                }
            };
            loops.push(BoundaryLoop {
                vertices,
                edges,
                closed,
            });
        }
        loops
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point3;

    fn quad() -> TriMesh {
        TriMesh::from_arrays(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(1.0, 1.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn quad_has_one_interior_edge_and_one_loop() {
        let t = Topology::build(&quad());
        assert_eq!(t.edge_count(), 5);
        assert_eq!(t.neighbor(FaceId(0), 2), Some(FaceId(1)));
        assert_eq!(t.neighbor(FaceId(1), 0), Some(FaceId(0)));
        assert_eq!(t.neighbor(FaceId(0), 0), None);
        let loops = t.boundary_loops();
        assert_eq!(loops.len(), 1);
        assert!(loops[0].closed);
        assert_eq!(
            loops[0].vertices,
            vec![VertexId(0), VertexId(1), VertexId(2), VertexId(3)]
        );
        assert!(t.non_manifold_edges().is_empty());
        assert!(t.non_manifold_vertices().is_empty());
        assert_eq!(t.components().1, 1);
        assert_eq!(t.valences(), vec![3, 2, 3, 2]);
    }

    #[test]
    fn three_faces_on_one_edge_are_non_manifold() {
        let m = TriMesh::from_arrays(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.5, 1.0, 0.0),
                Point3::new(0.5, -1.0, 0.0),
                Point3::new(0.5, 0.0, 1.0),
            ],
            vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
        )
        .unwrap();
        let t = Topology::build(&m);
        assert_eq!(t.non_manifold_edges().len(), 1);
        assert_eq!(t.non_manifold_vertices(), vec![VertexId(0), VertexId(1)]);
        assert_eq!(t.neighbor(FaceId(0), 0), None);
        assert_eq!(t.components().1, 1);
    }

    #[test]
    fn bow_tie_vertex_is_non_manifold() {
        let m = TriMesh::from_arrays(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(1.0, 1.0, 0.0),
                Point3::new(-1.0, 0.0, 0.0),
                Point3::new(-1.0, -1.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 3, 4]],
        )
        .unwrap();
        let t = Topology::build(&m);
        assert_eq!(t.non_manifold_vertices(), vec![VertexId(0)]);
        assert_eq!(t.components().1, 2);
        assert_eq!(t.boundary_loops().len(), 2);
    }

    #[test]
    fn two_closed_cones_meeting_at_their_tips_make_the_tip_non_manifold() {
        // Every edge has two faces, yet the tip's faces form two fans (closed cycles).
        let mut pos = vec![Point3::new(0.0, 0.0, 0.0)];
        let mut faces = Vec::new();
        for (side, z) in [(0u32, 1.0), (1, -1.0)] {
            let b = 1 + 4 * side;
            for k in 0..3 {
                let a = std::f64::consts::TAU * f64::from(k) / 3.0;
                pos.push(Point3::new(a.cos(), a.sin(), z));
            }
            pos.push(Point3::new(0.0, 0.0, 2.0 * z));
            for k in 0..3 {
                let (u, w) = (b + k, b + (k + 1) % 3);
                if side == 0 {
                    faces.push([0, u, w]);
                    faces.push([w, u, b + 3]);
                } else {
                    faces.push([0, w, u]);
                    faces.push([u, w, b + 3]);
                }
            }
        }
        let m = TriMesh::from_arrays(pos, faces).unwrap();
        let t = Topology::build(&m);
        assert!(t.boundary_edges().is_empty() && t.non_manifold_edges().is_empty());
        assert_eq!(t.fan_count(VertexId(0)), 2);
        assert_eq!(t.non_manifold_vertices(), vec![VertexId(0)]);
        for v in 1..m.vertex_count() {
            assert_eq!(t.fan_count(VertexId::from_idx(v)), 1, "vertex {v}");
        }
    }

    #[test]
    fn edges_come_in_key_order_with_their_faces_in_index_order() {
        // A strip of faces with shuffled vertex numbers, one edge shared by three faces, and
        // faces listed out of vertex order: the same ids as a sort of every half-edge.
        let n = 40u32;
        let perm = |i: u32| (i * 17 + 5) % (2 * n + 2);
        let mut pos = Vec::new();
        for i in 0..=2 * n + 1 {
            pos.push(Point3::new(f64::from(i), f64::from(i % 3), 0.0));
        }
        let mut faces = Vec::new();
        for i in 0..n {
            let (a, b, c, d) = (
                perm(2 * i),
                perm(2 * i + 1),
                perm(2 * i + 2),
                perm(2 * i + 3),
            );
            faces.push([a, b, c]);
            faces.push([c, b, d]);
        }
        faces.push([perm(0), perm(1), perm(5)]);
        faces.push([perm(1), perm(0), perm(7)]);
        let m = TriMesh::from_arrays(pos, faces.clone()).unwrap();
        let t = Topology::build(&m);
        let mut half: Vec<(EdgeKey, u32)> = Vec::new();
        for (fi, f) in faces.iter().enumerate() {
            for i in 0..3 {
                let k = EdgeKey::new(VertexId(f[i]), VertexId(f[(i + 1) % 3]));
                half.push((k, u32::try_from(fi).unwrap()));
            }
        }
        half.sort_unstable_by_key(|&(k, f)| (k.packed(), f));
        let mut keys: Vec<EdgeKey> = half.iter().map(|h| h.0).collect();
        keys.dedup();
        assert_eq!(t.edges(), &keys[..]);
        for (e, k) in keys.iter().enumerate() {
            let want: Vec<FaceId> = half
                .iter()
                .filter(|h| h.0 == *k)
                .map(|h| FaceId(h.1))
                .collect();
            assert_eq!(t.edge_faces(EdgeId::from_idx(e)), &want[..], "edge {k:?}");
        }
        for (fi, f) in faces.iter().enumerate() {
            for (i, e) in t
                .face_edges(FaceId(u32::try_from(fi).unwrap()))
                .iter()
                .enumerate()
            {
                let k = EdgeKey::new(VertexId(f[i]), VertexId(f[(i + 1) % 3]));
                assert_eq!(t.edge(*e), k);
            }
        }
    }
}
