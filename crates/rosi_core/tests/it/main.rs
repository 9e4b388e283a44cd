//! Integration tests of rosi_core.
#![allow(
    clippy::unwrap_used,
    reason = "test helpers: a panic is the failure report"
)]
mod fixtures;
mod repair;
mod stats;
mod topology;
