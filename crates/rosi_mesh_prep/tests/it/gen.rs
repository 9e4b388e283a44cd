//! Test inputs that `rosi_shapes` does not offer.

use std::f64::consts::PI;

use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;

/// A UV sphere of radius `r` centred on the origin with `nu` meridians and `nv` parallels
/// (pole fans of valence `nu`, slivers near the poles), outward oriented.
pub fn uv_sphere(r: f64, nu: u32, nv: u32) -> TriMesh {
    let mut pos = vec![Point3::new(0.0, 0.0, r)];
    for j in 1..nv {
        let th = PI * f64::from(j) / f64::from(nv);
        for i in 0..nu {
            let ph = 2.0 * PI * f64::from(i) / f64::from(nu);
            pos.push(Point3::new(
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r * th.cos(),
            ));
        }
    }
    pos.push(Point3::new(0.0, 0.0, -r));
    let south = u32::try_from(pos.len() - 1).unwrap();
    let ring = |j: u32, i: u32| 1 + (j - 1) * nu + (i % nu);
    let mut f = Vec::new();
    for i in 0..nu {
        f.push([0, ring(1, i), ring(1, i + 1)]);
        f.push([south, ring(nv - 1, i + 1), ring(nv - 1, i)]);
    }
    for j in 1..nv - 1 {
        for i in 0..nu {
            let (a, b, c, d) = (
                ring(j, i),
                ring(j, i + 1),
                ring(j + 1, i),
                ring(j + 1, i + 1),
            );
            f.push([a, c, d]);
            f.push([a, d, b]);
        }
    }
    TriMesh::from_arrays(pos, f).unwrap()
}

/// A flat open strip `w × h` in the xy plane, normals +z, triangulated like a CAD mesher
/// does a long face: `n_top` vertices on the top edge, `n_bot` on the bottom edge, connected by
/// long fan slivers.
pub fn sliver_strip(w: f64, h: f64, n_top: u32, n_bot: u32) -> TriMesh {
    let mut pos = Vec::new();
    for i in 0..n_bot {
        pos.push(Point3::new(
            w * f64::from(i) / f64::from(n_bot - 1),
            0.0,
            0.0,
        ));
    }
    for i in 0..n_top {
        // Slightly irregular spacing on the top edge.
        let t = f64::from(i) / f64::from(n_top - 1);
        let t = t + 0.3 * (t * PI).sin() * (1.0 - t) * t;
        pos.push(Point3::new(w * t, h, 0.0));
    }
    let bot = |i: u32| i;
    let top = |i: u32| n_bot + i;
    // Merge the two rows by x (the standard strip triangulation), giving fans of slivers.
    let (mut i, mut j) = (0, 0);
    let mut f = Vec::new();
    while i + 1 < n_bot || j + 1 < n_top {
        let adv_bot = if i + 1 >= n_bot {
            false
        } else if j + 1 >= n_top {
            true
        } else {
            pos[bot(i + 1) as usize].x <= pos[top(j + 1) as usize].x
        };
        if adv_bot {
            f.push([bot(i), bot(i + 1), top(j)]);
            i += 1;
        } else {
            f.push([bot(i), top(j + 1), top(j)]);
            j += 1;
        }
    }
    TriMesh::from_arrays(pos, f).unwrap()
}
