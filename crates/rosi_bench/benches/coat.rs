//! Coating simulation of the demonstrator (20 000 triangles, the pipeline's default) under the
//! default spray task's ring raster (`rosi_coat::demo`): BVH and samples, then the film with
//! occlusion ray casts, and the metrics.
#![expect(
    missing_docs,
    reason = "criterion_main! generates an undocumented main"
)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use rosi_coat::demo::demonstrator_rings;
use rosi_coat::{
    coating_metrics, paintable_faces, simulate, MetricsOptions, Scene, SimulationOptions, SprayGun,
};
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

fn bench(c: &mut Criterion) {
    let project = rosi_cell::Project::default();
    let task = &project.tasks[0];
    let mesh = generate(
        ShapeKind::Demonstrator,
        &ShapeOptions::default().with_target_triangles(20_000),
    );
    let gun = SprayGun::for_task(task);
    let traj = demonstrator_rings(
        task.stroke_spacing(),
        task.standoff,
        task.speed,
        0.05,
        96,
        0.0,
    );
    let opts = SimulationOptions::default();
    let mut g = c.benchmark_group("coat");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1));
    g.bench_function("demonstrator_20k_full", |b| {
        b.iter(|| {
            let scene = Scene::new(&mesh, gun.footprint.scale(), &opts);
            let field = simulate(&scene, &gun.source(), &[&traj], &opts).expect("valid");
            let paintable = paintable_faces(&mesh, 0.5);
            let m = coating_metrics(
                &mesh,
                &scene.samples,
                &field,
                &paintable,
                gun.solids_rate() * field.on_time,
                &MetricsOptions::default(),
            );
            black_box(m.film.cv)
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
