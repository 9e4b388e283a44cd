//! The round-trip law, on random meshes: reading what was written gives the mesh back (exactly
//! for PLY and OBJ in metres, within f32 precision for STL).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;
use rosi_core::units::LengthUnit;
use rosi_io::mesh::{read_mesh, write_mesh, MeshFormat, ReadOptions, WriteOptions};

use crate::mesh_common::{assert_same_mesh, assert_same_triangles};

fn mesh_strategy() -> impl Strategy<Value = TriMesh> {
    (3usize..40).prop_flat_map(|n| {
        let pts = prop::collection::vec(prop::array::uniform3(-5.0f64..5.0), n);
        let faces = prop::collection::vec(prop::array::uniform3(0..n as u32), 1..60);
        (pts, faces).prop_map(|(p, f)| {
            let p = p
                .into_iter()
                .map(|[x, y, z]| Point3::new(x, y, z))
                .collect();
            TriMesh::from_arrays(p, f).expect("indices in range")
        })
    })
}

fn config() -> Config {
    Config {
        cases: 48,
        rng_seed: RngSeed::Fixed(0x5EED_0100),
        ..Config::default()
    }
}

fn round_trip(mesh: &TriMesh, format: MeshFormat, units: LengthUnit, normals: bool) -> TriMesh {
    let mut out = Vec::new();
    let w = WriteOptions::default()
        .with_units(units)
        .with_normals(normals);
    write_mesh(&mut out, format, mesh, &w).expect("write");
    let r = ReadOptions::default().with_units(units).with_weld(false);
    read_mesh(&out[..], format, &r).expect("read back")
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn ply_and_obj_in_metres_are_exact(mesh in mesh_strategy(), normals in any::<bool>()) {
        for format in [MeshFormat::Ply, MeshFormat::Obj] {
            let back = round_trip(&mesh, format, LengthUnit::M, normals);
            assert_same_mesh(&mesh, &back, 0.0);
        }
    }

    #[test]
    fn millimetres_and_inches_round_trip_to_the_last_bits(mesh in mesh_strategy()) {
        for format in [MeshFormat::Ply, MeshFormat::Obj] {
            for units in [LengthUnit::Mm, LengthUnit::In] {
                let back = round_trip(&mesh, format, units, false);
                assert_same_mesh(&mesh, &back, 1e-14);
            }
        }
    }

    #[test]
    fn stl_keeps_every_triangle_within_f32_precision(mesh in mesh_strategy()) {
        let back = round_trip(&mesh, MeshFormat::Stl, LengthUnit::Mm, false);
        // |x| < 5 m = 5000 mm; f32 spacing there is < 5e-4 mm.
        assert_same_triangles(&mesh, &back, 5e-7);
    }
}
