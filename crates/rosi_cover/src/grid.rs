//! A uniform grid over triangles or segments for bounded distance queries.

use rosi_core::math::{Aabb, Point3, Vector3};
use rosi_core::mesh::TriMesh;

pub use rosi_core::geom::closest_on_triangle;

/// The distance from `p` to the segment `a b`.
#[must_use]
pub fn distance_to_segment(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// Primitives bucketed in a uniform grid of cubes; each primitive is listed in every cell its
/// bounding box overlaps.
#[derive(Clone, Debug)]
struct Buckets {
    origin: Point3,
    cell: f64,
    dims: [usize; 3],
    cells: Vec<Vec<u32>>,
}

impl Buckets {
    fn new(bbox: Aabb, cell_hint: f64, count: usize) -> Self {
        let ext = bbox.extent();
        // At most about 4 cells per primitive and 2 million cells.
        let budget = (4 * count).clamp(1, 2_000_000) as f64;
        let volume = (ext.x.max(1e-9)) * (ext.y.max(1e-9)) * (ext.z.max(1e-9));
        let min_cell = (volume / budget).cbrt();
        let cell = cell_hint.max(min_cell).max(1e-6);
        let dim = |e: f64| ((e / cell).floor() as usize + 1).min(1 << 20);
        let dims = [dim(ext.x), dim(ext.y), dim(ext.z)];
        Self {
            origin: bbox.min,
            cell,
            dims,
            cells: vec![Vec::new(); dims[0] * dims[1] * dims[2]],
        }
    }

    fn coord(&self, x: f64, axis: usize) -> usize {
        let i = ((x - self.origin[axis]) / self.cell).floor();
        if i <= 0.0 {
            0
        } else {
            (i as usize).min(self.dims[axis] - 1)
        }
    }

    fn range(&self, lo: &Point3, hi: &Point3) -> [[usize; 2]; 3] {
        [0, 1, 2].map(|k| [self.coord(lo[k], k), self.coord(hi[k], k)])
    }

    fn insert(&mut self, lo: &Point3, hi: &Point3, id: u32) {
        let r = self.range(lo, hi);
        for z in r[2][0]..=r[2][1] {
            for y in r[1][0]..=r[1][1] {
                for x in r[0][0]..=r[0][1] {
                    let i = (z * self.dims[1] + y) * self.dims[0] + x;
                    self.cells[i].push(id);
                }
            }
        }
    }

    /// Calls `f` for every primitive listed in the cells within `radius` of `p` (a primitive
    /// may be visited more than once).
    fn visit(&self, p: &Point3, radius: f64, mut f: impl FnMut(u32)) {
        let d = Vector3::repeat(radius);
        let r = self.range(&(p - d), &(p + d));
        for z in r[2][0]..=r[2][1] {
            for y in r[1][0]..=r[1][1] {
                for x in r[0][0]..=r[0][1] {
                    let i = (z * self.dims[1] + y) * self.dims[0] + x;
                    for &id in &self.cells[i] {
                        f(id);
                    }
                }
            }
        }
    }
}

/// Points bucketed in a uniform grid, for visiting those near a query point.
#[derive(Clone, Debug)]
pub struct PointGrid {
    points: Vec<Point3>,
    buckets: Buckets,
}

impl PointGrid {
    /// A grid over `points` for queries up to about `radius` (m).
    #[must_use]
    pub fn new(points: impl IntoIterator<Item = Point3>, radius: f64) -> Self {
        let points: Vec<Point3> = points.into_iter().collect();
        let bbox = Aabb::from_points(&points).unwrap_or(Aabb {
            min: Point3::origin(),
            max: Point3::origin(),
        });
        let mut buckets = Buckets::new(bbox, 0.5 * radius, points.len());
        for (i, p) in points.iter().enumerate() {
            buckets.insert(p, p, u32::try_from(i).unwrap_or(u32::MAX));
        }
        Self { points, buckets }
    }

    /// Calls `f` with the index of every point within `radius` of `p`, each once.
    pub fn visit(&self, p: &Point3, radius: f64, mut f: impl FnMut(usize)) {
        let r2 = radius * radius;
        self.buckets.visit(p, radius, |id| {
            let i = id as usize;
            if (self.points[i] - p).norm_squared() <= r2 {
                f(i);
            }
        });
    }
}

/// Bounded distance queries against the triangles of a mesh.
#[derive(Clone, Debug)]
pub struct MeshProximity<'a> {
    mesh: &'a TriMesh,
    buckets: Buckets,
}

impl<'a> MeshProximity<'a> {
    /// A grid over `mesh` for queries up to about `radius` (m).
    #[must_use]
    pub fn new(mesh: &'a TriMesh, radius: f64) -> Self {
        let bbox = mesh.bounding_box().unwrap_or(Aabb {
            min: Point3::origin(),
            max: Point3::origin(),
        });
        let mut buckets = Buckets::new(bbox, 0.5 * radius, mesh.face_count());
        for f in mesh.face_ids() {
            let t = mesh.triangle(f);
            let lo = t[0].inf(&t[1]).inf(&t[2]);
            let hi = t[0].sup(&t[1]).sup(&t[2]);
            buckets.insert(&lo, &hi, f.0);
        }
        Self { mesh, buckets }
    }

    /// The distance from `p` to the mesh, or `limit` when the mesh is farther than `limit`.
    #[must_use]
    pub fn distance(&self, p: &Point3, limit: f64) -> f64 {
        let mut best = limit;
        self.buckets.visit(p, limit, |id| {
            let [a, b, c] = self.mesh.triangle(rosi_core::FaceId(id));
            let d = (closest_on_triangle(p, &a, &b, &c) - p).norm();
            if d < best {
                best = d;
            }
        });
        best
    }
}

/// Bounded distance queries against a set of segments (polylines).
#[derive(Clone, Debug)]
pub struct SegmentProximity {
    segments: Vec<[Point3; 2]>,
    buckets: Buckets,
}

impl SegmentProximity {
    /// A grid over `segments` for queries up to about `radius` (m).
    #[must_use]
    pub fn new(segments: Vec<[Point3; 2]>, radius: f64) -> Self {
        let mut pts = segments.iter().flatten();
        let bbox = match pts.next() {
            Some(first) => {
                let mut b = Aabb {
                    min: *first,
                    max: *first,
                };
                for p in pts {
                    b.grow(p);
                }
                b
            }
            None => Aabb {
                min: Point3::origin(),
                max: Point3::origin(),
            },
        };
        let mut buckets = Buckets::new(bbox, 0.5 * radius, segments.len());
        for (i, s) in segments.iter().enumerate() {
            let id = u32::try_from(i).unwrap_or(u32::MAX);
            buckets.insert(&s[0].inf(&s[1]), &s[0].sup(&s[1]), id);
        }
        Self { segments, buckets }
    }

    /// The distance from `p` to the nearest segment, or `limit` when all are farther.
    #[must_use]
    pub fn distance(&self, p: &Point3, limit: f64) -> f64 {
        let mut best = limit;
        self.buckets.visit(p, limit, |id| {
            let s = &self.segments[id as usize];
            let d = distance_to_segment(p, &s[0], &s[1]);
            if d < best {
                best = d;
            }
        });
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_points_on_a_triangle() {
        let (a, b, c) = (
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        );
        let q = closest_on_triangle(&Point3::new(0.2, 0.2, 3.0), &a, &b, &c);
        assert!((q - Point3::new(0.2, 0.2, 0.0)).norm() < 1e-12);
        let q = closest_on_triangle(&Point3::new(-1.0, -1.0, 0.0), &a, &b, &c);
        assert!((q - a).norm() < 1e-12);
        let q = closest_on_triangle(&Point3::new(1.0, 1.0, 0.0), &a, &b, &c);
        assert!((q - Point3::new(0.5, 0.5, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn a_point_grid_visits_each_point_within_the_radius_once() {
        let pts: Vec<Point3> = (0..50)
            .map(|i| Point3::new(0.01 * f64::from(i), 0.0, 0.0))
            .collect();
        let g = PointGrid::new(pts, 0.05);
        let mut seen = Vec::new();
        g.visit(&Point3::new(0.2, 0.0, 0.0), 0.055, |i| seen.push(i));
        seen.sort_unstable();
        assert_eq!(seen, (15..=25).collect::<Vec<_>>());
    }

    #[test]
    fn segment_distances_are_bounded_by_the_limit() {
        let g = SegmentProximity::new(
            vec![[Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0)]],
            0.1,
        );
        assert!((g.distance(&Point3::new(0.5, 0.05, 0.0), 0.1) - 0.05).abs() < 1e-12);
        assert_eq!(g.distance(&Point3::new(0.5, 0.5, 0.0), 0.1), 0.1);
    }
}
