//! Integration tests of the coating simulation: closed-form cases on planes, occlusion, the
//! demonstrator raster.
#![allow(clippy::unwrap_used, reason = "tests")]

mod closed_form;
mod demonstrator;
mod util;
