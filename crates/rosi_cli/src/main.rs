//! `rosi3d` — the RoSi3D command line. Glue only: every verb parses its arguments, calls the
//! job layer or a library, and prints the answer. Exit codes: 0 success, 1 a planning result that
//! is not usable, 2 bad input.
#![expect(clippy::print_stdout, clippy::print_stderr, reason = "the CLI prints its results")]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod import;
mod kin;

/// RoSi3D: automatic spray-painting and drying programs for two cooperating ABB robots.
#[derive(Debug, Parser)]
#[command(name = "rosi3d", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Forward kinematics: joint angles (deg) → tool0/TCP pose (mm, quaternion) and confdata.
    Fk(kin::FkArgs),
    /// Inverse kinematics: every joint solution for a TCP pose, with confdata.
    Ik(kin::IkArgs),
    /// Import a STEP or IGES file and write its triangulation (PLY, STL or OBJ).
    Import(import::ImportArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Fk(a) => kin::run_fk(a),
        Command::Ik(a) => kin::run_ik(a),
        Command::Import(a) => import::run_import(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
