//! The read API over a real output folder.

use axum::http::StatusCode;

use crate::util::{get, Folder};

#[tokio::test]
async fn report_workpiece_files_and_cell_are_served() {
    let f = Folder::planned();
    let r = f.router();
    let a = get(&r, "/api/report").await;
    assert_eq!(a.status, StatusCode::OK);
    assert_eq!(a.content_type, "application/json");
    assert_eq!(a.body, std::fs::read(f.path().join("report.json")).unwrap());

    let a = get(&r, "/api/workpiece.stl").await;
    assert_eq!(a.status, StatusCode::OK);
    let tris = u32::from_le_bytes(a.body[80..84].try_into().unwrap()) as usize;
    assert!(tris > 100, "{tris}");
    assert_eq!(a.body.len(), 84 + 50 * tris);

    let list = get(&r, "/api/files").await.json();
    let names: Vec<&str> = list["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["path"].as_str().unwrap())
        .collect();
    for want in [
        "project.toml",
        "report.html",
        "report.json",
        "workpiece.stl",
    ] {
        assert!(names.contains(&want), "{want} not in {names:?}");
    }
    let mut sorted = names.clone();
    sorted.sort_unstable();
    assert_eq!(names, sorted);

    let cell = get(&r, "/api/cell").await.json();
    let robots = cell["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 2);
    assert_eq!(robots[0]["model"], "IRB4400_60");
    assert_eq!(robots[1]["role"], "dry");
    assert!(!robots[0]["colliders"].as_array().unwrap().is_empty());
    assert_eq!(cell["table"]["pose"]["pos_mm"][2], 800.0);

    let a = get(&r, "/api/file/report.html").await;
    assert_eq!(a.content_type, "text/html; charset=utf-8");
    let a = get(&r, "/api/file/nope.txt").await;
    assert_eq!(a.status, StatusCode::NOT_FOUND);
    assert!(a.error().contains("nope.txt"));
    let a = get(&r, "/api/unknown").await;
    assert_eq!(a.status, StatusCode::NOT_FOUND);
    assert!(a.error().contains("unknown API endpoint"));
}

#[tokio::test]
async fn pose_follows_the_kinematics_and_checks_its_input() {
    let f = Folder::planned();
    let r = f.router();
    let home = get(&r, "/api/robot/T_ROB1/pose").await.json();
    let moved = get(&r, "/api/robot/T_ROB1/pose?joints=30,0,0,0,30,0")
        .await
        .json();
    assert_eq!(moved["joints_deg"][0], 30.0);
    assert_ne!(home["tcp"]["pos_mm"], moved["tcp"]["pos_mm"]);
    // Axis 1 turns about the base z axis: the TCP keeps its height.
    let z0 = home["tcp"]["pos_mm"][2].as_f64().unwrap();
    let z1 = moved["tcp"]["pos_mm"][2].as_f64().unwrap();
    assert!((z0 - z1).abs() < 1e-6, "{z0} {z1}");
    let a = get(&r, "/api/robot/T_ROB1/pose?joints=1,2,3").await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST);
    assert!(a.error().contains("expected 6"), "{}", a.error());
    let a = get(&r, "/api/robot/T_ROB9/pose").await;
    assert_eq!(a.status, StatusCode::NOT_FOUND);
    assert!(a.error().contains("T_ROB1"), "{}", a.error());
}

#[tokio::test]
async fn motion_is_sampled_with_link_frames() {
    let f = Folder::planned();
    let dir = f.path().join("T_ROB2");
    std::fs::create_dir_all(&dir).unwrap();
    let motion = serde_json::json!({
        "task": "T_ROB2",
        "instructions": [
            {"kind": "MoveAbsJ", "name": "jHome", "joints_deg": [0, 0, 0, 0, 30, 0], "t_s": 0.0,
             "tool_on": false},
            {"kind": "MoveJ", "name": "p10", "pos_mm": [10, 0, 50], "quat": [0, 0, 1, 0],
             "joints_deg": [20, 10, 0, 0, 30, 0], "t_s": 2.0, "tool_on": true,
             "reachable": true, "collision_free": false}
        ]
    });
    std::fs::write(dir.join("motion.json"), motion.to_string()).unwrap();
    let r = f.router();
    let v = get(&r, "/api/robot/T_ROB2/motion").await.json();
    assert_eq!(v["instructions"].as_array().unwrap().len(), 2);
    assert_eq!(v["instructions"][1]["collision_free"], false);
    let samples = v["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 11, "20° in 2° steps plus the start");
    let links = v["links"].as_array().unwrap().len();
    assert_eq!(samples[5]["frames"].as_array().unwrap().len(), links);
    assert_eq!(v["t_range"], serde_json::json!([0.0, 2.0]));
    // The last sample is the pose service's answer for the same joints.
    let p = get(&r, "/api/robot/T_ROB2/pose?joints=20,10,0,0,30,0")
        .await
        .json();
    for k in 0..3 {
        let a = samples[10]["tcp_mm"][k].as_f64().unwrap();
        let b = p["tcp"]["pos_mm"][k].as_f64().unwrap();
        assert!((a - b).abs() < 1e-3, "{a} {b}");
    }
    // No motion for T_ROB1 in this folder: a clear 404.
    let a = get(&r, "/api/robot/T_ROB1/motion").await;
    assert_eq!(a.status, StatusCode::NOT_FOUND);
    assert!(a.error().contains("T_ROB1/motion.json"), "{}", a.error());
    // A broken file: 422 naming it.
    std::fs::write(dir.join("motion.json"), "[{\"joints_deg\": [1]}]").unwrap();
    let a = get(&r, "/api/robot/T_ROB2/motion").await;
    assert_eq!(a.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(a.error().contains("T_ROB2/motion.json"), "{}", a.error());
}

#[test]
fn a_folder_without_report_is_not_served() {
    let d = tempfile::tempdir().unwrap();
    let e = rosi_web::router(&rosi_web::ServeOptions {
        root: d.path().to_path_buf(),
        ..Default::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("no report.json"), "{e}");
    let e = rosi_web::router(&rosi_web::ServeOptions {
        root: d.path().join("missing"),
        ..Default::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("not found"), "{e}");
}
