//! PLY: all three encodings (written by hand here), odd property layouts, round trips.

use rosi_core::units::LengthUnit;
use rosi_io::mesh::{read_mesh, write_mesh, MeshFormat, ReadOptions, WriteOptions};

use crate::mesh_common::{assert_same_mesh, jittered_octahedron};

fn opts_m() -> ReadOptions {
    ReadOptions::default()
        .with_units(LengthUnit::M)
        .with_weld(false)
}

/// A PLY value written in one of the three encodings.
#[derive(Clone, Copy)]
enum V {
    U8(u8),
    I16(i16),
    U16(u16),
    I32(i32),
    U32(u32),
    F32(f32),
    F64(f64),
}

fn encode(enc: &str, values: &[V], out: &mut Vec<u8>) {
    for &v in values {
        match enc {
            "ascii" => {
                let s = match v {
                    V::U8(x) => x.to_string(),
                    V::I16(x) => x.to_string(),
                    V::U16(x) => x.to_string(),
                    V::I32(x) => x.to_string(),
                    V::U32(x) => x.to_string(),
                    V::F32(x) => x.to_string(),
                    V::F64(x) => x.to_string(),
                };
                out.extend_from_slice(s.as_bytes());
                out.push(b' ');
            }
            "binary_big_endian" => match v {
                V::U8(x) => out.push(x),
                V::I16(x) => out.extend_from_slice(&x.to_be_bytes()),
                V::U16(x) => out.extend_from_slice(&x.to_be_bytes()),
                V::I32(x) => out.extend_from_slice(&x.to_be_bytes()),
                V::U32(x) => out.extend_from_slice(&x.to_be_bytes()),
                V::F32(x) => out.extend_from_slice(&x.to_be_bytes()),
                V::F64(x) => out.extend_from_slice(&x.to_be_bytes()),
            },
            _ => match v {
                V::U8(x) => out.push(x),
                V::I16(x) => out.extend_from_slice(&x.to_le_bytes()),
                V::U16(x) => out.extend_from_slice(&x.to_le_bytes()),
                V::I32(x) => out.extend_from_slice(&x.to_le_bytes()),
                V::U32(x) => out.extend_from_slice(&x.to_le_bytes()),
                V::F32(x) => out.extend_from_slice(&x.to_le_bytes()),
                V::F64(x) => out.extend_from_slice(&x.to_le_bytes()),
            },
        }
    }
    if enc == "ascii" {
        out.push(b'\n');
    }
}

/// A PLY with properties in odd places and types, lists to skip in the vertex, face and an extra
/// element, a quad and a triangle.
fn sample(enc: &str, eol: &str) -> Vec<u8> {
    let header = [
        "ply".to_owned(),
        format!("format {enc} 1.0"),
        "comment written by hand".into(),
        "obj_info test".into(),
        "element vertex 4".into(),
        "property uchar red".into(),
        "property float y".into(),
        "property list uchar int extra".into(),
        "property double x".into(),
        "property short z".into(),
        "property float nx".into(),
        "property float ny".into(),
        "property float nz".into(),
        "element edge 2".into(),
        "property int vertex1".into(),
        "property int vertex2".into(),
        "element face 2".into(),
        "property uchar flags".into(),
        "property list ushort uint vertex_indices".into(),
        "property list uchar float texcoord".into(),
        "element material 1".into(),
        "property list uchar uchar name".into(),
        "end_header".into(),
    ];
    let mut out = Vec::new();
    for l in header {
        out.extend_from_slice(l.as_bytes());
        out.extend_from_slice(eol.as_bytes());
    }
    let xy = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    for (i, (x, y)) in xy.into_iter().enumerate() {
        let mut vals = vec![V::U8(200), V::F32(y as f32), V::U8(i as u8)];
        vals.extend((0..i).map(|k| V::I32(-(k as i32))));
        vals.extend([V::F64(x), V::I16(5), V::F32(0.0), V::F32(0.0), V::F32(2.0)]);
        encode(enc, &vals, &mut out);
    }
    encode(enc, &[V::I32(0), V::I32(1)], &mut out);
    encode(enc, &[V::I32(1), V::I32(2)], &mut out);
    encode(
        enc,
        &[
            V::U8(7),
            V::U16(4),
            V::U32(0),
            V::U32(1),
            V::U32(2),
            V::U32(3),
            V::U8(2),
            V::F32(0.5),
            V::F32(0.5),
        ],
        &mut out,
    );
    encode(
        enc,
        &[
            V::U8(0),
            V::U16(3),
            V::U32(0),
            V::U32(2),
            V::U32(3),
            V::U8(0),
        ],
        &mut out,
    );
    encode(
        enc,
        &[V::U8(3), V::U8(b'r'), V::U8(b'e'), V::U8(b'd')],
        &mut out,
    );
    out
}

#[test]
fn all_three_encodings_read_the_same_mesh() {
    for enc in ["ascii", "binary_little_endian", "binary_big_endian"] {
        for eol in ["\n", "\r\n"] {
            let data = sample(enc, eol);
            let m = read_mesh(&data[..], MeshFormat::Ply, &opts_m())
                .unwrap_or_else(|e| panic!("{enc}: {e}"));
            let pos: Vec<[f64; 3]> = m.positions().iter().map(|p| [p.x, p.y, p.z]).collect();
            assert_eq!(
                pos,
                vec![
                    [0.0, 0.0, 5.0],
                    [1.0, 0.0, 5.0],
                    [1.0, 1.0, 5.0],
                    [0.0, 1.0, 5.0]
                ],
                "{enc}"
            );
            let faces: Vec<[u32; 3]> = m.faces().iter().map(|f| f.map(|v| v.0)).collect();
            assert_eq!(faces, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]], "{enc}");
            let normals = m.stored_vertex_normals().expect("normals");
            assert!(
                normals.iter().all(|n| (n.z - 1.0).abs() < 1e-15),
                "{enc}: normalised"
            );
        }
    }
}

#[test]
fn vertex_index_name_signed_types_and_no_normals() {
    let text =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty int z\nproperty int y\nproperty int x\n\
                element face 1\nproperty list char short vertex_index\nend_header\n\
                0 0 0\n0 0 1000\n0 1000 0\n3 0 1 2\n";
    let m = read_mesh(text.as_bytes(), MeshFormat::Ply, &ReadOptions::default()).expect("read");
    assert_eq!(m.face_count(), 1);
    assert!(m.stored_vertex_normals().is_none());
    assert!((m.area() - 0.5).abs() < 1e-12);
    assert_eq!(m.positions()[1].x, 1.0);
}

#[test]
fn ascii_tokens_may_wrap_lines() {
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
                element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                0 0 0 1 0\n0 0 1 0\n3 0\n1 2\n";
    let m = read_mesh(text.as_bytes(), MeshFormat::Ply, &opts_m()).expect("read");
    assert_eq!(m.face_count(), 1);
}

#[test]
fn round_trip_binary_little_endian() {
    let mesh = jittered_octahedron();
    for normals in [false, true] {
        let mut out = Vec::new();
        write_mesh(
            &mut out,
            MeshFormat::Ply,
            &mesh,
            &WriteOptions::default().with_normals(normals),
        )
        .expect("write");
        assert!(out.starts_with(b"ply\nformat binary_little_endian 1.0\n"));
        let back = read_mesh(
            &out[..],
            MeshFormat::Ply,
            &ReadOptions::default().with_weld(false),
        )
        .expect("read");
        assert_same_mesh(&mesh, &back, 1e-15);
        assert_eq!(back.stored_vertex_normals().is_some(), normals);
        if normals {
            let (a, b) = (
                mesh.vertex_normals(),
                back.stored_vertex_normals().expect("normals"),
            );
            for (n, m) in a.iter().zip(b) {
                assert!((n - m).norm() < 1e-12);
            }
        }
    }
}

#[test]
fn round_trip_in_metres() {
    let mesh = jittered_octahedron();
    let mut out = Vec::new();
    write_mesh(
        &mut out,
        MeshFormat::Ply,
        &mesh,
        &WriteOptions::default().with_units(LengthUnit::M),
    )
    .expect("write");
    let back = read_mesh(&out[..], MeshFormat::Ply, &opts_m()).expect("read");
    assert_same_mesh(&mesh, &back, 0.0);
}
