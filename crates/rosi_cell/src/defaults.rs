//! The built-in default cell, after the original's real cell (seed report §8.2): an IRB 4400/60
//! with a spray gun (task T_ROB1, sprays first) and an IRB 2400/16 with a hot-air gun (T_ROB2,
//! dries afterwards) around a table that holds the demonstrator (table top at 800 mm).
//!
//! The original's bases stood about 2.77 m apart on opposite sides; then neither robot can reach
//! the far side of a Ø 400 mm part at stand-off (their real test painted one eighth of it), and
//! with the bases closer each robot's arm, reaching round the far side, runs into the other
//! robot waiting at home. Here the 4400 stands 1.25 m from the table centre and the 2400 1.05 m
//! from it at right angles to the first, each base turned so that its home pose
//! (`[0,0,0,0,30,0]`°) points away from the table and from the other robot: the waiting robot
//! is out of the way, and each robot reaches the whole top and sides of the demonstrator, the
//! cube, the hood and the torus with its tool at stand-off (axis 1 about +90° for the 4400,
//! −90° for the 2400) — checked by `rosi_cell::reach` and the motion tests.

use rosi_core::math::{Point3, Pose, Translation3, UnitQuaternion};
use rosi_robot::RobotModelId;

use crate::{
    pose_xyz_yaw, Holder, Placement, PrepareSettings, Process, Project, RobotSetup, Solid,
    TaskSettings, Tool, TransitionStrategy, Workpiece, WorkpieceSource,
};

/// The program name of the default project.
pub const DEFAULT_PROJECT_NAME: &str = "RoSi3D";

/// A tool frame at `tip` whose z axis is the flange z tilted by `tilt` about the flange y axis.
fn tilted_tcp(tip: Point3, tilt: f64) -> Pose {
    Pose::from_parts(
        Translation3::from(tip.coords),
        UnitQuaternion::from_euler_angles(0.0, tilt, 0.0),
    )
}

/// An automatic spray gun (about a Walther Pilot WA 600) on a right-angle bracket: the nozzle
/// 120 mm out from the flange and 120 mm to its side, spraying along the flange x axis, at right
/// angles to the flange normal — the usual mounting of paint guns, and the one that lets the
/// default cell reach the near and far sides of the part. Collision solids: the bracket along
/// the flange normal and the gun body along the spray axis from the bracket to 20 mm behind the
/// nozzle.
#[must_use]
pub fn default_spray_gun() -> Tool {
    let tilt = std::f64::consts::FRAC_PI_2;
    let tip = Point3::new(0.120, 0.0, 0.120);
    Tool {
        name: "tSprayGun".into(),
        tcp: tilted_tcp(tip, tilt),
        mass_kg: 1.5,
        cog: Point3::new(0.04, 0.0, 0.10),
        signal: "doSpray".into(),
        geometry: vec![
            Solid::Cylinder {
                from: Point3::origin(),
                to: Point3::new(0.0, 0.0, 0.12),
                radius: 0.04,
            },
            Solid::Cylinder {
                from: Point3::new(0.035, 0.0, 0.12),
                to: Point3::new(0.10, 0.0, 0.12),
                radius: 0.03,
            },
        ],
    }
}

/// A hot-air gun (about a Steinel HL 1502 S) on a right-angle bracket: the nozzle 120 mm out
/// from the flange and 160 mm to its side, blowing along the flange x axis. Collision solids:
/// the bracket along the flange normal and the gun body along the air axis from the bracket to
/// 20 mm behind the nozzle.
#[must_use]
pub fn default_dryer() -> Tool {
    let tilt = std::f64::consts::FRAC_PI_2;
    let tip = Point3::new(0.160, 0.0, 0.120);
    Tool {
        name: "tHotAirGun".into(),
        tcp: tilted_tcp(tip, tilt),
        mass_kg: 1.0,
        cog: Point3::new(0.04, 0.0, 0.11),
        signal: "doHeat".into(),
        geometry: vec![
            Solid::Cylinder {
                from: Point3::origin(),
                to: Point3::new(0.0, 0.0, 0.12),
                radius: 0.045,
            },
            Solid::Cylinder {
                from: Point3::new(0.04, 0.0, 0.12),
                to: Point3::new(0.14, 0.0, 0.12),
                radius: 0.035,
            },
        ],
    }
}

impl Default for Project {
    /// The default project: the default cell, the built-in demonstrator, default process
    /// parameters (spray: r = 50 mm, overlap 50 mm → 50 mm stroke spacing, 150 mm stand-off,
    /// 200 mm/s; dry: r = 75 mm, overlap 30 mm, 100 mm stand-off, 100 mm/s; both: 20° angle
    /// tolerance, 0.5 mm linear and arc deviation, arcs on, automatic transitions).
    fn default() -> Self {
        let deg = f64::to_radians;
        Self {
            name: DEFAULT_PROJECT_NAME.into(),
            robots: vec![
                RobotSetup {
                    task: "T_ROB1".into(),
                    model: RobotModelId::IRB4400_60,
                    // Facing −y: home points away from the table, work at axis 1 ≈ +90°.
                    base: pose_xyz_yaw(-1.25, 0.0, 0.0, deg(-90.0)),
                    tool: default_spray_gun(),
                },
                RobotSetup {
                    task: "T_ROB2".into(),
                    model: RobotModelId::IRB2400_16,
                    // Beside the table at right angles to the first robot, facing +x: home
                    // points away from the table, work at axis 1 ≈ −90°.
                    base: pose_xyz_yaw(0.0, 1.05, 0.0, 0.0),
                    tool: default_dryer(),
                },
            ],
            holder: Holder {
                name: "Table".into(),
                pose: Pose::from_parts(
                    Translation3::new(0.0, 0.0, 0.80),
                    UnitQuaternion::identity(),
                ),
                top_size: [0.30, 0.30],
                height: 0.80,
            },
            workpiece: Workpiece {
                source: WorkpieceSource::Builtin {
                    shape: "demonstrator".into(),
                    triangles: 20_000,
                },
                placement: Placement::Auto,
                only_cad_faces: None,
                skip_cad_faces: Vec::new(),
                edits: crate::MeshEdits::default(),
            },
            tasks: vec![
                TaskSettings {
                    task: "T_ROB1".into(),
                    enabled: true,
                    process: Process::Spray,
                    tool_radius: 0.050,
                    overlap: 0.050,
                    standoff: 0.150,
                    angle_tolerance: deg(20.0),
                    linear_deviation: 0.0005,
                    arc_deviation: 0.0005,
                    use_arcs: true,
                    speed: 0.200,
                    transition: TransitionStrategy::Auto,
                },
                TaskSettings {
                    task: "T_ROB2".into(),
                    enabled: true,
                    process: Process::Dry,
                    tool_radius: 0.075,
                    overlap: 0.030,
                    standoff: 0.100,
                    angle_tolerance: deg(20.0),
                    linear_deviation: 0.0005,
                    arc_deviation: 0.0005,
                    use_arcs: true,
                    speed: 0.100,
                    transition: TransitionStrategy::Auto,
                },
            ],
            prepare: PrepareSettings::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rosi_core::math::Vector3;

    #[test]
    fn default_project_is_valid() {
        Project::default().validate().unwrap();
    }

    #[test]
    fn tool_z_is_the_flange_x_axis() {
        for t in [default_spray_gun(), default_dryer()] {
            let z = t.tcp.rotation * Vector3::z();
            assert!((z - Vector3::x()).norm() < 1e-12, "{z:?}");
        }
    }

    #[test]
    fn spacing_follows_the_rule() {
        let p = Project::default();
        assert!((p.tasks[0].stroke_spacing() - 0.05).abs() < 1e-12);
    }

    #[test]
    fn invalid_speed_is_named() {
        let mut p = Project::default();
        p.tasks[1].speed = 8.0;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("tasks[1].speed_mm_s"), "{e}");
    }
}
