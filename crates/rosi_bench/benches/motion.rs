//! Full motion planning of the demonstrator in the default cell for both robots: targets,
//! configuration search over IK × free rotations, verification by interpolation, timing and
//! trajectories (`rosi_motion::plan_cell`), on the coverage paths of `rosi_cover` (segmented
//! with `rosi_segment`) — the path stages run once outside the measurement. Measured without
//! collisions and with the full `rosi_collision` scene (both robots, tools, table, floor, the
//! part's BVH: every node and every chosen motion checked).
#![expect(
    missing_docs,
    reason = "criterion_main! generates an undocumented main"
)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use rosi_cell::Project;
use rosi_core::math::{Translation3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::path::TaskPath;
use rosi_core::Warnings;
use rosi_motion::{plan_cell, MotionOptions, NoCollisions};

/// The demonstrator on the default table (centred, resting on the top), world frame.
fn world_part(project: &Project) -> TriMesh {
    let mut mesh = rosi_shapes::generate(
        rosi_shapes::ShapeKind::Demonstrator,
        &rosi_shapes::ShapeOptions::default().with_target_triangles(20_000),
    );
    let b = mesh.bounding_box().expect("the demonstrator has vertices");
    let c = b.center();
    let place = project.holder.pose * Translation3::new(-c.x, -c.y, -b.min.z);
    mesh.transform(|p| place * p, |n| place.rotation * n);
    mesh
}

/// Coverage paths of every enabled task (as the pipeline computes them).
fn demo_paths(project: &Project, world: &TriMesh) -> Vec<TaskPath> {
    let up = Vector3::z();
    let table = project.holder.pose.translation.vector.z;
    let mut warnings = Warnings::new();
    let mut so = rosi_segment::SegmentOptions {
        up,
        table_height: Some(table),
        ..Default::default()
    };
    so.angle_tolerance = project.tasks[0].angle_tolerance;
    let seg = rosi_segment::segment(world, &so, &mut warnings);
    let co = rosi_cover::CoverOptions {
        up,
        floor: Some(table),
        ..Default::default()
    };
    project
        .tasks
        .iter()
        .filter(|t| t.enabled)
        .map(|t| {
            let tool = rosi_cover::ToolParams::from_task(t);
            let r = rosi_cover::rasters(world, &seg, &tool, &co);
            rosi_cover::route(world, &r, &tool, &co, &mut warnings)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let project = Project::default();
    let world = world_part(&project);
    let paths = demo_paths(&project, &world);
    let opts = MotionOptions::default();
    let scene = rosi_collision::Scene::new(&project, &world, &Default::default())
        .expect("the default cell builds a scene");
    for (name, coll) in [
        (
            "no collisions",
            &NoCollisions as &dyn rosi_motion::CollisionCheck,
        ),
        ("scene", &scene),
    ] {
        let plan = plan_cell(&project, &paths, coll, &opts).expect("plannable");
        for (r, p) in plan.robots.iter().zip(&paths) {
            #[expect(clippy::print_stderr, reason = "figures of the benchmarked case")]
            {
                eprintln!(
                    "{name}: {}: {} path points, {} targets, {} unreachable, {} colliding, {} jumps, {:.1} s",
                    r.task,
                    p.point_count(),
                    r.target_count(),
                    r.unreachable.len(),
                    r.colliding,
                    r.jumps,
                    r.duration
                );
            }
        }
    }
    let mut g = c.benchmark_group("motion");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(1));
    g.bench_function("plan_cell_demonstrator_no_collisions", |b| {
        b.iter(|| plan_cell(black_box(&project), &paths, &NoCollisions, &opts));
    });
    g.bench_function("plan_cell_demonstrator_with_collisions", |b| {
        b.iter(|| plan_cell(black_box(&project), &paths, &scene, &opts));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
