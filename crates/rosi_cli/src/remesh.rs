//! `rosi3d remesh`: feature-preserving isotropic remeshing of a mesh or CAD file.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use rosi_cad::CadImportOptions;
use rosi_cell::WorkpieceSource;
use rosi_core::mesh::repair::{self, RepairOptions};
use rosi_core::units::{deg, mm, to_mm, LengthUnit};
use rosi_io::clock::process_cpu_seconds;
use rosi_io::mesh::{MeshFormat, WriteOptions};
use rosi_job::report::MeshFigures;
use rosi_mesh_prep::{IterationCounts, RemeshOptions};
use serde::Serialize;

/// Arguments of `rosi3d remesh`.
#[derive(Debug, clap::Args)]
pub struct RemeshArgs {
    /// The input: a mesh (STL, OBJ, PLY) or CAD (STEP, IGES) file.
    pub input: PathBuf,
    /// The output mesh (.stl, .ply or .obj).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Target edge length in millimetres (default: 1 % of the bounding-box diagonal).
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub edge_length: Option<f64>,
    /// Number of split/collapse/flip/smooth iterations.
    #[arg(long, default_value_t = 10)]
    pub iterations: u32,
    /// Dihedral angle (degrees) above which an edge is a feature edge.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 30.0,
        allow_negative_numbers = true
    )]
    pub feature_angle: f64,
    /// Uniform target length: no shortening where the surface is curved (by default the
    /// length shrinks, down to L/8, to keep within 0.05 % of the diagonal of the input).
    #[arg(long)]
    pub no_adaptive: bool,
    /// Do not repair the input first (weld, drop degenerate/duplicate faces, orient).
    #[arg(long)]
    pub no_repair: bool,
    /// Length unit of mesh files (input and output).
    #[arg(long, default_value = "mm")]
    pub units: LengthUnit,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct RemeshSummary {
    input: String,
    output: String,
    target_edge_length_mm: f64,
    /// Wall-clock time of the remeshing (s), without the statistics.
    seconds: f64,
    /// CPU time of the remeshing, all threads, without the statistics (s).
    cpu_seconds: f64,
    /// CPU time of the whole remesh call with the statistics of input and output (s).
    call_cpu_seconds: f64,
    max_vertex_distance_mm: f64,
    feature_edges: usize,
    corners: usize,
    iterations: Vec<IterationCounts>,
    before: MeshFigures,
    after: MeshFigures,
    warnings: Vec<String>,
}

pub fn run_remesh(args: &RemeshArgs) -> anyhow::Result<ExitCode> {
    if MeshFormat::from_path(&args.output).is_none() {
        bail!(
            "{}: unknown output format (use .stl, .ply or .obj)",
            args.output.display()
        );
    }
    if let Some(l) = args.edge_length {
        if !(l.is_finite() && l > 0.0) {
            bail!("--edge-length must be a positive number of millimetres, got {l}");
        }
    }
    if !(args.feature_angle.is_finite() && (0.0..=180.0).contains(&args.feature_angle)) {
        bail!(
            "--feature-angle must be within 0–180°, got {}",
            args.feature_angle
        );
    }
    let mut warnings = rosi_core::Warnings::new();
    let source = WorkpieceSource::File {
        path: args.input.clone(),
        units: args.units,
    };
    let plan_opts = rosi_job::PlanOptions {
        cad: CadImportOptions {
            worker: crate::import::cad_worker(),
            ..CadImportOptions::default()
        },
        ..rosi_job::PlanOptions::default()
    };
    let mut mesh = rosi_job::load_workpiece(&source, &plan_opts, &mut warnings)?.mesh;
    if !args.no_repair {
        repair::repair(&mut mesh, &RepairOptions::default(), &mut warnings);
    }
    let opts = RemeshOptions {
        target_edge_length: args.edge_length.map(mm),
        iterations: args.iterations,
        feature_angle: deg(args.feature_angle),
        adaptive: !args.no_adaptive,
        ..RemeshOptions::default()
    };
    let cpu0 = process_cpu_seconds();
    let (out, report) =
        rosi_mesh_prep::remesh_with_clock(&mesh, &opts, &mut warnings, Some(process_cpu_seconds))
            .with_context(|| format!("remeshing {}", args.input.display()))?;
    let call_cpu_seconds = process_cpu_seconds() - cpu0;
    rosi_io::mesh::write_mesh_path(
        &args.output,
        &out,
        &WriteOptions::default().with_units(args.units),
    )?;
    let summary = RemeshSummary {
        input: args.input.display().to_string(),
        output: args.output.display().to_string(),
        target_edge_length_mm: to_mm(report.target_edge_length_m),
        seconds: report.seconds,
        cpu_seconds: report.cpu_seconds.unwrap_or(call_cpu_seconds),
        call_cpu_seconds,
        max_vertex_distance_mm: to_mm(report.max_vertex_distance_m),
        feature_edges: report.feature_edges,
        corners: report.corners,
        iterations: report.iterations.clone(),
        before: MeshFigures::from_stats(&report.before),
        after: MeshFigures::from_stats(&report.after),
        warnings: warnings
            .items()
            .iter()
            .map(|w| format!("[{}] {}", w.stage, w.message))
            .collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(ExitCode::SUCCESS);
    }
    print_table(&summary);
    Ok(ExitCode::SUCCESS)
}

fn print_table(s: &RemeshSummary) {
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    let (b, a) = (&s.before, &s.after);
    println!(
        "remeshed {} → {} (L = {:.4} mm, {} iterations, {:.3} s, CPU {:.3} s; with the statistics {:.3} s)",
        s.input,
        s.output,
        s.target_edge_length_mm,
        s.iterations.len(),
        s.seconds,
        s.cpu_seconds,
        s.call_cpu_seconds
    );
    println!(
        "kept {} feature edges and {} corners; max vertex distance to the input {:.2e} mm",
        s.feature_edges, s.corners, s.max_vertex_distance_mm
    );
    println!("                        before        after");
    println!(
        "triangles:          {:>10} {:>12}",
        b.triangles, a.triangles
    );
    println!("vertices:           {:>10} {:>12}", b.vertices, a.vertices);
    println!(
        "area (mm²):         {:>10.1} {:>12.1}",
        b.area_mm2, a.area_mm2
    );
    println!(
        "boundary loops:     {:>10} {:>12}",
        b.boundary_loops, a.boundary_loops
    );
    println!(
        "components:         {:>10} {:>12}",
        b.components, a.components
    );
    println!(
        "non-manifold edges: {:>10} {:>12}",
        b.non_manifold_edges, a.non_manifold_edges
    );
    println!(
        "valence mean:       {:>10.4} {:>12.4}",
        b.valence.mean, a.valence.mean
    );
    println!(
        "valence max:        {:>10} {:>12}",
        b.valence.max, a.valence.max
    );
    println!(
        "valence variance:   {:>10.4} {:>12.4}",
        b.valence.variance, a.valence.variance
    );
    println!(
        "r/R min:            {:>10.4} {:>12.4}",
        b.radius_ratio.min, a.radius_ratio.min
    );
    println!(
        "r/R p5:             {:>10.4} {:>12.4}",
        b.radius_ratio.p5, a.radius_ratio.p5
    );
    println!(
        "r/R median:         {:>10.4} {:>12.4}",
        b.radius_ratio.median, a.radius_ratio.median
    );
    println!(
        "edge mean (mm):     {:>10.4} {:>12.4}",
        b.edge_length_mm.mean, a.edge_length_mm.mean
    );
}
