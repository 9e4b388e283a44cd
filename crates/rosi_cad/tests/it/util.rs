//! Shared helpers.

use std::path::PathBuf;

use rosi_cad::{CadImportOptions, WorkerCommand};

/// The folder of real sample CAD files (next to the repository, as in CI).
pub const CAD_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/cad");

/// The path of a sample file, or `None` (with a note) when the folder is absent.
#[expect(clippy::print_stderr, reason = "tests say why they skip")]
pub fn sample(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(CAD_DIR).join(name);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!(
            "skipped: sample CAD file {} not found (shared/data/cad is absent)",
            p.display()
        );
        None
    }
}

/// Default options with this crate's worker binary.
pub fn opts() -> CadImportOptions {
    CadImportOptions {
        worker: Some(WorkerCommand::new(env!("CARGO_BIN_EXE_rosi3d-cad-worker"))),
        ..CadImportOptions::default()
    }
}
