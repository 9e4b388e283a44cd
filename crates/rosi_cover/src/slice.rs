//! Plane/mesh intersection: parallel cutting planes through a set of faces, as polylines with
//! surface normals.

use std::collections::HashMap;

use rayon::prelude::*;

use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::{EdgeKey, TriMesh};
use rosi_core::FaceId;

/// One point of a cut line: on a mesh edge, with the surface normal there (the mean of the
/// normals of the sliced faces on either side of the edge).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutPoint {
    /// The point on the edge (m).
    pub p: Point3,
    /// Unit surface normal.
    pub n: Vector3,
    /// The mesh edge the point lies on.
    pub edge: EdgeKey,
}

/// One connected piece of the intersection of a cutting plane with the sliced faces.
#[derive(Clone, Debug, PartialEq)]
pub struct CutLine {
    /// The points in order along the line (at least two).
    pub points: Vec<CutPoint>,
    /// For an open line, the sliced face at its first and at its last point (the line leaves
    /// the sliced faces across the edge of its end point there); `None` for a closed loop.
    pub end_faces: Option<[FaceId; 2]>,
}

impl CutLine {
    /// Whether the line is a closed loop (its last point repeats the first).
    #[must_use]
    pub fn is_closed(&self) -> bool {
        self.end_faces.is_none()
    }

    /// Polyline length (m).
    #[must_use]
    pub fn length(&self) -> f64 {
        self.points
            .windows(2)
            .map(|w| (w[1].p - w[0].p).norm())
            .sum()
    }
}

/// Intersect `faces` of `mesh` with the planes `dir · p = c` for every `c` in `planes` (`dir`
/// unit). Returns per plane its cut lines, open lines first (in the order of their smallest
/// face), then closed loops. Vertices exactly on a plane count as above it, so every crossing
/// lies strictly inside an edge or at its lower end.
///
/// Cost: one pass over the vertices and faces plus the faces each plane crosses (faces are
/// bucketed by the planes their extent along `dir` spans; `planes` should be sorted for that,
/// unsorted planes still give the right lines, each plane then testing every face that
/// crosses any). The pass and the planes run in parallel; the result does not depend on it.
#[must_use]
pub fn slice(mesh: &TriMesh, faces: &[FaceId], dir: &Vector3, planes: &[f64]) -> Vec<Vec<CutLine>> {
    if planes.is_empty() || faces.is_empty() {
        return vec![Vec::new(); planes.len()];
    }
    let pos = mesh.positions();
    let height: Vec<f64> = pos.par_iter().map(|p| p.coords.dot(dir)).collect();
    let sorted = planes.windows(2).all(|w| w[0] <= w[1]);
    // Per face the planes it may cross, in parallel (face order kept): those with
    // lo < c ≤ hi (a plane at lo leaves all vertices above it).
    let spans: Vec<(FaceId, usize, usize)> = faces
        .par_iter()
        .filter_map(|&f| {
            let [a, b, c] = mesh.face(f);
            let (ha, hb, hc) = (height[a.idx()], height[b.idx()], height[c.idx()]);
            let lo = ha.min(hb).min(hc);
            let hi = ha.max(hb).max(hc);
            if sorted {
                // Most faces lie between two planes: one search tells.
                let first = planes.partition_point(|&c| c <= lo);
                if planes.get(first).is_none_or(|&c| c > hi) {
                    return None;
                }
                let last = first + planes[first..].partition_point(|&c| c <= hi);
                Some((f, first, last))
            } else {
                planes
                    .iter()
                    .any(|&c| lo < c && c <= hi)
                    .then_some((f, 0, planes.len()))
            }
        })
        .collect();
    let mut buckets: Vec<Vec<FaceId>> = vec![Vec::new(); planes.len()];
    for &(f, first, last) in &spans {
        for bucket in &mut buckets[first..last] {
            bucket.push(f);
        }
    }
    buckets
        .par_iter()
        .zip(planes)
        .map(|(bucket, &c)| slice_one(mesh, &height, bucket, c))
        .collect()
}

/// One crossing segment of a face: the face, its two crossed edges and its unit normal.
struct Crossing {
    face: FaceId,
    edges: [EdgeKey; 2],
    normal: Vector3,
}

fn slice_one(mesh: &TriMesh, height: &[f64], faces: &[FaceId], c: f64) -> Vec<CutLine> {
    let mut segs: Vec<Crossing> = Vec::new();
    for &f in faces {
        let v = mesh.face(f);
        let above = v.map(|x| height[x.idx()] >= c);
        if above[0] == above[1] && above[1] == above[2] {
            continue;
        }
        // Exactly two of the three edges change sides.
        let mut edges = [EdgeKey::new(v[0], v[1]); 2];
        let mut k = 0;
        for i in 0..3 {
            let j = (i + 1) % 3;
            if above[i] != above[j] && k < 2 {
                edges[k] = EdgeKey::new(v[i], v[j]);
                k += 1;
            }
        }
        if k == 2 {
            segs.push(Crossing {
                face: f,
                edges,
                normal: mesh.face_normal(f).unwrap_or_else(Vector3::zeros),
            });
        }
    }
    // Edge → the (at most two, on a manifold) crossings through it.
    let mut by_edge: HashMap<EdgeKey, [usize; 2]> = HashMap::with_capacity(segs.len() * 2);
    for (i, s) in segs.iter().enumerate() {
        for e in s.edges {
            by_edge
                .entry(e)
                .and_modify(|slot| {
                    if slot[1] == usize::MAX {
                        slot[1] = i;
                    }
                })
                .or_insert([i, usize::MAX]);
        }
    }
    let point_on = |e: EdgeKey| -> Point3 {
        let (pa, pb) = (mesh.position(e.a), mesh.position(e.b));
        let (ha, hb) = (height[e.a.idx()], height[e.b.idx()]);
        let t = if (hb - ha).abs() > 0.0 {
            ((c - ha) / (hb - ha)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        pa + (pb - pa) * t
    };
    let normal_at = |e: EdgeKey| -> Vector3 {
        let mut n = Vector3::zeros();
        if let Some(slot) = by_edge.get(&e) {
            for &i in slot.iter().filter(|&&i| i != usize::MAX) {
                n += segs[i].normal;
            }
        }
        n.try_normalize(1e-300).unwrap_or_else(Vector3::z)
    };
    let other = |e: EdgeKey, from: usize| -> Option<usize> {
        by_edge
            .get(&e)
            .and_then(|s| s.iter().copied().find(|&i| i != from && i != usize::MAX))
    };
    let mk = |e: EdgeKey| CutPoint {
        p: point_on(e),
        n: normal_at(e),
        edge: e,
    };

    let mut used = vec![false; segs.len()];
    let mut lines = Vec::new();
    // Open lines start at a crossing with an edge no other crossing shares.
    for pass in 0..2 {
        for start in 0..segs.len() {
            if used[start] {
                continue;
            }
            let free_end = segs[start]
                .edges
                .iter()
                .position(|&e| other(e, start).is_none());
            if pass == 0 && free_end.is_none() {
                continue;
            }
            let first_edge = segs[start].edges[free_end.unwrap_or(0)];
            let mut points = vec![mk(first_edge)];
            let first_face = segs[start].face;
            let mut cur = start;
            let mut entry = first_edge;
            let mut last_face;
            let mut closed = false;
            loop {
                used[cur] = true;
                last_face = segs[cur].face;
                let [e0, e1] = segs[cur].edges;
                let exit = if e0 == entry { e1 } else { e0 };
                points.push(mk(exit));
                match other(exit, cur) {
                    Some(next) if !used[next] => {
                        cur = next;
                        entry = exit;
                    }
                    Some(next) if next == start => {
                        closed = true;
                        break;
                    }
                    _ => break,
                }
            }
            if points.len() >= 2 {
                lines.push(CutLine {
                    points,
                    end_faces: (!closed || pass == 0).then_some([first_face, last_face]),
                });
            }
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;

    fn grid(n: usize) -> TriMesh {
        let mut pos = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                pos.push(Point3::new(i as f64 / n as f64, j as f64 / n as f64, 0.0));
            }
        }
        let id = |i: usize, j: usize| u32::try_from(j * (n + 1) + i).unwrap();
        let mut faces = Vec::new();
        for j in 0..n {
            for i in 0..n {
                faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        TriMesh::from_arrays(pos, faces).unwrap()
    }

    #[test]
    fn planes_through_a_unit_square_give_one_line_each_of_unit_length() {
        let m = grid(7);
        let faces: Vec<_> = m.face_ids().collect();
        let planes = [0.05, 0.3, 0.5, 0.77, 0.95];
        let cuts = slice(&m, &faces, &Vector3::x(), &planes);
        for (k, lines) in cuts.iter().enumerate() {
            assert_eq!(lines.len(), 1, "plane {k}");
            let l = &lines[0];
            assert!(!l.is_closed());
            assert!((l.length() - 1.0).abs() < 1e-9, "{}", l.length());
            for p in &l.points {
                assert!((p.p.x - planes[k]).abs() < 1e-12);
                assert!((p.n - Vector3::z()).norm() < 1e-12);
            }
        }
        // A plane through a column of vertices still gives one line.
        let cuts = slice(&m, &faces, &Vector3::x(), &[3.0 / 7.0]);
        assert_eq!(cuts[0].len(), 1);
        assert!((cuts[0][0].length() - 1.0).abs() < 1e-9);
        // Planes outside give nothing; unsorted planes give the same lines.
        let a = slice(&m, &faces, &Vector3::x(), &[-1.0, 0.3, 2.0]);
        assert!(a[0].is_empty() && a[2].is_empty());
        let b = slice(&m, &faces, &Vector3::x(), &[2.0, 0.3, -1.0]);
        assert_eq!(a[1], b[1]);
    }

    #[test]
    fn a_plane_through_a_cylinder_ring_gives_a_closed_loop() {
        // A closed tube around z: horizontal planes cut it in loops.
        let (n, rings) = (24, 4);
        let mut pos = Vec::new();
        for r in 0..=rings {
            for i in 0..n {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                pos.push(Point3::new(a.cos(), a.sin(), r as f64 * 0.25));
            }
        }
        let id = |r: usize, i: usize| u32::try_from(r * n + i % n).unwrap();
        let mut faces = Vec::new();
        for r in 0..rings {
            for i in 0..n {
                faces.push([id(r, i), id(r, i + 1), id(r + 1, i + 1)]);
                faces.push([id(r, i), id(r + 1, i + 1), id(r + 1, i)]);
            }
        }
        let m = TriMesh::from_arrays(pos, faces).unwrap();
        let fs: Vec<_> = m.face_ids().collect();
        let cuts = slice(&m, &fs, &Vector3::z(), &[0.6]);
        assert_eq!(cuts[0].len(), 1);
        assert!(cuts[0][0].is_closed());
        let perimeter = 2.0 * n as f64 * (std::f64::consts::PI / n as f64).sin();
        assert!((cuts[0][0].length() - perimeter).abs() < 1e-9);
    }
}
