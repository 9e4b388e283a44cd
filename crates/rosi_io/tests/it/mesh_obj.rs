//! OBJ: index forms, negative indices, polygons, ignored statements, round trips.

use rosi_core::units::LengthUnit;
use rosi_io::mesh::{read_mesh, write_mesh, MeshFormat, ReadOptions, WriteOptions};

use crate::mesh_common::{assert_same_mesh, jittered_octahedron};

fn read(text: &str) -> rosi_core::mesh::TriMesh {
    read_mesh(
        text.as_bytes(),
        MeshFormat::Obj,
        &ReadOptions::default()
            .with_units(LengthUnit::M)
            .with_weld(false),
    )
    .expect("read")
}

#[test]
fn round_trip_is_exact_up_to_unit_rounding() {
    let mesh = jittered_octahedron();
    for units in [LengthUnit::Mm, LengthUnit::M, LengthUnit::In] {
        let mut out = Vec::new();
        write_mesh(
            &mut out,
            MeshFormat::Obj,
            &mesh,
            &WriteOptions::default().with_units(units),
        )
        .expect("write");
        let back = read_mesh(
            &out[..],
            MeshFormat::Obj,
            &ReadOptions::default().with_units(units).with_weld(false),
        )
        .expect("read");
        assert_same_mesh(&mesh, &back, 1e-15);
        assert!(back.stored_vertex_normals().is_none());
    }
}

#[test]
fn round_trip_with_normals() {
    let mesh = jittered_octahedron();
    let mut out = Vec::new();
    write_mesh(
        &mut out,
        MeshFormat::Obj,
        &mesh,
        &WriteOptions::default().with_normals(true),
    )
    .expect("write");
    let text = String::from_utf8(out.clone()).expect("utf8");
    assert!(text.contains("\nvn "), "{text}");
    assert!(text.contains("f 1//1 "), "{text}");
    let back = read_mesh(&out[..], MeshFormat::Obj, &ReadOptions::default()).expect("read");
    assert_same_mesh(&mesh, &back, 1e-15);
    let (a, b) = (
        mesh.vertex_normals(),
        back.stored_vertex_normals().expect("normals"),
    );
    for (n, m) in a.iter().zip(b) {
        assert!((n - m).norm() < 1e-12);
    }
}

#[test]
fn every_index_form_reads_the_same_triangle() {
    let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n";
    for f in [
        "f 1 2 3",
        "f 1/1 2/2 3/3",
        "f 1//1 2//1 3//1",
        "f 1/1/1 2/2/1 3/3/1",
        "f -3 -2 -1",
        "f -3/-3/-1 -2/-2/-1 -1/-1/-1",
    ] {
        let m = read(&format!("{head}{f}\n"));
        assert_eq!(m.face_count(), 1, "{f}");
        assert_eq!(m.faces()[0].map(|v| v.0), [0, 1, 2], "{f}");
        assert!((m.area() - 0.5).abs() < 1e-15, "{f}");
    }
    // Only when every corner names a normal are normals kept.
    assert!(read(&format!("{head}f 1//1 2//1 3//1\n"))
        .stored_vertex_normals()
        .is_some());
    assert!(read(&format!("{head}f 1//1 2 3//1\n"))
        .stored_vertex_normals()
        .is_none());
}

#[test]
fn negative_indices_count_from_the_latest_vertex() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 0 1 0\nf -4 -2 -1\n";
    let m = read(text);
    assert_eq!(
        m.faces().iter().map(|f| f.map(|v| v.0)).collect::<Vec<_>>(),
        vec![[0, 1, 2], [0, 2, 3]]
    );
}

#[test]
fn polygons_are_fanned_into_triangles() {
    let text = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\nf 1 2 3 4\n";
    let m = read(text);
    assert_eq!(m.face_count(), 3 + 2);
    let pent = 3.0; // shoelace area of the pentagon
    let first: f64 = m.face_ids().take(3).map(|f| m.face_area(f)).sum();
    assert!((first - pent).abs() < 1e-12, "{first}");
    assert!(
        m.faces().iter().take(3).all(|f| f[0].0 == 0),
        "fanned from the first corner"
    );
}

#[test]
fn unsupported_statements_comments_crlf_and_continuations_are_fine() {
    let text = "# comment\r\nmtllib a.mtl\r\no thing\r\ng group\r\ns 1\r\nusemtl red\r\n\
                v 0 0 0 1.0\r\nv 1 0 0 # trailing comment\r\nv 0 1 0 0.5 0.5 0.5\r\n\
                vt 0 0\r\nvp 0.1\r\nl 1 2\r\ncurv 0 1 1 2\r\n\r\n   \r\nf 1 \\\r\n 2 3\r\n";
    let m = read(text);
    assert_eq!(m.face_count(), 1);
    assert_eq!(m.vertex_count(), 3);
}

#[test]
fn forward_references_are_allowed_when_the_vertex_comes_later() {
    let m = read("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    assert_eq!(m.face_count(), 1);
}

#[test]
fn millimetres_are_the_default_unit() {
    let m = read_mesh(
        &b"v 0 0 0\nv 1000 0 0\nv 0 1000 0\nf 1 2 3\n"[..],
        MeshFormat::Obj,
        &ReadOptions::default(),
    )
    .expect("read");
    assert!((m.area() - 0.5).abs() < 1e-12);
}

#[test]
fn concave_polygons_are_ear_clipped_not_folded() {
    // An L-shaped hexagon listed from a corner whose fan would leave the polygon.
    let text = "v 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nv 0 0 0\nv 2 0 0\nf 1 2 3 4 5 6\n";
    let m = read(text);
    assert_eq!(m.face_count(), 4);
    assert!((m.area() - 3.0).abs() < 1e-12, "{}", m.area());
    for f in m.face_ids() {
        assert!(
            m.face_normal_scaled(f).z > 0.0,
            "face {f} keeps the polygon's winding"
        );
    }
}
