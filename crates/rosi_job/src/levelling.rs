//! Film levelling: per-stroke speed factors from the coating model.
//!
//! A raster spacing tuned on a plane cannot even out what the part's shape does to the film: a
//! band narrower than the spacing (the 35 mm rim of the demonstrator) gets one stroke and about
//! 60 % of the film; rings on a dome get more where their neighbours crowd. Levelling closes the
//! loop per stroke ([`level`]): the film of the planned motion is simulated at the
//! programmed speeds (what the RAPID program states, no slow-downs), once in all and once per
//! tool-on path segment alone; film goes linearly with each segment's time, so the time factors
//! that minimise `Σ area · (film − target)²` over the paintable samples within the speed bounds
//! are a box-constrained least-squares problem, solved by coordinate descent. Each segment's
//! speed scale ([`rosi_core::path::PathSegment::speed_scale`]) is divided by its factor; the
//! pipeline then plans the motion again with those speeds (quantised like the aim-point speeds)
//! and the coating stage simulates the final programs.
//!
//! Only spray tasks are levelled; the target is the nominal film of the task
//! (`SprayGun::nominal_film` at its speed and spacing).

use rosi_cell::{Process, Project};
use rosi_coat::{simulate, FieldStats, MetricsOptions, Scene, SimulationOptions, SprayGun};
use rosi_core::mesh::TriMesh;
use rosi_core::path::{TaskPath, Trajectory};
use rosi_motion::RobotPlan;
use serde::{Deserialize, Serialize};

use crate::JobError;

/// Options of [`level`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelOptions {
    /// Rounds of levelling, each followed by planning the motion again with the new speeds.
    /// Default 1 (a second round gains little: 9.7 → 9.6 % on the demonstrator); 0 disables
    /// levelling.
    pub iterations: usize,
    /// Bounds of a segment's speed scale. Default `[0.5, 2.0]`.
    pub scale_bounds: [f64; 2],
    /// Coordinate-descent sweeps of the least-squares fit per round (it stops earlier when no
    /// time factor moves by 1e-4). Default 200.
    pub sweeps: usize,
}

impl Default for LevelOptions {
    fn default() -> Self {
        Self {
            iterations: 1,
            sweeps: 200,
            scale_bounds: [0.5, 2.0],
        }
    }
}

/// What levelling did for one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Levelling {
    /// The task.
    pub task: String,
    /// Film CV (the model at the programmed speeds, paintable samples, percent) of the planned
    /// motion at the start of each round: the first is the film without levelling.
    pub cv_rounds_percent: Vec<f64>,
    /// Film CV in the same model with the speeds of the last round (before the motion stage
    /// quantises them), percent.
    pub cv_predicted_percent: f64,
    /// Smallest and largest speed scale of the task's tool-on segments after the last round.
    pub scale_range: [f64; 2],
    /// Segments whose speed the last round changed.
    pub segments_changed: usize,
}

/// A paragraph for `report.html`: what levelling did per task (empty without levelling).
#[must_use]
pub fn html_paragraph(levels: &[Levelling]) -> String {
    use std::fmt::Write as _;
    let mut h = String::new();
    for l in levels {
        let Some(before) = l.cv_rounds_percent.first() else {
            continue;
        };
        let _ = writeln!(
            h,
            "<p>Film levelling for {}: {} stroke speeds changed (scales {:.2}–{:.2} of the \
             process speed); film CV at the programmed speeds {:.1} % before, {:.1} % \
             predicted after.</p>",
            crate::report::esc(&l.task),
            l.segments_changed,
            l.scale_range[0],
            l.scale_range[1],
            before,
            l.cv_predicted_percent
        );
    }
    h
}

/// One round of [`level_round`] for one task.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LevelRound {
    /// The task.
    pub task: String,
    /// Film CV before the round (model at the programmed speeds, percent).
    pub cv_percent: f64,
    /// Film CV the round's speeds give in the same model (before the motion stage quantises
    /// them), percent.
    pub cv_predicted_percent: f64,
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

/// Film CV over the paintable samples, as the coating metrics define it.
fn cv(values: &[f64], samples: &rosi_coat::SurfaceSamples, paintable: &[bool]) -> f64 {
    FieldStats::compute(values, samples, paintable, &MetricsOptions::default()).cv
}

/// One round of levelling for every spray task with a plan: the least-squares time factors of
/// its tool-on segments at the programmed speeds (see the module documentation), applied to
/// their speed scales within [`LevelOptions::scale_bounds`].
///
/// # Errors
/// [`JobError::Input`] when the coating simulation rejects a trajectory.
pub(crate) fn level_round(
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
        let paintable = rosi_coat::paintable_selected(
            world,
            &project.workpiece,
            MetricsOptions::default().down_cutoff,
        );
        let usable: Vec<bool> = scene
            .samples
            .faces
            .iter()
            .map(|f| paintable.get(f.idx()).copied().unwrap_or(false))
            .collect();
        let target = gun.nominal_film(task.speed, task.stroke_spacing());
        if target.is_nan() || target <= 0.0 {
            continue;
        }
        let process_speed = if path.speed > 0.0 {
            path.speed
        } else {
            task.speed
        };
        let seg_info = interval_segments(&plan.trajectory, plan, process_speed);
        let seg_of: Vec<Option<usize>> = seg_info.iter().map(|x| x.map(|(s, _)| s)).collect();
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
        // The film of every segment alone at those speeds (film goes as the segment's time).
        let sim_err = |e: rosi_coat::CoatError| {
            JobError::Input(format!("film levelling, {}: {e}", path.task))
        };
        let full = simulate(&scene, &gun.source(), &[&prog], &sim).map_err(sim_err)?;
        let cv_now = cv(&full.values, &scene.samples, &paintable);
        let on: Vec<usize> = (0..n_seg)
            .filter(|&s| path.segments[s].tool_on && seg_of.contains(&Some(s)))
            .collect();
        let mut contrib: Vec<Vec<(u32, f64)>> = Vec::with_capacity(on.len());
        let mut film = full.values.clone();
        for &s in &on {
            let mut t = prog.clone();
            for (j, x) in t.samples.iter_mut().enumerate() {
                x.tool_on = x.tool_on && seg_of.get(j).copied().flatten() == Some(s);
            }
            let f = simulate(&scene, &gun.source(), &[&t], &sim).map_err(sim_err)?;
            let c: Vec<(u32, f64)> = f
                .values
                .iter()
                .enumerate()
                .filter(|&(i, v)| *v > 0.0 && usable[i])
                .map(|(i, v)| (i as u32, *v))
                .collect();
            contrib.push(c);
        }
        // Time factors k (new time / now) minimising Σ area · (film − target)² over the
        // paintable samples within the speed bounds: coordinate descent on a convex quadratic.
        let mut k = vec![1.0f64; n_seg];
        let areas = &scene.samples.areas;
        for _ in 0..opts.sweeps {
            let mut moved = 0.0f64;
            for (c, &s) in contrib.iter().zip(&on) {
                let (mut g, mut h) = (0.0, 0.0);
                for &(i, v) in c {
                    let w = areas[i as usize];
                    g += w * v * (film[i as usize] - target);
                    h += w * v * v;
                }
                if h <= 0.0 {
                    continue;
                }
                let scale = path.segments[s].speed_scale;
                let new = (k[s] - g / h).clamp(scale / hi, scale / lo);
                let d = new - k[s];
                if d != 0.0 {
                    for &(i, v) in c {
                        film[i as usize] += d * v;
                    }
                    k[s] = new;
                    moved = moved.max(d.abs());
                }
            }
            if moved < 1e-4 {
                break;
            }
        }
        let cv_predicted = cv(&film, &scene.samples, &paintable);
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
            cv_predicted_percent: 100.0 * cv_predicted,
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

/// Level the film of every spray task: [`LevelOptions::iterations`] rounds (the least-squares
/// fit of the module documentation, applied to the segments' speed scales), each followed by
/// `replan` (the motion planned again with the new speeds;
/// the caller's motion stage). Returns the final plans and what levelling did per task.
///
/// # Errors
/// [`JobError::Input`] when the coating simulation rejects a trajectory, or what `replan`
/// returns.
pub fn level(
    project: &Project,
    world: &TriMesh,
    paths: &mut [TaskPath],
    mut plans: Vec<RobotPlan>,
    opts: &LevelOptions,
    mut replan: impl FnMut(&[TaskPath]) -> Result<Vec<RobotPlan>, JobError>,
) -> Result<(Vec<RobotPlan>, Vec<Levelling>), JobError> {
    let mut out: Vec<Levelling> = Vec::new();
    for _ in 0..opts.iterations {
        let round = level_round(project, world, paths, &plans, opts)?;
        for r in &round {
            let i = match out.iter().position(|l| l.task == r.task) {
                Some(i) => i,
                None => {
                    out.push(Levelling {
                        task: r.task.clone(),
                        cv_rounds_percent: Vec::new(),
                        cv_predicted_percent: 0.0,
                        scale_range: [1.0, 1.0],
                        segments_changed: 0,
                    });
                    out.len() - 1
                }
            };
            let l = &mut out[i];
            l.cv_rounds_percent
                .push(crate::report::round(r.cv_percent, 3));
            l.cv_predicted_percent = crate::report::round(r.cv_predicted_percent, 3);
            l.scale_range = r.scale_range;
            l.segments_changed = r.segments_changed;
        }
        if round.iter().all(|r| r.segments_changed == 0) {
            break;
        }
        plans = replan(paths)?;
    }
    Ok((plans, out))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;

    #[test]
    fn the_report_paragraph_names_task_speeds_and_film() {
        assert_eq!(html_paragraph(&[]), "");
        let p = html_paragraph(&[Levelling {
            task: "T_<1>".into(),
            cv_rounds_percent: vec![19.386],
            cv_predicted_percent: 9.275,
            scale_range: [0.5, 2.0],
            segments_changed: 45,
        }]);
        assert!(p.contains("T_&lt;1&gt;"), "{p}");
        assert!(
            p.contains("45 stroke speeds") && p.contains("0.50–2.00"),
            "{p}"
        );
        assert!(p.contains("19.4 % before, 9.3 % predicted"), "{p}");
    }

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
