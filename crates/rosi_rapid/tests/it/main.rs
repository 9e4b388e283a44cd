//! Integration tests of the RAPID export.
#![allow(clippy::unwrap_used, clippy::print_stderr, reason = "tests")]

use std::path::{Path, PathBuf};
use std::process::Command;

use rosi_cell::Project;
use rosi_core::math::{Point3, Pose, Translation3, UnitQuaternion, Vector3};
use rosi_core::path::{PathPoint, PathSegment, SegmentKind, TaskPath};
use rosi_motion::testing::raster_demonstrator;
use rosi_motion::{plan_cell, CellPlan, MotionOptions, NoCollisions};
use rosi_rapid::{export, read_motion_file, write_folder, MotionFile, RapidFile, RapidOptions};
use rosi_robot::{Joints, RobotModel, RobotModelId};

fn wobj() -> Pose {
    Pose::from_parts(
        Translation3::new(0.0, 0.0, 0.80),
        UnitQuaternion::identity(),
    )
}

fn demo_plan(project: &Project) -> CellPlan {
    let paths: Vec<TaskPath> = project
        .tasks
        .iter()
        .map(|t| raster_demonstrator(&t.task, t.standoff, t.stroke_spacing(), 0.005, t.speed))
        .collect();
    plan_cell(project, &paths, &NoCollisions, &MotionOptions::default()).unwrap()
}

/// A small case: one straight stroke and one arc per robot.
fn small_plan(project: &Project) -> CellPlan {
    let pt = |x: f64, y: f64, z: f64| PathPoint {
        tcp: Point3::new(x, y, z),
        dir: -Vector3::z(),
        surface: Point3::new(x, y, 0.835),
        on_part: true,
    };
    let path = |task: &str, h: f64| TaskPath {
        task: task.into(),
        standoff: h,
        speed: 0.2,
        tool_radius: 0.05,
        segments: vec![
            PathSegment {
                kind: SegmentKind::Stroke,
                patch: None,
                tool_on: true,
                points: (0..=10)
                    .map(|i| pt(-0.1 + 0.02 * f64::from(i), -0.05, 0.835 + h))
                    .collect(),
                speed_scale: 1.0,
            },
            PathSegment {
                kind: SegmentKind::Stroke,
                patch: None,
                tool_on: true,
                points: (0..=12)
                    .map(|i| {
                        let a = f64::from(i) * 15f64.to_radians();
                        pt(0.1 * a.cos(), 0.05 + 0.1 * a.sin(), 0.835 + h)
                    })
                    .collect(),
                speed_scale: 1.0,
            },
        ],
    };
    let paths = [path("T_ROB1", 0.15), path("T_ROB2", 0.10)];
    plan_cell(project, &paths, &NoCollisions, &MotionOptions::default()).unwrap()
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/small")
}

#[test]
fn small_case_matches_the_golden_files() {
    let project = Project::default();
    let files = export(
        &project,
        &small_plan(&project),
        &wobj(),
        &RapidOptions::default(),
    )
    .unwrap();
    let dir = golden_dir();
    if std::env::var_os("ROSI_UPDATE_GOLDEN").is_some() {
        let _ = std::fs::remove_dir_all(&dir);
        write_folder(&dir, &files).unwrap();
    }
    let mut expected: Vec<String> = Vec::new();
    for task in ["T_ROB1", "T_ROB2"] {
        for e in std::fs::read_dir(dir.join(task)).unwrap() {
            expected.push(format!(
                "{task}/{}",
                e.unwrap().file_name().to_string_lossy()
            ));
        }
    }
    expected.sort();
    let mut got: Vec<String> = files.iter().map(|f| f.path.clone()).collect();
    got.sort();
    assert_eq!(
        got, expected,
        "file list (ROSI_UPDATE_GOLDEN=1 to regenerate)"
    );
    for f in &files {
        let want = std::fs::read_to_string(dir.join(&f.path)).unwrap();
        assert!(
            want == f.text,
            "{} differs from the golden file (ROSI_UPDATE_GOLDEN=1 to regenerate)",
            f.path
        );
    }
    // The small case uses an arc, triggers and both sync points.
    let main1 = &files
        .iter()
        .find(|f| f.path == "T_ROB1/RoSi3D_T_ROB1_P1.mod")
        .unwrap()
        .text;
    assert!(
        main1.contains("TriggC ") || main1.contains("MoveC "),
        "{main1}"
    );
    assert!(main1.contains("TriggL "));
}

fn text_rules(f: &RapidFile) {
    if !f.path.ends_with(".mod") {
        return;
    }
    assert!(f.text.starts_with("MODULE "), "{}", f.path);
    assert!(f.text.ends_with("ENDMODULE\r\n"), "{}", f.path);
    assert!(f.text.is_ascii());
    assert!(!f.text.contains("\r\r\n"));
    assert!(!f.text.contains('\t'));
    let lines: Vec<&str> = f.text.split("\r\n").collect();
    assert!(lines.len() - 1 <= 5000, "{}: {} lines", f.path, lines.len());
    for l in &lines {
        assert!(!l.ends_with(' '), "{}: trailing space: {l:?}", f.path);
        assert!(l.len() <= 250, "{}: long line", f.path);
    }
}

#[test]
fn demo_export_follows_the_text_rules_and_syncs_match() {
    let project = Project::default();
    let files = export(
        &project,
        &demo_plan(&project),
        &wobj(),
        &RapidOptions::default(),
    )
    .unwrap();
    for f in &files {
        text_rules(f);
    }
    let syncs = |task: &str| -> Vec<String> {
        let main = &files
            .iter()
            .find(|f| f.path == format!("{task}/RoSi3D_{task}.mod"))
            .unwrap()
            .text;
        main.lines()
            .filter(|l| l.trim_start().starts_with("WaitSyncTask"))
            .map(|l| {
                l.replace("WaitSyncTask", "")
                    .replace("\\InPos,", "")
                    .trim()
                    .to_owned()
            })
            .collect()
    };
    let (a, b) = (syncs("T_ROB1"), syncs("T_ROB2"));
    assert_eq!(a, b);
    assert_eq!(a.len(), 3);
    // Same work object and task list in both tasks.
    let decl = |task: &str, what: &str| -> String {
        let main = &files
            .iter()
            .find(|f| f.path == format!("{task}/RoSi3D_{task}.mod"))
            .unwrap()
            .text;
        main.lines().find(|l| l.contains(what)).unwrap().to_owned()
    };
    assert_eq!(
        decl("T_ROB1", "PERS wobjdata"),
        decl("T_ROB2", "PERS wobjdata")
    );
    assert_eq!(decl("T_ROB1", "PERS tasks"), decl("T_ROB2", "PERS tasks"));
    assert!(decl("T_ROB1", "TASK PERS tooldata").contains("[1.5,"));
}

#[test]
fn modules_are_split_below_the_line_limit() {
    let project = Project::default();
    let opts = RapidOptions {
        max_lines: 40,
        ..RapidOptions::default()
    };
    let files = export(&project, &demo_plan(&project), &wobj(), &opts).unwrap();
    let parts: Vec<&RapidFile> = files
        .iter()
        .filter(|f| f.path.starts_with("T_ROB1/RoSi3D_T_ROB1_P"))
        .collect();
    assert!(parts.len() > 2, "{}", parts.len());
    for f in &parts {
        assert!(f.text.split("\r\n").count() - 1 <= 40, "{}", f.path);
    }
    let main = &files
        .iter()
        .find(|f| f.path == "T_ROB1/RoSi3D_T_ROB1.mod")
        .unwrap()
        .text;
    for k in 1..=parts.len() {
        assert!(main.contains(&format!("    Path{k};\r\n")));
    }
    let pgf = &files
        .iter()
        .find(|f| f.path == "T_ROB1/RoSi3D_T_ROB1.pgf")
        .unwrap()
        .text;
    assert_eq!(pgf.matches("<Module>").count(), parts.len() + 1);
}

fn pose_of(p: &rosi_rapid::PoseMm) -> Pose {
    let q = nalgebra::Quaternion::new(p.quat[0], p.quat[1], p.quat[2], p.quat[3]);
    Pose::from_parts(
        Translation3::new(p.pos_mm[0] * 1e-3, p.pos_mm[1] * 1e-3, p.pos_mm[2] * 1e-3),
        UnitQuaternion::from_quaternion(q),
    )
}

/// FK of every joint vector of the motion file reproduces its target (0.1 mm, 0.05°), using
/// only what the file holds.
fn check_fk(mf: &MotionFile) -> usize {
    let model = RobotModel::from_id(mf.model.parse::<RobotModelId>().unwrap());
    let base = pose_of(&mf.base_world);
    let tool = pose_of(&mf.tool.pose);
    let wobj = pose_of(&mf.wobj.pose);
    let mut n = 0;
    let mut check = |joints: &[f64; 6], pos: &[f64; 3], quat: &[f64; 4]| {
        let j = Joints::from_degrees(*joints);
        assert!(model.within_limits(&j, 1e-6));
        let fk = wobj.inverse() * model.forward_world(&base, &j, &tool);
        let want = pose_of(&rosi_rapid::PoseMm {
            pos_mm: *pos,
            quat: *quat,
        });
        let d = (fk.translation.vector - want.translation.vector).norm() * 1e3;
        let a = fk.rotation.angle_to(&want.rotation).to_degrees();
        assert!(d < 0.1 && a < 0.05, "{}: {d} mm {a}°", mf.task);
        assert!((quat.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-5);
        assert!(quat[0] >= 0.0);
        n += 1;
    };
    for m in &mf.moves {
        if let Some(j) = &m.joints_deg {
            check(j, &m.pos_mm, &m.quat);
        }
        if let Some(v) = &m.via {
            if let Some(j) = &v.joints_deg {
                check(j, &v.pos_mm, &v.quat);
            }
        }
    }
    n
}

#[test]
fn motion_files_reproduce_their_targets_and_round_trip() {
    let project = Project::default();
    let files = export(
        &project,
        &demo_plan(&project),
        &wobj(),
        &RapidOptions::default(),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path(), &files).unwrap();
    for task in ["T_ROB1", "T_ROB2"] {
        let path = dir.path().join(task).join("motion.json");
        let mf = read_motion_file(&path).unwrap();
        assert_eq!(mf.task, task);
        assert!(mf.moves.iter().all(|m| m.reachable));
        assert!(check_fk(&mf) > 10);
        // Every RAPID target name of the program appears in the motion file.
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(mf.to_json(), text);
        let modtext: String = files
            .iter()
            .filter(|f| f.path.starts_with(task) && f.path.ends_with(".mod"))
            .map(|f| f.text.clone())
            .collect();
        for m in &mf.moves {
            let name = m.target.as_ref().unwrap();
            assert!(modtext.contains(&format!(" {name}")), "{name}");
        }
    }
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{").unwrap();
    assert!(read_motion_file(&bad)
        .unwrap_err()
        .to_string()
        .contains("bad.json"));
}

fn rapidchecker_python() -> Option<PathBuf> {
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(p) = std::env::var_os("RAPIDCHECKER_PYTHON") {
        candidates.push(p.into());
    }
    if let Some(h) = std::env::var_os("HOME") {
        candidates.push(Path::new(&h).join(".cache/rosi3d/venv/bin/python"));
    }
    candidates.push("python3".into());
    candidates.into_iter().find(|p| {
        Command::new(p)
            .args(["-m", "rapidchecker", "--help"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

#[test]
fn generated_modules_pass_rapidchecker() {
    let Some(py) = rapidchecker_python() else {
        eprintln!(
            "note: rapidchecker is not installed (scripts/install-deps.sh sets it up); skipping"
        );
        return;
    };
    let project = Project::default();
    let dir = tempfile::tempdir().unwrap();
    let mut all = export(
        &project,
        &demo_plan(&project),
        &wobj(),
        &RapidOptions::default(),
    )
    .unwrap();
    let small = export(
        &project,
        &small_plan(&project),
        &wobj(),
        &RapidOptions::default(),
    )
    .unwrap();
    for f in small {
        all.push(RapidFile {
            path: format!("small/{}", f.path),
            text: f.text,
        });
    }
    write_folder(dir.path(), &all).unwrap();
    std::fs::write(
        dir.path().join("rapidchecker.toml"),
        "indentation_size = 2\n",
    )
    .unwrap();
    let mods: Vec<&str> = all
        .iter()
        .filter(|f| f.path.ends_with(".mod"))
        .map(|f| f.path.as_str())
        .collect();
    assert!(mods.len() >= 4);
    let out = Command::new(&py)
        .args(["-m", "rapidchecker"])
        .args(&mods)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let msg = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "rapidchecker failed:\n{msg}");
}

#[test]
fn scaled_process_speeds_are_declared_with_their_values() {
    // Strokes over the dome run faster than vProcess (the TCP at the stand-off travels farther
    // than the aim point): every vProcNNN used is declared as NNN % of the process speed, and
    // motion.json records the same speed.
    let project = Project::default();
    let files = export(
        &project,
        &demo_plan(&project),
        &wobj(),
        &RapidOptions::default(),
    )
    .unwrap();
    let main = files
        .iter()
        .find(|f| f.path == "T_ROB1/RoSi3D_T_ROB1.mod")
        .unwrap();
    let path = files
        .iter()
        .find(|f| f.path == "T_ROB1/RoSi3D_T_ROB1_P1.mod")
        .unwrap();
    let v = project.tasks[0].speed * 1e3;
    let mut used: Vec<u16> = path
        .text
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter_map(|w| w.strip_prefix("vProc"))
        .filter_map(|n| n.parse().ok())
        .collect();
    used.sort_unstable();
    used.dedup();
    assert!(
        used.iter().any(|&p| p > 100),
        "no scaled speed over the dome"
    );
    for p in &used {
        let decl = format!(
            "CONST speeddata vProc{p} := [{},",
            rosi_rapid::format::num(v * f64::from(*p) / 100.0, 1)
        );
        assert!(main.text.contains(&decl), "{decl} missing");
    }
    let motion = files
        .iter()
        .find(|f| f.path == "T_ROB1/motion.json")
        .unwrap();
    let mf: MotionFile = serde_json::from_str(&motion.text).unwrap();
    for m in mf.moves.iter().filter(|m| m.reachable) {
        let name = m.speed.as_deref().unwrap();
        let mm_s = m.speed_mm_s.unwrap();
        if let Some(Ok(p)) = name.strip_prefix("vProc").map(str::parse::<f64>) {
            assert!((mm_s - v * p / 100.0).abs() < 1e-6, "{name}: {mm_s}");
        }
    }
}
