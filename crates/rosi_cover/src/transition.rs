//! Transitions between patches (and long zig-zag links): the original's bounding-box and
//! hemisphere methods, a straight and a lifted move, and `auto` — per transition the shortest
//! candidate that keeps the required clearance from the part, checked against the mesh.

use std::cell::RefCell;
use std::collections::HashMap;

use rosi_cell::TransitionStrategy;
use rosi_core::math::{Aabb, Point3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::path::PathPoint;

use crate::grid::MeshProximity;
use crate::order::TravelCost;

/// What transition planning needs about the part.
#[derive(Debug)]
pub struct TransitionPlanner<'a> {
    prox: MeshProximity<'a>,
    bbox: Aabb,
    hemisphere_center: Point3,
    hemisphere_radius: f64,
    standoff: f64,
    tolerance: f64,
    up: Vector3,
}

/// A planned transition.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// The points from the exit point to the entry point (both included).
    pub points: Vec<PathPoint>,
    /// Whether the path keeps the required clearance from the part.
    pub clear: bool,
    /// The candidate that was used.
    pub method: TransitionStrategy,
}

fn length(pts: &[Point3]) -> f64 {
    pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

impl<'a> TransitionPlanner<'a> {
    /// A planner for `mesh` (world frame, `up` the table normal) with the tool `standoff`;
    /// `tolerance` is the allowed shortfall of the clearance as a fraction (0.1: 90 % of it).
    #[must_use]
    pub fn new(mesh: &'a TriMesh, standoff: f64, tolerance: f64, up: Vector3) -> Self {
        let bbox = mesh.bounding_box().unwrap_or(Aabb {
            min: Point3::origin(),
            max: Point3::origin(),
        });
        let c = bbox.center();
        let low = bbox.min.coords.dot(&up);
        let hemisphere_center = c - up * (c.coords.dot(&up) - low);
        let hemisphere_radius = mesh
            .positions()
            .iter()
            .map(|p| (p - hemisphere_center).norm())
            .fold(0.0, f64::max)
            + standoff;
        Self {
            prox: MeshProximity::new(mesh, standoff),
            bbox,
            hemisphere_center,
            hemisphere_radius,
            standoff,
            tolerance,
            up,
        }
    }

    /// The distance of `p` from the part, up to the stand-off.
    #[must_use]
    pub fn clearance(&self, p: &Point3) -> f64 {
        self.prox.distance(p, self.standoff)
    }

    /// Whether the polyline `pts` keeps `required` from the part (sampled at a third of it).
    fn is_clear(&self, pts: &[Point3], required: f64) -> bool {
        let step = (required / 3.0).max(1e-4);
        for w in pts.windows(2) {
            let l = (w[1] - w[0]).norm();
            let n = (l / step).ceil().max(1.0) as usize;
            for i in 0..=n {
                let p = w[0] + (w[1] - w[0]) * (i as f64 / n as f64);
                if self.prox.distance(&p, required) < required * (1.0 - 1e-9) {
                    return false;
                }
            }
        }
        true
    }

    fn lifted(a: &PathPoint, b: &PathPoint, h: f64) -> Vec<Point3> {
        if h <= 0.0 {
            return vec![a.tcp, b.tcp];
        }
        vec![a.tcp, a.tcp - a.dir * h, b.tcp - b.dir * h, b.tcp]
    }

    fn leave_box(&self, p: &Point3, out: &Vector3) -> Point3 {
        let s = Vector3::repeat(self.standoff);
        let (lo, hi) = (self.bbox.min - s, self.bbox.max + s);
        let inside = (0..3).all(|k| p[k] > lo[k] && p[k] < hi[k]);
        if !inside {
            return *p;
        }
        let mut t = f64::INFINITY;
        for k in 0..3 {
            if out[k] > 1e-12 {
                t = t.min((hi[k] - p[k]) / out[k]);
            } else if out[k] < -1e-12 {
                t = t.min((lo[k] - p[k]) / out[k]);
            }
        }
        if t.is_finite() {
            p + out * t
        } else {
            *p
        }
    }

    fn bounding_box(&self, a: &PathPoint, b: &PathPoint) -> Vec<Point3> {
        let top = self.bbox.max.coords.dot(&self.up) + self.standoff;
        let a1 = self.leave_box(&a.tcp, &-a.dir);
        let b1 = self.leave_box(&b.tcp, &-b.dir);
        let lift = |p: &Point3| {
            let h = p.coords.dot(&self.up);
            if h < top {
                p + self.up * (top - h)
            } else {
                *p
            }
        };
        let mut pts = vec![a.tcp, a1, lift(&a1), lift(&b1), b1, b.tcp];
        pts.dedup_by(|x, y| (*x - *y).norm() < 1e-9);
        pts
    }

    fn hemisphere(&self, a: &PathPoint, b: &PathPoint) -> Vec<Point3> {
        let c = self.hemisphere_center;
        let r = self.hemisphere_radius;
        let radial = |p: &Point3| -> Vector3 {
            let d = p - c;
            let d = d + self.up * (1e-3 * r - d.dot(&self.up)).max(0.0);
            d.try_normalize(1e-12).unwrap_or(self.up)
        };
        let (da, db) = (radial(&a.tcp), radial(&b.tcp));
        let on = |p: &Point3, d: &Vector3| {
            if (p - c).norm() >= r {
                *p
            } else {
                c + d * r
            }
        };
        let mut pts = vec![a.tcp, on(&a.tcp, &da)];
        let angle = da.dot(&db).clamp(-1.0, 1.0).acos();
        let n = (angle / 5f64.to_radians()).ceil() as usize;
        // Antipodal directions: go over the top.
        let mid = (da + db).try_normalize(1e-9).unwrap_or(self.up);
        for i in 1..n {
            let t = i as f64 / n as f64;
            let d = if angle < std::f64::consts::PI - 1e-6 {
                slerp(&da, &db, t)
            } else if t < 0.5 {
                slerp(&da, &mid, 2.0 * t)
            } else {
                slerp(&mid, &db, 2.0 * t - 1.0)
            };
            pts.push(c + d * r);
        }
        pts.push(on(&b.tcp, &db));
        pts.push(b.tcp);
        pts.dedup_by(|x, y| (*x - *y).norm() < 1e-9);
        pts
    }

    /// The transition from `a` to `b` with `strategy`.
    #[must_use]
    pub fn plan(&self, a: &PathPoint, b: &PathPoint, strategy: TransitionStrategy) -> Transition {
        let required = (1.0 - self.tolerance)
            * self
                .standoff
                .min(self.clearance(&a.tcp))
                .min(self.clearance(&b.tcp));
        let s = self.standoff;
        let mut cands: Vec<(TransitionStrategy, Vec<Point3>)> = match strategy {
            TransitionStrategy::BoundingBox => {
                vec![(TransitionStrategy::BoundingBox, self.bounding_box(a, b))]
            }
            TransitionStrategy::Hemisphere => {
                vec![(TransitionStrategy::Hemisphere, self.hemisphere(a, b))]
            }
            TransitionStrategy::Direct => vec![
                (TransitionStrategy::Direct, Self::lifted(a, b, s)),
                (TransitionStrategy::BoundingBox, self.bounding_box(a, b)),
                (TransitionStrategy::Hemisphere, self.hemisphere(a, b)),
            ],
            TransitionStrategy::Auto => {
                let mut c = vec![
                    (TransitionStrategy::Direct, Self::lifted(a, b, 0.0)),
                    (TransitionStrategy::Direct, Self::lifted(a, b, 0.5 * s)),
                    (TransitionStrategy::Direct, Self::lifted(a, b, s)),
                    (TransitionStrategy::Direct, Self::lifted(a, b, 2.0 * s)),
                    (TransitionStrategy::BoundingBox, self.bounding_box(a, b)),
                    (TransitionStrategy::Hemisphere, self.hemisphere(a, b)),
                ];
                c.sort_by(|x, y| length(&x.1).total_cmp(&length(&y.1)));
                c
            }
        };
        let pick = cands
            .iter()
            .position(|(_, pts)| self.is_clear(pts, required));
        let (method, pts, clear) = match pick {
            Some(i) => {
                let (m, p) = cands.swap_remove(i);
                (m, p, true)
            }
            None => {
                let (m, p) = cands
                    .pop()
                    .unwrap_or((TransitionStrategy::Direct, Self::lifted(a, b, 0.0)));
                (m, p, false)
            }
        };
        Transition {
            points: self.to_path(a, b, &pts),
            clear,
            method,
        }
    }

    fn to_path(&self, a: &PathPoint, b: &PathPoint, pts: &[Point3]) -> Vec<PathPoint> {
        let total = length(pts).max(1e-12);
        let mut acc = 0.0;
        let mut out = Vec::with_capacity(pts.len());
        for (i, p) in pts.iter().enumerate() {
            if i > 0 {
                acc += (pts[i] - pts[i - 1]).norm();
            }
            let t = (acc / total).clamp(0.0, 1.0);
            let dir = (a.dir * (1.0 - t) + b.dir * t)
                .try_normalize(1e-9)
                .unwrap_or(-self.up);
            out.push(PathPoint {
                tcp: *p,
                dir,
                surface: p + dir * self.standoff,
                on_part: false,
            });
        }
        if let Some(first) = out.first_mut() {
            *first = PathPoint {
                on_part: false,
                ..*a
            };
        }
        if let Some(last) = out.last_mut() {
            *last = PathPoint {
                on_part: false,
                ..*b
            };
        }
        out
    }
}

/// The length of the transition [`TransitionPlanner::plan`] gives between two path points, as
/// the travel cost of the patch order ([`crate::order::order_with_cost`]); a transition that
/// cannot keep the clearance counts twice its length. The points are the chain ends (their
/// spray directions matter); a point that is not one costs the straight line. Memoised.
pub struct PlannedCost<'a> {
    planner: &'a TransitionPlanner<'a>,
    strategy: TransitionStrategy,
    ends: HashMap<PointKey, PathPoint>,
    memo: RefCell<HashMap<(PointKey, PointKey), f64>>,
}

/// A point's exact coordinates as a hash key.
type PointKey = [u64; 3];

fn point_key(p: &Point3) -> PointKey {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

impl<'a> PlannedCost<'a> {
    /// The cost of `planner`'s transitions with `strategy` between any two of `ends`.
    pub fn new(
        planner: &'a TransitionPlanner<'a>,
        strategy: TransitionStrategy,
        ends: impl IntoIterator<Item = PathPoint>,
    ) -> Self {
        Self {
            planner,
            strategy,
            ends: ends.into_iter().map(|p| (point_key(&p.tcp), p)).collect(),
            memo: RefCell::new(HashMap::new()),
        }
    }
}

impl TravelCost for PlannedCost<'_> {
    fn cost(&self, from: &Point3, to: &Point3) -> f64 {
        let key = (point_key(from), point_key(to));
        if let Some(&c) = self.memo.borrow().get(&key) {
            return c;
        }
        let c = match (self.ends.get(&key.0), self.ends.get(&key.1)) {
            (Some(a), Some(b)) => {
                let t = self.planner.plan(a, b, self.strategy);
                let pts: Vec<Point3> = t.points.iter().map(|p| p.tcp).collect();
                length(&pts) * if t.clear { 1.0 } else { 2.0 }
            }
            _ => (to - from).norm(),
        };
        self.memo.borrow_mut().insert(key, c);
        c
    }

    fn is_symmetric(&self) -> bool {
        false
    }
}

fn slerp(a: &Vector3, b: &Vector3, t: f64) -> Vector3 {
    let dot = a.dot(b).clamp(-1.0, 1.0);
    let th = dot.acos();
    if th < 1e-9 {
        return *a;
    }
    let s = th.sin();
    a * (((1.0 - t) * th).sin() / s) + b * ((t * th).sin() / s)
}
