//! The benchmark workpiece: a closed torus tessellated into exactly `2 · nu · nv` triangles,
//! written as binary STL. Shared by `benches/mesh_io.rs` and `examples/load_stl.rs`.

use std::f64::consts::TAU;
use std::path::Path;

use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;
use rosi_io::mesh::{write_mesh_path, MeshIoError, WriteOptions};

/// A torus (major radius 0.3 m, minor 0.1 m) with `nu` segments around and `nv` across, outward.
pub fn torus(nu: u32, nv: u32) -> TriMesh {
    let (big, small) = (0.3, 0.1);
    let mut positions = Vec::with_capacity((nu * nv) as usize);
    for i in 0..nu {
        let u = TAU * f64::from(i) / f64::from(nu);
        for j in 0..nv {
            let v = TAU * f64::from(j) / f64::from(nv);
            let rr = big + small * v.cos();
            positions.push(Point3::new(rr * u.cos(), rr * u.sin(), small * v.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut faces = Vec::with_capacity(2 * (nu * nv) as usize);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    TriMesh::from_arrays(positions, faces).expect("valid torus")
}

/// Write a torus of about `triangles` triangles (at least 8) as binary STL in millimetres;
/// returns the exact triangle count.
pub fn write_torus_stl(path: &Path, triangles: usize) -> Result<usize, MeshIoError> {
    // nu = 2 nv: 2 · nu · nv = 4 nv² triangles.
    let nv = ((triangles as f64 / 4.0).sqrt().round() as u32).max(2);
    let nu = u32::try_from(triangles / (2 * nv as usize))
        .unwrap_or(u32::MAX)
        .max(2);
    let mesh = torus(nu, nv);
    write_mesh_path(path, &mesh, &WriteOptions::default())?;
    Ok(mesh.face_count())
}
