use proptest::prelude::*;
use rosi_core::mesh::{Topology, TriMesh};
use rosi_core::{FaceId, VertexId};

use crate::fixtures::{grid, sphere};

#[test]
fn closed_sphere_has_euler_characteristic_two() {
    for level in 0..4 {
        let m = sphere(level);
        let t = Topology::build(&m);
        let chi = m.vertex_count() as i64 - t.edge_count() as i64 + m.face_count() as i64;
        assert_eq!(chi, 2, "level {level}");
        assert!(t.boundary_loops().is_empty());
        assert!(t.non_manifold_edges().is_empty());
        assert!(t.non_manifold_vertices().is_empty());
        assert_eq!(t.components().1, 1);
        for f in m.face_ids() {
            assert!(t.neighbors(f).iter().all(Option::is_some));
        }
    }
}

#[test]
fn grid_boundary_loop_runs_around_the_border() {
    let n = 5;
    let m = grid(n);
    let t = Topology::build(&m);
    let loops = t.boundary_loops();
    assert_eq!(loops.len(), 1);
    assert!(loops[0].closed);
    assert_eq!(loops[0].vertices.len(), 4 * n as usize);
    // Counter-clockwise seen from +z (faces wind counter-clockwise).
    let area: f64 = loops[0]
        .vertices
        .iter()
        .zip(loops[0].vertices.iter().cycle().skip(1))
        .map(|(a, b)| {
            let (p, q) = (m.position(*a), m.position(*b));
            p.x * q.y - q.x * p.y
        })
        .sum::<f64>()
        / 2.0;
    assert!(
        (area - f64::from(n * n)).abs() < 1e-9,
        "signed loop area {area}"
    );
}

#[test]
fn neighbour_relation_is_symmetric_and_shares_the_edge() {
    let m = sphere(3);
    let t = Topology::build(&m);
    for f in m.face_ids() {
        for i in 0..3 {
            let g = t.neighbor(f, i).unwrap();
            let e = t.face_edges(f)[i];
            assert!(t.face_edges(g).contains(&e));
            assert!(t.neighbors(g).contains(&Some(f)));
            let k = t.edge(e);
            let fv = m.face(f);
            assert_eq!(rosi_core::mesh::EdgeKey::new(fv[i], fv[(i + 1) % 3]), k);
        }
    }
}

fn random_mesh() -> impl Strategy<Value = TriMesh> {
    (4usize..40).prop_flat_map(|nv| {
        let pts = prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), nv);
        let faces = prop::collection::vec((0..nv as u32, 0..nv as u32, 0..nv as u32), 1..80);
        (pts, faces).prop_map(|(p, f)| {
            TriMesh::from_arrays(
                p.into_iter()
                    .map(|(x, y, z)| rosi_core::math::Point3::new(x, y, z))
                    .collect(),
                f.into_iter().map(|(a, b, c)| [a, b, c]).collect(),
            )
            .unwrap()
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Every face edge is listed once per occurrence, and the face lists sum to 3·F.
    #[test]
    fn edge_face_incidence_is_complete(m in random_mesh()) {
        let t = Topology::build(&m);
        let total: usize = (0..t.edge_count()).map(|e| t.edge_faces(rosi_core::EdgeId::from_idx(e)).len()).sum();
        prop_assert_eq!(total, 3 * m.face_count());
        for f in m.face_ids() {
            for e in t.face_edges(f) {
                prop_assert!(t.edge_faces(e).contains(&f));
            }
        }
        let vf: usize = m.vertex_ids().map(|v| t.vertex_faces(v).len()).sum();
        prop_assert_eq!(vf, 3 * m.face_count());
        // Components partition the faces.
        let (comp, n) = t.components();
        prop_assert_eq!(comp.len(), m.face_count());
        prop_assert!(comp.iter().all(|c| c.idx() < n));
        // Every boundary edge belongs to exactly one loop.
        let mut seen = std::collections::BTreeSet::new();
        for l in t.boundary_loops() {
            for e in l.edges {
                prop_assert!(seen.insert(e));
            }
        }
        prop_assert_eq!(seen.len(), t.boundary_edges().len());
        let _ = (FaceId(0), VertexId(0));
    }
}

/// The fans around vertex `v`, counted by a search over its faces across the edges at `v`
/// (two faces sharing an edge at `v` are in one fan), as `fan_count` defines them.
fn fans_by_search(m: &TriMesh, v: VertexId) -> usize {
    let star: Vec<usize> = (0..m.face_count())
        .filter(|&f| m.faces()[f].contains(&v))
        .collect();
    let shared = |f: usize, g: usize| {
        m.faces()[f]
            .iter()
            .any(|&w| w != v && m.faces()[g].contains(&w))
    };
    let mut seen = vec![false; star.len()];
    let mut fans = 0;
    for s in 0..star.len() {
        if seen[s] {
            continue;
        }
        fans += 1;
        seen[s] = true;
        let mut todo = vec![s];
        while let Some(i) = todo.pop() {
            for j in 0..star.len() {
                if !seen[j] && shared(star[i], star[j]) {
                    seen[j] = true;
                    todo.push(j);
                }
            }
        }
    }
    fans
}

/// `fan_count` (a walk around the vertex, a union-find where the walk does not cover its
/// faces) agrees with a plain search on a grid with a slit, a bow tie at a corner and an edge
/// of three faces.
#[test]
fn fan_counts_agree_with_a_search_on_a_slit_grid_with_a_bow_tie() {
    let g = grid(6);
    let id = |i: u32, j: u32| j * 7 + i;
    let slit = [id(0, 2), id(1, 3), id(0, 3)];
    let mut faces: Vec<[u32; 3]> = g
        .faces()
        .iter()
        .map(|f| f.map(|v| v.0))
        .filter(|f| {
            // The slit: the upper triangles left of x = 3 in row 2.
            !(f[1] == f[0] + 8 && f[2] == f[0] + 7 && f[0] / 7 == 2 && f[0] % 7 < 3)
        })
        .collect();
    assert_eq!(faces.len(), g.face_count() - 3);
    assert!(!faces.contains(&slit));
    let mut pos = g.positions().to_vec();
    let tip = u32::try_from(pos.len()).unwrap();
    pos.push(rosi_core::math::Point3::new(-1.0, -1.0, 0.0));
    pos.push(rosi_core::math::Point3::new(-1.0, 0.0, 1.0));
    faces.push([id(0, 0), tip, tip + 1]);
    pos.push(rosi_core::math::Point3::new(3.0, 3.0, 1.0));
    faces.push([id(3, 3), id(4, 3), tip + 2]);
    let m = TriMesh::from_arrays(pos, faces).unwrap();
    let t = Topology::build(&m);
    let mut several = 0;
    for v in m.vertex_ids() {
        assert_eq!(t.fan_count(v), fans_by_search(&m, v), "vertex {v:?}");
        several += usize::from(t.fan_count(v) > 1);
    }
    assert!(several >= 1, "the bow tie at the corner");
}
