//! `rosi3d-cad-worker INPUT OUTPUT key=value…`: runs OpenCASCADE on one STEP/IGES file in its own
//! process, so that a crash or hang inside OpenCASCADE cannot take down the caller. Started by
//! `rosi_cad::import_path`; not meant to be run by hand.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<_> = std::env::args_os().skip(1).collect();
    let code = rosi_cad::run_worker(&args);
    ExitCode::from(u8::try_from(code).unwrap_or(1))
}
