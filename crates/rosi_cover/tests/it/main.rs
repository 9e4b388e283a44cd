//! Integration tests of the coverage paths.
#![allow(
    clippy::unwrap_used,
    reason = "tests and their helpers unwrap on purpose: a panic is a test failure"
)]

mod paths;
mod transitions;

use rosi_core::mesh::TriMesh;
use rosi_core::path::TaskPath;
use rosi_core::Warnings;
use rosi_cover::{cover, CoverOptions, ToolParams};
use rosi_segment::{segment, SegmentOptions, Segmentation};
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

/// Generate `kind` at about `target` triangles.
pub fn shape(kind: ShapeKind, target: usize) -> TriMesh {
    generate(kind, &ShapeOptions::default().with_target_triangles(target))
}

/// The default cell's sprayer (r 50 mm, overlap 50 mm, stand-off 150 mm) and dryer
/// (r 75 mm, overlap 30 mm, stand-off 100 mm).
pub fn tools() -> [ToolParams; 2] {
    let p = rosi_cell::Project::default();
    [
        ToolParams::from_task(&p.tasks[0]),
        ToolParams::from_task(&p.tasks[1]),
    ]
}

/// Segment and cover `mesh` with `tool`; the floor is the lowest point (the table top).
pub fn plan(mesh: &TriMesh, tool: &ToolParams) -> (Segmentation, TaskPath, Warnings) {
    let mut w = Warnings::new();
    let seg = segment(mesh, &SegmentOptions::default(), &mut w);
    let floor = mesh.bounding_box().map(|b| b.min.z);
    let path = cover(
        mesh,
        &seg,
        tool,
        &CoverOptions::default().with_floor(floor),
        &mut w,
    );
    (seg, path, w)
}
