//! Closed-form primitives of the hot path: capsule and oriented-box shapes placed in the world,
//! segment–segment, point–triangle and segment–triangle distances (Ericson, *Real-Time Collision
//! Detection*, 2005, §5.1), and the parry3d-f64 adapters for the box cases (GJK).

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::shape::{Capsule, Cuboid, Triangle};
use rosi_core::math::{Point3, Pose, Vector3};

/// A shape in some frame: a capsule (sphere-swept segment; a sphere when `a == b`) or a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Prim {
    /// Segment `a`–`b` swept by a sphere of radius `r`.
    Capsule { a: Point3, b: Point3, r: f64 },
    /// A box with centre pose `pose` and half extents `half`.
    Box { pose: Pose, half: Vector3 },
}

impl Prim {
    /// The shape moved by `pose`.
    #[inline]
    pub(crate) fn transformed(&self, pose: &Pose) -> Self {
        match *self {
            Self::Capsule { a, b, r } => Self::Capsule {
                a: pose * a,
                b: pose * b,
                r,
            },
            Self::Box { pose: p, half } => Self::Box {
                pose: pose * p,
                half,
            },
        }
    }

    /// The world-axis-aligned bounding box of the shape grown by `margin`.
    #[inline]
    pub(crate) fn aabb(&self, margin: f64) -> Aabb {
        match *self {
            Self::Capsule { a, b, r } => {
                let m = Vector3::repeat(r + margin);
                Aabb::new(a.inf(&b) - m, a.sup(&b) + m)
            }
            Self::Box { pose, half } => {
                let rot = pose.rotation.to_rotation_matrix();
                let e = rot.matrix().abs() * half + Vector3::repeat(margin);
                let c = Point3::from(pose.translation.vector);
                Aabb::new(c - e, c + e)
            }
        }
    }

    /// The largest distance of a point of the shape from the frame origin.
    pub(crate) fn extent_from_origin(&self) -> f64 {
        match *self {
            Self::Capsule { a, b, r } => a.coords.norm().max(b.coords.norm()) + r,
            Self::Box { pose, half } => pose.translation.vector.norm() + half.norm(),
        }
    }

    /// One point inside the shape (for containment tests).
    #[inline]
    pub(crate) fn inner_point(&self) -> Point3 {
        match *self {
            Self::Capsule { a, .. } => a,
            Self::Box { pose, .. } => Point3::from(pose.translation.vector),
        }
    }
}

/// Whether the distance between two shapes is below `threshold` (touching or penetrating counts).
#[inline]
pub(crate) fn prims_closer_than(p: &Prim, q: &Prim, threshold: f64) -> bool {
    match (*p, *q) {
        (
            Prim::Capsule {
                a: a1,
                b: b1,
                r: r1,
            },
            Prim::Capsule {
                a: a2,
                b: b2,
                r: r2,
            },
        ) => {
            let t = threshold + r1 + r2;
            segment_segment_dist2(&a1, &b1, &a2, &b2) < t * t
        }
        (Prim::Capsule { a, b, r }, Prim::Box { pose, half })
        | (Prim::Box { pose, half }, Prim::Capsule { a, b, r }) => {
            // Separating box axis first (exact reject), GJK only when it fails.
            let la = pose.inverse_transform_point(&a);
            let lb = pose.inverse_transform_point(&b);
            let g = r + threshold;
            for k in 0..3 {
                let lim = half[k] + g;
                if (la[k] > lim && lb[k] > lim) || (la[k] < -lim && lb[k] < -lim) {
                    return false;
                }
            }
            capsule_box_distance(&a, &b, r, &pose, &half) < threshold
        }
        (Prim::Box { pose: p1, half: h1 }, Prim::Box { pose: p2, half: h2 }) => {
            let d = parry3d_f64::query::distance(&p1, &Cuboid::new(h1), &p2, &Cuboid::new(h2))
                .unwrap_or(0.0);
            d < threshold
        }
    }
}

/// Distance between a capsule and a box (0 when they overlap), by parry's GJK.
fn capsule_box_distance(a: &Point3, b: &Point3, r: f64, pose: &Pose, half: &Vector3) -> f64 {
    // Parry's `Capsule` stores its end points, so the capsule goes into the box frame as is.
    let la = pose.inverse_transform_point(a);
    let lb = pose.inverse_transform_point(b);
    let cap = Capsule::new(la, lb, r);
    parry3d_f64::query::distance(
        &Pose::identity(),
        &Cuboid::new(*half),
        &Pose::identity(),
        &cap,
    )
    .unwrap_or(0.0)
}

/// Whether the shape comes closer than `threshold` to the triangle `tri`.
#[inline]
pub(crate) fn prim_triangle_closer_than(p: &Prim, tri: &[Point3; 3], threshold: f64) -> bool {
    match *p {
        Prim::Capsule { a, b, r } => segment_triangle_closer_than(&a, &b, tri, threshold + r),
        Prim::Box { pose, half } => {
            let l = tri.map(|p| pose.inverse_transform_point(&p));
            // Separating axes: the box faces and the triangle normal (exact rejects).
            for k in 0..3 {
                let lim = half[k] + threshold;
                if l.iter().all(|p| p[k] > lim) || l.iter().all(|p| p[k] < -lim) {
                    return false;
                }
            }
            let n = (l[1] - l[0]).cross(&(l[2] - l[0]));
            let radius = half.x * n.x.abs() + half.y * n.y.abs() + half.z * n.z.abs();
            if n.dot(&l[0].coords).abs() > radius + threshold * n.norm() {
                return false;
            }
            let lt = Triangle::new(l[0], l[1], l[2]);
            let d = parry3d_f64::query::distance(
                &Pose::identity(),
                &Cuboid::new(half),
                &Pose::identity(),
                &lt,
            )
            .unwrap_or(0.0);
            d < threshold
        }
    }
}

/// The distance between the shape and the triangle (0 when they touch).
pub(crate) fn prim_triangle_distance(p: &Prim, tri: &[Point3; 3]) -> f64 {
    match *p {
        Prim::Capsule { a, b, r } => (segment_triangle_dist2(&a, &b, tri).sqrt() - r).max(0.0),
        Prim::Box { pose, half } => {
            let lt = Triangle::new(
                pose.inverse_transform_point(&tri[0]),
                pose.inverse_transform_point(&tri[1]),
                pose.inverse_transform_point(&tri[2]),
            );
            parry3d_f64::query::distance(
                &Pose::identity(),
                &Cuboid::new(half),
                &Pose::identity(),
                &lt,
            )
            .unwrap_or(0.0)
        }
    }
}

/// Squared distance between segments `p1`–`q1` and `p2`–`q2` (Ericson §5.1.9).
#[inline]
pub(crate) fn segment_segment_dist2(p1: &Point3, q1: &Point3, p2: &Point3, q2: &Point3) -> f64 {
    const EPS: f64 = 1e-18;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let (s, t);
    if a <= EPS && e <= EPS {
        return r.norm_squared();
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    (c1 - c2).norm_squared()
}

pub(crate) use rosi_core::geom::closest_on_triangle as closest_point_on_triangle;

/// Whether segment `p`–`q` crosses the triangle (Möller–Trumbore on the segment).
#[inline]
fn segment_hits_triangle(p: &Point3, q: &Point3, tri: &[Point3; 3]) -> bool {
    let dir = q - p;
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let h = dir.cross(&e2);
    let det = e1.dot(&h);
    if det.abs() < 1e-18 {
        return false;
    }
    let inv = 1.0 / det;
    let s = p - tri[0];
    let u = inv * s.dot(&h);
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = s.cross(&e1);
    let v = inv * dir.dot(&qv);
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let t = inv * e2.dot(&qv);
    (0.0..=1.0).contains(&t)
}

/// Squared distance between segment `p`–`q` and a triangle: zero when they cross, otherwise the
/// smallest of the end-point–triangle and segment–edge distances.
pub(crate) fn segment_triangle_dist2(p: &Point3, q: &Point3, tri: &[Point3; 3]) -> f64 {
    if segment_hits_triangle(p, q, tri) {
        return 0.0;
    }
    let [a, b, c] = tri;
    let mut best = (closest_point_on_triangle(p, a, b, c) - p).norm_squared();
    best = best.min((closest_point_on_triangle(q, a, b, c) - q).norm_squared());
    best = best.min(segment_segment_dist2(p, q, a, b));
    best = best.min(segment_segment_dist2(p, q, b, c));
    best.min(segment_segment_dist2(p, q, c, a))
}

/// Whether segment `p`–`q` comes closer than `t` to the triangle, with a plane-side early out.
#[inline]
pub(crate) fn segment_triangle_closer_than(
    p: &Point3,
    q: &Point3,
    tri: &[Point3; 3],
    t: f64,
) -> bool {
    let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0]));
    let n2 = n.norm_squared();
    if n2 > 0.0 {
        let dp = n.dot(&(p - tri[0]));
        let dq = n.dot(&(q - tri[0]));
        // Both end points on the same side and farther than t from the plane: the whole segment is.
        let lim = t * n2.sqrt();
        if (dp >= lim && dq >= lim) || (dp <= -lim && dq <= -lim) {
            return false;
        }
    }
    let t2 = t * t;
    if segment_hits_triangle(p, q, tri) {
        return true;
    }
    let [a, b, c] = tri;
    (closest_point_on_triangle(p, a, b, c) - p).norm_squared() < t2
        || (closest_point_on_triangle(q, a, b, c) - q).norm_squared() < t2
        || segment_segment_dist2(p, q, a, b) < t2
        || segment_segment_dist2(p, q, b, c) < t2
        || segment_segment_dist2(p, q, c, a) < t2
}

/// Ray–triangle hit distance along `dir` from `o` (two-sided), if within `max_t`.
#[inline]
pub(crate) fn ray_triangle(
    o: &Point3,
    dir: &Vector3,
    tri: &[Point3; 3],
    max_t: f64,
) -> Option<f64> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let h = dir.cross(&e2);
    let det = e1.dot(&h);
    if det.abs() < 1e-18 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - tri[0];
    let u = inv * s.dot(&h);
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = s.cross(&e1);
    let v = inv * dir.dot(&qv);
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = inv * e2.dot(&qv);
    (t >= 0.0 && t <= max_t).then_some(t)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use proptest::prelude::*;

    fn pt() -> impl Strategy<Value = Point3> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
    }

    #[test]
    fn segment_segment_closed_form() {
        // Two skew perpendicular segments 1 apart.
        let d2 = segment_segment_dist2(
            &Point3::new(-1.0, 0.0, 0.0),
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::new(0.0, -1.0, 1.0),
            &Point3::new(0.0, 1.0, 1.0),
        );
        assert!((d2 - 1.0).abs() < 1e-15);
        // Parallel, overlapping in x, 2 apart.
        let d2 = segment_segment_dist2(
            &Point3::new(0.0, 0.0, 0.0),
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::new(0.5, 2.0, 0.0),
            &Point3::new(3.0, 2.0, 0.0),
        );
        assert!((d2 - 4.0).abs() < 1e-15);
    }

    #[test]
    fn segment_triangle_closed_form() {
        let tri = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        // Vertical segment through the interior crosses.
        let p = Point3::new(0.2, 0.2, -1.0);
        let q = Point3::new(0.2, 0.2, 1.0);
        assert_eq!(segment_triangle_dist2(&p, &q, &tri), 0.0);
        // Above the interior, 0.5 away.
        let p = Point3::new(0.2, 0.2, 0.5);
        let q = Point3::new(0.3, 0.2, 0.7);
        assert!((segment_triangle_dist2(&p, &q, &tri) - 0.25).abs() < 1e-15);
        // Parallel to the hypotenuse outside it.
        let p = Point3::new(1.0, 1.0, 0.0);
        let q = Point3::new(2.0, 0.0, 0.0);
        let d = segment_triangle_dist2(&p, &q, &tri).sqrt();
        assert!((d - 0.5f64.sqrt()).abs() < 1e-12, "{d}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// Our segment–triangle and capsule–box distances agree with parry's GJK.
        #[test]
        fn segment_triangle_matches_parry(p in pt(), q in pt(), a in pt(), b in pt(), c in pt()) {
            let tri = [a, b, c];
            prop_assume!((b - a).cross(&(c - a)).norm() > 1e-3);
            let ours = segment_triangle_dist2(&p, &q, &tri).sqrt();
            let seg = parry3d_f64::shape::Segment::new(p, q);
            let t = Triangle::new(a, b, c);
            let theirs = parry3d_f64::query::distance(&Pose::identity(), &seg, &Pose::identity(), &t).unwrap();
            prop_assert!((ours - theirs).abs() < 1e-6, "ours {} parry {}", ours, theirs);
        }

        /// The separating-axis rejects in front of GJK never change the answer.
        #[test]
        fn box_tests_match_parry(
            c in pt(), axis in pt(), angle in -3.0..3.0f64,
            h in (0.01..0.5f64, 0.01..0.5f64, 0.01..0.5f64),
            a in pt(), b in pt(), r in 0.0..0.3f64, t in 0.0..0.2f64,
            p0 in pt(), p1 in pt(), p2 in pt(),
        ) {
            let rot = nalgebra::Unit::try_new(axis.coords, 1e-6)
                .map_or_else(rosi_core::math::UnitQuaternion::identity, |ax| {
                    rosi_core::math::UnitQuaternion::from_axis_angle(&ax, angle)
                });
            let pose = Pose::from_parts(rosi_core::math::Translation3::from(c.coords), rot);
            let half = Vector3::new(h.0, h.1, h.2);
            let bx = Prim::Box { pose, half };
            let cap = Prim::Capsule { a, b, r };
            let d = parry3d_f64::query::distance(&pose, &Cuboid::new(half), &Pose::identity(), &Capsule::new(a, b, r)).unwrap();
            if (d - t).abs() > 1e-9 {
                prop_assert_eq!(prims_closer_than(&bx, &cap, t), d < t);
                prop_assert_eq!(prims_closer_than(&cap, &bx, t), d < t);
            }
            let tri = [p0, p1, p2];
            prop_assume!((p1 - p0).cross(&(p2 - p0)).norm() > 1e-3);
            let d = parry3d_f64::query::distance(&pose, &Cuboid::new(half), &Pose::identity(), &Triangle::new(p0, p1, p2)).unwrap();
            if (d - t).abs() > 1e-9 {
                prop_assert_eq!(prim_triangle_closer_than(&bx, &tri, t), d < t);
            }
            let dc = (segment_triangle_dist2(&a, &b, &tri).sqrt() - r).max(0.0);
            if (dc - t).abs() > 1e-9 {
                prop_assert_eq!(prim_triangle_closer_than(&cap, &tri, t), dc < t);
            }
        }

        #[test]
        fn segment_segment_is_min_over_samples(p in pt(), q in pt(), a in pt(), b in pt()) {
            let d = segment_segment_dist2(&p, &q, &a, &b).sqrt();
            let mut best = f64::MAX;
            for i in 0..=40 {
                for j in 0..=40 {
                    let x = p + (q - p) * (f64::from(i) / 40.0);
                    let y = a + (b - a) * (f64::from(j) / 40.0);
                    best = best.min((x - y).norm());
                }
            }
            prop_assert!(d <= best + 1e-12);
            prop_assert!(best - d < 0.1);
        }
    }
}
