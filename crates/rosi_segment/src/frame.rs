//! The oriented bounding box of a patch whose top faces the patch's area-weighted mean normal.

use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::FaceId;
use serde::{Deserialize, Serialize};

/// An orthonormal frame of a patch with the extent of the patch in it (an oriented bounding box).
///
/// `w` is the area-weighted mean normal (the box's top), `u` the longer and `v` the shorter
/// horizontal side of the smallest-area box around the patch's vertices projected along `w`.
/// Raster cutting planes are perpendicular to `u` (they sweep along the longer side, as in the
/// original), so strokes run roughly along `v`. `(u, v, w)` is right-handed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PatchFrame {
    /// The frame origin (the area-weighted centroid of the patch).
    pub origin: Point3,
    /// The longer horizontal axis (unit); the sweep direction of the cutting planes.
    pub u: Vector3,
    /// The shorter horizontal axis (unit), `w × u`.
    pub v: Vector3,
    /// The top of the box: the area-weighted mean normal (unit).
    pub w: Vector3,
    /// Smallest coordinates of the patch's vertices in `(u, v, w)` relative to `origin` (m).
    pub min: [f64; 3],
    /// Largest coordinates of the patch's vertices in `(u, v, w)` relative to `origin` (m).
    pub max: [f64; 3],
}

impl PatchFrame {
    /// Coordinates of `p` in the frame `(u, v, w)`, relative to the origin.
    #[must_use]
    pub fn local(&self, p: &Point3) -> [f64; 3] {
        let d = p - self.origin;
        [d.dot(&self.u), d.dot(&self.v), d.dot(&self.w)]
    }

    /// The box's side lengths along `u`, `v`, `w` (m).
    #[must_use]
    pub fn extent(&self) -> [f64; 3] {
        [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ]
    }
}

/// A unit vector perpendicular to `w`, chosen deterministically.
pub(crate) fn perpendicular(w: &Vector3) -> Vector3 {
    let a = if w.x.abs() <= w.y.abs() && w.x.abs() <= w.z.abs() {
        Vector3::x()
    } else if w.y.abs() <= w.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    w.cross(&a).try_normalize(1e-300).unwrap_or_else(Vector3::x)
}

/// The area-weighted mean normal of `faces` (unit) and their total area; `None` for the normal
/// when the normals cancel out (or the faces have no area).
pub(crate) fn mean_normal(mesh: &TriMesh, faces: &[FaceId]) -> (Option<Vector3>, f64) {
    let mut sum = Vector3::zeros();
    let mut area = 0.0;
    for &f in faces {
        let n = mesh.face_normal_scaled(f);
        sum += n;
        area += 0.5 * n.norm();
    }
    // `sum` has length 2·(projected area); call it cancelled below 1e-9 of the area.
    let unit = if sum.norm() > 2.0 * area * 1e-9 {
        sum.try_normalize(1e-300)
    } else {
        None
    };
    (unit, area)
}

fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Convex hull (counter-clockwise, no collinear points) of 2-D points (Andrew's monotone chain).
fn hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && cross2(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross2(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The frame of the patch made of `faces`; `fallback_normal` is used as `w` when the normals of
/// the faces cancel out. `None` when `faces` is empty.
#[must_use]
pub fn patch_frame(
    mesh: &TriMesh,
    faces: &[FaceId],
    fallback_normal: &Vector3,
) -> Option<PatchFrame> {
    if faces.is_empty() {
        return None;
    }
    let (n, area) = mean_normal(mesh, faces);
    let w = n
        .or_else(|| fallback_normal.try_normalize(1e-300))
        .unwrap_or_else(Vector3::z);
    // Origin: area-weighted centroid (plain centroid average for zero area).
    let mut c = Vector3::zeros();
    for &f in faces {
        let weight = if area > 0.0 { mesh.face_area(f) } else { 1.0 };
        c += mesh.face_centroid(f).coords * weight;
    }
    let total = if area > 0.0 { area } else { faces.len() as f64 };
    let origin = Point3::from(c / total);

    let mut verts: Vec<u32> = faces
        .iter()
        .flat_map(|&f| mesh.face(f).map(|v| v.0))
        .collect();
    verts.sort_unstable();
    verts.dedup();
    let e1 = perpendicular(&w);
    let e2 = w.cross(&e1);
    let pts: Vec<[f64; 2]> = verts
        .iter()
        .map(|&v| {
            let d = mesh.positions()[v as usize] - origin;
            [d.dot(&e1), d.dot(&e2)]
        })
        .collect();
    let h = hull(pts);

    // Smallest-area rectangle: one side is collinear with a hull edge.
    let mut best: Option<(f64, [f64; 2], f64, f64)> = None; // (area, dir, len along, len across)
    for i in 0..h.len() {
        let a = h[i];
        let b = h[(i + 1) % h.len()];
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        if len <= 0.0 {
            continue;
        }
        let d = [dx / len, dy / len];
        let (mut lo0, mut hi0, mut lo1, mut hi1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in &h {
            let s = p[0] * d[0] + p[1] * d[1];
            let t = -p[0] * d[1] + p[1] * d[0];
            lo0 = lo0.min(s);
            hi0 = hi0.max(s);
            lo1 = lo1.min(t);
            hi1 = hi1.max(t);
        }
        let (l0, l1) = (hi0 - lo0, hi1 - lo1);
        let a = l0 * l1;
        if best.is_none_or(|(ba, ..)| a < ba * (1.0 - 1e-9)) {
            best = Some((a, d, l0, l1));
        }
    }
    let (dir, along, across) = match best {
        Some((_, d, l0, l1)) => (d, l0, l1),
        None => ([1.0, 0.0], 1.0, 0.0),
    };
    let d_along = e1 * dir[0] + e2 * dir[1];
    let d_across = w.cross(&d_along);
    let mut u = if across > along * (1.0 + 1e-9) {
        d_across
    } else {
        d_along
    };
    // A deterministic sign: u points to +x (then +y, then +z) where it can.
    let key = if u.x.abs() > 1e-9 {
        u.x
    } else if u.y.abs() > 1e-9 {
        u.y
    } else {
        u.z
    };
    if key < 0.0 {
        u = -u;
    }
    let v = w.cross(&u);
    let mut frame = PatchFrame {
        origin,
        u,
        v,
        w,
        min: [f64::MAX; 3],
        max: [f64::MIN; 3],
    };
    for &vi in &verts {
        let l = frame.local(&mesh.positions()[vi as usize]);
        for (k, &c) in l.iter().enumerate() {
            frame.min[k] = frame.min[k].min(c);
            frame.max[k] = frame.max[k].max(c);
        }
    }
    Some(frame)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_square_with_inner_point() {
        let h = hull(vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
        ]);
        assert_eq!(h.len(), 4);
    }

    #[test]
    fn frame_of_a_long_rectangle_sweeps_along_its_length() {
        // 3 × 1 rectangle in the xy plane, rotated by 30° about z.
        let (s, c) = 30f64.to_radians().sin_cos();
        let p = |x: f64, y: f64| Point3::new(c * x - s * y, s * x + c * y, 0.0);
        let mesh = TriMesh::from_arrays(
            vec![p(0.0, 0.0), p(3.0, 0.0), p(3.0, 1.0), p(0.0, 1.0)],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        let f = patch_frame(&mesh, &[FaceId(0), FaceId(1)], &Vector3::z()).unwrap();
        assert!((f.w - Vector3::z()).norm() < 1e-12);
        assert!((f.u - Vector3::new(c, s, 0.0)).norm() < 1e-9, "{:?}", f.u);
        let e = f.extent();
        assert!((e[0] - 3.0).abs() < 1e-9 && (e[1] - 1.0).abs() < 1e-9 && e[2].abs() < 1e-12);
    }
}
