//! `rosi3d` — the RoSi3D command line. Glue only: every verb parses its arguments, calls the
//! job layer or a library, and prints the answer. Exit codes: 0 success, 1 a planning result that
//! is not usable, 2 bad input.
#![expect(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "the CLI prints its results"
)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod import;
mod kin;
mod mesh;
mod paths;
mod plan;
mod progress;
mod remesh;
mod serve;
mod simulate;

/// RoSi3D: automatic spray-painting and drying programs for two cooperating ABB robots.
#[derive(Debug, Parser)]
#[command(name = "rosi3d", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan the built-in demonstrator in the default cell and write all outputs.
    Demo(plan::DemoArgs),
    /// Plan a workpiece (and/or a project) and write all outputs.
    Plan(plan::PlanArgs),
    /// Whether a part can be processed in the cell, and if not why (exit 1), with areas and
    /// patches per reason.
    Check(plan::CheckArgs),
    /// Write the default project file.
    New(plan::NewArgs),
    /// Generate a built-in workpiece (`--list` shows them).
    Shape(mesh::ShapeArgs),
    /// Counts and quality figures of a mesh or CAD file.
    MeshStats(mesh::MeshStatsArgs),
    /// Forward kinematics: joint angles (deg) → tool0/TCP pose (mm, quaternion) and confdata.
    Fk(kin::FkArgs),
    /// Inverse kinematics: every joint solution for a TCP pose, with confdata.
    Ik(kin::IkArgs),
    /// Import a STEP or IGES file and write its triangulation (PLY, STL or OBJ).
    Import(import::ImportArgs),
    /// Plan up to the coverage paths (segment, cover, order) and write paths.json.
    Paths(paths::PathsArgs),
    /// Feature-preserving isotropic remeshing of a mesh or CAD file.
    Remesh(remesh::RemeshArgs),
    /// Recompute the coating of an output folder and rewrite its report.
    Simulate(simulate::SimulateArgs),
    /// The local web app: view (and plan) an output folder in the browser.
    Serve(serve::ServeArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match &cli.command {
        Command::Demo(a) => plan::run_demo(a),
        Command::Plan(a) => plan::run_plan(a),
        Command::Check(a) => plan::run_check(a),
        Command::New(a) => plan::run_new(a),
        Command::Shape(a) => mesh::run_shape(a),
        Command::MeshStats(a) => mesh::run_mesh_stats(a),
        Command::Fk(a) => kin::run_fk(a),
        Command::Ik(a) => kin::run_ik(a),
        Command::Import(a) => import::run_import(a),
        Command::Paths(a) => paths::run_paths(a),
        Command::Remesh(a) => remesh::run_remesh(a),
        Command::Simulate(a) => simulate::run_simulate(a),
        Command::Serve(a) => serve::run_serve(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
