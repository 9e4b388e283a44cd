//! Integration tests of `rosi_mesh_prep`.
#![allow(
    clippy::unwrap_used,
    reason = "tests unwrap results whose failure is the test failing"
)]
#![allow(
    clippy::print_stderr,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    clippy::cast_precision_loss,
    reason = "tests print the measured figures (--nocapture) and convert small counts"
)]

mod checks;
mod figures;
mod gen;
mod remesh;
