//! Small procedural meshes for the tests.
use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;

/// A unit octahedron subdivided `levels` times and projected onto the unit sphere: closed,
/// outward-oriented, 8·4^levels faces.
pub fn sphere(levels: u32) -> TriMesh {
    let mut pos = vec![
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(-1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(0.0, -1.0, 0.0),
        Point3::new(0.0, 0.0, 1.0),
        Point3::new(0.0, 0.0, -1.0),
    ];
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::BTreeMap::new();
        let mut next = Vec::new();
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<Point3>| -> u32 {
            let k = (a.min(b), a.max(b));
            *mid.entry(k).or_insert_with(|| {
                let m = nalgebra::center(&pos[a as usize], &pos[b as usize]);
                pos.push(Point3::from(m.coords / m.coords.norm()));
                (pos.len() - 1) as u32
            })
        };
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            next.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        faces = next;
    }
    TriMesh::from_arrays(pos, faces).unwrap()
}

/// A flat `n × n` grid of unit squares split into triangles (open, one boundary loop).
pub fn grid(n: u32) -> TriMesh {
    let mut pos = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            pos.push(Point3::new(f64::from(i), f64::from(j), 0.0));
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::from_arrays(pos, faces).unwrap()
}

/// The mesh as an unwelded soup (three fresh vertices per face), keeping CAD face ids.
pub fn soup(mesh: &TriMesh) -> TriMesh {
    let tris: Vec<[Point3; 3]> = mesh.face_ids().map(|f| mesh.triangle(f)).collect();
    let mut s = TriMesh::from_soup(&tris).unwrap();
    s.set_cad_faces(mesh.cad_faces().map(<[_]>::to_vec))
        .unwrap();
    s
}
