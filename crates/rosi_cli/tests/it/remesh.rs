//! `rosi3d remesh`: the real binary on a generated cube and on bad input.

use crate::util::TestDir;

#[test]
fn remesh_a_cube_writes_the_mesh_and_reports_before_and_after() {
    let t = TestDir::new();
    t.run(&["shape", "cube", "--triangles", "300", "-o", "cube.stl"])
        .expect_code(0);
    let r = t
        .run(&[
            "remesh",
            "cube.stl",
            "-o",
            "out.ply",
            "--edge-length",
            "20",
            "--iterations",
            "5",
            "--json",
        ])
        .expect_code(0);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["target_edge_length_mm"], 20.0);
    assert_eq!(j["iterations"].as_array().unwrap().len(), 5);
    assert_eq!(j["corners"], 8);
    // CPU time of the remeshing and of the whole call (all threads) beside the wall time.
    let cpu = j["cpu_seconds"].as_f64().unwrap();
    let call = j["call_cpu_seconds"].as_f64().unwrap();
    assert!(cpu > 0.0 && cpu <= call && call < 60.0, "{cpu} {call}");
    let (b, a) = (&j["before"], &j["after"]);
    assert_eq!(a["closed"], true);
    assert_eq!(a["non_manifold_edges"], 0);
    assert_eq!(a["components"], 1);
    // Equilateral is 0.5; the bar is q = 2 r/R ≥ 0.9 at the median.
    assert!(a["radius_ratio"]["median"].as_f64().unwrap() >= 0.45, "{a}");
    assert!(a["valence"]["max"].as_u64().unwrap() <= 9, "{a}");
    let area = |m: &serde_json::Value| m["area_mm2"].as_f64().unwrap();
    assert!((area(a) - area(b)).abs() < 1e-6 * area(b));
    for k in 0..3 {
        let s = a["size_mm"][k].as_f64().unwrap();
        assert!((s - 200.0).abs() < 1e-6, "{a}");
    }
    // The written file reads back with the same figures.
    let s = t.run(&["mesh-stats", "out.ply", "--json"]).expect_code(0);
    let m: serde_json::Value = serde_json::from_str(&s.stdout).unwrap();
    assert_eq!(m["triangles"], a["triangles"]);
    assert_eq!(m["closed"], true);
}

#[test]
fn remesh_prints_a_table_by_default() {
    let t = TestDir::new();
    t.run(&["shape", "torus", "--triangles", "800", "-o", "t.obj"])
        .expect_code(0);
    let r = t
        .run(&["remesh", "t.obj", "-o", "r.stl", "--iterations", "2"])
        .expect_code(0);
    assert!(r.stdout.contains("remeshed t.obj → r.stl"), "{}", r.stdout);
    assert!(r.stdout.contains("valence max"), "{}", r.stdout);
    assert!(t.join("r.stl").is_file());
}

#[test]
fn remesh_rejects_bad_input_with_exit_code_2() {
    let t = TestDir::new();
    t.run(&["shape", "cube", "--triangles", "100", "-o", "c.stl"])
        .expect_code(0);
    for (args, what) in [
        (
            vec!["remesh", "c.stl", "-o", "o.stl", "--edge-length", "-1"],
            "--edge-length",
        ),
        (
            vec!["remesh", "c.stl", "-o", "o.stl", "--edge-length", "0"],
            "--edge-length",
        ),
        (
            vec!["remesh", "c.stl", "-o", "o.xyz"],
            "unknown output format",
        ),
        (
            vec!["remesh", "c.stl", "-o", "o.stl", "--feature-angle", "200"],
            "--feature-angle",
        ),
        (vec!["remesh", "missing.stl", "-o", "o.stl"], "missing.stl"),
        (
            vec!["remesh", "c.stl", "-o", "o.stl", "--edge-length", "0.001"],
            "triangles",
        ),
    ] {
        let r = t.run(&args).expect_code(2);
        assert!(r.stderr.contains(what), "{args:?}: {}", r.stderr);
        assert!(!t.join("o.stl").exists(), "{args:?} wrote a file");
    }
    let r = t.run(&["remesh", "--help"]).expect_code(0);
    assert!(r.stdout.contains("--edge-length <MM>"), "{}", r.stdout);
}
