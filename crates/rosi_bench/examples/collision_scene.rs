//! Export the collision scene of the default cell (demonstrator on the table) and seeded random
//! poses of one robot as JSON for `benches/compare/collision.py` (FCL), and time
//! `rosi_collision` on the same poses.
//!
//! `cargo run --release -p rosi_bench --example collision_scene -- OUT.json [POSES] [TRIANGLES] [ROBOT]`
//!
//! Every pose carries the world shapes of the robot's bodies (so the other side needs no
//! kinematics) and our answer. The timing line printed last is ours, for the same poses,
//! including the forward kinematics the other side is given for free.
#![expect(clippy::print_stderr, reason = "a command-line example")]

use std::fmt::Write as _;
use std::io::Write as _;
use std::time::Instant;

use rosi_cell::Project;
use rosi_collision::{BodyShape, CollisionOptions, Obstacle, RobotIndex, Scene};
use rosi_core::math::{Pose, Translation3};
use rosi_core::mesh::TriMesh;
use rosi_robot::Joints;
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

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

fn shape_json(s: &BodyShape) -> String {
    match s {
        BodyShape::Capsule { a, b, radius } => format!(
            "{{\"kind\":\"capsule\",\"a\":[{},{},{}],\"b\":[{},{},{}],\"r\":{}}}",
            a.x, a.y, a.z, b.x, b.y, b.z, radius
        ),
        BodyShape::Box {
            center,
            half_extents: h,
        } => {
            let t = center.translation.vector;
            let q = center.rotation.quaternion();
            format!(
                "{{\"kind\":\"box\",\"t\":[{},{},{}],\"q_wxyz\":[{},{},{},{}],\"half\":[{},{},{}]}}",
                t.x, t.y, t.z, q.w, q.i, q.j, q.k, h.x, h.y, h.z
            )
        }
        _ => "null".into(),
    }
}

fn obstacle_name(o: Option<Obstacle>) -> &'static str {
    match o {
        None => "free",
        Some(Obstacle::Workpiece) => "workpiece",
        Some(Obstacle::Table) => "table",
        Some(Obstacle::Floor) => "floor",
        Some(Obstacle::SelfCollision(_)) => "self",
        Some(Obstacle::OtherRobot { .. }) => "robot",
        Some(_) => "other",
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args
        .get(1)
        .ok_or("usage: collision_scene OUT.json [POSES] [TRIANGLES] [ROBOT]")?;
    let n: usize = args.get(2).map_or(Ok(5000), |s| s.parse())?;
    let triangles: usize = args.get(3).map_or(Ok(20_000), |s| s.parse())?;
    let r: u8 = args.get(4).map_or(Ok(0), |s| s.parse())?;
    let project = Project::default();
    let mesh = placed_demonstrator(&project, triangles);
    let opts = CollisionOptions::default();
    let scene = Scene::new(&project, &mesh, &opts)?;
    let ri = RobotIndex(r);
    if ri.get() >= scene.robot_count() {
        return Err(format!("robot {r} is not in the cell").into());
    }
    let poses = random_joints(&scene, ri, n, 0x9E37_79B9_7F4A_7C15 + u64::from(r));

    // Our timing on the same poses: median of 7 runs, batch (all cores) and one thread.
    let mut batch = Vec::new();
    let mut single = Vec::new();
    let mut answers = Vec::new();
    for _ in 0..7 {
        let t = Instant::now();
        answers = scene.check_poses(ri, &poses);
        batch.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let free = poses
            .iter()
            .filter(|j| scene.check_pose(ri, j).is_free())
            .count();
        single.push(t.elapsed().as_secs_f64());
        std::hint::black_box(free);
    }
    batch.sort_by(f64::total_cmp);
    single.sort_by(f64::total_cmp);

    let mut s = String::new();
    write!(
        s,
        "{{\"clearance\":{},\"floor_z\":{},\"part\":{{\"vertices\":[",
        opts.clearance_m,
        opts.floor_z_m.unwrap_or(f64::NAN)
    )?;
    for (i, p) in mesh.positions().iter().enumerate() {
        let sep = if i == 0 { "" } else { "," };
        write!(s, "{sep}[{},{},{}]", p.x, p.y, p.z)?;
    }
    s.push_str("],\"triangles\":[");
    for (i, f) in mesh.faces().iter().enumerate() {
        let sep = if i == 0 { "" } else { "," };
        write!(s, "{sep}[{},{},{}]", f[0].0, f[1].0, f[2].0)?;
    }
    s.push_str("]},\"table\":");
    s.push_str(
        &scene
            .table_shape()
            .map_or("null".into(), |t| shape_json(&t)),
    );
    s.push_str(",\"other_robot\":[");
    let other = (0..scene.robot_count()).find(|i| *i != ri.get());
    if let Some(o) = other {
        let oi = RobotIndex(u8::try_from(o)?);
        let home = scene.robot_model(oi).home();
        let bodies: Vec<String> = scene
            .placed_bodies(oi, &home)
            .iter()
            .filter(|b| b.body != rosi_collision::Body::Nozzle)
            .map(|b| shape_json(&b.shape))
            .collect();
        s.push_str(&bodies.join(","));
    }
    s.push_str("],\"self_pairs\":[");
    let pairs: Vec<String> = scene
        .self_pairs(ri)
        .iter()
        .map(|(a, b)| format!("[{a},{b}]"))
        .collect();
    s.push_str(&pairs.join(","));
    s.push_str("],\"poses\":[");
    for (i, (j, a)) in poses.iter().zip(&answers).enumerate() {
        let sep = if i == 0 { "" } else { "," };
        let bodies = scene.placed_bodies(ri, j);
        let shapes: Vec<String> = bodies
            .iter()
            .map(|b| {
                let kind = match b.body {
                    rosi_collision::Body::Nozzle => "nozzle",
                    _ if b.floor_checked => "moving",
                    _ => "grounded",
                };
                format!("{{\"role\":\"{kind}\",\"shape\":{}}}", shape_json(&b.shape))
            })
            .collect();
        write!(
            s,
            "{sep}{{\"joints\":[{}],\"ours\":\"{}\",\"bodies\":[{}]}}",
            j.0.map(|v| v.to_string()).join(","),
            obstacle_name(a.collision.map(|c| c.obstacle)),
            shapes.join(",")
        )?;
    }
    s.push_str("]}\n");
    std::fs::File::create(out)?.write_all(s.as_bytes())?;
    let free = answers.iter().filter(|a| a.is_free()).count();
    eprintln!(
        "rosi_collision {}: {n} poses ({free} free), {} triangles; check_poses (rayon, {} threads) median {:.0} poses/s; check_pose 1 thread median {:.0} poses/s",
        scene.robot_model(ri).id().as_str(),
        mesh.face_count(),
        std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
        n as f64 / batch[batch.len() / 2],
        n as f64 / single[single.len() / 2],
    );
    Ok(())
}
