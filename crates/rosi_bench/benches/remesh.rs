//! Isotropic remeshing (issue 5: at most 500 ns of CPU time per output triangle and iteration,
//! i.e. a 1M-triangle, 5-iteration remesh in about 2 s on the 2-core machine).
//!
//! - `remesh_torus_200k/5_iterations`: a 200k-triangle torus remeshed at the edge length that
//!   keeps the triangle count, 5 iterations, adaptive sizing off (pure isotropic).
//!
//! Before the criterion group, one 1M-triangle run prints the wall and CPU time of the call and
//! of the remeshing alone (without the statistics of input and output), and CPU time per
//! output triangle and iteration (set `ROSI_BENCH_REMESH_1M=0` to skip it).
#![expect(
    missing_docs,
    reason = "criterion_main! generates an undocumented main"
)]
#![expect(clippy::print_stderr, reason = "the bench prints per-triangle figures")]

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rosi_core::mesh::TriMesh;
use rosi_core::Warnings;
use rosi_io::clock::process_cpu_seconds as cpu_seconds;
use rosi_mesh_prep::{remesh, remesh_with_clock, RemeshOptions};
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

const ITERATIONS: u32 = 5;

/// The edge length whose equilateral triangles cover `mesh` with `n` triangles.
fn length_for(mesh: &TriMesh, n: usize) -> f64 {
    (mesh.area() / (n as f64 * 3f64.sqrt() / 4.0)).sqrt()
}

fn one_run(n: usize) {
    let mesh = generate(
        ShapeKind::Torus,
        &ShapeOptions::default().with_target_triangles(n),
    );
    let opts = RemeshOptions::default()
        .with_target_edge_length(length_for(&mesh, n))
        .with_iterations(ITERATIONS)
        .with_adaptive(false);
    let (c0, t0) = (cpu_seconds(), Instant::now());
    let (out, rep) =
        remesh_with_clock(&mesh, &opts, &mut Warnings::new(), Some(cpu_seconds)).expect("remesh");
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - c0;
    let per = |s: f64| s / (out.face_count() as f64 * f64::from(ITERATIONS)) * 1e9;
    eprintln!(
        "remesh torus {} → {} triangles, {ITERATIONS} iterations: call wall {wall:.3} s, CPU {cpu:.3} s \
         ({:.0} ns/tri/it); remeshing alone wall {:.3} s, CPU {:.3} s ({:.0} ns/tri/it); \
         q p5 {:.3}, median {:.3} (q = 2r/R)",
        mesh.face_count(),
        out.face_count(),
        per(cpu),
        rep.seconds,
        rep.cpu_seconds.unwrap_or(f64::NAN),
        per(rep.cpu_seconds.unwrap_or(f64::NAN)),
        2.0 * rep.after.quality.p5,
        2.0 * rep.after.quality.median,
    );
}

fn remeshing(c: &mut Criterion) {
    if std::env::var("ROSI_BENCH_REMESH_1M").as_deref() != Ok("0") {
        one_run(1_000_000);
    }
    let n = 200_000;
    let mesh = generate(
        ShapeKind::Torus,
        &ShapeOptions::default().with_target_triangles(n),
    );
    let opts = RemeshOptions::default()
        .with_target_edge_length(length_for(&mesh, n))
        .with_iterations(ITERATIONS)
        .with_adaptive(false);
    let out = remesh(&mesh, &opts, &mut Warnings::new())
        .expect("remesh")
        .0
        .face_count();
    let mut g = c.benchmark_group("remesh_torus_200k");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1))
        .throughput(Throughput::Elements(out as u64 * u64::from(ITERATIONS)));
    g.bench_function("5_iterations", |b| {
        b.iter(|| black_box(remesh(&mesh, &opts, &mut Warnings::new()).expect("remesh")));
    });
    g.finish();
}

criterion_group!(benches, remeshing);
criterion_main!(benches);
