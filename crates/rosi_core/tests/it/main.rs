//! Integration tests of rosi_core.
mod fixtures;
mod repair;
mod stats;
mod topology;
