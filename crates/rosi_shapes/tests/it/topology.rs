//! Watertightness, manifoldness, orientation, Euler characteristic, welding — computed here from
//! the face list alone, and cross-checked with `rosi_core::mesh::Topology`.

use std::collections::BTreeMap;

use rosi_core::mesh::{Topology, TriMesh};
use rosi_shapes::ShapeKind;

use crate::{shape, TARGETS};

#[derive(Debug, Default)]
struct EdgeCensus {
    vertices_used: usize,
    edges: usize,
    boundary_edges: usize,
    non_manifold_edges: usize,
    /// Edges with two faces that traverse it in the same direction.
    misoriented_edges: usize,
    boundary_loops: usize,
    components: usize,
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

fn census(mesh: &TriMesh) -> EdgeCensus {
    let mut half: Vec<(u32, u32, bool)> = Vec::with_capacity(3 * mesh.face_count());
    let mut used = vec![false; mesh.vertex_count()];
    let mut parent: Vec<usize> = (0..mesh.vertex_count()).collect();
    for f in mesh.faces() {
        for i in 0..3 {
            let (u, v) = (f[i].0, f[(i + 1) % 3].0);
            assert_ne!(u, v, "degenerate face {f:?}");
            half.push((u.min(v), u.max(v), u < v));
            used[u as usize] = true;
            let (ru, rv) = (find(&mut parent, u as usize), find(&mut parent, v as usize));
            parent[ru] = rv;
        }
    }
    half.sort_unstable();
    let mut c = EdgeCensus::default();
    let mut boundary_next: BTreeMap<u32, u32> = BTreeMap::new();
    let mut i = 0;
    while i < half.len() {
        let mut j = i;
        while j < half.len() && half[j].0 == half[i].0 && half[j].1 == half[i].1 {
            j += 1;
        }
        c.edges += 1;
        match j - i {
            1 => {
                c.boundary_edges += 1;
                let (a, b, fwd) = half[i];
                let (u, v) = if fwd { (a, b) } else { (b, a) };
                assert!(
                    boundary_next.insert(u, v).is_none(),
                    "boundary vertex {u} used twice"
                );
            }
            2 => {
                if half[i].2 == half[i + 1].2 {
                    c.misoriented_edges += 1;
                }
            }
            _ => c.non_manifold_edges += 1,
        }
        i = j;
    }
    c.vertices_used = used.iter().filter(|&&u| u).count();
    let mut seen = BTreeMap::new();
    for &start in boundary_next.keys() {
        if seen.contains_key(&start) {
            continue;
        }
        c.boundary_loops += 1;
        let mut v = start;
        while seen.insert(v, ()).is_none() {
            v = boundary_next[&v];
        }
        assert_eq!(v, start, "boundary chain does not close");
    }
    c.components = (0..mesh.vertex_count())
        .filter(|&v| used[v] && find(&mut parent, v) == v)
        .count();
    c
}

fn euler(c: &EdgeCensus, faces: usize) -> i64 {
    c.vertices_used as i64 - c.edges as i64 + faces as i64
}

#[test]
fn closed_shapes_are_watertight_consistently_oriented_and_of_the_right_genus() {
    for kind in ShapeKind::ALL {
        let genus = match kind {
            ShapeKind::Torus => 1,
            ShapeKind::PlateHoles => 5,
            _ => 0,
        };
        for t in TARGETS {
            let m = shape(kind, t);
            let c = census(&m);
            let ctx = format!("{kind} at {t}: {c:?}");
            assert_eq!(
                c.vertices_used,
                m.vertex_count(),
                "unreferenced vertices, {ctx}"
            );
            assert_eq!(c.non_manifold_edges, 0, "{ctx}");
            assert_eq!(c.misoriented_edges, 0, "{ctx}");
            assert_eq!(c.components, 1, "{ctx}");
            if !kind.is_closed() {
                assert_eq!(c.boundary_loops, 1, "{ctx}");
                // A disc: χ = 1.
                assert_eq!(euler(&c, m.face_count()), 1, "{ctx}");
            } else {
                assert_eq!(c.boundary_edges, 0, "{ctx}");
                assert_eq!(euler(&c, m.face_count()), 2 - 2 * genus, "{ctx}");
                assert!(m.signed_volume() > 0.0, "{ctx}");
            }
        }
    }
}

#[test]
fn core_topology_agrees() {
    for kind in ShapeKind::ALL {
        let m = shape(kind, 3_000);
        let topo = Topology::build(&m);
        let c = census(&m);
        assert_eq!(topo.edge_count(), c.edges, "{kind}");
        assert!(topo.non_manifold_edges().is_empty(), "{kind}");
        assert_eq!(topo.boundary_loops().len(), c.boundary_loops, "{kind}");
        assert_eq!(topo.components().1, 1, "{kind}");
    }
}

#[test]
fn vertices_are_welded() {
    for kind in ShapeKind::ALL {
        for t in [500, 20_000] {
            let m = shape(kind, t);
            let mut p: Vec<[u64; 3]> = m
                .positions()
                .iter()
                // Round to 1 nm: two vertices closer than that count as duplicates.
                .map(|p| [p.x, p.y, p.z].map(|c| ((c + 10.0) * 1e9).round() as u64))
                .collect();
            p.sort_unstable();
            let before = p.len();
            p.dedup();
            assert_eq!(p.len(), before, "{kind} at {t} has duplicate vertices");
        }
    }
}

#[test]
fn sheet_normals_point_up() {
    // The blade's steepest face: the section's 25.6° edge slope (camber 12 %: 4 × 0.12 = tan)
    // on top of the 20° twist at root and tip.
    for (kind, min_z) in [(ShapeKind::Hood, 0.9), (ShapeKind::Blade, 0.68)] {
        for t in TARGETS {
            let m = shape(kind, t);
            for f in m.face_ids() {
                let n = m.face_normal(f).expect("no degenerate faces");
                assert!(n.z > min_z, "{kind} at {t}: face {f} normal {n:?}");
            }
        }
    }
}

/// A shape, its number of CAD faces and the CAD face pairs that meet at a sharp crease.
type Creases = (ShapeKind, u32, &'static [(u32, u32)]);

#[test]
fn cad_faces_and_feature_edges() {
    // (kind, number of CAD faces, the CAD face pairs that meet at a sharp crease; all other
    // CAD borders are tangent-continuous)
    let expect: [Creases; 7] = [
        (ShapeKind::Demonstrator, 5, &[(0, 1), (3, 4)]),
        (
            ShapeKind::Cube,
            6,
            &[
                (0, 2),
                (0, 3),
                (0, 4),
                (0, 5),
                (1, 2),
                (1, 3),
                (1, 4),
                (1, 5),
                (2, 4),
                (2, 5),
                (3, 4),
                (3, 5),
            ],
        ),
        (ShapeKind::Torus, 1, &[]),
        (ShapeKind::Hood, 1, &[]),
        (ShapeKind::Bowl, 3, &[(0, 1), (1, 2)]),
        (
            ShapeKind::PlateHoles,
            11,
            &[
                (0, 2),
                (0, 3),
                (0, 4),
                (0, 5),
                (0, 6),
                (0, 7),
                (0, 8),
                (0, 9),
                (0, 10),
                (1, 2),
                (1, 3),
                (1, 4),
                (1, 5),
                (1, 6),
                (1, 7),
                (1, 8),
                (1, 9),
                (1, 10),
                (2, 3),
                (3, 4),
                (4, 5),
                (2, 5),
            ],
        ),
        (ShapeKind::Blade, 1, &[]),
    ];
    for (kind, cad_count, creases) in expect {
        for t in [500, 5_000] {
            let m = shape(kind, t);
            let cad = m.cad_faces().expect("CAD face ids are set");
            let mut ids: Vec<u32> = cad.iter().map(|c| c.0).collect();
            ids.sort_unstable();
            ids.dedup();
            assert_eq!(ids, (0..cad_count).collect::<Vec<_>>(), "{kind}");
            assert_eq!(m.feature_edges().is_empty(), creases.is_empty(), "{kind}");
            let mut edge_cads: BTreeMap<(u32, u32), Vec<u32>> = BTreeMap::new();
            for (f, c) in m.faces().iter().zip(cad) {
                for i in 0..3 {
                    let (u, v) = (f[i].0, f[(i + 1) % 3].0);
                    edge_cads.entry((u.min(v), u.max(v))).or_default().push(c.0);
                }
            }
            let mut seen = Vec::new();
            for ((u, v), cs) in &edge_cads {
                let pair = (cs[0].min(cs[cs.len() - 1]), cs[0].max(cs[cs.len() - 1]));
                let crease = cs.len() == 2 && creases.contains(&pair);
                let feature = m.is_feature_edge(rosi_core::VertexId(*u), rosi_core::VertexId(*v));
                assert_eq!(
                    crease, feature,
                    "{kind} at {t}: edge {u}-{v} CAD faces {cs:?}"
                );
                if crease {
                    seen.push(pair);
                }
            }
            seen.sort_unstable();
            seen.dedup();
            let mut want = creases.to_vec();
            want.sort_unstable();
            assert_eq!(
                seen, want,
                "{kind} at {t}: every crease is marked somewhere"
            );
            // Every marked feature edge is an edge of the mesh.
            assert!(
                m.feature_edges()
                    .iter()
                    .all(|e| edge_cads.contains_key(&(e.a.0, e.b.0))),
                "{kind}"
            );
        }
    }
}
