//! The simulate stage of the pipeline and its part of `report.html`: the film thickness on the
//! part from several views with a colour bar, the under-coated regions, a thickness histogram,
//! and the coating figures of every task.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rosi_cell::Project;
use rosi_coat::{
    histogram_svg, simulate_cell, CellCoating, CellCoatingOptions, CoatingFigures, HistogramOptions,
};
use rosi_core::math::{pose_from_wxyz, Point3, Pose, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::path::{Trajectory, TrajectorySample};
use rosi_rapid::{MotionFile, PoseMm};

use crate::pipeline::{JobError, StageStatus};
use crate::render::{mesh_svg, ColourMap, Colouring, RenderOptions, ScalarField, View};

/// Run the coating simulation of every task with a trajectory (the motion stage's
/// `RobotPlan::trajectory`) on the world-frame part.
///
/// # Errors
/// [`JobError::Input`] when a trajectory or a process parameter cannot be simulated.
pub fn simulate_stage(
    project: &Project,
    world: &TriMesh,
    trajectories: &[Trajectory],
) -> Result<(CellCoating, StageStatus), JobError> {
    if trajectories.is_empty() {
        return Err(JobError::Input(
            "coating simulation: no trajectories (the motion stage produced none)".into(),
        ));
    }
    let c = simulate_cell(project, world, trajectories, &CellCoatingOptions::default())
        .map_err(|e| JobError::Input(e.to_string()))?;
    Ok((c, StageStatus::Done))
}

use crate::report::esc;

/// Give `mesh` the patch of every face for the coating figures (an under-coated region names
/// the patch holding most of its area): the segmentation's patch, and for a face that is not
/// painted the patch of the nearest painted face over edge neighbours (a region on faces the
/// segmentation left out names the patch next to it). Nothing is set when no face is painted
/// or the lengths differ.
pub fn set_region_patches(mesh: &mut TriMesh, patch_of_face: &[Option<rosi_core::PatchId>]) {
    if patch_of_face.len() != mesh.face_count() {
        return;
    }
    let topo = rosi_core::mesh::Topology::build(mesh);
    let mut ids = patch_of_face.to_vec();
    let mut front: std::collections::VecDeque<rosi_core::FaceId> =
        mesh.face_ids().filter(|f| ids[f.idx()].is_some()).collect();
    while let Some(f) = front.pop_front() {
        for g in topo.neighbors(f).into_iter().flatten() {
            if ids[g.idx()].is_none() {
                ids[g.idx()] = ids[f.idx()];
                front.push_back(g);
            }
        }
    }
    // A component without painted faces: the first patch.
    let all: Option<Vec<rosi_core::PatchId>> = ids
        .iter()
        .map(|p| p.or_else(|| patch_of_face.iter().flatten().next().copied()))
        .collect();
    if let Some(all) = all {
        let _ = mesh.set_patches(Some(all));
    }
}

/// The figures of `report.json` (`coating`, one entry per simulated task).
#[must_use]
pub fn figures(c: &CellCoating) -> Vec<CoatingFigures> {
    c.figures()
}

/// The coating section of `report.html`: thickness pictures (iso, top, side) with a colour bar
/// from 0 to twice the target, under-coated faces in red, the histogram, and a figures table.
#[must_use]
pub fn html_section(world: &TriMesh, c: &CellCoating) -> String {
    let mut h = String::new();
    let figs = c.figures();
    h.push_str("<h2>Coating</h2>\n");
    h.push_str("<table><tr><th>task</th><th>process</th><th>target</th><th>mean</th><th>CV</th><th>min / p5 / p95</th><th>coverage</th><th>transfer eff.</th><th>under-coated</th><th>drying</th></tr>\n");
    for f in &figs {
        let (target, mean, cv, pct, cov, te, under) = match &f.film {
            Some(m) => (
                format!("{:.1} µm", m.target_um),
                format!("{:.1} µm", m.mean_um),
                format!("{:.1} %", m.cv_percent),
                format!("{:.1} / {:.1} / {:.1} µm", m.min_um, m.p5_um, m.p95_um),
                format!("{:.2} %", m.coverage_percent),
                format!("{:.1} %", m.transfer_efficiency_percent),
                format!(
                    "{} regions, {:.1} cm²",
                    m.under_coated_regions, m.under_coated_area_cm2
                ),
            ),
            None => Default::default(),
        };
        let dry = f.drying.as_ref().map_or_else(String::new, |d| {
            format!(
                "{:.1} % of the sprayed area dried; {:.1} cm² sprayed but not dried",
                d.dried_percent_of_sprayed, d.sprayed_not_dried_area_cm2
            )
        });
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{target}</td><td>{mean}</td><td>{cv}</td><td>{pct}</td><td>{cov}</td><td>{te}</td><td>{under}</td><td>{}</td></tr>",
            esc(&f.task),
            esc(&f.process),
            esc(&dry)
        );
    }
    h.push_str("</table>\n");
    for f in &figs {
        if let Some(r) = f.film.as_ref().and_then(|m| m.raster.as_ref()) {
            let _ = writeln!(
                h,
                "<p>Raster spacing for {} on a {:.0} mm plate: plain rule {:.1} mm ({} strokes) CV {:.2} %; original (trimmed r/2) CV {:.2} %; optimised {:.1} mm ({} strokes, outer strokes {:.1} mm beyond the edge) CV {:.2} %; strokes should run {:.1} mm past outer edges.</p>",
                esc(&f.task),
                r.plate_width_mm,
                r.plain_spacing_mm,
                r.plain_strokes,
                r.plain_cv_percent,
                r.original_cv_percent,
                r.optimised_spacing_mm,
                r.optimised_strokes,
                r.optimised_edge_offset_mm,
                r.optimised_cv_percent,
                r.end_extension_mm
            );
        }
    }
    let target = figs
        .iter()
        .filter_map(|f| f.film.as_ref().map(|m| m.target_um))
        .fold(0.0, f64::max);
    if target <= 0.0 {
        return h;
    }
    let film = c.film_faces_um();
    let field = ScalarField {
        values: film.clone(),
        range: Some((0.0, 2.0 * target)),
        map: ColourMap::Viridis,
        label: "film thickness [µm]".into(),
    };
    for (view, name) in [(View::Iso, "iso"), (View::Top, "top"), (View::Side, "side")] {
        let svg = mesh_svg(
            world,
            &RenderOptions {
                width: 420,
                height: 320,
                view,
                colouring: Colouring::FaceScalar(field.clone()),
                title: Some(format!("film thickness, {name}")),
                ..RenderOptions::default()
            },
        );
        let _ = writeln!(
            h,
            "<figure>{svg}<figcaption>Film thickness ({name} view), grey: not paintable</figcaption></figure>"
        );
    }
    // Under-coated faces in red.
    let threshold = figs
        .iter()
        .filter_map(|f| f.film.as_ref().map(|m| m.coverage_threshold_um))
        .fold(0.0, f64::max);
    let colours: Vec<[u8; 3]> = film
        .iter()
        .map(|v| {
            if !v.is_finite() {
                [170, 170, 170]
            } else if *v < threshold {
                [220, 40, 30]
            } else {
                [215, 225, 235]
            }
        })
        .collect();
    let svg = mesh_svg(
        world,
        &RenderOptions {
            width: 420,
            height: 320,
            colouring: Colouring::PerFace(colours),
            title: Some(format!("under-coated (< {threshold:.1} µm)")),
            ..RenderOptions::default()
        },
    );
    let _ = writeln!(
        h,
        "<figure>{svg}<figcaption>Under-coated regions in red</figcaption></figure>"
    );
    let (vals, areas) = c.film_samples_um();
    let hist = histogram_svg(
        &vals,
        &areas,
        &HistogramOptions {
            scale: 1.0,
            markers: vec![
                (target, "target".into()),
                (threshold, "coverage threshold".into()),
            ],
            ..HistogramOptions::default()
        },
    );
    let _ = writeln!(
        h,
        "<figure>{hist}<figcaption>Film thickness over the paintable surface (area share)</figcaption></figure>"
    );
    h
}

fn pose_of(p: &PoseMm, what: &str) -> Result<Pose, JobError> {
    let pos = Point3::new(p.pos_mm[0], p.pos_mm[1], p.pos_mm[2]) * 1e-3;
    pose_from_wxyz(pos, p.quat).ok_or_else(|| {
        JobError::Input(format!(
            "motion.json: {what}: invalid position or quaternion"
        ))
    })
}

/// Chords per `MoveC` when rebuilding a trajectory from `motion.json`.
const ARC_CHORDS: usize = 24;

/// The timed world-frame TCP trajectory of a `motion.json`: the programmed targets (work-object
/// frame → world) at their planned end times, straight between targets (`MoveL`; `MoveJ` and
/// `MoveAbsJ` are approximated the same way — the tool is off on them), circular arcs through
/// the circle point for `MoveC` (time proportional to the angle); unreachable moves, which are
/// not in the program, are left out. The spray direction is the target's tool z axis.
///
/// # Errors
/// [`JobError::Input`] for a non-finite position or a zero quaternion (naming the move).
pub fn trajectory_from_motion(m: &MotionFile) -> Result<Trajectory, JobError> {
    let wobj = pose_of(&m.wobj.pose, "wobj")?;
    let frame = |pos: [f64; 3], quat: [f64; 4], what: &str| {
        let p = wobj * pose_of(&PoseMm { pos_mm: pos, quat }, what)?;
        Ok::<_, JobError>((
            Point3::from(p.translation.vector),
            p.rotation * Vector3::z(),
        ))
    };
    let mut samples: Vec<TrajectorySample> = Vec::new();
    for (i, mv) in m.moves.iter().enumerate().filter(|(_, mv)| mv.reachable) {
        let what = format!("{} move {i}", m.task);
        let (end, end_dir) = frame(mv.pos_mm, mv.quat, &what)?;
        // The previous sample's tool flag describes the interval up to this move's end.
        if let Some(last) = samples.last_mut() {
            last.tool_on = mv.tool_on;
        }
        if let (Some(via), Some(&start)) = (&mv.via, samples.last()) {
            let (mid, mid_dir) = frame(via.pos_mm, via.quat, &what)?;
            let arc = arc_points(&start.tcp, &mid, &end);
            if let Some(arc) = arc {
                let n = arc.len();
                for (p, frac) in arc.into_iter().take(n - 1).skip(1) {
                    let d = if frac < 0.5 {
                        start.dir.lerp(&mid_dir, frac * 2.0)
                    } else {
                        mid_dir.lerp(&end_dir, frac * 2.0 - 1.0)
                    };
                    samples.push(TrajectorySample {
                        t: start.t + (mv.t_s - start.t) * frac,
                        tcp: p,
                        dir: d,
                        tool_on: mv.tool_on,
                    });
                }
            }
        }
        samples.push(TrajectorySample {
            t: mv.t_s,
            tcp: end,
            dir: end_dir,
            tool_on: false,
        });
    }
    Ok(Trajectory {
        task: m.task.clone(),
        samples,
    })
}

/// The numbers of a RAPID datum in order (`FALSE`, `TRUE`, names and strings skipped).
fn rapid_numbers(s: &str) -> Vec<f64> {
    s.split(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'E' | 'e')))
        .filter_map(|t| t.parse().ok())
        .collect()
}

/// `NAME := DATUM` → the name and the datum's numbers.
fn rapid_datum(rest: &str) -> Option<(&str, Vec<f64>)> {
    rest.split_once(" := ").map(|(a, b)| (a, rapid_numbers(b)))
}

/// The timed world-frame TCP trajectory of a RAPID program read from its text alone, as an
/// outside coating evaluator would: the work object (`PERS wobjdata`, user frame × object
/// frame), `CONST robtarget`s in it, `CONST speeddata` TCP speeds, the gun on from the start
/// of a move with `trOn` to the end of a move with `trOff` (`TriggL`/`TriggC`), straight
/// `MoveL`/`TriggL`, circular `MoveC`/`TriggC` through the circle point, time = length /
/// programmed speed (no acceleration); `MoveJ` is a one-second jump with the gun off and
/// `MoveAbsJ` is skipped. `modules` is the text of every module of the task.
///
/// # Errors
/// [`JobError::Input`] naming the line for a datum that cannot be read or an instruction that
/// names an undeclared target or speed.
pub fn trajectory_from_rapid(task: &str, modules: &str) -> Result<Trajectory, JobError> {
    use std::collections::BTreeMap;
    let bad = |n: usize, what: &str| JobError::Input(format!("RAPID line {}: {what}", n + 1));
    let mut wobj = Pose::identity();
    let mut targets: BTreeMap<&str, Pose> = BTreeMap::new();
    let mut speeds: BTreeMap<&str, f64> = BTreeMap::new();
    let pose = |v: &[f64]| {
        pose_from_wxyz(
            Point3::new(v[0], v[1], v[2]) * 1e-3,
            [v[3], v[4], v[5], v[6]],
        )
    };
    for (n, line) in modules.lines().map(str::trim).enumerate() {
        if let Some((name, v)) = line.strip_prefix("CONST robtarget ").and_then(rapid_datum) {
            let p = (v.len() >= 7)
                .then(|| pose(&v))
                .flatten()
                .ok_or_else(|| bad(n, "robtarget"))?;
            targets.insert(name, p);
        } else if let Some((name, v)) = line.strip_prefix("CONST speeddata ").and_then(rapid_datum)
        {
            let v = v
                .first()
                .copied()
                .filter(|v| *v > 0.0)
                .ok_or_else(|| bad(n, "speeddata"))?;
            speeds.insert(name, v * 1e-3);
        } else if let Some((_, v)) = line.strip_prefix("PERS wobjdata ").and_then(rapid_datum) {
            let (Some(u), Some(o)) = (
                (v.len() >= 7).then(|| pose(&v[..7])).flatten(),
                (v.len() >= 14).then(|| pose(&v[7..14])).flatten(),
            ) else {
                return Err(bad(n, "wobjdata"));
            };
            wobj = u * o;
        }
    }
    let mut samples: Vec<TrajectorySample> = Vec::new();
    let mut on = false;
    let mut t = 0.0;
    for (n, line) in modules.lines().map(str::trim).enumerate() {
        let Some((instr, args)) = line.split_once(' ') else {
            continue;
        };
        let args: Vec<&str> = args.trim_end_matches(';').split(", ").collect();
        let (ends, speed, trig) = match (instr, args.len()) {
            ("MoveL", 4..) => (&args[..1], args[1], None),
            ("TriggL", 5..) => (&args[..1], args[1], Some(args[2])),
            ("MoveC", 5..) => (&args[..2], args[2], None),
            ("TriggC", 6..) => (&args[..2], args[2], Some(args[3])),
            ("MoveJ", 4..) => {
                let p = wobj
                    * targets
                        .get(args[0])
                        .ok_or_else(|| bad(n, "unknown target"))?;
                t += 1.0;
                samples.push(TrajectorySample {
                    t,
                    tcp: p.translation.vector.into(),
                    dir: p.rotation * Vector3::z(),
                    tool_on: false,
                });
                continue;
            }
            _ => continue,
        };
        let v = *speeds
            .get(speed)
            .ok_or_else(|| bad(n, "unknown speeddata"))?;
        let mut world = Vec::new();
        for e in ends {
            let p = wobj * targets.get(e).ok_or_else(|| bad(n, "unknown target"))?;
            world.push((
                Point3::from(p.translation.vector),
                p.rotation * Vector3::z(),
            ));
        }
        if trig.is_some_and(|g| g.starts_with("trOn")) {
            on = true;
        }
        let Some(start) = samples.last_mut() else {
            // The first Cartesian move starts at its own target.
            let (p, d) = world[world.len() - 1];
            samples.push(TrajectorySample {
                t,
                tcp: p,
                dir: d,
                tool_on: false,
            });
            continue;
        };
        start.tool_on = on;
        let start = *start;
        let (end, end_dir) = world[world.len() - 1];
        let mut pts = vec![(end, end_dir)];
        if world.len() == 2 {
            if let Some(arc) = arc_points(&start.tcp, &world[0].0, &end) {
                pts = arc
                    .iter()
                    .skip(1)
                    .map(|&(p, f)| (p, start.dir.lerp(&end_dir, f)))
                    .collect();
            }
        }
        let mut prev = start.tcp;
        let k_last = pts.len() - 1;
        for (k, (p, d)) in pts.into_iter().enumerate() {
            t += (p - prev).norm() / v;
            prev = p;
            samples.push(TrajectorySample {
                t,
                tcp: p,
                dir: d,
                tool_on: on && k < k_last,
            });
        }
        if trig.is_some_and(|g| g.contains("trOff")) {
            on = false;
        }
        if let Some(last) = samples.last_mut() {
            last.tool_on = on;
        }
    }
    Ok(Trajectory {
        task: task.to_owned(),
        samples,
    })
}

/// Points of the circular arc from `a` through `b` to `c` with their angle fraction (first `a`,
/// last `c`); `None` when the three points are (nearly) collinear.
fn arc_points(a: &Point3, b: &Point3, c: &Point3) -> Option<Vec<(Point3, f64)>> {
    let u = b - a;
    let v = c - a;
    let n = u.cross(&v);
    let nn = n.norm_squared();
    if nn < 1e-18 {
        return None;
    }
    let centre = a + (v * u.norm_squared() - u * v.norm_squared()).cross(&n) / (2.0 * nn);
    let n = n / nn.sqrt();
    let e1 = a - centre;
    let radius = e1.norm();
    let e1 = e1 / radius;
    let e2 = n.cross(&e1);
    let angle = |p: &Point3| {
        let w = p - centre;
        let t = w.dot(&e2).atan2(w.dot(&e1));
        if t <= 0.0 {
            t + std::f64::consts::TAU
        } else {
            t
        }
    };
    let total = angle(c);
    Some(
        (0..=ARC_CHORDS)
            .map(|k| {
                let f = k as f64 / ARC_CHORDS as f64;
                let (s, co) = (total * f).sin_cos();
                (centre + (e1 * co + e2 * s) * radius, f)
            })
            .collect(),
    )
}

/// What [`simulate_folder`] did.
#[derive(Clone, Debug)]
pub struct FolderCoating {
    /// The simulation.
    pub coating: CellCoating,
    /// Its `report.json` figures.
    pub figures: Vec<CoatingFigures>,
    /// The files rewritten.
    pub files: Vec<PathBuf>,
}

/// Insert (or replace) the coating section in a `report.html` text, before the stage table.
#[must_use]
pub fn with_coating_section(html: &str, section: &str) -> String {
    crate::report::with_section(html, "coating", section, &[])
}

/// Recompute the coating of an existing output folder (`project.toml`, `workpiece.stl` in the
/// world frame, `<task>/motion.json` per task) and rewrite `report.json` (its `coating` entry),
/// `report.html` (its coating section) and the film and dose of `faces.json` (when it is there
/// and matches the mesh).
///
/// # Errors
/// [`JobError::Input`] when a file is missing or unusable (naming it), [`JobError::Io`] when the
/// report cannot be written.
pub fn simulate_folder(out: &Path) -> Result<FolderCoating, JobError> {
    let input = |e: String| JobError::Input(e);
    let project =
        rosi_io::project::load(&out.join("project.toml")).map_err(|e| input(e.to_string()))?;
    let stl = out.join("workpiece.stl");
    let mut world = rosi_io::mesh::read_mesh_path(&stl, &rosi_io::mesh::ReadOptions::default())
        .map_err(|e| input(format!("{}: {e}", stl.display())))?;
    // The per-face data of the plan, when it fits the mesh: its CAD faces let the workpiece's
    // face selection apply again (workpiece.stl has none).
    let fj = out.join("faces.json");
    let mut faces = std::fs::read_to_string(&fj)
        .ok()
        .and_then(|t| serde_json::from_str::<crate::faces::FacesFile>(&t).ok())
        .filter(|f| f.triangles == world.face_count());
    if let Some(ids) = faces.as_ref().and_then(|f| f.cad_face.clone()) {
        let _ = world.set_cad_faces(Some(ids.into_iter().map(rosi_core::CadFaceId).collect()));
    }
    if let Some(f) = &faces {
        let ids: Vec<_> = f.patch.iter().map(|p| p.map(rosi_core::PatchId)).collect();
        set_region_patches(&mut world, &ids);
    }
    let mut trajectories = Vec::new();
    for t in project.tasks.iter().filter(|t| t.enabled) {
        let p = out.join(&t.task).join("motion.json");
        if !p.exists() {
            continue;
        }
        let m = rosi_rapid::read_motion_file(&p).map_err(|e| input(e.to_string()))?;
        trajectories.push(trajectory_from_motion(&m)?);
    }
    if trajectories.is_empty() {
        return Err(input(format!(
            "{}: no <task>/motion.json for any enabled task (plan the folder with the motion stage first)",
            out.display()
        )));
    }
    let (coating, _) = simulate_stage(&project, &world, &trajectories)?;
    let figures = coating.figures();
    let mut files = Vec::new();

    let rj = out.join("report.json");
    let text = std::fs::read_to_string(&rj).map_err(|source| JobError::Io {
        path: rj.clone(),
        source,
    })?;
    let mut v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| input(format!("{}: not a report: {e}", rj.display())))?;
    let obj = v
        .as_object_mut()
        .ok_or_else(|| input(format!("{}: not a JSON object", rj.display())))?;
    obj.insert(
        "coating".into(),
        serde_json::to_value(&figures).map_err(|e| input(e.to_string()))?,
    );
    let mut json = serde_json::to_string_pretty(&v).map_err(|e| input(e.to_string()))?;
    json.push('\n');
    rosi_io::mesh::write_atomic(&rj, |w| w.write_all(json.as_bytes())).map_err(|source| {
        JobError::Io {
            path: rj.clone(),
            source,
        }
    })?;
    files.push(rj);

    let rh = out.join("report.html");
    let old = std::fs::read_to_string(&rh).unwrap_or_else(|_| {
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>RoSi3D report</title></head><body>\n</body></html>\n".into()
    });
    let html = with_coating_section(&old, &html_section(&world, &coating));
    rosi_io::mesh::write_atomic(&rh, |w| w.write_all(html.as_bytes())).map_err(|source| {
        JobError::Io {
            path: rh.clone(),
            source,
        }
    })?;
    files.push(rh);
    // The per-face data keeps its patches and CAD faces (workpiece.stl has neither) and gets
    // the new film and dose.
    if let Some(faces) = &mut faces {
        faces.set_coating(Some(&coating));
        let json = faces.to_json();
        rosi_io::mesh::write_atomic(&fj, |w| w.write_all(json.as_bytes())).map_err(|source| {
            JobError::Io {
                path: fj.clone(),
                source,
            }
        })?;
        files.push(fj);
    }
    Ok(FolderCoating {
        coating,
        figures,
        files,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use rosi_coat::demo::demonstrator_rings;
    use rosi_core::math::UnitQuaternion;
    use rosi_shapes::{generate, ShapeKind, ShapeOptions};

    /// A motion.json (MoveL only, work object = world) for a trajectory.
    fn motion_json(t: &Trajectory) -> String {
        let moves: Vec<serde_json::Value> = t
            .samples
            .iter()
            .enumerate()
            .map(|(i, s)| {
                // Straight down has no unique shortest rotation: half a turn about x.
                let q =
                    UnitQuaternion::rotation_between(&Vector3::z(), &s.dir).unwrap_or_else(|| {
                        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                    });
                // The move ending at sample i runs with the tool flag of sample i − 1.
                let on = i > 0 && t.samples[i - 1].tool_on;
                serde_json::json!({
                    "kind": "MoveL", "instruction": "MoveL", "purpose": "stroke",
                    "target": format!("p{i}"),
                    "pos_mm": [s.tcp.x * 1e3, s.tcp.y * 1e3, s.tcp.z * 1e3],
                    "quat": [q.w, q.i, q.j, q.k],
                    "joints_deg": null, "confdata": null, "via": null,
                    "tool_on": on, "switch_on": false, "switch_off": false,
                    "reachable": true, "collision_free": true, "reason": null,
                    "t_s": s.t
                })
            })
            .collect();
        let frame = serde_json::json!({"pos_mm": [0.0, 0.0, 0.0], "quat": [1.0, 0.0, 0.0, 0.0]});
        serde_json::json!({
            "schema": 1, "task": t.task, "model": "IRB4400_60", "process": "spray",
            "base_world": frame,
            "tool": {"name": "tSprayGun", "pos_mm": [0.0, 0.0, 0.0], "quat": [1.0, 0.0, 0.0, 0.0]},
            "wobj": {"name": "wobjPart", "pos_mm": [0.0, 0.0, 0.0], "quat": [1.0, 0.0, 0.0, 0.0]},
            "wait_s": 0.0, "duration_s": t.duration(), "moves": moves
        })
        .to_string()
    }

    /// The planned demonstrator program of T_ROB1 (collisions off), its world part and project.
    fn demonstrator_plan() -> (Project, TriMesh, Pose, rosi_motion::CellPlan) {
        shape_plan(ShapeKind::Demonstrator)
    }

    /// The planned program of T_ROB1 (collisions off) for a built-in part at 4000 triangles,
    /// its world part and project.
    fn shape_plan(kind: ShapeKind) -> (Project, TriMesh, Pose, rosi_motion::CellPlan) {
        let (project, world, wobj, path) = shape_path(kind);
        let cell = rosi_motion::plan_cell(
            &project,
            &[path],
            &rosi_motion::NoCollisions,
            &rosi_motion::MotionOptions::default(),
        )
        .unwrap();
        (project, world, wobj, cell)
    }

    /// The demonstrator (4000 triangles) placed in the default cell with only T_ROB1 enabled,
    /// and T_ROB1's coverage path.
    pub(crate) fn demonstrator_path() -> (Project, TriMesh, Pose, rosi_core::path::TaskPath) {
        shape_path(ShapeKind::Demonstrator)
    }

    /// A built-in part (4000 triangles) placed in the default cell with only T_ROB1 enabled,
    /// and T_ROB1's coverage path.
    fn shape_path(kind: ShapeKind) -> (Project, TriMesh, Pose, rosi_core::path::TaskPath) {
        let mut project = Project::default();
        project.tasks[1].enabled = false;
        let mesh = generate(kind, &ShapeOptions::default().with_target_triangles(4000));
        let wobj = crate::place_workpiece(&mesh, &project);
        let mut world = mesh.clone();
        world.transform(|p| wobj * p, |n| wobj.rotation * n);
        let mut w = rosi_core::Warnings::new();
        let seg =
            rosi_segment::segment(&world, &crate::pipeline::segment_options(&project), &mut w);
        let (up, table) = crate::pipeline::table_frame(&project);
        let opts = rosi_cover::CoverOptions {
            up,
            floor: Some(table),
            ..Default::default()
        };
        let tool = rosi_cover::ToolParams::from_task(&project.tasks[0]);
        let path = rosi_cover::cover(&world, &seg, &tool, &opts, &mut w);
        (project, world, wobj, path)
    }

    #[test]
    fn film_from_the_rapid_program_alone_matches_the_planned_film() {
        // An outside evaluator reads only the RAPID program: robtargets, vProcNNN speeddata,
        // TriggL/TriggC on and off points, and sees the film of the programmed speeds: near the
        // target (measured 54.1 µm for 52, CV 21.4 %). Ours from the planned trajectory is
        // thicker (59.1 µm, CV 22.9 %): the robot slows down at the zig-zag turns into the
        // strokes with the gun already on (about 0.1 s per stroke start where the overspray
        // extension is blocked by the part, 4.6 s in all on the full-size demo), which a
        // RAPID-only evaluator without acceleration does not see.
        let (project, world, wobj, cell) = demonstrator_plan();
        let planned = cell.robots[0].trajectory.clone();
        let (a, _) = simulate_stage(&project, &world, &[planned]).unwrap();
        let fa = a.figures()[0].film.clone().unwrap();
        let fb = film_from_rapid(&project, &world, &wobj, &cell);
        assert!(
            (fb.mean_um / fb.target_um - 1.0).abs() < 0.12,
            "planned {fa:?}\nRAPID {fb:?}"
        );
        assert!(
            fb.mean_um < fa.mean_um && fb.mean_um > 0.75 * fa.mean_um,
            "planned {fa:?}\nRAPID {fb:?}"
        );
        assert!(
            fb.cv_percent < 23.0 && (fb.cv_percent - fa.cv_percent).abs() < 4.0,
            "planned {fa:?}\nRAPID {fb:?}"
        );
        assert!(fb.coverage_percent > 99.5, "{fb:?}");
    }

    /// The film that an outside evaluator sees in the RAPID program of `cell`'s T_ROB1.
    fn film_from_rapid(
        project: &Project,
        world: &TriMesh,
        wobj: &Pose,
        cell: &rosi_motion::CellPlan,
    ) -> rosi_coat::FilmFigures {
        let files =
            rosi_rapid::export(project, cell, wobj, &rosi_rapid::RapidOptions::default()).unwrap();
        let text: String = files
            .iter()
            .filter(|f| f.path.starts_with("T_ROB1/") && f.path.ends_with(".mod"))
            .map(|f| f.text.clone())
            .collect();
        // On a curved part the aim point keeps the process speed, not the TCP.
        assert!(text.contains("vProc"), "no scaled speeds");
        let from_rapid = trajectory_from_rapid("T_ROB1", &text).unwrap();
        let (c, _) = simulate_stage(project, world, &[from_rapid]).unwrap();
        c.figures()[0].film.clone().unwrap()
    }

    #[test]
    fn under_coated_regions_name_a_patch_also_on_faces_left_unpainted() {
        // Regression (issue 8): the coating stage got the world mesh without patch ids, so
        // every under-coated region in report.json said "patch": null.
        let mut cube = generate(
            ShapeKind::Cube,
            &ShapeOptions::default().with_target_triangles(1200),
        );
        let mut w = rosi_core::Warnings::new();
        let opts = rosi_segment::SegmentOptions {
            table_height: Some(0.0),
            ..Default::default()
        };
        let seg = rosi_segment::segment(&cube, &opts, &mut w);
        assert!(
            seg.patch_of_face.iter().any(Option::is_none),
            "the bottom is unpainted"
        );
        set_region_patches(&mut cube, &seg.patch_of_face);
        let ids = cube.patches().unwrap();
        for f in cube.face_ids() {
            match seg.patch_of_face[f.idx()] {
                Some(p) => assert_eq!(ids[f.idx()], p),
                // A bottom face takes the patch of a side it borders (or is a row further in).
                None => assert!(seg.patch(ids[f.idx()]).is_some()),
            }
        }
        let all_under = vec![true; cube.face_count()];
        let r = rosi_coat::regions(&cube, &all_under, &vec![0.0; cube.face_count()]);
        assert!(r[0].patch.is_some());
    }

    #[test]
    fn a_twisted_blades_film_is_even_from_the_rapid_program() {
        // Regression (issue 8): strokes along the tapering blade's span left its root corners
        // thin (CV 17.5 %, 96.5 % covered in the product); across it, without levelling at
        // 4000 triangles, measured CV 5.2 %, everything covered.
        let (project, world, wobj, cell) = shape_plan(ShapeKind::Blade);
        let f = film_from_rapid(&project, &world, &wobj, &cell);
        assert!(f.cv_percent < 7.0, "{f:?}");
        assert!(f.coverage_percent > 99.5, "{f:?}");
        assert!((f.mean_um / f.target_um - 1.0).abs() < 0.15, "{f:?}");
    }

    #[test]
    fn demonstrator_film_is_near_the_target_with_collisions_off() {
        // Regression (issue 8): with the TCP at the process speed over the dome (the aim
        // point 2.2 times slower), overspray extensions spraying the dome from the side band
        // and the ring from the rim fillet, and 28 short strokes across the 35 mm side band,
        // the demonstrator got a mean of 114 µm for the 52 µm target at a CV of 34 %. The whole
        // chain here (segment, cover, motion without collision checks, coating): mean within
        // 35 % of the target, CV under 24 % (measured: +14 %, 22.9 %), everything covered.
        let (project, world, _, cell) = demonstrator_plan();
        let trajectories: Vec<_> = cell.robots.iter().map(|p| p.trajectory.clone()).collect();
        let (c, _) = simulate_stage(&project, &world, &trajectories).unwrap();
        let figs = c.figures();
        let film = figs[0].film.as_ref().unwrap();
        assert!(
            (film.mean_um / film.target_um - 1.0).abs() < 0.35,
            "{film:?}"
        );
        assert!(film.cv_percent < 24.0, "{film:?}");
        assert!(film.coverage_percent > 99.5, "{film:?}");
    }

    #[test]
    fn folder_is_resimulated_from_motion_json() {
        let mut project = Project::default();
        project.tasks[1].enabled = false;
        let t = &project.tasks[0];
        let mesh = generate(
            ShapeKind::Demonstrator,
            &ShapeOptions::default().with_target_triangles(1000),
        );
        let traj = demonstrator_rings(t.stroke_spacing(), t.standoff, t.speed, 0.05, 32, 0.0);
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        rosi_io::project::save(&out.join("project.toml"), &project).unwrap();
        rosi_io::mesh::write_mesh_path(
            out.join("workpiece.stl"),
            &mesh,
            &rosi_io::mesh::WriteOptions::default(),
        )
        .unwrap();
        std::fs::create_dir_all(out.join("T_ROB1")).unwrap();
        std::fs::write(out.join("T_ROB1/motion.json"), motion_json(&traj)).unwrap();
        std::fs::write(out.join("report.json"), "{\"schema\": 1}\n").unwrap();
        let r = simulate_folder(out).unwrap();
        let direct = simulate_stage(&project, &mesh, &[traj])
            .unwrap()
            .0
            .figures();
        let (a, b) = (
            r.figures[0].film.as_ref().unwrap(),
            direct[0].film.as_ref().unwrap(),
        );
        assert!(
            (a.mean_um - b.mean_um).abs() < 0.01 * b.mean_um,
            "{a:?} vs {b:?}"
        );
        assert!((a.cv_percent - b.cv_percent).abs() < 0.5, "{a:?} vs {b:?}");
        let json = std::fs::read_to_string(out.join("report.json")).unwrap();
        assert!(json.contains("\"coating\"") && json.contains("\"schema\": 1"));
        let html = std::fs::read_to_string(out.join("report.html")).unwrap();
        assert!(html.contains("<h2>Coating</h2>"));
        // No motion files: a clear error.
        std::fs::remove_file(out.join("T_ROB1/motion.json")).unwrap();
        let e = simulate_folder(out).unwrap_err().to_string();
        assert!(e.contains("motion.json"), "{e}");
    }

    #[test]
    fn coating_section_is_inserted_once() {
        let html = "<html><body><h1>x</h1>\n<h2>Stages</h2>\n</body></html>\n";
        let a = with_coating_section(html, "<h2>Coating</h2>\n<p>one</p>\n");
        assert!(a.find("<h2>Coating</h2>").unwrap() < a.find("<h2>Stages</h2>").unwrap());
        let b = with_coating_section(&a, "<h2>Coating</h2>\n<p>two</p>\n");
        assert_eq!(b.matches("<h2>Coating</h2>").count(), 1);
        assert!(b.contains("two") && !b.contains("one"));
        assert_eq!(
            with_coating_section(&b, "<h2>Coating</h2>\n<p>two</p>\n"),
            b
        );
    }

    #[test]
    fn arcs_pass_through_the_circle_point() {
        let a = Point3::new(1.0, 0.0, 0.0);
        let b = Point3::new(0.0, 1.0, 0.0);
        let c = Point3::new(-1.0, 0.0, 0.0);
        let pts = arc_points(&a, &b, &c).unwrap();
        assert!((pts[0].0 - a).norm() < 1e-12);
        assert!((pts[ARC_CHORDS].0 - c).norm() < 1e-12);
        assert!((pts[ARC_CHORDS / 2].0 - b).norm() < 1e-12);
        assert!(pts
            .iter()
            .all(|(p, _)| (p.coords.norm() - 1.0).abs() < 1e-12));
        assert!(arc_points(&a, &Point3::new(0.5, 0.0, 0.0), &Point3::origin()).is_none());
    }

    #[test]
    fn coating_section_has_pictures_and_figures() {
        let project = Project::default();
        let t = &project.tasks[0];
        let mesh = generate(
            ShapeKind::Demonstrator,
            &ShapeOptions::default().with_target_triangles(1500),
        );
        let traj = demonstrator_rings(t.stroke_spacing(), t.standoff, t.speed, 0.05, 48, 0.0);
        let (c, status) = simulate_stage(&project, &mesh, &[traj]).unwrap();
        assert_eq!(status, StageStatus::Done);
        let html = html_section(&mesh, &c);
        assert!(html.contains("film thickness [µm]"), "colour bar label");
        assert!(
            html.matches("<svg").count() >= 5,
            "3 views, regions, histogram"
        );
        assert!(html.contains("Raster spacing for T_ROB1"));
        let json = serde_json::to_string(&figures(&c)).unwrap();
        assert!(json.contains("\"cv_percent\""));
        assert!(simulate_stage(&project, &mesh, &[]).is_err());
    }
}
