//! Integration tests of the `rosi3d` binary: one module per area.

mod import;
mod kin;
