//! Film levelling: per-stroke speed factors from the coating model.
//!
//! A raster spacing tuned on a plane cannot even out what the part's shape does to the film: a
//! band narrower than the spacing (the 35 mm rim of the demonstrator) gets one stroke and about
//! 60 % of the film; rings on a dome get more where their neighbours crowd. Levelling closes the
//! loop per stroke ([`level_round`]): the film of the planned motion is simulated, every
//! paintable surface sample is owned by the tool-on segment whose aim point (TCP + stand-off
//! along the spray axis) passes nearest (within the stroke spacing), and each segment's speed
//! scale ([`rosi_core::path::PathSegment::speed_scale`]) is multiplied by `mean film of its
//! samples / target film`. The pipeline then plans the motion again (the speeds quantised like
//! the aim-point speeds, the timing with its corner slow-downs) and repeats
//! ([`LevelOptions::iterations`]); the coating stage simulates the final programs.
//!
//! The film of a segment's samples also comes from its neighbours, so one round corrects only
//! part of the error: on the demonstrator three rounds bring the film CV of the model from
//! about 19 % to about 10 %. Only spray tasks are levelled; the target is the nominal film of
//! the task (`SprayGun::nominal_film` at its speed and spacing).

use rayon::prelude::*;
use rosi_cell::{Process, Project};
use rosi_coat::{paintable_faces, simulate, Scene, SimulationOptions, SprayGun};
use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;
use rosi_core::path::{TaskPath, Trajectory};
use rosi_motion::RobotPlan;
use serde::{Deserialize, Serialize};

use crate::JobError;

/// Options of [`level_speeds`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelOptions {
    /// Rounds of levelling, each followed by planning the motion again with the new speeds.
    /// Default 1 (a second round gains little: 9.7 → 9.6 % on the demonstrator); 0 disables
    /// levelling.
    pub iterations: usize,
    /// Corrections per round on the planned trajectory with its tool-on times stretched.
    /// Default 3.
    pub inner_iterations: usize,
    /// Bounds of a segment's speed scale. Default `[0.5, 2.0]`.
    pub scale_bounds: [f64; 2],
    /// A surface sample belongs to a segment only when an aim point of it passes within this
    /// fraction of the task's stroke spacing. Default 1.0.
    pub reach_fraction: f64,
    /// Faces whose normal points down more steeply than this (the cosine of the angle with
    /// −z) are not paintable (as in the coating metrics). Default 0.5.
    pub down_cutoff: f64,
}

impl Default for LevelOptions {
    fn default() -> Self {
        Self {
            iterations: 1,
            inner_iterations: 3,
            scale_bounds: [0.5, 2.0],
            reach_fraction: 1.0,
            down_cutoff: 0.5,
        }
    }
}

/// What levelling did for one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Levelling {
    /// The task.
    pub task: String,
    /// Film CV (the model at the programmed speeds, paintable samples, percent) of the planned
    /// motion at the start of each
    /// round: the first is the film without levelling.
    pub cv_rounds_percent: Vec<f64>,
    /// Smallest and largest speed scale of the task's tool-on segments after the last round.
    pub scale_range: [f64; 2],
    /// Segments whose speed the last round changed.
    pub segments_changed: usize,
}

/// One round of [`level_round`] for one task.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelRound {
    /// The task.
    pub task: String,
    /// Film CV before the round (model at the programmed speeds, percent).
    pub cv_percent: f64,
    /// Smallest and largest speed scale of the task's tool-on segments after the round.
    pub scale_range: [f64; 2],
    /// Segments whose speed the round changed.
    pub segments_changed: usize,
}

/// Per trajectory interval: the path segment it belongs to and the programmed TCP speed of its
/// move (tool-on intervals only), from the moves' time spans.
fn interval_segments(
    traj: &Trajectory,
    plan: &RobotPlan,
    process_speed: f64,
) -> Vec<Option<(usize, f64)>> {
    let spans: Vec<(f64, f64, Option<usize>, f64)> = plan
        .moves
        .iter()
        .filter(|m| m.tool_on)
        .map(|m| {
            let v = match m.speed {
                rosi_motion::SpeedRef::ProcessScaled(p) => process_speed * f64::from(p) / 100.0,
                _ => process_speed,
            };
            (m.t_end - m.duration, m.t_end, m.segment, v)
        })
        .collect();
    traj.samples
        .windows(2)
        .map(|w| {
            if !w[0].tool_on {
                return None;
            }
            let mid = 0.5 * (w[0].t + w[1].t);
            let k = spans.partition_point(|s| s.1 < mid);
            spans
                .get(k)
                .filter(|s| s.0 <= mid + 1e-9)
                .and_then(|s| s.2.map(|seg| (seg, s.3)))
        })
        .collect()
}

/// The segment owning each sample: the one with the nearest aim point within `reach`, found on
/// a uniform grid of aim points (cell = `reach`).
fn owners(
    points: &[Point3],
    usable: &[bool],
    aims: &[(Point3, usize)],
    reach: f64,
) -> Vec<Option<usize>> {
    use std::collections::HashMap;
    let cell = |p: &Point3| [p.x, p.y, p.z].map(|c| (c / reach).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, (a, _)) in aims.iter().enumerate() {
        grid.entry(cell(a)).or_default().push(i as u32);
    }
    points
        .par_iter()
        .zip(usable)
        .map(|(p, &ok)| {
            if !ok {
                return None;
            }
            let c = cell(p);
            let mut best = (reach * reach, None);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                            continue;
                        };
                        for &i in list {
                            let (a, s) = aims[i as usize];
                            let d2 = (a - p).norm_squared();
                            // Ties by the lower aim index: deterministic.
                            if d2 < best.0 {
                                best = (d2, Some(s));
                            }
                        }
                    }
                }
            }
            best.1
        })
        .collect()
}

/// Area-weighted CV of `values` over the samples flagged in `usable`.
fn cv(values: &[f64], areas: &[f64], usable: &[bool]) -> f64 {
    let (mut a, mut s1, mut s2) = (0.0, 0.0, 0.0);
    for ((v, w), &ok) in values.iter().zip(areas).zip(usable) {
        if ok {
            a += w;
            s1 += w * v;
            s2 += w * v * v;
        }
    }
    if a <= 0.0 || s1 <= 0.0 {
        return 0.0;
    }
    let mean = s1 / a;
    (s2 / a - mean * mean).max(0.0).sqrt() / mean
}

/// One round of levelling for every spray task: simulate the film of its planned motion, and
/// scale the speed of each tool-on segment of its path by `mean film of the segment's samples /
/// target film` (bounded by [`LevelOptions::scale_bounds`]). The caller plans the motion again
/// with the new speeds and repeats ([`LevelOptions::iterations`]). Returns per levelled task the
/// film CV before the round, the speed scales and how many segments changed.
///
/// # Errors
/// [`JobError::Input`] when the coating simulation rejects a trajectory.
pub fn level_round(
    project: &Project,
    world: &TriMesh,
    paths: &mut [TaskPath],
    plans: &[RobotPlan],
    opts: &LevelOptions,
) -> Result<Vec<LevelRound>, JobError> {
    let mut out = Vec::new();
    for path in paths.iter_mut() {
        let Some(task) = project
            .tasks
            .iter()
            .find(|t| t.task == path.task && t.enabled && t.process == Process::Spray)
        else {
            continue;
        };
        let Some(plan) = plans.iter().find(|p| p.task == path.task) else {
            continue;
        };
        let gun = SprayGun::for_task(task);
        let sim = SimulationOptions::default();
        let scene = Scene::new(world, gun.footprint.scale(), &sim);
        let paintable = paintable_faces(world, opts.down_cutoff);
        let usable: Vec<bool> = scene
            .samples
            .faces
            .iter()
            .map(|f| paintable.get(f.idx()).copied().unwrap_or(false))
            .collect();
        let target = gun.nominal_film(task.speed, task.stroke_spacing());
        let process_speed = if path.speed > 0.0 {
            path.speed
        } else {
            task.speed
        };
        let seg_info = interval_segments(&plan.trajectory, plan, process_speed);
        let seg_of: Vec<Option<usize>> = seg_info.iter().map(|x| x.map(|(s, _)| s)).collect();
        let aims: Vec<(Point3, usize)> = plan
            .trajectory
            .samples
            .windows(2)
            .zip(&seg_of)
            .filter_map(|(w, s)| {
                let s = (*s)?;
                let mid = Point3::from((w[0].tcp.coords + w[1].tcp.coords) * 0.5);
                let dir = (w[0].dir + w[1].dir).try_normalize(1e-9)?;
                Some((mid + dir * gun.standoff, s))
            })
            .collect();
        if aims.is_empty() || target.is_nan() || target <= 0.0 {
            continue;
        }
        let reach = (opts.reach_fraction * task.stroke_spacing()).max(1e-3);
        let own = owners(&scene.samples.points, &usable, &aims, reach);
        let n_seg = path.segments.len();
        let [lo, hi] = opts.scale_bounds;
        // The film as the programs state it: every tool-on interval at its move's programmed
        // speed (no slow-downs), so that a segment's film goes exactly as 1 / its speed.
        let mut prog = plan.trajectory.clone();
        let mut t = prog.samples.first().map_or(0.0, |x| x.t);
        let mut dts = Vec::with_capacity(seg_info.len());
        for (j, info) in seg_info.iter().enumerate() {
            let (a, b) = (&plan.trajectory.samples[j], &plan.trajectory.samples[j + 1]);
            let dt = match *info {
                Some((_, v)) if v > 0.0 => (b.tcp - a.tcp).norm() / v,
                _ => b.t - a.t,
            };
            dts.push(dt);
            t += dt;
            prog.samples[j + 1].t = t;
        }
        // Time factor per segment, refined on that trajectory with the tool-on intervals of
        // every segment stretched by it.
        let mut k = vec![1.0f64; n_seg];
        let mut traj = prog.clone();
        let mut cv_now = 0.0;
        for inner in 0..opts.inner_iterations.max(1) {
            let field = simulate(&scene, &gun.source(), &[&traj], &sim)
                .map_err(|e| JobError::Input(format!("film levelling, {}: {e}", path.task)))?;
            if inner == 0 {
                cv_now = cv(&field.values, &scene.samples.areas, &usable);
            }
            let (mut sum, mut area) = (vec![0.0; n_seg], vec![0.0; n_seg]);
            for (i, o) in own.iter().enumerate() {
                if let Some(s) = *o {
                    sum[s] += field.values[i] * scene.samples.areas[i];
                    area[s] += scene.samples.areas[i];
                }
            }
            for (s, seg) in path.segments.iter().enumerate() {
                if seg.tool_on && area[s] > 0.0 && sum[s] > 0.0 {
                    let mean = sum[s] / area[s];
                    // New scale = old / k within the bounds.
                    let (k_lo, k_hi) = (seg.speed_scale / hi, seg.speed_scale / lo);
                    k[s] = (k[s] * target / mean).clamp(k_lo, k_hi);
                }
            }
            let mut t = prog.samples.first().map_or(0.0, |x| x.t);
            for (j, dt) in dts.iter().enumerate() {
                t += dt * seg_of[j].map_or(1.0, |s| k[s]);
                traj.samples[j + 1].t = t;
            }
        }
        let mut changed = 0;
        let mut range = [f64::INFINITY, 0.0f64];
        for (s, seg) in path.segments.iter_mut().enumerate() {
            if !seg.tool_on {
                continue;
            }
            // Rounded to 0.1 %: the scale is stored in path files.
            let scaled = ((seg.speed_scale / k[s]).clamp(lo, hi) * 1000.0).round() / 1000.0;
            if scaled != seg.speed_scale {
                seg.speed_scale = scaled;
                changed += 1;
            }
            range[0] = range[0].min(seg.speed_scale);
            range[1] = range[1].max(seg.speed_scale);
        }
        out.push(LevelRound {
            task: path.task.clone(),
            cv_percent: 100.0 * cv_now,
            scale_range: if range[0].is_finite() {
                range
            } else {
                [1.0, 1.0]
            },
            segments_changed: changed,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;

    #[test]
    fn levelling_evens_out_the_demonstrator_film() {
        let (project, world, _, path) = crate::coating::tests::demonstrator_path();
        let mut paths = vec![path];
        let opts = rosi_motion::MotionOptions::default();
        let plan = |paths: &[TaskPath]| {
            rosi_motion::plan_robots(&project, paths, &rosi_motion::NoCollisions, &opts).unwrap()
        };
        let before = plan(&paths);
        let lev = LevelOptions::default();
        let r1 = level_round(&project, &world, &mut paths, &before, &lev).unwrap();
        assert_eq!(r1.len(), 1);
        assert!(r1[0].segments_changed > 0);
        let after = plan(&paths);
        // The next round measures the levelled programs.
        let mut again = paths.clone();
        let r2 = level_round(&project, &world, &mut again, &after, &lev).unwrap();
        let (cv0, cv1) = (r1[0].cv_percent, r2[0].cv_percent);
        assert!(cv1 < 0.7 * cv0, "film CV {cv0:.2} % → {cv1:.2} %");
        // Speeds within the bounds; the single stroke on the 35 mm rim is slowed down.
        let on: Vec<_> = paths[0].segments.iter().filter(|s| s.tool_on).collect();
        assert!(on
            .iter()
            .all(|s| (lev.scale_bounds[0]..=lev.scale_bounds[1]).contains(&s.speed_scale)));
        assert!(on.iter().any(|s| s.speed_scale < 0.8));
        // The programs state the new speeds.
        assert!(after[0]
            .moves
            .iter()
            .zip(&before[0].moves)
            .any(|(a, b)| a.tool_on && a.speed != b.speed));
    }
}
