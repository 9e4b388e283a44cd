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
