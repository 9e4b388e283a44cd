//! Probe of one linear move of an output folder: every configuration at its two ends (all free
//! rotations about tool z, every IK solution), which are free, and which straight moves
//! between them are free. A developer tool for colliding strokes.
//!
//! `cargo run --release -p rosi_job --example motion_probe -- OUT_DIR TASK MOVE_INDEX [SUBS]`
//! (`PROBE_SCAN=1`: also the free configurations at the middle of the move by elevation of the
//! spray direction and stand-off)
#![allow(
    clippy::print_stdout,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "a developer tool"
)]

use std::path::Path;

use rosi_collision::{RobotIndex, Scene};
use rosi_core::math::{Pose, Translation3, UnitQuaternion, Vector3};
use rosi_robot::{IkOptions, Joints, RobotModel};

fn pose_of(m: &serde_json::Value) -> Pose {
    let p: Vec<f64> = m["pos_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() / 1e3)
        .collect();
    let q: Vec<f64> = m["quat"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    Pose::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3])),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let out = Path::new(&args[1]);
    let task = &args[2];
    let k: usize = args[3].parse().unwrap();
    let project = rosi_io::project::load(&out.join("project.toml")).expect("project.toml");
    let world = rosi_io::mesh::read_mesh_path(
        out.join("workpiece.stl"),
        &rosi_io::mesh::ReadOptions::default(),
    )
    .expect("workpiece.stl");
    let scene = Scene::new(&project, &world, &Default::default()).expect("scene");
    let motion: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(task).join("motion.json")).unwrap())
            .unwrap();
    let robot = project.robots.iter().position(|r| r.task == *task).unwrap();
    let setup = &project.robots[robot];
    let model = RobotModel::from_id(setup.model);
    let wobj = pose_of(&motion["wobj"]);
    let moves = motion["moves"].as_array().unwrap();
    let a = wobj * pose_of(&moves[k - 1]);
    let b = wobj * pose_of(&moves[k]);
    println!(
        "move {k}: {} {} from {:?} to {:?}",
        moves[k]["kind"],
        moves[k]["purpose"],
        moves[k - 1]["pos_mm"],
        moves[k]["pos_mm"]
    );
    let ri = RobotIndex(robot as u8);
    let ik = |tcp: &Pose| -> Vec<Joints> {
        let tool0 = setup.base.inverse() * tcp * setup.tool.tcp.inverse();
        model
            .inverse_with(&tool0, &IkOptions::default())
            .map(|s| s.iter().map(|x| x.joints).collect())
            .unwrap_or_default()
    };
    let spin = |f: &Pose, ang: f64| f * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), ang);
    let steps = 24;
    let mut free_a = Vec::new();
    let mut free_b = Vec::new();
    for s in 0..steps {
        let ang = std::f64::consts::TAU * f64::from(s) / f64::from(steps);
        for (f, list, name) in [(&a, &mut free_a, "start"), (&b, &mut free_b, "end")] {
            for j in ik(&spin(f, ang)) {
                let c = scene.check_path(ri, std::slice::from_ref(&j));
                if c.is_free() {
                    list.push((ang, j));
                } else if s % 6 == 0 {
                    println!(
                        "  {name} {:4.0}° {:?}: {:?}",
                        ang.to_degrees(),
                        j.0.map(|x| x.to_degrees().round()),
                        c.fault
                    );
                }
            }
        }
    }
    println!("free: start {}, end {}", free_a.len(), free_b.len());
    for (name, f, list) in [("start", &a, &free_a), ("end", &b, &free_b)] {
        for (ang, j) in list {
            let x = spin(f, *ang) * Vector3::x();
            println!(
                "  free {name} {:4.0}° tool x {:+.2} {:+.2} {:+.2}: {:?}",
                ang.to_degrees(),
                x.x,
                x.y,
                x.z,
                j.0.map(|x| x.to_degrees().round())
            );
        }
    }
    let n = 60;
    let mut ok = 0;
    for (aa, ja) in &free_a {
        for (ab, jb) in &free_b {
            if model.confdata(ja).cfx != model.confdata(jb).cfx {
                continue;
            }
            // Straight line, orientation slerp, nearest IK.
            let pa = spin(&a, *aa);
            let pb = spin(&b, *ab);
            let mut prev = *ja;
            let mut samples = vec![*ja];
            let mut jumped = false;
            for i in 1..=n {
                let t = f64::from(i) / f64::from(n);
                let p = Pose::from_parts(
                    Translation3::from(pa.translation.vector.lerp(&pb.translation.vector, t)),
                    pa.rotation.slerp(&pb.rotation, t),
                );
                let best = ik(&p).into_iter().min_by(|x, y| {
                    x.max_abs_diff(&prev)
                        .partial_cmp(&y.max_abs_diff(&prev))
                        .unwrap()
                });
                match best {
                    Some(j) if j.max_abs_diff(&prev) < 10f64.to_radians() => {
                        prev = j;
                        samples.push(j);
                    }
                    _ => {
                        jumped = true;
                        break;
                    }
                }
            }
            if jumped || prev.max_abs_diff(jb) > 1e-3 {
                continue;
            }
            let c = scene.check_path(ri, &samples);
            if c.is_free() {
                ok += 1;
                if ok <= 5 {
                    println!(
                        "  free line {:4.0}° → {:4.0}°: {:?} → {:?}",
                        aa.to_degrees(),
                        ab.to_degrees(),
                        ja.0.map(|x| x.to_degrees().round()),
                        jb.0.map(|x| x.to_degrees().round())
                    );
                }
            } else if ok == 0 {
                println!(
                    "  line {:4.0}° → {:4.0}° {:?}: {:?}",
                    aa.to_degrees(),
                    ab.to_degrees(),
                    ja.0.map(|x| x.to_degrees().round()),
                    c.fault
                );
            }
        }
    }
    println!("free straight moves: {ok}");
    // A chain through sub-rungs: can the free rotation vary along the line?
    let subs: usize = args.get(4).map_or(8, |v| v.parse().unwrap());
    let frame_at = |t: f64, ang: f64| {
        spin(
            &Pose::from_parts(
                Translation3::from(a.translation.vector.lerp(&b.translation.vector, t)),
                a.rotation.slerp(&b.rotation, t),
            ),
            ang,
        )
    };
    let nodes: Vec<Vec<(f64, Joints)>> = (0..=subs)
        .map(|i| {
            let t = i as f64 / subs as f64;
            let mut v = Vec::new();
            for s in 0..steps {
                let ang = std::f64::consts::TAU * f64::from(s) / f64::from(steps);
                for j in ik(&frame_at(t, ang)) {
                    if scene.check_path(ri, std::slice::from_ref(&j)).is_free() {
                        v.push((ang, j));
                    }
                }
            }
            v
        })
        .collect();
    println!(
        "free per sub-rung: {:?}",
        nodes.iter().map(Vec::len).collect::<Vec<_>>()
    );
    let line_free = |t0: f64, a0: f64, j0: &Joints, t1: f64, a1: f64, j1: &Joints| -> bool {
        let pa = frame_at(t0, a0);
        let pb = frame_at(t1, a1);
        let mut prev = *j0;
        let mut samples = vec![*j0];
        for i in 1..=20 {
            let t = f64::from(i) / 20.0;
            let p = Pose::from_parts(
                Translation3::from(pa.translation.vector.lerp(&pb.translation.vector, t)),
                pa.rotation.slerp(&pb.rotation, t),
            );
            let Some(j) = ik(&p).into_iter().min_by(|x, y| {
                x.max_abs_diff(&prev)
                    .partial_cmp(&y.max_abs_diff(&prev))
                    .unwrap()
            }) else {
                return false;
            };
            if j.max_abs_diff(&prev) > 10f64.to_radians() {
                return false;
            }
            prev = j;
            samples.push(j);
        }
        prev.max_abs_diff(j1) < 1e-3 && scene.check_path(ri, &samples).is_free()
    };
    // Tilts about the aim point (stand-off 150 mm ahead) at the middle of the line.
    for tilt in [0.0f64, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0] {
        let mut line = String::new();
        for az in 0..8 {
            let azr = std::f64::consts::TAU * f64::from(az) / 8.0;
            let axis = nalgebra::Unit::new_normalize(Vector3::new(azr.cos(), azr.sin(), 0.0));
            let about = Translation3::new(0.0, 0.0, 0.15);
            let mut n = 0;
            for s in 0..steps {
                let ang = std::f64::consts::TAU * f64::from(s) / f64::from(steps);
                let f = frame_at(0.5, 0.0)
                    * about
                    * UnitQuaternion::from_axis_angle(&axis, tilt.to_radians())
                    * about.inverse();
                for j in ik(&spin(&f, ang)) {
                    if scene.check_path(ri, std::slice::from_ref(&j)).is_free() {
                        n += 1;
                    }
                }
            }
            let d = (frame_at(0.5, 0.0)
                * about
                * UnitQuaternion::from_axis_angle(&axis, tilt.to_radians()))
                * Vector3::z();
            line += &format!(" [{:+.2} {:+.2} {:+.2}]:{n}", d.x, d.y, d.z);
        }
        println!("tilt {tilt:2.0}:{line}");
    }
    // Elevation × stand-off scan at the middle of the line: the spray direction turned
    // about the horizontal axis across the move (towards pointing down), the TCP at the
    // stand-off from the aim point.
    if std::env::var_os("PROBE_SCAN").is_some() {
        let mid = frame_at(0.5, 0.0);
        let aim = mid.translation.vector + 0.15 * (mid.rotation * Vector3::z());
        let along = (b.translation.vector - a.translation.vector)
            .try_normalize(1e-12)
            .unwrap();
        let horiz = Vector3::new(along.x, along.y, 0.0)
            .try_normalize(1e-12)
            .unwrap();
        let d0 = mid.rotation * Vector3::z();
        let flat = (d0 - horiz * d0.dot(&horiz)).try_normalize(1e-12).unwrap();
        let level = Vector3::new(flat.x, flat.y, 0.0)
            .try_normalize(1e-12)
            .unwrap();
        for standoff in [0.12f64, 0.15, 0.18, 0.21, 0.25, 0.3] {
            let mut line = String::new();
            for e in (0..=80).step_by(10) {
                let er = f64::from(e).to_radians();
                let dir = level * er.cos() - Vector3::z() * er.sin();
                let tcp = aim - standoff * dir;
                let rot = UnitQuaternion::rotation_between(&Vector3::z(), &dir).unwrap();
                let f = Pose::from_parts(Translation3::from(tcp), rot);
                let mut n = 0;
                for s in 0..steps {
                    let ang = std::f64::consts::TAU * f64::from(s) / f64::from(steps);
                    for j in ik(&spin(&f, ang)) {
                        if scene.check_path(ri, std::slice::from_ref(&j)).is_free() {
                            n += 1;
                        }
                    }
                }
                line += &format!(" {e:2}°:{n:3}");
            }
            println!("stand-off {:3.0} mm:{line}", standoff * 1e3);
        }
    }
    let mut reach: Vec<bool> = vec![true; nodes[0].len()];
    for i in 1..=subs {
        let (t0, t1) = ((i - 1) as f64 / subs as f64, i as f64 / subs as f64);
        let next: Vec<bool> = nodes[i]
            .iter()
            .map(|(a1, j1)| {
                nodes[i - 1].iter().zip(&reach).any(|((a0, j0), &r)| {
                    r && model.confdata(j0).cfx == model.confdata(j1).cfx
                        && line_free(t0, *a0, j0, t1, *a1, j1)
                })
            })
            .collect();
        println!(
            "  sub-rung {i}: {} of {} reachable",
            next.iter().filter(|&&x| x).count(),
            next.len()
        );
        reach = next;
    }
}
