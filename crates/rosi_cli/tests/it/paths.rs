//! `rosi3d paths`: coverage paths of a workpiece file.

use crate::util::TestDir;

#[test]
fn paths_of_a_cube_file_are_written_with_their_figures() {
    let t = TestDir::new();
    t.run(&["shape", "cube", "--triangles", "1200", "-o", "cube.stl"])
        .expect_code(0);
    let r = t
        .run(&["paths", "--workpiece", "cube.stl", "--out", "p"])
        .expect_code(0);
    assert!(r.stdout.contains("segmentation: 5 patches"), "{}", r.stdout);
    assert!(r.stdout.contains("path T_ROB1:"), "{}", r.stdout);
    let doc = t.json("p/paths.json");
    assert_eq!(doc["units"], "m");
    let paths = doc["paths"].as_array().unwrap();
    assert_eq!(paths.len(), 2);
    assert_eq!(paths[0]["task"], "T_ROB1");
    assert!(paths[0]["segments"].as_array().unwrap().len() > 10);
    let share = doc["figures"][0]["transition_share"].as_f64().unwrap();
    assert!(share > 0.0 && share <= 0.10, "{share}");
}

#[test]
fn paths_without_a_workpiece_is_bad_input() {
    let t = TestDir::new();
    let r = t.run(&["paths", "--out", "p"]).expect_code(2);
    assert!(r.stderr.contains("--workpiece"), "{}", r.stderr);
    let r = t
        .run(&["paths", "--workpiece", "missing.stl", "--out", "p"])
        .expect_code(2);
    assert!(r.stderr.contains("missing.stl"), "{}", r.stderr);
}

#[test]
fn plan_from_saved_paths_checks_workpiece_and_placement() {
    let t = TestDir::new();
    t.run(&["shape", "cube", "--triangles", "1200", "-o", "cube.stl"])
        .expect_code(0);
    t.run(&["paths", "--workpiece", "cube.stl", "--out", "p"])
        .expect_code(0);
    let r = t
        .run(&[
            "plan",
            "--workpiece",
            "cube.stl",
            "--paths",
            "p/paths.json",
            "--out",
            "o",
            // A few cube moves still collide in the default cell (issue 7).
            "--allow-partial",
        ])
        .expect_code(0);
    assert!(r.stdout.contains("o/paths.json"), "{}", r.stdout);
    // The plan used (and wrote back) exactly the saved paths, with the stroke speeds of film
    // levelling added.
    let strip = |mut v: serde_json::Value| {
        for p in v["paths"].as_array_mut().unwrap() {
            for s in p["segments"].as_array_mut().unwrap() {
                s.as_object_mut().unwrap().remove("speed_scale");
            }
        }
        v
    };
    let written = t.json("o/paths.json");
    assert!(written["paths"][0]["segments"]
        .as_array()
        .unwrap()
        .iter()
        .any(|s| s.get("speed_scale").is_some()));
    assert_eq!(strip(written), strip(t.json("p/paths.json")));
    let rep = t.json("o/report.json");
    let order = rep["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["stage"] == "order")
        .unwrap();
    assert_eq!(order["status"], "skipped", "{order}");

    // Another mesh: refused with exit code 2, naming the file and the mesh.
    t.run(&["shape", "cube", "--triangles", "3000", "-o", "cube3.stl"])
        .expect_code(0);
    let r = t
        .run(&[
            "plan",
            "--workpiece",
            "cube3.stl",
            "--paths",
            "p/paths.json",
            "--out",
            "o3",
        ])
        .expect_code(2);
    assert!(
        r.stderr
            .contains("p/paths.json: the paths were planned for another workpiece"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.contains("the workpiece mesh differs"),
        "{}",
        r.stderr
    );

    // Another placement (the table 50 mm higher).
    t.run(&["new", "proj.toml"]).expect_code(0);
    let text = std::fs::read_to_string(t.join("proj.toml")).unwrap();
    let higher = text.replacen(
        "pos_mm = [0.0, 0.0, 800.0]",
        "pos_mm = [0.0, 0.0, 850.0]",
        1,
    );
    assert_ne!(higher, text);
    std::fs::write(t.join("proj.toml"), higher).unwrap();
    let r = t
        .run(&[
            "plan",
            "--project",
            "proj.toml",
            "--workpiece",
            "cube.stl",
            "--paths",
            "p/paths.json",
            "--out",
            "o4",
        ])
        .expect_code(2);
    assert!(r.stderr.contains("the placement differs"), "{}", r.stderr);
    assert!(
        r.stderr.contains("(0.000, 0.000, 850.000) mm"),
        "{}",
        r.stderr
    );

    // Another stand-off for the sprayer.
    let closer = text.replacen("standoff_mm = 150.0", "standoff_mm = 120.0", 1);
    assert_ne!(closer, text);
    std::fs::write(t.join("closer.toml"), closer).unwrap();
    let r = t
        .run(&[
            "plan",
            "--project",
            "closer.toml",
            "--workpiece",
            "cube.stl",
            "--paths",
            "p/paths.json",
            "--out",
            "o6",
        ])
        .expect_code(2);
    assert!(
        r.stderr
            .contains("T_ROB1 was planned with a stand-off of 150.0 mm"),
        "{}",
        r.stderr
    );

    // A corrupt file: file, line and column.
    std::fs::write(
        t.join("bad.json"),
        "{\n  \"schema\": 1,\n  \"kind\": 3\n}\n",
    )
    .unwrap();
    let r = t
        .run(&[
            "plan",
            "--workpiece",
            "cube.stl",
            "--paths",
            "bad.json",
            "--out",
            "o5",
        ])
        .expect_code(2);
    assert!(r.stderr.contains("bad.json:3:"), "{}", r.stderr);
}

/// The project's mesh edits reach the paths: a cube at half scale paints a quarter of the
/// area; a hood painted from its other side faces the table and gets no patch; a border
/// between CAD faces that do not meet (the cube's −x and +x sides) is warned about.
#[test]
fn mesh_edits_scale_the_part_and_flip_a_sheet() {
    let t = TestDir::new();
    t.run(&["new", "p.toml"]).expect_code(0);
    let base = String::from_utf8(t.read("p.toml")).unwrap();
    let with = |shape: &str, extra: &str| {
        base.replacen(
            "shape = \"demonstrator\"",
            &format!("shape = \"{shape}\""),
            1,
        )
        .replacen(
            "triangles = 20000",
            &format!("triangles = 2000\n{extra}"),
            1,
        )
    };
    let painted = |r: &crate::util::Run| -> f64 {
        let line = r
            .stdout
            .lines()
            .find(|l| l.starts_with("segmentation:"))
            .unwrap();
        line.split(" patches, ")
            .nth(1)
            .unwrap()
            .split(" cm²")
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    std::fs::write(t.join("cube.toml"), with("cube", "")).unwrap();
    let full = t
        .run(&["paths", "--project", "cube.toml", "--out", "a"])
        .expect_code(0);
    std::fs::write(t.join("half.toml"), with("cube", "scale = 0.5")).unwrap();
    let half = t
        .run(&["paths", "--project", "half.toml", "--out", "b"])
        .expect_code(0);
    assert!((painted(&full) - 2000.0).abs() < 1.0, "{}", full.stdout);
    assert!((painted(&half) - 500.0).abs() < 1.0, "{}", half.stdout);
    std::fs::write(t.join("hood.toml"), with("hood", "flip_cad_faces = [0]")).unwrap();
    let flipped = t
        .run(&["paths", "--project", "hood.toml", "--out", "c"])
        .expect_code(0);
    assert!(
        flipped.stdout.contains("segmentation: 0 patches"),
        "{}",
        flipped.stdout
    );
    std::fs::write(
        t.join("far.toml"),
        with("cube", "feature_borders = [[0, 1]]"),
    )
    .unwrap();
    let far = t
        .run(&["paths", "--project", "far.toml", "--out", "d"])
        .expect_code(0);
    assert!(
        far.stderr.contains("do not meet") || far.stdout.contains("do not meet"),
        "{}\n{}",
        far.stdout,
        far.stderr
    );
}
