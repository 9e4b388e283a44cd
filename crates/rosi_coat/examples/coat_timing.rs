//! Times the coating simulation of the demonstrator (20 000 triangles) under the default spray
//! task's ring raster and prints the figures: `cargo run --release -p rosi_coat --example
//! coat_timing [TRIANGLES]`.
#![expect(clippy::print_stderr, reason = "an example that reports timings")]

use std::time::Instant;

use rosi_coat::demo::demonstrator_rings;
use rosi_coat::{
    coating_metrics, paintable_faces, simulate, MetricsOptions, Scene, SimulationOptions, SprayGun,
};
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

/// Process CPU time (user + system) in seconds, from `/proc/self/stat` (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command name in parentheses; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |x| x.1);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0)
        + f.get(12).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    ticks / 100.0
}

fn main() {
    let tris: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let project = rosi_cell::Project::default();
    let task = &project.tasks[0];
    let mesh = generate(
        ShapeKind::Demonstrator,
        &ShapeOptions::default().with_target_triangles(tris),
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
    for occlusion in [false, true] {
        let opts = SimulationOptions {
            occlusion,
            ..SimulationOptions::default()
        };
        let t0 = Instant::now();
        let scene = Scene::new(&mesh, gun.footprint.scale(), &opts);
        let t1 = Instant::now();
        let c1 = cpu_seconds();
        let field = simulate(&scene, &gun.source(), &[&traj], &opts).expect("valid");
        let t2 = Instant::now();
        let c2 = cpu_seconds();
        let m = coating_metrics(
            &mesh,
            &scene.samples,
            &field,
            &paintable_faces(&mesh, 0.5),
            gun.solids_rate() * field.on_time,
            &MetricsOptions {
                target: Some(gun.nominal_film(task.speed, task.stroke_spacing())),
                ..MetricsOptions::default()
            },
        );
        let t3 = Instant::now();
        eprintln!(
            "occlusion {occlusion}: {} faces, {} samples, {} sub-steps; scene {:.3} s, film {:.3} s wall / {:.2} s CPU, metrics {:.3} s; coverage {:.2} %, mean {:.1} µm, CV {:.1} %",
            mesh.face_count(),
            scene.samples.len(),
            field.substeps,
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            c2 - c1,
            (t3 - t2).as_secs_f64(),
            100.0 * m.film.coverage,
            m.film.mean * 1e6,
            100.0 * m.film.cv
        );
    }
}
