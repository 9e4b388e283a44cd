//! Mesh file import on a 1M-triangle binary STL (a closed torus, generated here once into a temp
//! dir): read alone (a triangle soup), read + weld, and read + weld + `Topology::build` — the
//! figure issue 2 asks for (aim: under 1 s on the 2-core machine).
#![expect(
    missing_docs,
    reason = "criterion_main! generates an undocumented main"
)]

#[path = "support/torus.rs"]
mod torus;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rosi_core::mesh::Topology;
use rosi_io::mesh::{read_mesh_path, ReadOptions};

fn mesh_io(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("torus_1m.stl");
    let n = torus::write_torus_stl(&path, 1_000_000).expect("write the STL");
    let mut g = c.benchmark_group("mesh_io_1m_binary_stl");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .throughput(Throughput::Elements(n as u64));
    let soup = ReadOptions::default().with_weld(false);
    let welded = ReadOptions::default();
    g.bench_function("read", |b| {
        b.iter(|| black_box(read_mesh_path(&path, &soup).expect("read")));
    });
    g.bench_function("read_weld", |b| {
        b.iter(|| black_box(read_mesh_path(&path, &welded).expect("read")));
    });
    g.bench_function("read_weld_topology", |b| {
        b.iter(|| {
            let m = read_mesh_path(&path, &welded).expect("read");
            black_box(Topology::build(&m))
        });
    });
    g.finish();
}

criterion_group!(benches, mesh_io);
criterion_main!(benches);
