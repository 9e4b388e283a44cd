//! `rosi3d import` (owned by the CAD import work; placeholder).
use std::process::ExitCode;

/// Arguments of `rosi3d import`.
#[derive(Debug, clap::Args)]
pub struct ImportArgs {}

/// Run `rosi3d import`.
pub fn run_import(_args: &ImportArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("import is not implemented yet")
}
