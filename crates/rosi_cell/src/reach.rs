//! Kinematic reach of the paintable surface: for sample points of the workpiece, can each robot
//! place its TCP at the task's stand-off with the tool axis along the inverted surface normal,
//! for some rotation about the tool axis, inside its joint limits? Collisions are not checked
//! here (that is the motion stage's job); this answers "is the cell laid out right?".

use rosi_core::math::{Point3, Pose, Rotation3, UnitQuaternion, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_robot::{IkOptions, RobotModel};
use serde::{Deserialize, Serialize};

use crate::Project;

/// Options of [`reach_check`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReachOptions {
    /// Faces whose normal points down more than this (z component below `-min_up`… i.e. the
    /// underside resting on the holder) are not paintable. Default 0.5 (60° from straight down).
    pub down_cutoff: f64,
    /// Rotations about the tool axis tried per point. Default 24 (15° steps).
    pub rotations: usize,
    /// At most this many sample faces (spread evenly over the face list). Default 2000.
    pub max_samples: usize,
}

impl Default for ReachOptions {
    fn default() -> Self {
        Self {
            down_cutoff: 0.5,
            rotations: 24,
            max_samples: 2000,
        }
    }
}

/// Reach of one robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotReach {
    /// The task.
    pub task: String,
    /// Sample points tried.
    pub samples: usize,
    /// Sample points reachable.
    pub reachable: usize,
    /// Area-weighted fraction of the paintable surface that is reachable (0–1).
    pub area_fraction: f64,
    /// Up to ten unreachable sample points (world frame, m).
    pub unreachable_examples: Vec<Point3>,
}

/// A TCP frame at `p` whose z axis is `z` (unit), rotated by `angle` about it.
#[must_use]
pub fn frame_along(p: &Point3, z: &Vector3, angle: f64) -> Pose {
    // Any x perpendicular to z, chosen deterministically.
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x0 = (helper - z * helper.dot(z))
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::x);
    let y0 = z.cross(&x0);
    let r = Rotation3::from_basis_unchecked(&[x0, y0, *z])
        * Rotation3::from_axis_angle(&Vector3::z_axis(), angle);
    Pose::from_parts(p.coords.into(), UnitQuaternion::from_rotation_matrix(&r))
}

/// The reach of every enabled task's robot over `world` (the workpiece in the world frame).
#[must_use]
pub fn reach_check(project: &Project, world: &TriMesh, opts: &ReachOptions) -> Vec<RobotReach> {
    let normals = world.face_normals();
    let paintable: Vec<usize> = (0..world.face_count())
        .filter(|&f| normals[f].z > -opts.down_cutoff && normals[f].norm() > 0.5)
        .collect();
    let step = paintable.len().div_ceil(opts.max_samples.max(1)).max(1);
    let samples: Vec<usize> = paintable.iter().copied().step_by(step).collect();
    let ik = IkOptions::default();
    let mut out = Vec::new();
    for t in project.tasks.iter().filter(|t| t.enabled) {
        let Some(robot) = project.robot(&t.task) else {
            continue;
        };
        let model = RobotModel::from_id(robot.model);
        let (mut ok, mut area_ok, mut area_all) = (0, 0.0, 0.0);
        let mut bad = Vec::new();
        for &f in &samples {
            let fid = rosi_core::FaceId::from_idx(f);
            let c = world.face_centroid(fid);
            let n = normals[f];
            let a = world.face_area(fid);
            area_all += a;
            let tcp_pos = c + n * t.standoff;
            let z = -n;
            let reachable = (0..opts.rotations.max(1)).any(|k| {
                let ang = std::f64::consts::TAU * k as f64 / opts.rotations.max(1) as f64;
                let tcp = frame_along(&tcp_pos, &z, ang);
                model
                    .inverse_world(&robot.base, &tcp, &robot.tool.tcp, &ik)
                    .is_ok_and(|s| !s.is_empty())
            });
            if reachable {
                ok += 1;
                area_ok += a;
            } else if bad.len() < 10 {
                bad.push(c);
            }
        }
        out.push(RobotReach {
            task: t.task.clone(),
            samples: samples.len(),
            reachable: ok,
            area_fraction: if area_all > 0.0 {
                area_ok / area_all
            } else {
                1.0
            },
            unreachable_examples: bad,
        });
    }
    out
}
