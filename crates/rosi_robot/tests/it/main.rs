//! Integration tests for rosi_robot: one binary, one module per area.

mod cross_opw;
mod golden;
mod ik_props;
mod support;
