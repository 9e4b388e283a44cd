//! Parts smaller than the spray spot: sprayed as their enclosing box.
//!
//! A part whose width across the table is not much more than the gun's spot diameter (a
//! 64 × 105 mm housing under a 100 mm spot) splits into dozens of patches of a few square
//! centimetres. Each gets its own raster, every raster's spot covers the whole part, and the
//! film piles up: four times the target on such a housing, CV 63 %. A painter sprays such a part
//! in a few passes from above and from each side, over its whole outline. [`enclosing_box`]
//! gives the surface for that: the part's box on the table (top and four sides, no bottom), each
//! side a patch of its own, so that [`crate::rasters`] and [`crate::route`] on it give parallel
//! strokes over the whole part from five directions, run past its outline.

use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::{FaceId, PatchId};
use rosi_segment::{Patch, Segmentation};

/// The horizontal axes of the box: world x and y made perpendicular to `up` (any pair when `up`
/// is horizontal along x).
fn horizontal_axes(up: &Vector3) -> (Vector3, Vector3) {
    let e1 = (Vector3::x() - up * up.x)
        .try_normalize(1e-9)
        .or_else(|| (Vector3::y() - up * up.y).try_normalize(1e-9))
        .unwrap_or_else(Vector3::x);
    (e1, up.cross(&e1))
}

/// The part's extent in the box frame: `(min, max)` along (e1, e2, up), `None` for an empty
/// mesh.
fn extent(mesh: &TriMesh, up: &Vector3) -> Option<([f64; 3], [f64; 3])> {
    let (e1, e2) = horizontal_axes(up);
    let axes = [e1, e2, *up];
    let mut it = mesh.positions().iter();
    let first = it.next()?;
    let c = |p: &Point3| axes.map(|a| p.coords.dot(&a));
    let (mut lo, mut hi) = (c(first), c(first));
    for p in it {
        let q = c(p);
        for k in 0..3 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    Some((lo, hi))
}

/// Whether `mesh` (world frame) is a small part for a spray spot of `spot_diameter`: both sides
/// of its box across the table are at most `factor` spot diameters.
#[must_use]
pub fn is_small_part(mesh: &TriMesh, up: &Vector3, spot_diameter: f64, factor: f64) -> bool {
    extent(mesh, up).is_some_and(|(lo, hi)| {
        factor > 0.0 && (0..2).all(|k| hi[k] - lo[k] <= factor * spot_diameter)
    })
}

/// The enclosing box of `mesh` (world frame) standing on the table (`floor` along `up`, or the
/// part's lowest point): its top and four sides as separate grids of triangles at most `cell`
/// apart, outward normals, and the segmentation with one patch per side (top first). `None`
/// for an empty mesh or a flat box.
#[must_use]
pub fn enclosing_box(
    mesh: &TriMesh,
    up: &Vector3,
    floor: Option<f64>,
    cell: f64,
) -> Option<(TriMesh, Segmentation)> {
    let (e1, e2) = horizontal_axes(up);
    let (lo, hi) = extent(mesh, up)?;
    let bottom = floor.map_or(lo[2], |f| f.min(lo[2]));
    let size = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - bottom];
    if size.iter().any(|&s| !s.is_finite() || s <= 1e-6) || cell.is_nan() || cell <= 0.0 {
        return None;
    }
    let at = |a: f64, b: f64, c: f64| Point3::from(e1 * a + e2 * b + up * c);
    let top = hi[2];
    // Each side: a corner and two edge vectors whose cross product points outward.
    let sides: [(Point3, Vector3, Vector3); 5] = [
        (at(lo[0], lo[1], top), e1 * size[0], e2 * size[1]),
        (at(lo[0], lo[1], bottom), e1 * size[0], up * size[2]),
        (at(hi[0], lo[1], bottom), e2 * size[1], up * size[2]),
        (at(hi[0], hi[1], bottom), -e1 * size[0], up * size[2]),
        (at(lo[0], hi[1], bottom), -e2 * size[1], up * size[2]),
    ];
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    let mut patches = Vec::new();
    for (k, (corner, a, b)) in sides.iter().enumerate() {
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "small, ≥ 1"
        )]
        let steps = |v: &Vector3| ((v.norm() / cell).ceil() as u32).clamp(1, 10_000);
        let (na, nb) = (steps(a), steps(b));
        let base = u32::try_from(positions.len()).ok()?;
        for i in 0..=na {
            for j in 0..=nb {
                positions.push(
                    corner
                        + a * (f64::from(i) / f64::from(na))
                        + b * (f64::from(j) / f64::from(nb)),
                );
            }
        }
        let id = |i: u32, j: u32| base + i * (nb + 1) + j;
        let first = faces.len();
        for i in 0..na {
            for j in 0..nb {
                faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let normal = a.cross(b).try_normalize(1e-12)?;
        patches.push(Patch {
            id: PatchId(u32::try_from(k).ok()?),
            faces: (first..faces.len()).map(FaceId::from_idx).collect(),
            area: a.cross(b).norm(),
            mean_normal: normal,
            reference_normal: normal,
            seed: FaceId::from_idx(first),
        });
    }
    let mesh = TriMesh::from_arrays(positions, faces).ok()?;
    let mut patch_of_face = vec![None; mesh.face_count()];
    for p in &patches {
        for f in &p.faces {
            patch_of_face[f.idx()] = Some(p.id);
        }
    }
    Some((
        mesh,
        Segmentation {
            patch_of_face,
            patches,
            excluded: Vec::new(),
        },
    ))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use rosi_shapes::{generate, ShapeKind, ShapeOptions};

    #[test]
    fn the_box_of_a_cube_is_the_cube_without_its_bottom() {
        let cube = generate(
            ShapeKind::Cube,
            &ShapeOptions::default().with_target_triangles(1200),
        );
        let (b, seg) = enclosing_box(&cube, &Vector3::z(), Some(0.0), 0.01).unwrap();
        assert_eq!(seg.patches.len(), 5);
        assert!((b.area() - 5.0 * 0.04).abs() < 1e-9, "{}", b.area());
        // Outward normals: every face of a patch faces away from the box's centre.
        let centre = Point3::new(0.0, 0.0, 0.1);
        for p in &seg.patches {
            assert!((p.area - 0.04).abs() < 1e-12);
            for &f in &p.faces {
                let n = b.face_normal(f).unwrap();
                assert!((n - p.reference_normal).norm() < 1e-9);
                assert!((b.triangle(f)[0] - centre).dot(&n) > 0.0);
            }
        }
        assert!(seg.patch_of_face.iter().all(Option::is_some));
        assert_eq!(seg.patches[0].reference_normal, Vector3::z());
    }

    #[test]
    fn small_means_narrower_than_the_spot_across_the_table() {
        let cube = generate(
            ShapeKind::Cube,
            &ShapeOptions::default().with_target_triangles(1200),
        );
        assert!(is_small_part(&cube, &Vector3::z(), 0.100, 2.0));
        assert!(!is_small_part(&cube, &Vector3::z(), 0.100, 1.2));
        assert!(!is_small_part(&cube, &Vector3::z(), 0.100, 0.0));
    }
}
