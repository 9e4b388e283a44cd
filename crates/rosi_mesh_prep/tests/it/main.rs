//! Integration tests of `rosi_mesh_prep`.
#![allow(
    clippy::unwrap_used,
    reason = "tests unwrap results whose failure is the test failing"
)]

mod checks;
mod gen;
mod remesh;
