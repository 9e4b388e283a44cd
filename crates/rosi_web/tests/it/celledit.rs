//! Editing the cell: poses saved and read back, workpiece uploads checked, stored inside the
//! folder and refused when too large, misnamed or malformed.

use axum::body::Body;
use axum::http::{Method, StatusCode};
use rosi_cell::{Placement, WorkpieceSource};

use crate::util::{get, send, Folder, HOST};

const JSON: (&str, &str) = ("content-type", "application/json");
const BYTES: (&str, &str) = ("content-type", "application/octet-stream");

/// An ASCII STL of a unit tetrahedron (mm).
fn tetrahedron() -> String {
    let v = [
        [0.0, 0.0, 0.0],
        [30.0, 0.0, 0.0],
        [0.0, 30.0, 0.0],
        [0.0, 0.0, 30.0],
    ];
    let mut s = String::from("solid t\n");
    for f in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        s += "facet normal 0 0 0\nouter loop\n";
        for i in f {
            let p: [f64; 3] = v[i];
            s += &format!("vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid t\n"
}

#[tokio::test]
async fn poses_are_saved_and_read_back() {
    let f = Folder::planned();
    let r = f.router();
    let p = get(&r, "/api/project").await.json();
    assert!(
        p["cell"]["workpiece"].is_null(),
        "automatic placement: {}",
        p["cell"]
    );
    assert!(p["cell"]["workpiece_source"]
        .as_str()
        .unwrap()
        .starts_with("builtin demonstrator"));
    let body = r#"{"position_mm": [10, -20, 5], "rpy_deg": [0, 0, 30]}"#;
    let a = send(
        &r,
        Method::PUT,
        "/api/project/pose/workpiece",
        &[("host", HOST), JSON],
        Body::from(body),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert_eq!(a.json()["cell"]["workpiece"]["rpy_deg"][2], 30.0);
    let a = send(
        &r,
        Method::PUT,
        "/api/project/pose/T_ROB2",
        &[("host", HOST), JSON],
        Body::from(r#"{"position_mm": [0, 1100, 0], "rpy_deg": [0, 0, 0]}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    let Placement::Pose { pose } = saved.workpiece.placement else {
        panic!("the workpiece pose was not saved");
    };
    assert!(
        (pose.translation.vector - rosi_core::math::Vector3::new(0.010, -0.020, 0.005)).norm()
            < 1e-12
    );
    assert!((pose.rotation.angle() - 30f64.to_radians()).abs() < 1e-9);
    let base = &saved
        .robots
        .iter()
        .find(|r| r.task == "T_ROB2")
        .unwrap()
        .base;
    assert!((base.translation.vector.y - 1.1).abs() < 1e-12);
    // Back to the automatic placement.
    let a = send(
        &r,
        Method::PUT,
        "/api/project/pose/workpiece",
        &[("host", HOST), JSON],
        Body::from(r#"{"auto": true}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert!(a.json()["cell"]["workpiece"].is_null());
}

#[tokio::test]
async fn bad_poses_are_refused_and_nothing_is_saved() {
    let f = Folder::planned();
    let r = f.router();
    let before = std::fs::read(f.path().join("project.toml")).unwrap();
    for (object, body, status, needle) in [
        (
            "workpiece",
            r#"{"position_mm": [0, 0], "rpy_deg": [0, 0, 0]}"#,
            StatusCode::BAD_REQUEST,
            "pose of workpiece",
        ),
        (
            "holder",
            r#"{"position_mm": [1e9, 0, 0], "rpy_deg": [0, 0, 0]}"#,
            StatusCode::BAD_REQUEST,
            "within ±100 m",
        ),
        (
            "holder",
            r#"{"auto": true}"#,
            StatusCode::BAD_REQUEST,
            "only the workpiece",
        ),
        (
            "T_ROB9",
            r#"{"position_mm": [0, 0, 0], "rpy_deg": [0, 0, 0]}"#,
            StatusCode::NOT_FOUND,
            "no object 'T_ROB9'",
        ),
    ] {
        let a = send(
            &r,
            Method::PUT,
            &format!("/api/project/pose/{object}"),
            &[("host", HOST), JSON],
            Body::from(body),
        )
        .await;
        assert_eq!(a.status, status, "{object} {body}: {}", a.text());
        assert!(a.error().contains(needle), "{object} {body}: {}", a.error());
    }
    assert_eq!(
        std::fs::read(f.path().join("project.toml")).unwrap(),
        before
    );
}

#[tokio::test]
async fn an_uploaded_mesh_becomes_the_workpiece_inside_the_folder() {
    let f = Folder::planned();
    let r = f.router();
    let a = send(
        &r,
        Method::PUT,
        "/api/project/workpiece?name=tetra%201.stl&units=mm",
        &[("host", HOST), BYTES],
        Body::from(tetrahedron()),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert_eq!(a.json()["cell"]["workpiece_source"], "tetra 1.stl (mm)");
    let stored = f.path().join(rosi_web::UPLOAD_DIR).join("tetra 1.stl");
    assert_eq!(std::fs::read_to_string(&stored).unwrap(), tetrahedron());
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    match &saved.workpiece.source {
        WorkpieceSource::File { path, .. } => {
            assert_eq!(path.canonicalize().unwrap(), stored.canonicalize().unwrap());
        }
        other => panic!("not a file workpiece: {other:?}"),
    }
    // The project file refers to it relative to itself, so the folder can move.
    let text = std::fs::read_to_string(f.path().join("project.toml")).unwrap();
    assert!(text.contains("input/tetra 1.stl"), "{text}");
}

#[tokio::test]
async fn uploads_that_are_too_large_misnamed_or_malformed_are_refused() {
    let f = Folder::planned();
    let small = rosi_web::router(&rosi_web::ServeOptions {
        root: f.path().to_path_buf(),
        port: crate::util::PORT,
        frontend: rosi_web::Frontend::Fallback,
        max_upload_bytes: 1000,
        ..Default::default()
    })
    .unwrap();
    let before = std::fs::read(f.path().join("project.toml")).unwrap();
    let big = "x".repeat(5000);
    for (uri, body, status, needle) in [
        (
            "/api/project/workpiece?name=big.stl",
            big.clone(),
            StatusCode::PAYLOAD_TOO_LARGE,
            "larger than the limit of 1000 bytes",
        ),
        (
            "/api/project/workpiece?name=..%2Fescape.stl",
            "solid".to_owned(),
            StatusCode::BAD_REQUEST,
            "a plain file name is needed",
        ),
        (
            "/api/project/workpiece?name=run.sh",
            "solid".to_owned(),
            StatusCode::BAD_REQUEST,
            "unknown file type",
        ),
        (
            "/api/project/workpiece?name=bad.stl",
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n".to_owned(),
            StatusCode::UNPROCESSABLE_ENTITY,
            "bad.stl: ",
        ),
        (
            "/api/project/workpiece?name=p.step",
            "solid t".to_owned(),
            StatusCode::UNPROCESSABLE_ENTITY,
            "not a STEP file",
        ),
        (
            "/api/project/workpiece?name=t.stl&units=furlong",
            "solid".to_owned(),
            StatusCode::BAD_REQUEST,
            "unknown length unit",
        ),
    ] {
        let a = send(
            &small,
            Method::PUT,
            uri,
            &[("host", HOST), BYTES],
            Body::from(body),
        )
        .await;
        assert_eq!(a.status, status, "{uri}: {}", a.text());
        assert!(a.error().contains(needle), "{uri}: {}", a.error());
    }
    assert_eq!(
        std::fs::read(f.path().join("project.toml")).unwrap(),
        before
    );
    assert!(!f.path().join("escape.stl").exists());
    assert!(
        !f.path().join(rosi_web::UPLOAD_DIR).join("bad.stl").exists(),
        "a malformed file is not kept"
    );
    // A foreign Host is refused before anything is read.
    let a = send(
        &small,
        Method::PUT,
        "/api/project/workpiece?name=t.stl",
        &[("host", "evil.example:8787"), BYTES],
        Body::from(tetrahedron()),
    )
    .await;
    assert_eq!(a.status, StatusCode::FORBIDDEN, "{}", a.text());
    // Read-only refuses uploads too.
    let a = send(
        &f.router_with(true),
        Method::PUT,
        "/api/project/workpiece?name=t.stl",
        &[("host", HOST), BYTES],
        Body::from(tetrahedron()),
    )
    .await;
    assert_eq!(a.status, StatusCode::FORBIDDEN);
    assert!(a.error().contains("read-only"), "{}", a.error());
}

#[tokio::test]
async fn the_cad_faces_to_spray_are_saved() {
    let f = Folder::planned();
    let r = f.router();
    let a = send(
        &r,
        Method::PUT,
        "/api/project/paint",
        &[("host", HOST), JSON],
        Body::from(r#"{"skip_cad_faces": [9, 2, 9]}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert_eq!(
        a.json()["cell"]["skip_cad_faces"],
        serde_json::json!([2, 9])
    );
    assert!(a.json()["cell"]["only_cad_faces"].is_null());
    let a = send(
        &r,
        Method::PUT,
        "/api/project/paint",
        &[("host", HOST), JSON],
        Body::from(r#"{"only_cad_faces": [4]}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    assert_eq!(saved.workpiece.only_cad_faces, Some(vec![4]));
    assert_eq!(
        saved.workpiece.skip_cad_faces,
        vec![2, 9],
        "an absent field stays"
    );
    let a = send(
        &r,
        Method::PUT,
        "/api/project/paint",
        &[("host", HOST), JSON],
        Body::from(r#"{"only_cad_faces": null, "skip_cad_faces": []}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    assert_eq!(saved.workpiece.only_cad_faces, None);
    assert!(saved.workpiece.skip_cad_faces.is_empty());
    let a = send(
        &r,
        Method::PUT,
        "/api/project/paint",
        &[("host", HOST), JSON],
        Body::from(r#"{"skip_cad_faces": [-1]}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::BAD_REQUEST);
    assert!(a.error().contains("paint selection"), "{}", a.error());
}

#[tokio::test]
async fn a_robot_model_and_tool_are_chosen_from_the_offered_ones() {
    let f = Folder::planned();
    let r = f.router();
    let p = get(&r, "/api/project").await.json();
    let models = p["cell"]["models"].as_array().unwrap().clone();
    assert!(models.contains(&serde_json::json!("IRB6620")), "{models:?}");
    let tools = p["cell"]["tools"].as_array().unwrap().clone();
    assert_eq!(
        tools,
        vec![
            serde_json::json!("tSprayGun"),
            serde_json::json!("tHotAirGun")
        ]
    );
    let a = send(
        &r,
        Method::PUT,
        "/api/project/robot/T_ROB2",
        &[("host", HOST), JSON],
        Body::from(r#"{"model": "IRB6620", "tool": "tSprayGun"}"#),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let e = &a.json()["cell"]["equipment"][1];
    assert_eq!(
        (e["model"].as_str(), e["tool"].as_str()),
        (Some("IRB6620"), Some("tSprayGun"))
    );
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    assert_eq!(saved.robots[1].model, rosi_robot::RobotModelId::IRB6620);
    // The spray gun, to the TOML file's rounding.
    let gun = &rosi_cell::Project::default().robots[0].tool;
    let got = &saved.robots[1].tool;
    assert_eq!((&got.name, &got.signal), (&gun.name, &gun.signal));
    assert!((got.tcp.translation.vector - gun.tcp.translation.vector).norm() < 1e-12);
    assert!(got.tcp.rotation.angle_to(&gun.tcp.rotation) < 1e-9);
    assert_eq!(got.geometry.len(), gun.geometry.len());
    for (body, needle) in [
        (r#"{"model": "KR16"}"#, "KR16"),
        (r#"{"tool": "tLaser"}"#, "no tool 'tLaser'"),
    ] {
        let a = send(
            &r,
            Method::PUT,
            "/api/project/robot/T_ROB1",
            &[("host", HOST), JSON],
            Body::from(body),
        )
        .await;
        assert_eq!(a.status, StatusCode::BAD_REQUEST, "{body}");
        assert!(a.error().contains(needle), "{body}: {}", a.error());
    }
}

#[tokio::test]
async fn a_file_already_in_the_folder_becomes_the_workpiece_and_paths_out_are_refused() {
    let f = Folder::planned();
    let r = f.router();
    std::fs::create_dir_all(f.path().join("parts")).unwrap();
    std::fs::write(f.path().join("parts/tetra.stl"), tetrahedron()).unwrap();
    std::fs::write(
        f.path().join("parts/bad.stl"),
        "solid t\nfacet normal 0 0 1\n",
    )
    .unwrap();
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("x.stl"), tetrahedron()).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(
        outside.path().join("x.stl"),
        f.path().join("parts/link.stl"),
    )
    .unwrap();
    let before = std::fs::read(f.path().join("project.toml")).unwrap();
    let put = |body: String| {
        let r = r.clone();
        async move {
            send(
                &r,
                Method::PUT,
                "/api/project/workpiece/file",
                &[("host", HOST), JSON],
                Body::from(body),
            )
            .await
        }
    };
    for (path, status, needle) in [
        ("../x.stl", StatusCode::BAD_REQUEST, "'..' is not allowed"),
        (
            "/etc/passwd",
            StatusCode::BAD_REQUEST,
            "absolute paths are not allowed",
        ),
        (
            "parts/none.stl",
            StatusCode::NOT_FOUND,
            "no file parts/none.stl",
        ),
        ("report.json", StatusCode::BAD_REQUEST, "unknown file type"),
        (
            "parts/bad.stl",
            StatusCode::UNPROCESSABLE_ENTITY,
            "parts/bad.stl: ",
        ),
        #[cfg(unix)]
        (
            "parts/link.stl",
            StatusCode::FORBIDDEN,
            "outside the served folder",
        ),
    ] {
        let a = put(format!(r#"{{"path": "{path}"}}"#)).await;
        assert_eq!(a.status, status, "{path}: {}", a.text());
        assert!(a.error().contains(needle), "{path}: {}", a.error());
    }
    assert_eq!(
        std::fs::read(f.path().join("project.toml")).unwrap(),
        before
    );
    let a = put(r#"{"path": "parts/tetra.stl", "units": "m"}"#.to_owned()).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert_eq!(a.json()["cell"]["workpiece_source"], "tetra.stl (m)");
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    match &saved.workpiece.source {
        WorkpieceSource::File { path, units } => {
            assert_eq!(
                path.canonicalize().unwrap(),
                f.path().join("parts/tetra.stl").canonicalize().unwrap()
            );
            assert_eq!(*units, rosi_core::units::LengthUnit::M);
        }
        other => panic!("not a file workpiece: {other:?}"),
    }
}

#[tokio::test]
async fn mesh_edits_are_saved_normalised_and_bad_ones_refused() {
    let f = Folder::planned();
    let r = f.router();
    let put = |body: &'static str| {
        let r = r.clone();
        async move {
            send(
                &r,
                Method::PUT,
                "/api/project/paint",
                &[("host", HOST), JSON],
                Body::from(body),
            )
            .await
        }
    };
    let a = put(r#"{"scale": 0.5, "flip_cad_faces": [3, 1, 3], "feature_borders": [[3, 1], [1, 3]], "smooth_borders": [[2, 4]]}"#).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert_eq!(
        a.json()["cell"]["edits"]["flip_cad_faces"],
        serde_json::json!([1, 3])
    );
    let saved = rosi_io::project::load(&f.path().join("project.toml")).unwrap();
    let e = &saved.workpiece.edits;
    assert_eq!(e.scale, 0.5);
    assert_eq!(e.flip_cad_faces, vec![1, 3]);
    assert_eq!(e.feature_borders, vec![[1, 3]]);
    assert_eq!(e.smooth_borders, vec![[2, 4]]);
    let text = std::fs::read_to_string(f.path().join("project.toml")).unwrap();
    assert!(text.contains("scale = 0.5"), "{text}");
    let before = std::fs::read(f.path().join("project.toml")).unwrap();
    for (body, needle) in [
        (r#"{"scale": 0}"#, "workpiece.scale"),
        (r#"{"scale": -2}"#, "must be a finite number > 0"),
        (r#"{"feature_borders": [[2, 2]]}"#, "is no border"),
        (r#"{"flip_cad_faces": "all"}"#, "expected a sequence"),
    ] {
        let a = put(body).await;
        assert!(a.status.is_client_error(), "{body}: {}", a.text());
        assert!(a.error().contains(needle), "{body}: {}", a.error());
    }
    assert_eq!(
        std::fs::read(f.path().join("project.toml")).unwrap(),
        before
    );
    // Back to no edits: the project file has no edit keys left.
    let a =
        put(r#"{"scale": 1, "flip_cad_faces": [], "feature_borders": [], "smooth_borders": []}"#)
            .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let text = std::fs::read_to_string(f.path().join("project.toml")).unwrap();
    for key in [
        "scale",
        "flip_cad_faces",
        "feature_borders",
        "smooth_borders",
    ] {
        assert!(!text.contains(key), "{key} left in {text}");
    }
}
