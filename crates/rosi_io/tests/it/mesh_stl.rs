//! STL: binary and ASCII reading, detection, units, round trips.

use rosi_core::mesh::Topology;
use rosi_core::units::LengthUnit;
use rosi_io::mesh::{
    read_mesh, read_mesh_path, write_mesh, write_mesh_path, MeshFormat, ReadOptions, WriteOptions,
};

use crate::mesh_common::{assert_same_triangles, jittered_octahedron, octahedron};

/// f32 precision of STL, in metres, for coordinates below 1 m written in mm.
const F32_TOL: f64 = 1e-7;

fn stl_bytes(mesh: &rosi_core::mesh::TriMesh, opts: &WriteOptions) -> Vec<u8> {
    let mut out = Vec::new();
    write_mesh(&mut out, MeshFormat::Stl, mesh, opts).expect("write");
    out
}

#[test]
fn binary_round_trip_welds_back_to_the_closed_mesh() {
    let mesh = jittered_octahedron();
    let bytes = stl_bytes(&mesh, &WriteOptions::default());
    assert_eq!(bytes.len(), 84 + 50 * 8);
    assert!(
        !bytes.starts_with(b"solid"),
        "a binary header must not start with 'solid'"
    );
    let back = read_mesh(&bytes[..], MeshFormat::Stl, &ReadOptions::default()).expect("read");
    assert_same_triangles(&mesh, &back, F32_TOL);
    assert_eq!(back.vertex_count(), 6, "welded");
    let topo = Topology::build(&back);
    assert_eq!(topo.edge_count(), 12);
    assert!(topo.boundary_loops().is_empty(), "closed after welding");
    assert!((back.signed_volume() - mesh.signed_volume()).abs() < 1e-9);
}

#[test]
fn without_weld_stl_is_a_triangle_soup() {
    let mesh = octahedron(0.05);
    let bytes = stl_bytes(&mesh, &WriteOptions::default());
    let soup = read_mesh(
        &bytes[..],
        MeshFormat::Stl,
        &ReadOptions::default().with_weld(false),
    )
    .expect("read");
    assert_eq!(soup.vertex_count(), 24);
    assert_eq!(soup.face_count(), 8);
    assert_same_triangles(&mesh, &soup, F32_TOL);
}

#[test]
fn binary_stl_stores_unit_face_normals_and_zero_attributes() {
    let mesh = octahedron(0.05);
    let bytes = stl_bytes(&mesh, &WriteOptions::default());
    let normals = mesh.face_normals();
    for (i, rec) in bytes[84..].chunks_exact(50).enumerate() {
        let f = |o: usize| {
            f64::from(f32::from_le_bytes([
                rec[o],
                rec[o + 1],
                rec[o + 2],
                rec[o + 3],
            ]))
        };
        let n = [f(0), f(4), f(8)];
        for k in 0..3 {
            assert!((n[k] - normals[i][k]).abs() < 1e-6, "face {i}");
        }
        assert_eq!(&rec[48..50], &[0, 0]);
        // Millimetres on disk: the first corner of face 0 is (50, 0, 0).
        if i == 0 {
            assert_eq!(f(12), 50.0);
        }
    }
}

#[test]
fn units_convert_on_read_and_write() {
    let mesh = octahedron(0.0254); // one inch
    let in_m = stl_bytes(&mesh, &WriteOptions::default().with_units(LengthUnit::M));
    let rec = &in_m[84..134];
    assert_eq!(
        f32::from_le_bytes([rec[12], rec[13], rec[14], rec[15]]),
        0.0254_f32
    );
    let in_inches = stl_bytes(&mesh, &WriteOptions::default().with_units(LengthUnit::In));
    let rec = &in_inches[84..134];
    assert_eq!(
        f32::from_le_bytes([rec[12], rec[13], rec[14], rec[15]]),
        1.0_f32
    );
    for (bytes, unit) in [(&in_m, LengthUnit::M), (&in_inches, LengthUnit::In)] {
        let back = read_mesh(
            &bytes[..],
            MeshFormat::Stl,
            &ReadOptions::default().with_units(unit),
        )
        .expect("read");
        assert_same_triangles(&mesh, &back, F32_TOL);
    }
    // Read inches as millimetres: 25.4 times smaller.
    let wrong = read_mesh(&in_inches[..], MeshFormat::Stl, &ReadOptions::default()).expect("read");
    let bb = wrong.bounding_box().expect("box");
    assert!((bb.max.x - 0.001).abs() < 1e-9);
}

const ASCII: &str = "solid cube_corner
  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 10 0 0
      vertex 0 10 0
    endloop
  endfacet
  facet normal 0 0 1
    outer loop
      vertex 10 0 0
      vertex 10 10 0
      vertex 0 10.0e0 0
    endloop
  endfacet
endsolid cube_corner
";

#[test]
fn ascii_stl_reads_and_welds() {
    let m = read_mesh(ASCII.as_bytes(), MeshFormat::Stl, &ReadOptions::default()).expect("read");
    assert_eq!(m.face_count(), 2);
    assert_eq!(m.vertex_count(), 4);
    assert!((m.area() - 1e-4).abs() < 1e-15);
    assert_eq!(m.positions()[1].x, 0.01);
}

#[test]
fn ascii_stl_tolerates_case_crlf_several_solids_and_a_missing_endsolid() {
    let text = ASCII.to_uppercase().replace('\n', "\r\n");
    let two = format!("{text}{}", ASCII.replace("endsolid cube_corner\n", ""));
    let m = read_mesh(
        two.as_bytes(),
        MeshFormat::Stl,
        &ReadOptions::default().with_weld(false),
    )
    .expect("read");
    assert_eq!(m.face_count(), 4);
    assert_eq!(m.vertex_count(), 12);
}

#[test]
fn ascii_stl_with_a_quad_loop_is_fanned() {
    let text = "solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid q\n";
    let m = read_mesh(
        text.as_bytes(),
        MeshFormat::Stl,
        &ReadOptions::default().with_units(LengthUnit::M),
    )
    .expect("read");
    assert_eq!(m.face_count(), 2);
    assert!((m.area() - 1.0).abs() < 1e-12);
}

#[test]
fn binary_stl_whose_header_starts_with_solid_is_read_as_binary() {
    let mesh = octahedron(0.05);
    let mut bytes = stl_bytes(&mesh, &WriteOptions::default());
    bytes[..10].copy_from_slice(b"solid part");
    let back = read_mesh(&bytes[..], MeshFormat::Stl, &ReadOptions::default()).expect("read");
    assert_same_triangles(&mesh, &back, F32_TOL);
}

#[test]
fn binary_stl_with_solid_header_and_trailing_bytes_is_still_binary() {
    // The size check fails (padding), but the binary body is not text.
    let mesh = octahedron(0.05);
    let mut bytes = stl_bytes(&mesh, &WriteOptions::default());
    bytes[..6].copy_from_slice(b"solid ");
    bytes.extend_from_slice(&[0; 7]);
    let back = read_mesh(&bytes[..], MeshFormat::Stl, &ReadOptions::default()).expect("read");
    assert_same_triangles(&mesh, &back, F32_TOL);
}

#[test]
fn path_round_trip_and_format_by_extension() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mesh = jittered_octahedron();
    for name in ["part.stl", "PART.STL"] {
        let p = dir.path().join(name);
        write_mesh_path(&p, &mesh, &WriteOptions::default()).expect("write");
        let back = read_mesh_path(&p, &ReadOptions::default()).expect("read");
        assert_same_triangles(&mesh, &back, F32_TOL);
    }
    assert_eq!(
        MeshFormat::from_path("a/b.Ply".as_ref()),
        Some(MeshFormat::Ply)
    );
    assert_eq!(
        MeshFormat::from_path("a/b.obj".as_ref()),
        Some(MeshFormat::Obj)
    );
    assert_eq!(MeshFormat::from_path("a/b.step".as_ref()), None);
    assert_eq!(MeshFormat::from_path("a/stl".as_ref()), None);
}

#[test]
fn reading_with_weld_equals_welding_the_soup() {
    let mesh = octahedron(0.05);
    let mut bytes = stl_bytes(&mesh, &WriteOptions::default());
    // Turn one 0.0 into -0.0: the same point.
    let zero_at = (0..9)
        .map(|k| 84 + 12 + 4 * k)
        .find(|&o| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) == 0.0);
    let o = zero_at.expect("the octahedron has zero coordinates");
    bytes[o..o + 4].copy_from_slice(&(-0.0f32).to_le_bytes());
    let welded = read_mesh(&bytes[..], MeshFormat::Stl, &ReadOptions::default()).expect("read");
    let mut soup = read_mesh(
        &bytes[..],
        MeshFormat::Stl,
        &ReadOptions::default().with_weld(false),
    )
    .expect("read");
    rosi_core::mesh::repair::weld(&mut soup, &rosi_core::mesh::repair::WeldOptions::default());
    rosi_core::mesh::repair::remove_unreferenced_vertices(&mut soup);
    assert_eq!(welded.vertex_count(), 6);
    assert_eq!(soup.vertex_count(), 6);
    assert_same_triangles(&welded, &soup, 0.0);
    assert_eq!(welded.faces(), soup.faces());
}

#[test]
fn corners_a_hair_apart_are_merged_by_the_tolerance_weld() {
    // Two triangles sharing an edge whose copies differ in the last f32 bit.
    let mut bytes = vec![b' '; 80];
    bytes.extend_from_slice(&2u32.to_le_bytes());
    let tri = |bytes: &mut Vec<u8>, c: [[f32; 3]; 3]| {
        bytes.extend_from_slice(&[0; 12]);
        for p in c {
            for x in p {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0, 0]);
    };
    let hair = f32::from_bits(100.0f32.to_bits() + 1);
    tri(
        &mut bytes,
        [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 100.0, 0.0]],
    );
    tri(
        &mut bytes,
        [[hair, 0.0, 0.0], [100.0, 100.0, 0.0], [0.0, hair, 0.0]],
    );
    let m = read_mesh(&bytes[..], MeshFormat::Stl, &ReadOptions::default()).expect("read");
    let used: std::collections::BTreeSet<u32> = m.faces().iter().flatten().map(|v| v.0).collect();
    assert_eq!(used.len(), 4, "6 corners, 4 distinct points");
}
