//! Integration tests of the built-in shapes.

mod analytic;
mod api;
mod geometry;
mod topology;

use rosi_core::mesh::TriMesh;
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

/// Resolutions checked in full.
pub const TARGETS: [usize; 4] = [500, 2_000, 20_000, 100_000];

/// Generate `kind` at `target` triangles.
pub fn shape(kind: ShapeKind, target: usize) -> TriMesh {
    generate(
        kind,
        &ShapeOptions {
            target_triangles: target,
        },
    )
}
