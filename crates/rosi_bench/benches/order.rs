//! Patch ordering (`rosi_cover::order`): random segments in a 1 m cube, each run either way
//! (2 alternatives), a closed tour from a home point above the cube. 50, 500 and 5000 items.
//! Quality against LKH-3 is measured by `benches/compare/tsp.sh`.
#![expect(
    missing_docs,
    reason = "criterion_main! generates an undocumented main"
)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rosi_core::math::{Point3, Vector3};
use rosi_cover::order::{order, OrderItem, OrderOptions};

/// Segments with centres uniform in [0.1, 0.9]³, random directions, lengths 0.02–0.2 m.
fn segments(n: usize, seed: u64) -> Vec<OrderItem> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let c = Point3::new(0.1 + 0.8 * next(), 0.1 + 0.8 * next(), 0.1 + 0.8 * next());
            let d = loop {
                let v = Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5);
                if let Some(u) = v.try_normalize(1e-3) {
                    if v.norm() <= 0.5 {
                        break u;
                    }
                }
            };
            let half = 0.5 * (0.02 + 0.18 * next());
            OrderItem::segment(c - d * half, c + d * half)
        })
        .collect()
}

fn bench_order(c: &mut Criterion) {
    let mut g = c.benchmark_group("order");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let home = Some(Point3::new(0.5, 0.5, 1.2));
    let opts = OrderOptions::default().with_return_to_start(true);
    for n in [50, 500, 5000] {
        let items = segments(n, n as u64);
        g.bench_with_input(BenchmarkId::from_parameter(n), &items, |b, items| {
            b.iter(|| order(black_box(items), home, &opts).expect("valid instance"));
        });
    }
    g.finish();
}

criterion_group!(benches, bench_order);
criterion_main!(benches);
