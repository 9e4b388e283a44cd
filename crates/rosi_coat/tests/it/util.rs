//! Test helpers: planes and straight strokes.

use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::path::{Trajectory, TrajectorySample};

/// A rectangular grid plane `[x0, x1] × [y0, y1]` at z = 0 with `cell` spacing, normal +z, then
/// mapped through `f` (positions) — `f` must be a rigid motion for the normals to stay right.
pub fn plane(x: (f64, f64), y: (f64, f64), cell: f64, f: impl Fn(Point3) -> Point3) -> TriMesh {
    let nx = ((x.1 - x.0) / cell).round() as usize;
    let ny = ((y.1 - y.0) / cell).round() as usize;
    let mut pos = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let p = Point3::new(
                x.0 + (x.1 - x.0) * i as f64 / nx as f64,
                y.0 + (y.1 - y.0) * j as f64 / ny as f64,
                0.0,
            );
            pos.push(f(p));
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut faces = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::from_arrays(pos, faces).unwrap()
}

/// Straight strokes at constant speed, tool on along each and off between them.
pub fn strokes(lines: &[(Point3, Point3)], speed: f64, dir: Vector3) -> Trajectory {
    let mut samples = Vec::new();
    let mut t = 0.0;
    for (k, (a, b)) in lines.iter().enumerate() {
        if k > 0 {
            t += 1.0; // tool off while moving to the next stroke
        }
        samples.push(TrajectorySample {
            t,
            tcp: *a,
            dir,
            tool_on: true,
        });
        t += (b - a).norm() / speed;
        samples.push(TrajectorySample {
            t,
            tcp: *b,
            dir,
            tool_on: false,
        });
    }
    Trajectory {
        task: "T_ROB1".into(),
        samples,
    }
}
