//! `rosi3d fk` and `rosi3d ik` (owned by the kinematics work; placeholder).
use std::process::ExitCode;

/// Arguments of `rosi3d fk`.
#[derive(Debug, clap::Args)]
pub struct FkArgs {}

/// Arguments of `rosi3d ik`.
#[derive(Debug, clap::Args)]
pub struct IkArgs {}

/// Run `rosi3d fk`.
pub fn run_fk(_args: &FkArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("fk is not implemented yet")
}

/// Run `rosi3d ik`.
pub fn run_ik(_args: &IkArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("ik is not implemented yet")
}
