//! Full-pose collision checks of the default cell: one robot (all links grown by the 50 mm link
//! margin, the tool solids and the nozzle sphere) against the demonstrator (20 000 triangles,
//! placed on the table), the table, the floor, the other robot at home and itself, 10 mm
//! clearance. Seeded random joint vectors inside the axis and coupled limits; `check_poses`
//! (rayon over the batch) and a single-thread loop. "free" are the poses of the same set that
//! are collision-free, which do every test (no early exit) — the planner's common case.
#![expect(
    missing_docs,
    reason = "criterion_main! generates an undocumented main"
)]
#![expect(clippy::print_stderr, reason = "the bench prints its pose set")]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rosi_cell::Project;
use rosi_collision::{CollisionOptions, RobotIndex, Scene};
use rosi_core::math::{Pose, Translation3};
use rosi_core::mesh::TriMesh;
use rosi_robot::Joints;
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

const POSES: usize = 20_000;

/// The demonstrator on the table of `project` (the `Placement::Auto` rule), world frame.
fn placed_demonstrator(project: &Project, triangles: usize) -> TriMesh {
    let mut mesh = generate(
        ShapeKind::Demonstrator,
        &ShapeOptions::default().with_target_triangles(triangles),
    );
    let b = mesh.bounding_box().expect("the demonstrator is not empty");
    let c = b.center();
    let pose: Pose = project.holder.pose * Translation3::new(-c.x, -c.y, -b.min.z);
    mesh.transform(|p| pose * p, |n| pose.rotation * n);
    mesh
}

/// Seeded random joints inside the axis and coupled limits of robot `r`.
fn random_joints(scene: &Scene, r: RobotIndex, n: usize, seed: u64) -> Vec<Joints> {
    let mut state = seed;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let m = scene.robot_model(r);
    let l = *m.joint_limits();
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let q = Joints(std::array::from_fn(|i| l[i].min + next() * l[i].width()));
        if m.within_limits(&q, 0.0) {
            out.push(q);
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let project = Project::default();
    let mesh = placed_demonstrator(&project, 20_000);
    let t = std::time::Instant::now();
    let scene =
        Scene::new(&project, &mesh, &CollisionOptions::default()).expect("the default cell builds");
    eprintln!("scene built in {:.3} s", t.elapsed().as_secs_f64());
    let mut g = c.benchmark_group("collision");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for r in 0..2u8 {
        let ri = RobotIndex(r);
        let name = scene.robot_model(ri).id().as_str();
        let random = random_joints(&scene, ri, POSES, 0x9E37_79B9_7F4A_7C15 + u64::from(r));
        let free: Vec<Joints> = random
            .iter()
            .zip(scene.check_poses(ri, &random))
            .filter(|(_, c)| c.is_free())
            .map(|(j, _)| *j)
            .collect();
        eprintln!(
            "{name}: {} of {} random poses are free ({} triangles)",
            free.len(),
            random.len(),
            mesh.face_count()
        );
        for (set, poses) in [("random", &random), ("free", &free)] {
            g.throughput(Throughput::Elements(poses.len() as u64));
            g.bench_with_input(
                BenchmarkId::new(format!("check_poses/{set}"), name),
                poses,
                |b, p| b.iter(|| black_box(scene.check_poses(ri, black_box(p)))),
            );
            g.bench_with_input(
                BenchmarkId::new(format!("check_pose_1thread/{set}"), name),
                poses,
                |b, p| {
                    b.iter(|| {
                        p.iter()
                            .filter(|j| scene.check_pose(ri, black_box(j)).is_free())
                            .count()
                    });
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
