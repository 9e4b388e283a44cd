//! The RoSi3D job layer: one pipeline that the CLI and the web app both call. It loads the
//! workpiece (built-in shape, mesh file or CAD file), prepares it, places it on the holder, runs
//! every planning stage that exists, and writes the output folder of ARCHITECTURE.md:
//! `project.toml`, `report.json`, `report.html`, `workpiece.stl`, and more as stages arrive.
//! Stages that do not exist yet are reported as missing — never invented.
//!
//! Entry points: [`plan`] (the whole job), [`load_workpiece`], [`place_workpiece`],
//! [`report::Report`].

pub mod coating;
pub mod faces;
pub mod feasibility;
pub mod figures;
pub mod levelling;
pub mod pipeline;
pub mod render;
pub mod report;

pub use pipeline::{
    load_workpiece, place_workpiece, plan, JobError, LoadedWorkpiece, NoProgress, PlanOptions,
    PlanOutcome, Progress, Stage, StageStatus,
};
