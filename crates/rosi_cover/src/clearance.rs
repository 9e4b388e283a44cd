//! Nozzle clearance in concave corners.
//!
//! A stroke point puts the tool centre point at the stand-off along the surface normal. Next to
//! a concave corner (the foot of the demonstrator's dome on its disc, a wall beside a floor,
//! a narrow groove) that point can lie much closer to *another* part of the workpiece than the
//! stand-off, and the gun would run into it. Such points keep their aim point on the surface
//! and their stand-off, but the spray direction is tilted away from the obstacle: about a
//! direction shared by every close point of a stroke run (so the tool does not wobble), by the
//! smallest angle that restores the clearance, ramped in and out along the stroke.
//!
//! The holder's top (the floor height) counts as an obstacle too. Runs of points that no tilt
//! within the limit frees are dropped where they reach a stroke end (the inside of a ring
//! too narrow for the stand-off, the underside next to the table) and counted; runs inside a
//! stroke are left as they are for motion planning to report.

use rosi_core::math::{UnitQuaternion, UnitVector3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::path::PathPoint;
use rosi_core::PatchId;

use crate::grid::MeshProximity;
use crate::raster::PatchRaster;

/// Options of [`keep_clearance`] (SI units).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ClearanceOptions {
    /// Smallest distance from the tool centre point to the workpiece, as a fraction of the
    /// stand-off. Default 0.6 (the collision scene's nozzle check uses 0.5).
    pub min_fraction: f64,
    /// Largest tilt of the spray direction from the surface normal (rad). Default 60°: the
    /// inside of a ring or a hole is then coated obliquely from above (thinner, but coated).
    pub max_tilt: f64,
    /// Tilt search step (rad); also the ramp per point into and out of a tilted run. Default 2.5°.
    pub step: f64,
    /// Length of the gun body behind the nozzle that must keep the clearance too, as a
    /// fraction of the stand-off (the body is taken as the segment from the TCP backwards
    /// along the spray axis). Default 1.0.
    pub body_fraction: f64,
}

impl Default for ClearanceOptions {
    fn default() -> Self {
        Self {
            min_fraction: 0.6,
            max_tilt: 60f64.to_radians(),
            step: 2.5f64.to_radians(),
            body_fraction: 1.0,
        }
    }
}

/// What [`keep_clearance`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ClearanceFigures {
    /// Points whose spray direction was tilted (including the ramps).
    pub tilted: usize,
    /// Points still closer than the clearance after the largest tilt, left in their strokes.
    pub still_close: usize,
    /// Points dropped because no tilt frees them (runs at stroke ends, whole strokes).
    pub dropped: usize,
    /// The dropped points per patch, in patch order.
    pub dropped_per_patch: Vec<(PatchId, usize)>,
}

/// Candidate tilt directions: world axes and diagonals (fixed, so a run keeps one direction).
fn candidates() -> Vec<Vector3> {
    let mut out = Vec::new();
    for x in [-1.0, 0.0, 1.0] {
        for y in [-1.0, 0.0, 1.0] {
            for z in [-1.0, 0.0, 1.0] {
                if let Some(v) = Vector3::new(x, y, z).try_normalize(0.0) {
                    out.push(v);
                }
            }
        }
    }
    out
}

/// The point `p` with its spray direction tilted by `angle` towards `towards` (the TCP moves
/// towards it), aim point and stand-off kept. `None` when `towards` is parallel to the normal.
fn tilted(p: &PathPoint, standoff: f64, towards: &Vector3, angle: f64) -> Option<PathPoint> {
    let n = -p.dir;
    let t = towards - n * n.dot(towards);
    if t.norm() < 0.2 {
        return None;
    }
    let axis = UnitVector3::new_normalize(n.cross(&t));
    let n2 = UnitQuaternion::from_axis_angle(&axis, angle) * n;
    Some(PathPoint {
        tcp: p.surface + n2 * standoff,
        dir: -n2,
        ..*p
    })
}

/// What a clearance is measured against: the part, the floor, the gun body's length.
struct Probe<'a> {
    prox: MeshProximity<'a>,
    floor: Option<f64>,
    body: f64,
    need: f64,
}

impl Probe<'_> {
    /// Whether the nozzle at `p.tcp` and the gun body behind it keep `need` from the part and
    /// the floor (height along z); stops at the first sample that is too close, floor first.
    fn is_clear(&self, p: &PathPoint) -> bool {
        let n = (self.body / (0.5 * self.need)).ceil().clamp(0.0, 64.0) as usize;
        let at = |k: usize| {
            let t = if n == 0 {
                0.0
            } else {
                self.body * k as f64 / n as f64
            };
            p.tcp - p.dir * t
        };
        if let Some(z) = self.floor {
            if (0..=n).any(|k| at(k).z - z < self.need) {
                return false;
            }
        }
        (0..=n).all(|k| self.prox.distance(&at(k), self.need) >= self.need)
    }
}

/// Tilt the spray direction of stroke points that come closer to `mesh` than the clearance
/// (see the module docs). `standoff` is the task's stand-off (m), `floor` the height of the
/// holder's top in the world (m; `None`: no floor). Rasters left without strokes are removed.
#[must_use]
pub fn keep_clearance(
    mesh: &TriMesh,
    rasters: &mut Vec<PatchRaster>,
    standoff: f64,
    floor: Option<f64>,
    opts: &ClearanceOptions,
) -> ClearanceFigures {
    let mut figures = ClearanceFigures::default();
    let need = opts.min_fraction * standoff;
    if !(need > 0.0 && opts.max_tilt > 0.0 && opts.step > 0.0) || mesh.face_count() == 0 {
        return figures;
    }
    let probe = Probe {
        prox: MeshProximity::new(mesh, need),
        floor,
        body: opts.body_fraction.max(0.0) * standoff,
        need,
    };
    let dirs = candidates();
    let steps = (opts.max_tilt / opts.step).round().max(1.0) as usize;
    for raster in rasters.iter_mut() {
        for stroke in &mut raster.strokes {
            let close: Vec<bool> = stroke.iter().map(|p| !probe.is_clear(p)).collect();
            let mut i = 0;
            let mut drop_run: Vec<std::ops::Range<usize>> = Vec::new();
            while i < stroke.len() {
                if !close[i] {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < stroke.len() && close[i] {
                    i += 1;
                }
                let run = start..i;
                // The direction that frees the whole run with the smallest largest tilt.
                // (largest step count, sum of step counts, direction, step count per point)
                let mut best: Option<(usize, usize, usize, Vec<usize>)> = None;
                for (di, d) in dirs.iter().enumerate() {
                    // No direction needs more steps than the best one found so far.
                    let limit = best.as_ref().map_or(steps, |b| b.0);
                    let mut ks = Vec::with_capacity(run.len());
                    for p in &stroke[run.clone()] {
                        let k = (1..=limit).find(|&k| {
                            tilted(p, standoff, d, opts.step * k as f64)
                                .is_some_and(|q| probe.is_clear(&q))
                        });
                        match k {
                            Some(k) => ks.push(k),
                            None => break,
                        }
                    }
                    if ks.len() < run.len() {
                        continue;
                    }
                    let (mx, sum) = (
                        ks.iter().copied().max().unwrap_or(0),
                        ks.iter().sum::<usize>(),
                    );
                    if best
                        .as_ref()
                        .is_none_or(|(bm, bs, _, _)| (mx, sum) < (*bm, *bs))
                    {
                        best = Some((mx, sum, di, ks));
                    }
                }
                let Some((_, _, di, ks)) = best else {
                    if run.start == 0 || run.end == stroke.len() {
                        drop_run.push(run);
                    } else {
                        figures.still_close += run.len();
                    }
                    continue;
                };
                let d = dirs[di];
                // Tilt per point: the run's own, ramped down by one step per point outside.
                let mut tilt = vec![0usize; stroke.len()];
                for (j, &k) in run.clone().zip(&ks) {
                    tilt[j] = k;
                }
                for (j, t) in tilt.iter_mut().enumerate() {
                    for (r, &k) in run.clone().zip(&ks) {
                        *t = (*t).max(k.saturating_sub(j.abs_diff(r)));
                    }
                }
                for (p, &k) in stroke.iter_mut().zip(&tilt) {
                    if k > 0 {
                        if let Some(q) = tilted(p, standoff, &d, opts.step * k as f64) {
                            *p = q;
                            figures.tilted += 1;
                        }
                    }
                }
            }
            for run in drop_run.into_iter().rev() {
                figures.dropped += run.len();
                match figures.dropped_per_patch.last_mut() {
                    Some((p, n)) if *p == raster.patch => *n += run.len(),
                    _ => figures.dropped_per_patch.push((raster.patch, run.len())),
                }
                stroke.drain(run);
            }
        }
        // Empty strokes at either end go (inner ones stay: the zig-zag alternates by index).
        while raster.strokes.last().is_some_and(Vec::is_empty) {
            raster.strokes.pop();
        }
        let lead = raster.strokes.iter().take_while(|s| s.is_empty()).count();
        raster.strokes.drain(..lead);
    }
    rasters.retain(|r| !r.strokes.is_empty());
    figures
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use rosi_core::math::Point3;

    /// A raster of one stroke of one point, in patch 0.
    fn one_point(p: PathPoint) -> Vec<PatchRaster> {
        vec![PatchRaster {
            patch: PatchId(0),
            strokes: vec![vec![p]],
        }]
    }

    /// A floor (z = 0, 1 m square) and a wall (x = 0, 0.3 m high) meeting in a concave corner.
    fn corner() -> TriMesh {
        let v = vec![
            Point3::new(0.0, -0.5, 0.0),
            Point3::new(1.0, -0.5, 0.0),
            Point3::new(1.0, 0.5, 0.0),
            Point3::new(0.0, 0.5, 0.0),
            Point3::new(0.0, -0.5, 0.3),
            Point3::new(0.0, 0.5, 0.3),
        ];
        TriMesh::from_arrays(v, vec![[0, 1, 2], [0, 2, 3], [0, 3, 5], [0, 5, 4]]).unwrap()
    }

    #[test]
    fn points_near_a_corner_are_tilted_away_and_keep_aim_and_standoff() {
        let mesh = corner();
        let h = 0.15;
        // A stroke on the wall 30 mm above the floor, spraying at the wall (-x).
        let stroke: Vec<PathPoint> = (0..11)
            .map(|i| {
                let s = Point3::new(0.0, -0.25 + 0.05 * f64::from(i), 0.03);
                PathPoint {
                    tcp: s + Vector3::x() * h,
                    dir: -Vector3::x(),
                    surface: s,
                    on_part: true,
                }
            })
            .collect();
        let before = stroke.clone();
        let mut rasters = vec![PatchRaster {
            patch: PatchId(0),
            strokes: vec![stroke],
        }];
        let f = keep_clearance(&mesh, &mut rasters, h, None, &ClearanceOptions::default());
        assert_eq!(f.still_close, 0);
        assert_eq!(f.tilted, 11);
        let prox = MeshProximity::new(&mesh, 1.0);
        for (p, b) in rasters[0].strokes[0].iter().zip(&before) {
            assert_eq!(p.surface, b.surface);
            assert!(((p.tcp - p.surface).norm() - h).abs() < 1e-12);
            assert!(((p.tcp - p.surface) / h + p.dir).norm() < 1e-9);
            assert!(prox.distance(&p.tcp, 1.0) >= 0.6 * h - 1e-9);
            // Tilted upwards (away from the floor), by at most the limit.
            assert!(p.tcp.z > b.tcp.z);
            assert!(p.dir.dot(&b.dir) >= 30f64.to_radians().cos() - 1e-12);
        }
        // One direction for the whole run: every point gets the same tilt here.
        let t0 = rasters[0].strokes[0][0].dir;
        for p in &rasters[0].strokes[0] {
            assert!((p.dir - t0).norm() < 1e-12);
        }
    }

    #[test]
    fn points_with_room_are_left_alone() {
        let mesh = corner();
        let s = Point3::new(0.5, 0.0, 0.0);
        let p = PathPoint {
            tcp: s + Vector3::z() * 0.15,
            dir: -Vector3::z(),
            surface: s,
            on_part: true,
        };
        let mut rasters = one_point(p);
        let f = keep_clearance(
            &mesh,
            &mut rasters,
            0.15,
            None,
            &ClearanceOptions::default(),
        );
        assert_eq!(f, ClearanceFigures::default());
        assert_eq!(rasters[0].strokes[0][0], p);
    }

    #[test]
    fn a_slot_too_narrow_is_counted_not_forced() {
        // Two walls 100 mm apart: at 150 mm stand-off from one, no tilt within 30° clears both.
        let v = vec![
            Point3::new(0.0, -0.5, -0.5),
            Point3::new(0.0, 0.5, -0.5),
            Point3::new(0.0, 0.5, 0.5),
            Point3::new(0.0, -0.5, 0.5),
            Point3::new(0.1, -0.5, -0.5),
            Point3::new(0.1, 0.5, -0.5),
            Point3::new(0.1, 0.5, 0.5),
            Point3::new(0.1, -0.5, 0.5),
        ];
        let mesh =
            TriMesh::from_arrays(v, vec![[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]]).unwrap();
        let s = Point3::new(0.0, 0.0, 0.0);
        let p = PathPoint {
            tcp: s + Vector3::x() * 0.15,
            dir: -Vector3::x(),
            surface: s,
            on_part: true,
        };
        let mut rasters = one_point(p);
        let f = keep_clearance(
            &mesh,
            &mut rasters,
            0.15,
            None,
            &ClearanceOptions::default(),
        );
        assert_eq!((f.still_close, f.dropped), (0, 1));
        assert_eq!(f.dropped_per_patch, vec![(PatchId(0), 1)]);
        assert!(
            rasters.is_empty(),
            "the only stroke is dropped, and its raster"
        );
    }

    #[test]
    fn a_blocked_run_inside_a_stroke_is_kept_and_counted() {
        // A 1 m stroke over a floor at 150 mm, with a floor height that leaves only its middle
        // closer than 90 mm: the middle is inside the stroke, so it stays (motion reports it).
        let mesh = corner();
        let mut stroke: Vec<PathPoint> = (0..21)
            .map(|i| {
                let s = Point3::new(0.2 + 0.03 * f64::from(i), 0.0, 0.0);
                PathPoint {
                    tcp: s + Vector3::z() * 0.15,
                    dir: -Vector3::z(),
                    surface: s,
                    on_part: true,
                }
            })
            .collect();
        // Raise the middle points' TCPs into a 'roof' made by the floor option: instead, lower
        // their TCP below the floor by hand so no tilt can free them.
        for p in &mut stroke[8..12] {
            p.surface.z = -0.3;
            p.tcp.z = -0.15;
        }
        let n = stroke.len();
        let mut rasters = vec![PatchRaster {
            patch: PatchId(0),
            strokes: vec![stroke],
        }];
        let f = keep_clearance(
            &mesh,
            &mut rasters,
            0.15,
            Some(0.0),
            &ClearanceOptions::default(),
        );
        assert_eq!((f.still_close, f.dropped), (4, 0));
        assert_eq!(rasters[0].strokes[0].len(), n);
    }

    #[test]
    fn the_gun_body_counts_in_a_pipe() {
        // A vertical pipe of radius 100 mm: a stroke point on its wall at a 100 mm stand-off
        // puts the nozzle on the axis (100 mm from every wall), but the gun body behind it
        // reaches the opposite wall.
        let n = 24;
        let mut v = Vec::new();
        for i in 0..n {
            let a = std::f64::consts::TAU * f64::from(i) / f64::from(n);
            v.push(Point3::new(0.1 * a.cos(), 0.1 * a.sin(), -0.4));
            v.push(Point3::new(0.1 * a.cos(), 0.1 * a.sin(), 0.0));
        }
        let mut f = Vec::new();
        for i in 0..n {
            let (a, b) = (2 * i, 2 * ((i + 1) % n));
            f.push([a, a + 1, b + 1]);
            f.push([a, b + 1, b]);
        }
        let mesh = TriMesh::from_arrays(v, f).unwrap();
        let s = Point3::new(0.1, 0.0, -0.2);
        let p = PathPoint {
            tcp: Point3::new(0.0, 0.0, -0.2),
            dir: Vector3::x(),
            surface: s,
            on_part: true,
        };
        let raster = || one_point(p);
        let no_body = ClearanceOptions {
            body_fraction: 0.0,
            ..ClearanceOptions::default()
        };
        let mut r = raster();
        let f0 = keep_clearance(&mesh, &mut r, 0.1, None, &no_body);
        assert_eq!(f0, ClearanceFigures::default(), "the nozzle alone has room");
        let mut r = raster();
        let f1 = keep_clearance(&mesh, &mut r, 0.1, None, &ClearanceOptions::default());
        assert_eq!(f1.tilted + f1.dropped, 1, "{f1:?}");
        // Whatever it chose, the nozzle and the whole body now keep 60 mm from the pipe.
        let prox = MeshProximity::new(&mesh, 1.0);
        for q in r.iter().flat_map(|r| r.strokes.iter().flatten()) {
            for k in 0..=20 {
                let b = q.tcp - q.dir * (0.1 * f64::from(k) / 20.0);
                assert!(prox.distance(&b, 1.0) >= 0.06 - 1e-3, "{q:?} body {b:?}");
            }
        }
    }
}
