//! `report.json` and `report.html`: every figure of a run, for programs and for people.
//! Lengths in millimetres, angles in degrees (the reporting edge of the system).

use rosi_cell::{Process, Project};
use rosi_core::math::{quat_to_wxyz, Pose};
use rosi_core::mesh::repair::RepairReport;
use rosi_core::mesh::{MeshStats, TriMesh};
use rosi_core::Warning;
use serde::{Deserialize, Serialize};

use crate::pipeline::{LoadedWorkpiece, Stage, StageStatus};

/// The `report.json` schema version.
pub const REPORT_SCHEMA: u32 = 1;

/// A pose for reports: position in mm, quaternion [w, x, y, z] with w ≥ 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseMm {
    /// Position (mm).
    pub pos_mm: [f64; 3],
    /// Orientation, ABB order.
    pub quat: [f64; 4],
}

/// Round to `d` decimals (reports print stable, readable numbers).
#[must_use]
pub fn round(v: f64, d: i32) -> f64 {
    let s = 10f64.powi(d);
    let r = (v * s).round() / s;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

impl PoseMm {
    /// The report form of `p` (mm to 1e-6, quaternion to 1e-9).
    #[must_use]
    pub fn from_pose(p: &Pose) -> Self {
        let t = p.translation.vector * 1e3;
        Self {
            pos_mm: [round(t.x, 6), round(t.y, 6), round(t.z, 6)],
            quat: quat_to_wxyz(&p.rotation).map(|q| round(q, 9)),
        }
    }
}

/// Mesh figures in report units (the `rosi3d mesh-stats` answer).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshFigures {
    /// Triangles.
    pub triangles: usize,
    /// Vertices used by faces.
    pub vertices: usize,
    /// Vertices no face uses.
    pub unreferenced_vertices: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Surface area (mm²).
    pub area_mm2: f64,
    /// Signed volume (mm³; positive for closed outward shells).
    pub signed_volume_mm3: f64,
    /// Bounding box corner (mm).
    pub bbox_min_mm: [f64; 3],
    /// Bounding box corner (mm).
    pub bbox_max_mm: [f64; 3],
    /// Bounding box size (mm).
    pub size_mm: [f64; 3],
    /// Edge-connected components.
    pub components: usize,
    /// Boundary loops.
    pub boundary_loops: usize,
    /// Boundary edges.
    pub boundary_edges: usize,
    /// Edges with more than two faces.
    pub non_manifold_edges: usize,
    /// Non-manifold vertices.
    pub non_manifold_vertices: usize,
    /// Every edge has exactly two faces.
    pub closed: bool,
    /// Degenerate faces.
    pub degenerate_faces: usize,
    /// Feature edges.
    pub feature_edges: usize,
    /// Vertex valence: mean, min, max, variance.
    pub valence: ValenceFigures,
    /// Inradius / circumradius ratio (0.5 = equilateral): min, p5, median, mean.
    pub radius_ratio: RatioFigures,
    /// Edge lengths (mm): min, mean, max.
    pub edge_length_mm: LengthFigures,
}

/// Valence figures.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValenceFigures {
    /// Mean.
    pub mean: f64,
    /// Smallest.
    pub min: u32,
    /// Largest.
    pub max: u32,
    /// Population variance.
    pub variance: f64,
}

/// Triangle quality figures.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RatioFigures {
    /// Smallest.
    pub min: f64,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub median: f64,
    /// Mean.
    pub mean: f64,
}

/// Length figures (mm).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LengthFigures {
    /// Smallest.
    pub min: f64,
    /// Mean.
    pub mean: f64,
    /// Largest.
    pub max: f64,
}

impl MeshFigures {
    /// The report form of `s`.
    #[must_use]
    pub fn from_stats(s: &MeshStats) -> Self {
        let mm3 = |p: rosi_core::math::Point3| {
            [
                round(p.x * 1e3, 6),
                round(p.y * 1e3, 6),
                round(p.z * 1e3, 6),
            ]
        };
        let (bmin, bmax) = s
            .bounding_box
            .map_or(([0.0; 3], [0.0; 3]), |b| (mm3(b.min), mm3(b.max)));
        Self {
            triangles: s.triangles,
            vertices: s.vertices,
            unreferenced_vertices: s.unreferenced_vertices,
            edges: s.edges,
            area_mm2: round(s.area_m2 * 1e6, 6),
            signed_volume_mm3: round(s.signed_volume_m3 * 1e9, 3),
            bbox_min_mm: bmin,
            bbox_max_mm: bmax,
            size_mm: [
                round(bmax[0] - bmin[0], 6),
                round(bmax[1] - bmin[1], 6),
                round(bmax[2] - bmin[2], 6),
            ],
            components: s.components,
            boundary_loops: s.boundary_loops,
            boundary_edges: s.boundary_edges,
            non_manifold_edges: s.non_manifold_edges,
            non_manifold_vertices: s.non_manifold_vertices,
            closed: s.closed,
            degenerate_faces: s.degenerate_faces,
            feature_edges: s.feature_edges,
            valence: ValenceFigures {
                mean: round(s.valence.mean, 9),
                min: s.valence.min,
                max: s.valence.max,
                variance: round(s.valence.variance, 9),
            },
            radius_ratio: RatioFigures {
                min: round(s.quality.min, 9),
                p5: round(s.quality.p5, 9),
                median: round(s.quality.median, 9),
                mean: round(s.quality.mean, 9),
            },
            edge_length_mm: LengthFigures {
                min: round(s.edge_length.min * 1e3, 6),
                mean: round(s.edge_length.mean * 1e3, 6),
                max: round(s.edge_length.max * 1e3, 6),
            },
        }
    }
}

/// The tool of a robot, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToolFigures {
    /// RAPID tooldata name.
    pub name: String,
    /// The TCP in the flange frame.
    pub tcp: PoseMm,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Digital output.
    pub signal: String,
}

/// A robot of the cell, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotFigures {
    /// RAPID task.
    pub task: String,
    /// Model name (`IRB4400_60`, ...).
    pub model: String,
    /// `spray` or `dry`.
    pub role: String,
    /// The base frame in the world (what the controller configuration must hold).
    pub base_world: PoseMm,
    /// The tool.
    pub tool: ToolFigures,
}

/// Process parameters of a task, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskFigures {
    /// RAPID task.
    pub task: String,
    /// Whether it runs.
    pub enabled: bool,
    /// `spray` or `dry`.
    pub process: Process,
    /// Tool effect radius (mm).
    pub tool_radius_mm: f64,
    /// Overlap (mm).
    pub overlap_mm: f64,
    /// Stroke spacing 2r − overlap (mm).
    pub stroke_spacing_mm: f64,
    /// Stand-off (mm).
    pub standoff_mm: f64,
    /// TCP speed (mm/s).
    pub speed_mm_s: f64,
    /// Segmentation angle tolerance (deg).
    pub angle_tolerance_deg: f64,
    /// Linear deviation (mm).
    pub linear_deviation_mm: f64,
    /// Arc deviation (mm).
    pub arc_deviation_mm: f64,
    /// Circular arcs allowed.
    pub use_arcs: bool,
    /// Transition strategy.
    pub transition: rosi_cell::TransitionStrategy,
}

/// Reach of one robot, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReachFigures {
    /// The task.
    pub task: String,
    /// Sample points (face centroids of the paintable surface).
    pub samples: usize,
    /// Reachable sample points.
    pub reachable: usize,
    /// Reachable share of the paintable area (%).
    pub reachable_area_percent: f64,
    /// Up to ten unreachable points (world, mm).
    pub unreachable_examples_mm: Vec<[f64; 3]>,
}

impl ReachFigures {
    /// The report form of `r`.
    #[must_use]
    pub fn from_reach(r: &rosi_cell::reach::RobotReach) -> Self {
        Self {
            task: r.task.clone(),
            samples: r.samples,
            reachable: r.reachable,
            reachable_area_percent: round(100.0 * r.area_fraction, 3),
            unreachable_examples_mm: r
                .unreachable_examples
                .iter()
                .map(|p| {
                    [
                        round(p.x * 1e3, 3),
                        round(p.y * 1e3, 3),
                        round(p.z * 1e3, 3),
                    ]
                })
                .collect(),
        }
    }
}

/// The segmentation, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SegmentFigures {
    /// Patches.
    pub patches: usize,
    /// Painted area (cm²).
    pub painted_area_cm2: f64,
    /// Faces not painted (resting on or facing the holder, outside a CAD selection).
    pub excluded_faces: usize,
    /// Area of the faces not painted (cm²).
    pub excluded_area_cm2: f64,
}

impl SegmentFigures {
    /// The report form of `s` (made on `mesh`).
    #[must_use]
    pub fn from_segmentation(s: &rosi_segment::Segmentation, mesh: &TriMesh) -> Self {
        let excluded: f64 = s.excluded.iter().map(|&f| mesh.face_area(f)).sum();
        Self {
            patches: s.patches.len(),
            painted_area_cm2: round(s.painted_area() * 1e4, 3),
            excluded_faces: s.excluded.len(),
            excluded_area_cm2: round(excluded * 1e4, 3),
        }
    }
}

/// The coverage path of one task, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathFigures {
    /// The task.
    pub task: String,
    /// Patches with strokes.
    pub patches: usize,
    /// Strokes.
    pub strokes: usize,
    /// Path points.
    pub points: usize,
    /// TCP length of the strokes over the part (mm).
    pub on_part_length_mm: f64,
    /// TCP length of the strokes, overspray included (mm).
    pub stroke_length_mm: f64,
    /// TCP length of the zig-zag links (mm).
    pub link_length_mm: f64,
    /// TCP length of the transitions between patches (mm).
    pub transition_length_mm: f64,
    /// Total TCP length (mm).
    pub total_length_mm: f64,
    /// Transitions' share of the total length (%).
    pub transition_share_percent: f64,
}

impl PathFigures {
    /// The report form of the figures of `p`.
    #[must_use]
    pub fn from_path(p: &rosi_core::path::TaskPath) -> Self {
        let f = rosi_cover::PathFigures::of(p);
        let mm = |v: f64| round(v * 1e3, 3);
        Self {
            task: f.task,
            patches: f.patches,
            strokes: f.strokes,
            points: f.points,
            on_part_length_mm: mm(f.on_part_length),
            stroke_length_mm: mm(f.stroke_length),
            link_length_mm: mm(f.link_length),
            transition_length_mm: mm(f.transition_length),
            total_length_mm: mm(f.total_length),
            transition_share_percent: round(100.0 * f.transition_share, 3),
        }
    }
}

/// The planned motion of one robot, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionFigures {
    /// The task.
    pub task: String,
    /// Motion instructions in the program (home moves included).
    pub moves: usize,
    /// Reachable Cartesian targets (circle points included).
    pub targets: usize,
    /// Circular moves.
    pub arcs: usize,
    /// Targets without a configuration (left out of the program).
    pub unreachable: usize,
    /// Moves whose target or motion collides.
    pub colliding: usize,
    /// Linear moves whose joints would jump.
    pub jumps: usize,
    /// Waiting time at home before the robot starts (s).
    pub wait_s: f64,
    /// The robot's own cycle time, home to home (s).
    pub cycle_time_s: f64,
    /// Time with the tool on (s).
    pub tool_on_s: f64,
}

impl MotionFigures {
    /// The report form of a robot's plan.
    #[must_use]
    pub fn from_plan(p: &rosi_motion::RobotPlan) -> Self {
        let live = || p.moves.iter().filter(|m| m.reachable);
        Self {
            task: p.task.clone(),
            moves: live().count(),
            targets: p.target_count(),
            arcs: live()
                .filter(|m| m.kind == rosi_motion::MoveKind::C)
                .count(),
            unreachable: p.unreachable.len(),
            colliding: p.colliding,
            jumps: p.jumps,
            wait_s: round(p.wait, 3),
            cycle_time_s: round(p.duration, 3),
            tool_on_s: round(live().filter(|m| m.tool_on).map(|m| m.duration).sum(), 3),
        }
    }
}

/// What the remesh stage did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RemeshFigures {
    /// The target edge length L (mm).
    pub target_edge_length_mm: f64,
    /// The shortest target of the curvature-adaptive sizing (mm).
    pub min_target_edge_length_mm: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Edge splits, collapses and flips over all iterations.
    pub splits: usize,
    /// See `splits`.
    pub collapses: usize,
    /// See `splits`.
    pub flips: usize,
    /// Input edges kept as feature lines.
    pub feature_edges: usize,
    /// Input vertices kept fixed as corners.
    pub corners: usize,
    /// Largest distance of an output vertex from the input surface (mm).
    pub max_vertex_distance_mm: f64,
    /// Triangles before and after.
    pub triangles: [usize; 2],
    /// Largest vertex valence before and after.
    pub valence_max: [u32; 2],
    /// 5th percentile of the inradius/circumradius ratio (0.5 = equilateral), before and after.
    pub radius_ratio_p5: [f64; 2],
    /// Median of the inradius/circumradius ratio, before and after.
    pub radius_ratio_median: [f64; 2],
}

impl RemeshFigures {
    /// The report form of `r` (the wall-clock time is in the stage record).
    #[must_use]
    pub fn from_report(r: &rosi_mesh_prep::RemeshReport) -> Self {
        let mm = |v: f64| round(v * 1e3, 6);
        let sum =
            |f: fn(&rosi_mesh_prep::IterationCounts) -> usize| r.iterations.iter().map(f).sum();
        Self {
            target_edge_length_mm: mm(r.target_edge_length_m),
            min_target_edge_length_mm: mm(r.min_target_edge_length_m),
            iterations: r.iterations.len(),
            splits: sum(|c| c.splits),
            collapses: sum(|c| c.collapses),
            flips: sum(|c| c.flips),
            feature_edges: r.feature_edges,
            corners: r.corners,
            max_vertex_distance_mm: mm(r.max_vertex_distance_m),
            triangles: [r.before.triangles, r.after.triangles],
            valence_max: [r.before.valence.max, r.after.valence.max],
            radius_ratio_p5: [round(r.before.quality.p5, 6), round(r.after.quality.p5, 6)],
            radius_ratio_median: [
                round(r.before.quality.median, 6),
                round(r.after.quality.median, 6),
            ],
        }
    }
}

/// One stage of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageRecord {
    /// The stage.
    pub stage: Stage,
    /// What it does.
    pub title: String,
    /// How it ended.
    #[serde(flatten)]
    pub status: StageStatus,
    /// Wall-clock seconds (`null` in reproducible runs and for missing stages).
    pub seconds: Option<f64>,
}

/// The workpiece, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkpieceFigures {
    /// `builtin`, `mesh` or `cad`.
    pub kind: String,
    /// Shape name or file path.
    pub source: String,
    /// Figures of the mesh as loaded (file frame).
    pub input: MeshFigures,
    /// Figures of the mesh as planned (work-object frame).
    pub prepared: MeshFigures,
    /// What repair did (absent when switched off).
    pub repair: Option<RepairReport>,
    /// The CAD import report, for CAD files.
    pub cad: Option<serde_json::Value>,
}

/// The work object shared by both tasks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkObject {
    /// RAPID name.
    pub name: String,
    /// The user frame (workpiece frame) in the world.
    pub uframe: PoseMm,
}

/// Everything `report.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Schema version of this file.
    pub schema: u32,
    /// The program that wrote it.
    pub generator: String,
    /// Project (program) name.
    pub project: String,
    /// The robots.
    pub robots: Vec<RobotFigures>,
    /// Process parameters per task.
    pub tasks: Vec<TaskFigures>,
    /// The work object.
    pub work_object: WorkObject,
    /// The workpiece.
    pub workpiece: WorkpieceFigures,
    /// Kinematic reach of the paintable surface per robot (stand-off, tool axis along the
    /// inverted normal, any rotation about it; joint limits, no collisions).
    pub reach: Vec<ReachFigures>,
    /// What the remesh stage did (absent when it did not run).
    #[serde(default)]
    pub remesh: Option<RemeshFigures>,
    /// The segmentation (absent when the stage did not run).
    #[serde(default)]
    pub segmentation: Option<SegmentFigures>,
    /// Coverage-path figures per enabled task (the original's table 8.4).
    #[serde(default)]
    pub paths: Vec<PathFigures>,
    /// Motion figures per robot (targets, unreachable, colliding, cycle time).
    #[serde(default)]
    pub motion: Vec<MotionFigures>,
    /// Cycle time of the cell: sprayer, then dryer (s).
    #[serde(default)]
    pub cycle_time_s: Option<f64>,
    /// Coating (film thickness, drying dose) per task, simulated over the planned motion.
    #[serde(default)]
    pub coating: Vec<rosi_coat::CoatingFigures>,
    /// Film levelling per spray task (per-stroke speeds from the coating model).
    #[serde(default)]
    pub levelling: Vec<crate::levelling::Levelling>,
    /// Every stage, in order, with its status and time.
    pub stages: Vec<StageRecord>,
    /// Stages that are not implemented in this build (nothing was produced for them).
    pub missing_stages: Vec<String>,
    /// Whether the part can be processed completely, and if not why (`rosi3d check`).
    #[serde(default)]
    pub feasibility: Option<crate::feasibility::Feasibility>,
    /// Partial problems.
    pub warnings: Vec<Warning>,
}

impl Report {
    /// The report of a run (stages and warnings are filled in by the pipeline).
    #[must_use]
    pub fn new(
        project: &Project,
        loaded: &LoadedWorkpiece,
        wobj: &Pose,
        input: &MeshStats,
        prepared: &MeshStats,
        repair: Option<RepairReport>,
    ) -> Self {
        let mm = |v: f64| round(v * 1e3, 6);
        Self {
            schema: REPORT_SCHEMA,
            generator: format!("rosi3d {}", env!("CARGO_PKG_VERSION")),
            project: project.name.clone(),
            robots: project
                .robots
                .iter()
                .map(|r| RobotFigures {
                    task: r.task.clone(),
                    model: r.model.as_str().to_owned(),
                    role: project
                        .task_settings(&r.task)
                        .map_or("none", |t| t.process.as_str())
                        .to_owned(),
                    base_world: PoseMm::from_pose(&r.base),
                    tool: ToolFigures {
                        name: r.tool.name.clone(),
                        tcp: PoseMm::from_pose(&r.tool.tcp),
                        mass_kg: r.tool.mass_kg,
                        signal: r.tool.signal.clone(),
                    },
                })
                .collect(),
            tasks: project
                .tasks
                .iter()
                .map(|t| TaskFigures {
                    task: t.task.clone(),
                    enabled: t.enabled,
                    process: t.process,
                    tool_radius_mm: mm(t.tool_radius),
                    overlap_mm: mm(t.overlap),
                    stroke_spacing_mm: mm(t.stroke_spacing()),
                    standoff_mm: mm(t.standoff),
                    speed_mm_s: mm(t.speed),
                    angle_tolerance_deg: round(t.angle_tolerance.to_degrees(), 6),
                    linear_deviation_mm: mm(t.linear_deviation),
                    arc_deviation_mm: mm(t.arc_deviation),
                    use_arcs: t.use_arcs,
                    transition: t.transition,
                })
                .collect(),
            work_object: WorkObject {
                name: "wobjPart".into(),
                uframe: PoseMm::from_pose(wobj),
            },
            workpiece: WorkpieceFigures {
                kind: loaded.kind.to_owned(),
                source: loaded.description.clone(),
                input: MeshFigures::from_stats(input),
                prepared: MeshFigures::from_stats(prepared),
                repair,
                cad: loaded
                    .cad_report
                    .as_ref()
                    .and_then(|r| serde_json::to_value(r).ok()),
            },
            reach: Vec::new(),
            remesh: None,
            segmentation: None,
            paths: Vec::new(),
            motion: Vec::new(),
            coating: Vec::new(),
            levelling: Vec::new(),
            cycle_time_s: None,
            stages: Vec::new(),
            missing_stages: Vec::new(),
            feasibility: None,
            warnings: Vec::new(),
        }
    }

    /// `report.json` text (pretty, deterministic, newline at the end).
    #[must_use]
    pub fn to_json(&self) -> String {
        let mut r = self.clone();
        r.missing_stages = self
            .stages
            .iter()
            .filter(|s| s.status == StageStatus::Missing)
            .map(|s| s.stage.name().to_owned())
            .collect();
        let mut s =
            serde_json::to_string_pretty(&r).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
        s.push('\n');
        s
    }
}

/// `s` escaped for HTML text and attribute values.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `report.html`: the report for people, with pictures of the workpiece and the cell.
#[must_use]
pub fn html(rep: &Report, world: &TriMesh, project: Option<&Project>) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n");
    h.push_str(&format!(
        "<title>RoSi3D report: {}</title>\n",
        esc(&rep.project)
    ));
    h.push_str("<style>body{font-family:sans-serif;margin:2em;max-width:1100px}table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:3px 8px;text-align:left}th{background:#eee}.missing{color:#a60}.done{color:#070}.skipped{color:#666}figure{display:inline-block;margin:0 1em 1em 0}figcaption{font-size:90%;color:#444}</style>\n");
    h.push_str("</head><body>\n");
    h.push_str(&format!(
        "<h1>RoSi3D report: {}</h1>\n<p>{} — workpiece <code>{}</code> ({})</p>\n",
        esc(&rep.project),
        esc(&rep.generator),
        esc(&rep.workpiece.source),
        esc(&rep.workpiece.kind)
    ));

    let missing: Vec<&str> = rep
        .stages
        .iter()
        .filter(|s| s.status == StageStatus::Missing)
        .map(|s| s.stage.name())
        .collect();
    if !missing.is_empty() {
        h.push_str(&format!(
            "<p class=\"missing\"><b>Not planned by this build:</b> {}. No robot program was produced for these stages.</p>\n",
            esc(&missing.join(", "))
        ));
    }

    h.push_str("<h2>Pictures</h2>\n");
    h.push_str(&crate::figures::report_figures(world, rep, project));

    h.push_str("<h2>Stages</h2>\n<table><tr><th>stage</th><th>what</th><th>status</th><th>time (s)</th></tr>\n");
    for s in &rep.stages {
        let (class, text) = match &s.status {
            StageStatus::Done => ("done", "done".to_owned()),
            StageStatus::Skipped { reason } => ("skipped", format!("skipped: {reason}")),
            StageStatus::Missing => ("missing", "missing (not in this build)".to_owned()),
        };
        let t = s
            .seconds
            .map_or_else(|| "–".to_owned(), |v| format!("{v:.3}"));
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td class=\"{class}\">{}</td><td>{t}</td></tr>\n",
            s.stage.name(),
            esc(&s.title),
            esc(&text)
        ));
    }
    h.push_str("</table>\n");

    h.push_str("<h2>Cell</h2>\n<table><tr><th>task</th><th>robot</th><th>role</th><th>base in world (mm)</th><th>base quaternion</th><th>tool</th><th>TCP (mm)</th><th>mass (kg)</th><th>signal</th></tr>\n");
    for r in &rep.robots {
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&r.task), esc(&r.model), esc(&r.role), fmt3(&r.base_world.pos_mm), fmt4(&r.base_world.quat),
            esc(&r.tool.name), fmt3(&r.tool.tcp.pos_mm), r.tool.mass_kg, esc(&r.tool.signal)
        ));
    }
    h.push_str("</table>\n");
    h.push_str("<p>Kinematic reach of the paintable surface at stand-off (joint limits only; collisions are the motion stage's job):</p>\n<table><tr><th>task</th><th>reachable samples</th><th>reachable area</th></tr>\n");
    for r in &rep.reach {
        h.push_str(&format!(
            "<tr><td>{}</td><td>{} / {}</td><td>{:.1} %</td></tr>\n",
            esc(&r.task),
            r.reachable,
            r.samples,
            r.reachable_area_percent
        ));
    }
    h.push_str("</table>\n");
    if let Some(sg) = &rep.segmentation {
        h.push_str(&format!(
            "<h2>Coverage paths</h2>\n<p>{} patches, {:.0} cm² painted; {} faces ({:.0} cm²) not painted (on or facing the holder).</p>\n",
            sg.patches, sg.painted_area_cm2, sg.excluded_faces, sg.excluded_area_cm2
        ));
    }
    if !rep.paths.is_empty() {
        h.push_str("<table><tr><th>task</th><th>patches</th><th>strokes</th><th>points</th><th>on part</th><th>strokes (with overspray)</th><th>links</th><th>transitions</th><th>transition share</th></tr>\n");
        for p in &rep.paths {
            h.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0} mm</td><td>{:.0} mm</td><td>{:.0} mm</td><td>{:.0} mm</td><td>{:.1} %</td></tr>\n",
                esc(&p.task), p.patches, p.strokes, p.points, p.on_part_length_mm, p.stroke_length_mm,
                p.link_length_mm, p.transition_length_mm, p.transition_share_percent
            ));
        }
        h.push_str("</table>\n");
    }
    h.push_str(&format!(
        "<p>Work object <code>{}</code>: user frame at {} mm, quaternion {}.</p>\n",
        esc(&rep.work_object.name),
        fmt3(&rep.work_object.uframe.pos_mm),
        fmt4(&rep.work_object.uframe.quat)
    ));

    h.push_str("<h2>Process parameters</h2>\n<table><tr><th>task</th><th>process</th><th>tool radius</th><th>overlap</th><th>spacing</th><th>stand-off</th><th>speed</th><th>angle tol.</th><th>lin. dev.</th><th>arc dev.</th><th>arcs</th><th>transitions</th></tr>\n");
    for t in &rep.tasks {
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{} mm</td><td>{} mm</td><td>{} mm</td><td>{} mm</td><td>{} mm/s</td><td>{}°</td><td>{} mm</td><td>{} mm</td><td>{}</td><td>{:?}</td></tr>\n",
            esc(&t.task), t.process.as_str(), t.tool_radius_mm, t.overlap_mm, t.stroke_spacing_mm, t.standoff_mm,
            t.speed_mm_s, t.angle_tolerance_deg, t.linear_deviation_mm, t.arc_deviation_mm, t.use_arcs, t.transition
        ));
    }
    h.push_str("</table>\n");

    h.push_str("<h2>Workpiece mesh</h2>\n<table><tr><th>figure</th><th>as loaded</th><th>as planned</th></tr>\n");
    let (a, b) = (&rep.workpiece.input, &rep.workpiece.prepared);
    let rows: Vec<(&str, String, String)> = vec![
        (
            "triangles",
            a.triangles.to_string(),
            b.triangles.to_string(),
        ),
        ("vertices", a.vertices.to_string(), b.vertices.to_string()),
        (
            "area (mm²)",
            format!("{:.1}", a.area_mm2),
            format!("{:.1}", b.area_mm2),
        ),
        (
            "signed volume (mm³)",
            format!("{:.1}", a.signed_volume_mm3),
            format!("{:.1}", b.signed_volume_mm3),
        ),
        ("size (mm)", fmt3(&a.size_mm), fmt3(&b.size_mm)),
        (
            "components",
            a.components.to_string(),
            b.components.to_string(),
        ),
        (
            "boundary loops",
            a.boundary_loops.to_string(),
            b.boundary_loops.to_string(),
        ),
        (
            "non-manifold edges",
            a.non_manifold_edges.to_string(),
            b.non_manifold_edges.to_string(),
        ),
        ("closed", a.closed.to_string(), b.closed.to_string()),
        (
            "feature edges",
            a.feature_edges.to_string(),
            b.feature_edges.to_string(),
        ),
        (
            "valence mean / max / variance",
            format!(
                "{:.3} / {} / {:.3}",
                a.valence.mean, a.valence.max, a.valence.variance
            ),
            format!(
                "{:.3} / {} / {:.3}",
                b.valence.mean, b.valence.max, b.valence.variance
            ),
        ),
        (
            "r/R min / p5 / median",
            format!(
                "{:.3} / {:.3} / {:.3}",
                a.radius_ratio.min, a.radius_ratio.p5, a.radius_ratio.median
            ),
            format!(
                "{:.3} / {:.3} / {:.3}",
                b.radius_ratio.min, b.radius_ratio.p5, b.radius_ratio.median
            ),
        ),
        (
            "edge length min / mean / max (mm)",
            format!(
                "{:.2} / {:.2} / {:.2}",
                a.edge_length_mm.min, a.edge_length_mm.mean, a.edge_length_mm.max
            ),
            format!(
                "{:.2} / {:.2} / {:.2}",
                b.edge_length_mm.min, b.edge_length_mm.mean, b.edge_length_mm.max
            ),
        ),
    ];
    for (k, x, y) in rows {
        h.push_str(&format!(
            "<tr><td>{k}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&x),
            esc(&y)
        ));
    }
    h.push_str("</table>\n");

    h.push_str("<h2>Warnings</h2>\n");
    if rep.warnings.is_empty() {
        h.push_str("<p>None.</p>\n");
    } else {
        h.push_str("<ul>\n");
        for w in &rep.warnings {
            h.push_str(&format!(
                "<li><b>{}</b> [{}]: {}</li>\n",
                esc(&w.stage),
                esc(&w.code),
                esc(&w.message)
            ));
        }
        h.push_str("</ul>\n");
    }
    h.push_str("</body></html>\n");
    h
}

fn fmt3(v: &[f64; 3]) -> String {
    format!("({:.1}, {:.1}, {:.1})", v[0], v[1], v[2])
}

fn fmt4(v: &[f64; 4]) -> String {
    format!("[{:.6}, {:.6}, {:.6}, {:.6}]", v[0], v[1], v[2], v[3])
}

/// Put `section` into a `report.html` text between the markers `<!-- name -->` and
/// `<!-- /name -->`, replacing an earlier one; a new section goes before the first of
/// `before` found, else before the stage table, else before `</body>`, else at the end.
#[must_use]
pub fn with_section(html: &str, name: &str, section: &str, before: &[&str]) -> String {
    let start = format!("<!-- {name} -->");
    let end = format!("<!-- /{name} -->");
    let block = format!("{start}\n{section}{end}\n");
    if let (Some(a), Some(b)) = (html.find(&start), html.find(&end)) {
        if a < b {
            return format!(
                "{}{block}{}",
                &html[..a],
                html[b + end.len()..].trim_start_matches('\n')
            );
        }
    }
    let at = before
        .iter()
        .chain(&["<h2>Stages</h2>", "</body>"])
        .find_map(|m| html.find(m))
        .unwrap_or(html.len());
    format!("{}{block}{}", &html[..at], &html[at..])
}
