//! `rosi3d shape` and `rosi3d mesh-stats`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::bail;
use rosi_cell::WorkpieceSource;
use rosi_core::mesh::MeshStats;
use rosi_core::units::LengthUnit;
use rosi_io::mesh::{MeshFormat, WriteOptions};
use rosi_job::report::MeshFigures;
use rosi_shapes::{ShapeKind, ShapeOptions};

/// Arguments of `rosi3d shape`.
#[derive(Debug, clap::Args)]
pub struct ShapeArgs {
    /// The shape (see --list).
    #[arg(required_unless_present = "list")]
    pub name: Option<String>,
    /// List the built-in shapes.
    #[arg(long)]
    pub list: bool,
    /// Approximate number of triangles.
    #[arg(long, default_value_t = 20_000)]
    pub triangles: usize,
    /// Output file (.stl, .ply or .obj).
    #[arg(short, long, required_unless_present = "list")]
    pub output: Option<PathBuf>,
    /// Length unit written to the file.
    #[arg(long, default_value = "mm")]
    pub units: LengthUnit,
}

/// Arguments of `rosi3d mesh-stats`.
#[derive(Debug, clap::Args)]
pub struct MeshStatsArgs {
    /// A mesh (STL, OBJ, PLY) or CAD (STEP, IGES) file.
    pub file: PathBuf,
    /// Length unit of a mesh file.
    #[arg(long, default_value = "mm")]
    pub units: LengthUnit,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run_shape(args: &ShapeArgs) -> anyhow::Result<ExitCode> {
    if args.list {
        for k in ShapeKind::ALL {
            println!("{:<14} {}", k.name(), k.description());
        }
        return Ok(ExitCode::SUCCESS);
    }
    let (Some(name), Some(out)) = (&args.name, &args.output) else {
        bail!("give a shape name and -o FILE (or --list)");
    };
    let kind: ShapeKind = name.parse()?;
    if args.triangles < 12 || args.triangles > rosi_shapes::MAX_TARGET_TRIANGLES {
        bail!(
            "--triangles must be within 12–{}",
            rosi_shapes::MAX_TARGET_TRIANGLES
        );
    }
    if MeshFormat::from_path(out).is_none() {
        bail!(
            "{}: unknown output format (use .stl, .ply or .obj)",
            out.display()
        );
    }
    let mesh = rosi_shapes::generate(
        kind,
        &ShapeOptions::default().with_target_triangles(args.triangles),
    );
    rosi_io::mesh::write_mesh_path(out, &mesh, &WriteOptions::default().with_units(args.units))?;
    println!(
        "wrote {} ({} triangles, {} vertices) to {}",
        kind.name(),
        mesh.face_count(),
        mesh.vertex_count(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

pub fn run_mesh_stats(args: &MeshStatsArgs) -> anyhow::Result<ExitCode> {
    let mut warnings = rosi_core::Warnings::new();
    let source = WorkpieceSource::File {
        path: args.file.clone(),
        units: args.units,
    };
    let loaded =
        rosi_job::load_workpiece(&source, &rosi_job::PlanOptions::default(), &mut warnings)?;
    let stats = MeshStats::compute(&loaded.mesh);
    let f = MeshFigures::from_stats(&stats);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&f)?);
        return Ok(ExitCode::SUCCESS);
    }
    for w in warnings.items() {
        eprintln!("warning: [{}] {}", w.stage, w.message);
    }
    println!("file:                  {}", args.file.display());
    println!("triangles:             {}", f.triangles);
    println!(
        "vertices:              {} (+{} unreferenced)",
        f.vertices, f.unreferenced_vertices
    );
    println!("edges:                 {}", f.edges);
    println!("area:                  {:.3} mm²", f.area_mm2);
    println!("signed volume:         {:.3} mm³", f.signed_volume_mm3);
    println!(
        "bounding box:          ({:.3}, {:.3}, {:.3}) – ({:.3}, {:.3}, {:.3}) mm",
        f.bbox_min_mm[0],
        f.bbox_min_mm[1],
        f.bbox_min_mm[2],
        f.bbox_max_mm[0],
        f.bbox_max_mm[1],
        f.bbox_max_mm[2]
    );
    println!(
        "size:                  {:.3} × {:.3} × {:.3} mm",
        f.size_mm[0], f.size_mm[1], f.size_mm[2]
    );
    println!("components:            {}", f.components);
    println!(
        "boundary loops:        {} ({} boundary edges)",
        f.boundary_loops, f.boundary_edges
    );
    println!("non-manifold edges:    {}", f.non_manifold_edges);
    println!("non-manifold vertices: {}", f.non_manifold_vertices);
    println!("closed:                {}", f.closed);
    println!("degenerate faces:      {}", f.degenerate_faces);
    println!("feature edges:         {}", f.feature_edges);
    println!(
        "valence:               mean {:.4}, min {}, max {}, variance {:.4}",
        f.valence.mean, f.valence.min, f.valence.max, f.valence.variance
    );
    println!(
        "inradius/circumradius: min {:.4}, p5 {:.4}, median {:.4}, mean {:.4} (0.5 = equilateral)",
        f.radius_ratio.min, f.radius_ratio.p5, f.radius_ratio.median, f.radius_ratio.mean
    );
    println!(
        "edge length:           min {:.4}, mean {:.4}, max {:.4} mm",
        f.edge_length_mm.min, f.edge_length_mm.mean, f.edge_length_mm.max
    );
    Ok(ExitCode::SUCCESS)
}
