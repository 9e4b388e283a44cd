//! `rosi3d demo`, `plan`, `new`, `shape`, `mesh-stats`: the real binary in a temporary folder.

use crate::util::TestDir;

const OUT_FILES: [&str; 4] = [
    "project.toml",
    "report.json",
    "report.html",
    "workpiece.stl",
];

#[test]
fn demo_runs_every_stage_and_writes_the_output_folder() {
    let t = TestDir::new();
    let r = t
        .run(&["demo", "--out", "d", "--reproducible"])
        .expect_code(0);
    assert!(r.stdout.contains("results in d"), "{}", r.stdout);
    assert!(!r.stderr.contains("MISSING"), "{}", r.stderr);
    for f in OUT_FILES {
        assert!(t.join("d").join(f).is_file(), "{f}");
    }
    let rep = t.json("d/report.json");
    assert_eq!(rep["robots"][0]["model"], "IRB4400_60");
    assert_eq!(rep["robots"][0]["role"], "spray");
    assert_eq!(rep["robots"][1]["model"], "IRB2400_16");
    assert_eq!(rep["robots"][1]["role"], "dry");
    assert_eq!(rep["tasks"][0]["tool_radius_mm"], 50.0);
    let missing: Vec<&str> = rep["missing_stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(missing.is_empty(), "{missing:?}");
    // Coating simulation over the planned motion (issue 8): film for the sprayer, dose for the
    // dryer.
    let coating = rep["coating"].as_array().unwrap();
    assert_eq!(coating.len(), 2, "{coating:?}");
    let html = String::from_utf8(t.read("d/report.html")).unwrap();
    assert!(html.contains("<h2>Coating</h2>"));
    // Coverage paths for both tasks (issue 6).
    let paths = rep["paths"].as_array().unwrap();
    assert_eq!(paths.len(), 2);
    // Issue 6's bar: transitions at most 5 % of the path on the demonstrator, for both tools
    // (measured: sprayer 2.1 %, dryer 4.7 %).
    for p in paths {
        assert!(p["strokes"].as_u64().unwrap() > 10, "{p}");
        assert!(
            p["transition_share_percent"].as_f64().unwrap() <= 5.0,
            "{p}"
        );
    }
    assert!(r.stdout.contains("path T_ROB1:"), "{}", r.stdout);
    assert!(!missing.contains(&"load"));
    // RAPID programs and motion files for both tasks (issue 7).
    for task in ["T_ROB1", "T_ROB2"] {
        assert!(t.join(&format!("d/{task}/RoSi3D_{task}.pgf")).is_file());
        assert!(t.join(&format!("d/{task}/motion.json")).is_file());
    }
    assert_eq!(rep["motion"].as_array().unwrap().len(), 2);
    // Issue 7: the demonstrator is done completely in the default cell, collision-free.
    for m in rep["motion"].as_array().unwrap() {
        assert_eq!(m["unreachable"], 0, "{m}");
        assert_eq!(m["colliding"], 0, "{m}");
    }
    assert_eq!(
        rep["feasibility"]["feasible"], true,
        "{}",
        rep["feasibility"]
    );
    assert!(rep["cycle_time_s"].as_f64().unwrap() > 10.0);
    let w = &rep["workpiece"]["prepared"];
    assert_eq!(w["closed"], true);
    assert!((w["size_mm"][0].as_f64().unwrap() - 400.0).abs() < 1.0);
    // Resting on the table top (z = 800 mm in the default cell).
    let uframe_z = rep["work_object"]["uframe"]["pos_mm"][2].as_f64().unwrap();
    assert!((uframe_z - 800.0).abs() < 1e-6, "{uframe_z}");
    // Both robots reach the whole top and sides of the demonstrator.
    for r in rep["reach"].as_array().unwrap() {
        assert_eq!(r["reachable"], r["samples"], "{r}");
    }
}

#[test]
fn reproducible_runs_are_byte_identical_and_the_written_project_reproduces_them() {
    let t = TestDir::new();
    t.run(&["demo", "--out", "a", "--reproducible"])
        .expect_code(0);
    t.run(&["demo", "--out", "b", "--reproducible"])
        .expect_code(0);
    for f in OUT_FILES {
        assert!(
            t.read(&format!("a/{f}")) == t.read(&format!("b/{f}")),
            "{f} differs"
        );
    }
    t.run(&[
        "plan",
        "--project",
        "a/project.toml",
        "--out",
        "c",
        "--reproducible",
    ])
    .expect_code(0);
    for f in OUT_FILES {
        assert!(
            t.read(&format!("a/{f}")) == t.read(&format!("c/{f}")),
            "{f} differs after re-planning"
        );
    }
}

#[test]
fn reproducible_runs_of_a_cad_file_are_byte_identical() {
    // Regression: the CAD import's phase times stayed in report.json under --reproducible.
    let t = TestDir::new();
    let igs = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../rosi_cad/tests/fixtures/sphere_brep.igs"
    );
    for out in ["a", "b"] {
        t.run(&["plan", "--workpiece", igs, "--out", out, "--reproducible"])
            .expect_code(0);
    }
    let rep = t.json("a/report.json");
    assert!(
        rep["workpiece"]["cad"]["times"]["read_s"].is_null(),
        "{}",
        rep["workpiece"]["cad"]
    );
    for f in OUT_FILES {
        assert!(
            t.read(&format!("a/{f}")) == t.read(&format!("b/{f}")),
            "{f} differs"
        );
    }
}

#[test]
fn plan_a_mesh_file_from_shape() {
    let t = TestDir::new();
    t.run(&["shape", "cube", "--triangles", "1200", "-o", "cube.stl"])
        .expect_code(0);
    // Without --allow-partial: the whole cube is planned in the default cell (its far-face
    // bottom stroke once collided in every configuration, until split targets could back off).
    let r = t.run(&["plan", "--workpiece", "cube.stl"]).expect_code(0);
    assert!(r.stdout.contains("200 × 200 × 200 mm"), "{}", r.stdout);
    let rep = t.json("out/cube/report.json");
    assert_eq!(
        rep["feasibility"]["feasible"], true,
        "{}",
        rep["feasibility"]
    );
    for task in ["T_ROB1", "T_ROB2"] {
        let m = t.json(&format!("out/cube/{task}/motion.json"));
        let bad: Vec<_> = m["moves"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|m| m["reachable"] != true || m["collision_free"] != true)
            .collect();
        assert!(bad.is_empty(), "{task}: {bad:?}");
    }
    assert_eq!(rep["workpiece"]["kind"], "mesh");
    assert_eq!(rep["workpiece"]["input"]["triangles"], 1200);
    assert_eq!(rep["workpiece"]["prepared"]["closed"], true);
    // Timings are present without --reproducible.
    assert!(rep["stages"][0]["seconds"].is_number());
    // The planned project names the workpiece file by absolute path.
    let p = String::from_utf8(t.read("out/cube/project.toml")).unwrap();
    assert!(p.contains("cube.stl"), "{p}");
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let t = TestDir::new();
    let r = t.run(&["plan"]).expect_code(2);
    assert!(r.stderr.contains("--workpiece"), "{}", r.stderr);
    let r = t.run(&["plan", "--workpiece", "nope.stl"]).expect_code(2);
    assert!(r.stderr.contains("nope.stl"), "{}", r.stderr);
    std::fs::write(t.join("bad.stl"), b"\x00\x01garbage that is not an STL").unwrap();
    let r = t.run(&["plan", "--workpiece", "bad.stl"]).expect_code(2);
    assert!(r.stderr.contains("bad.stl"), "{}", r.stderr);
    std::fs::write(t.join("p.toml"), "version = 1\nname = 3\n").unwrap();
    let r = t.run(&["plan", "--project", "p.toml"]).expect_code(2);
    assert!(r.stderr.contains("p.toml:2:"), "{}", r.stderr);
    t.run(&["no-such-verb"]).expect_code(2);
    t.run(&["shape", "pyramid", "-o", "x.stl"]).expect_code(2);
}

#[test]
fn help_exits_0() {
    let t = TestDir::new();
    for verb in ["demo", "plan", "new", "shape", "mesh-stats"] {
        let r = t.run(&[verb, "--help"]).expect_code(0);
        assert!(r.stdout.contains("Usage"), "{verb}: {}", r.stdout);
    }
}

#[test]
fn new_never_overwrites_without_force() {
    let t = TestDir::new();
    t.run(&["new", "p.toml"]).expect_code(0);
    let before = t.read("p.toml");
    std::fs::write(t.join("p.toml"), b"# mine\n").unwrap();
    let r = t.run(&["new", "p.toml"]).expect_code(2);
    assert!(r.stderr.contains("--force"), "{}", r.stderr);
    assert_eq!(t.read("p.toml"), b"# mine\n");
    t.run(&["new", "p.toml", "--force"]).expect_code(0);
    assert_eq!(t.read("p.toml"), before);
    // The default project plans.
    t.run(&["plan", "--project", "p.toml", "--out", "o"])
        .expect_code(0);
}

#[test]
fn shape_list_names_every_shape() {
    let t = TestDir::new();
    let r = t.run(&["shape", "--list"]).expect_code(0);
    for n in [
        "demonstrator",
        "cube",
        "torus",
        "hood",
        "bowl",
        "plate-holes",
        "blade",
    ] {
        assert!(r.stdout.contains(n), "{n}: {}", r.stdout);
    }
}

#[test]
fn mesh_stats_of_a_cube() {
    let t = TestDir::new();
    t.run(&["shape", "cube", "--triangles", "1200", "-o", "cube.ply"])
        .expect_code(0);
    let r = t.run(&["mesh-stats", "cube.ply", "--json"]).expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["triangles"], 1200);
    assert_eq!(v["closed"], true);
    assert_eq!(v["components"], 1);
    assert_eq!(v["boundary_loops"], 0);
    assert!((v["area_mm2"].as_f64().unwrap() - 240_000.0).abs() < 1e-3);
    assert!((v["signed_volume_mm3"].as_f64().unwrap() - 8.0e6).abs() < 1.0);
    // In metres the same file is 1000 × larger.
    let r = t
        .run(&["mesh-stats", "cube.ply", "--units", "m", "--json"])
        .expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!((v["size_mm"][0].as_f64().unwrap() - 200_000.0).abs() < 1e-3);
    let r = t.run(&["mesh-stats", "cube.ply"]).expect_code(0);
    assert!(r.stdout.contains("inradius/circumradius"), "{}", r.stdout);
}

/// An ASCII STL of a 200 mm cube with a 40 × 40 mm pocket 180 mm deep in its top: too narrow
/// for the guns at their stand-off.
fn cup_stl() -> String {
    let (x, h, p, d) = (100.0f64, 200.0f64, 20.0f64, 180.0f64);
    let a = |x: f64, y: f64, z: f64| [x, y, z];
    let mut tris: Vec<[[f64; 3]; 3]> = Vec::new();
    let mut quad = |q: [[f64; 3]; 4]| {
        tris.push([q[0], q[1], q[2]]);
        tris.push([q[0], q[2], q[3]]);
    };
    quad([a(-x, -x, 0.0), a(-x, x, 0.0), a(x, x, 0.0), a(x, -x, 0.0)]);
    quad([a(-x, -x, 0.0), a(x, -x, 0.0), a(x, -x, h), a(-x, -x, h)]);
    quad([a(x, x, 0.0), a(-x, x, 0.0), a(-x, x, h), a(x, x, h)]);
    quad([a(-x, x, 0.0), a(-x, -x, 0.0), a(-x, -x, h), a(-x, x, h)]);
    quad([a(x, -x, 0.0), a(x, x, 0.0), a(x, x, h), a(x, -x, h)]);
    let o = [a(-x, -x, h), a(x, -x, h), a(x, x, h), a(-x, x, h)];
    let i = [a(-p, -p, h), a(p, -p, h), a(p, p, h), a(-p, p, h)];
    let z = h - d;
    let b = [a(-p, -p, z), a(p, -p, z), a(p, p, z), a(-p, p, z)];
    for k in 0..4 {
        quad([o[k], o[(k + 1) % 4], i[(k + 1) % 4], i[k]]);
        quad([i[k], i[(k + 1) % 4], b[(k + 1) % 4], b[k]]);
    }
    quad(b);
    let mut s = String::from("solid cup\n");
    for t in &tris {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for v in t {
            s.push_str(&format!("vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid cup\n");
    s
}

#[test]
fn check_rejects_a_deep_narrow_cavity_and_plan_needs_allow_partial() {
    let t = TestDir::new();
    std::fs::write(t.join("cup.stl"), cup_stl()).unwrap();
    let r = t.run(&["check", "--workpiece", "cup.stl"]).expect_code(1);
    assert!(r.stdout.contains("not feasible"), "{}", r.stdout);
    assert!(
        r.stdout.contains("cavities too narrow for the stand-off"),
        "{}",
        r.stdout
    );
    let r = t
        .run(&["check", "--workpiece", "cup.stl", "--json"])
        .expect_code(1);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["feasible"], false);
    let kinds: Vec<&str> = v["reasons"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["kind"].as_str().unwrap())
        .collect();
    assert!(kinds.contains(&"cavity_too_narrow"), "{kinds:?}");
    for reason in v["reasons"].as_array().unwrap() {
        assert!(reason["area_cm2"].as_f64().unwrap() > 0.0, "{reason}");
    }
    // plan: a report but no programs, exit 1 …
    let r = t
        .run(&["plan", "--workpiece", "cup.stl", "--out", "o1"])
        .expect_code(1);
    assert!(r.stderr.contains("--allow-partial"), "{}", r.stderr);
    assert!(t.join("o1/report.json").exists());
    assert!(!t.join("o1/T_ROB1").exists());
    let rep = t.json("o1/report.json");
    assert_eq!(rep["feasibility"]["feasible"], false);
    // … and with --allow-partial the programs of what can be done.
    t.run(&[
        "plan",
        "--workpiece",
        "cup.stl",
        "--out",
        "o2",
        "--allow-partial",
    ])
    .expect_code(0);
    assert!(t.join("o2/T_ROB1/motion.json").exists());
}

#[test]
fn skipped_cad_faces_are_left_unpainted_and_listed_per_face() {
    // The cube's top is CAD face 5: skipped in the project, it gets no patch; faces.json
    // tells it per triangle of workpiece.stl.
    let t = TestDir::new();
    t.run(&["new", "p.toml"]).expect_code(0);
    let text = std::fs::read_to_string(t.join("p.toml")).unwrap();
    let text = text
        .replace("shape = \"demonstrator\"", "shape = \"cube\"")
        .replace(
            "triangles = 20000",
            "triangles = 1200\nskip_cad_faces = [5]",
        )
        .replace("enabled = true", "enabled = false");
    std::fs::write(t.join("p.toml"), text).unwrap();
    t.run(&[
        "plan",
        "--project",
        "p.toml",
        "--out",
        "o",
        "--reproducible",
    ])
    .expect_code(0);
    let rep = t.json("o/report.json");
    assert_eq!(rep["segmentation"]["patches"], 4, "{}", rep["segmentation"]);
    let faces = t.json("o/faces.json");
    let n = faces["triangles"].as_u64().unwrap() as usize;
    let cad = faces["cad_face"].as_array().unwrap();
    let patch = faces["patch"].as_array().unwrap();
    assert_eq!((cad.len(), patch.len()), (n, n));
    let top: Vec<usize> = (0..n).filter(|&f| cad[f] == 5).collect();
    assert!(!top.is_empty());
    assert!(
        top.iter().all(|&f| patch[f].is_null()),
        "the skipped top is painted"
    );
    assert!((0..n).any(|f| !patch[f].is_null()), "the sides are painted");
    let planned = std::fs::read_to_string(t.join("o/project.toml")).unwrap();
    assert!(planned.contains("skip_cad_faces = [5]"), "{planned}");
}

#[test]
fn a_part_narrower_than_the_spot_is_sprayed_as_its_box() {
    // Regression (issue 8): a 64 × 105 mm housing under the 100 mm spot split into 54 patches
    // of a few cm², each with its own raster coating the whole part: mean film 210 µm for the
    // 52 µm target, CV 63 %. An 80 mm cube (the built-in one at 0.4 scale) stands for such a
    // part here: sprayed as its enclosing box, its film is near the target.
    let t = TestDir::new();
    t.run(&["new", "p.toml"]).expect_code(0);
    let p = String::from_utf8(t.read("p.toml"))
        .unwrap()
        .replacen("shape = \"demonstrator\"", "shape = \"cube\"", 1)
        .replacen("triangles = 20000", "triangles = 3000\nscale = 0.4", 1);
    std::fs::write(t.join("small.toml"), p).unwrap();
    t.run(&[
        "plan",
        "--project",
        "small.toml",
        "--out",
        "o",
        "--reproducible",
    ])
    .expect_code(0);
    let rep = t.json("o/report.json");
    let warned = rep["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w["code"] == "small-part");
    assert!(warned, "{}", rep["warnings"]);
    let film = &rep["coating"][0]["film"];
    let (mean, target) = (
        film["mean_um"].as_f64().unwrap(),
        film["target_um"].as_f64().unwrap(),
    );
    assert!((mean / target - 1.0).abs() < 0.2, "{film}");
    assert!(film["cv_percent"].as_f64().unwrap() < 15.0, "{film}");
    assert!(film["coverage_percent"].as_f64().unwrap() > 99.5, "{film}");
    // The strokes belong to the box's sides, not to the cube's patches.
    let paths = t.json("o/paths.json");
    for s in paths["paths"][0]["segments"].as_array().unwrap() {
        assert!(s["patch"].is_null(), "{}", s["patch"]);
    }
}
