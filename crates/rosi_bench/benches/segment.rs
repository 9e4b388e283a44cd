//! Segmentation and raster slicing on a 1M-triangle demonstrator (issue 6: aim segmentation
//! under 0.5 s and 100 cutting planes through 1M triangles under 50 ms on the 2-core machine).
//!
//! - `segment`: the whole segmentation (topology, region growing, merging, hole and monotone
//!   cuts) of the world-placed part.
//! - `slice_100_planes`: 100 parallel cutting planes through all faces of the part, polylines
//!   with normals ([`rosi_cover::slice`]).
//! - `rasters_sprayer`: the raster strokes of every patch for the default sprayer.
#![expect(
    missing_docs,
    reason = "criterion_main! generates an undocumented main"
)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rosi_core::math::Vector3;
use rosi_core::Warnings;
use rosi_cover::{rasters, slice, CoverOptions, ToolParams};
use rosi_segment::{segment, SegmentOptions};
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

fn segmentation(c: &mut Criterion) {
    let mesh = generate(
        ShapeKind::Demonstrator,
        &ShapeOptions::default().with_target_triangles(1_000_000),
    );
    let n = mesh.face_count();
    let opts = SegmentOptions::default();
    let mut g = c.benchmark_group("segment_1m_demonstrator");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(6))
        .warm_up_time(Duration::from_secs(1))
        .throughput(Throughput::Elements(n as u64));
    g.bench_function("segment", |b| {
        b.iter(|| {
            let mut w = Warnings::new();
            black_box(segment(&mesh, &opts, &mut w))
        });
    });
    let faces: Vec<_> = mesh.face_ids().collect();
    let bbox = mesh.bounding_box().expect("not empty");
    let planes: Vec<f64> = (0..100)
        .map(|i| bbox.min.x + (f64::from(i) + 0.5) / 100.0 * (bbox.max.x - bbox.min.x))
        .collect();
    g.bench_function("slice_100_planes", |b| {
        b.iter(|| black_box(slice(&mesh, &faces, &Vector3::x(), &planes)));
    });
    let mut w = Warnings::new();
    let seg = segment(&mesh, &opts, &mut w);
    let tool = ToolParams::new("T_ROB1", 0.05, 0.05, 0.15, 0.2);
    let cover = CoverOptions::default();
    g.bench_function("rasters_sprayer", |b| {
        b.iter(|| black_box(rasters(&mesh, &seg, &tool, &cover)));
    });
    g.finish();
}

criterion_group!(benches, segmentation);
criterion_main!(benches);
