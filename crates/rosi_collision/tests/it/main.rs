//! Integration tests of the collision scene on the default cell.
#![allow(clippy::unwrap_used, reason = "tests")]

mod support;

mod motion;
mod pose;
