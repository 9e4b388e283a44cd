//! `rosi3d paths`: plan up to the coverage paths (load, repair, place, segment, cover, order)
//! and write them with their figures.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use rosi_core::mesh::repair::{self, RepairOptions};
use rosi_core::Warnings;
use rosi_job::PlanOptions;

/// Arguments of `rosi3d paths`.
#[derive(Debug, clap::Args)]
pub struct PathsArgs {
    /// Workpiece and project.
    #[command(flatten)]
    pub input: crate::plan::InputArgs,
    /// Output folder: `paths.json` (world frame, metres; `rosi3d plan --paths` reads it) is
    /// written there.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run_paths(args: &PathsArgs) -> anyhow::Result<ExitCode> {
    let project = args
        .input
        .project("give --workpiece FILE or --project FILE")?;
    project.validate().context("project")?;
    let mut warnings = Warnings::new();
    let loaded = rosi_job::load_workpiece(
        &project.workpiece.source,
        &PlanOptions::default(),
        &mut warnings,
    )?;
    let mut mesh = loaded.mesh;
    let edits = &project.workpiece.edits;
    rosi_job::pipeline::scale_part(&mut mesh, edits);
    if project.prepare.repair {
        repair::repair(&mut mesh, &RepairOptions::default(), &mut warnings);
    }
    if mesh.is_empty() {
        bail!("{}: no usable triangles", loaded.description);
    }
    rosi_job::pipeline::flip_sheets(&mut mesh, edits, &mut warnings);
    // The same preparation as `rosi3d plan`, so that `plan --paths` accepts the file.
    if project.prepare.remesh {
        mesh = rosi_mesh_prep::remesh(
            &mesh,
            &rosi_job::pipeline::remesh_options(&project),
            &mut warnings,
        )
        .with_context(|| format!("{}: remesh", loaded.description))?
        .0;
    }
    rosi_job::pipeline::set_cad_borders(&mut mesh, edits, &mut warnings);
    let wobj = rosi_job::place_workpiece(&mesh, &project);
    let mut world = mesh.clone();
    world.transform(|p| wobj * p, |n| wobj.rotation * n);
    let seg = rosi_segment::segment(
        &world,
        &rosi_job::pipeline::segment_options(&project),
        &mut warnings,
    );
    let plan = rosi_job::pipeline::cover_rasters(&project, &world, &seg, &mut warnings);
    let paths = rosi_job::pipeline::route_paths(&world, &plan, &mut warnings);
    for w in warnings.items() {
        eprintln!("warning: [{}] {}", w.stage, w.message);
    }
    println!(
        "segmentation: {} patches, {:.0} cm² painted, {} faces not painted",
        seg.patches.len(),
        seg.painted_area() * 1e4,
        seg.excluded.len()
    );
    let figures: Vec<rosi_cover::PathFigures> =
        paths.iter().map(rosi_cover::PathFigures::of).collect();
    for f in &figures {
        println!(
            "path {}: {} patches, {} strokes, {} points, on part {:.2} m, transitions {:.2} m = {:.1} % of {:.2} m",
            f.task,
            f.patches,
            f.strokes,
            f.points,
            f.on_part_length,
            f.transition_length,
            100.0 * f.transition_share,
            f.total_length
        );
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
    let file = args.out.join("paths.json");
    let doc = rosi_io::paths_file::PathsFile::new(
        rosi_io::paths_file::WorkpieceKey::new(&mesh, &wobj),
        loaded.description,
        paths,
    );
    rosi_io::paths_file::save(&file, &doc)?;
    println!("results in {}:", args.out.display());
    println!("  {}", file.display());
    Ok(ExitCode::SUCCESS)
}
