//! `rosi3d fk` / `rosi3d ik`: run the real binary.

use std::process::{Command, Output};

fn rosi3d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rosi3d"))
        .args(args)
        .output()
        .expect("rosi3d runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json_lines(o: &Output) -> Vec<serde_json::Value> {
    stdout(o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

fn close(v: &serde_json::Value, expect: &[f64], tol: f64) -> bool {
    let a = v.as_array().expect("array");
    a.len() == expect.len()
        && a.iter()
            .zip(expect)
            .all(|(x, e)| (x.as_f64().expect("number") - e).abs() < tol)
}

#[test]
fn fk_zero_pose_json() {
    let o = rosi3d(&[
        "fk",
        "--robot",
        "IRB2400_16",
        "--joints",
        "0,0,0,0,0,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    assert_eq!(v["robot"], "IRB2400_16");
    assert!(close(&v["pos_mm"], &[940.0, 0.0, 1455.0], 1e-9), "{v}");
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!(close(&v["quat"], &[h, 0.0, h, 0.0], 1e-12), "{v}");
    assert_eq!(v["confdata"], serde_json::json!([0, 0, 0, 0]));
}

#[test]
fn fk_text_and_short_model_names() {
    for (name, x) in [
        ("irb2400", "940.0000"),
        ("irb4400", "1220.0000"),
        ("irb6620", "1407.0000"),
    ] {
        let o = rosi3d(&["fk", "--robot", name, "--joints", "0,0,0,0,30,0"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let s = stdout(&o);
        assert!(s.contains("confdata: [0, 0, 0, 0]"), "{s}");
        // A5 = 30° tilts the flange down, so x shrinks.
        assert!(!s.contains(x), "{s}");
    }
}

#[test]
fn fk_with_tool_moves_tcp_along_flange_normal() {
    // At zero pose tool0 z points along +x base: a 100 mm TCP on z adds 100 mm in x.
    let o = rosi3d(&[
        "fk",
        "--robot",
        "IRB6620",
        "--joints",
        "0,0,0,0,0,0",
        "--tool",
        "0,0,100,1,0,0,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    assert!(close(&v["pos_mm"], &[1507.0, 0.0, 1855.0], 1e-9), "{v}");
    assert_eq!(v["frame"], "tcp");
}

#[test]
fn ik_returns_fk_joints_with_confdata() {
    let q = "20,10,5,40,50,-30";
    let fk = rosi3d(&["fk", "--robot", "IRB4400_60", "--joints", q, "--json"]);
    let v = &json_lines(&fk)[0];
    let p: Vec<f64> = v["pos_mm"]
        .as_array()
        .unwrap()
        .iter()
        .chain(v["quat"].as_array().unwrap())
        .map(|x| x.as_f64().unwrap())
        .collect();
    let pose = p
        .iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(",");
    let o = rosi3d(&["ik", "--robot", "irb4400", "--pose", &pose, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = &json_lines(&o)[0];
    assert_eq!(r["reachable"], true);
    let sols = r["solutions"].as_array().unwrap();
    assert_eq!(r["count"].as_u64().unwrap() as usize, sols.len());
    let hit = sols
        .iter()
        .find(|s| {
            close(
                &s["joints_deg"],
                &[20.0, 10.0, 5.0, 40.0, 50.0, -30.0],
                1e-6,
            )
        })
        .expect("original joints");
    assert_eq!(hit["confdata"], v["confdata"]);
    // Text output lists the same solutions.
    let t = rosi3d(&["ik", "--robot", "irb4400", "--pose", &pose]);
    assert!(t.status.success());
    assert!(
        stdout(&t).contains(&format!("{} solutions", sols.len())),
        "{}",
        stdout(&t)
    );
}

#[test]
fn ik_unreachable_exits_1_with_reason() {
    let o = rosi3d(&[
        "ik",
        "--robot",
        "IRB2400_16",
        "--pose",
        "4000,0,1000,1,0,0,0",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v = &json_lines(&o)[0];
    assert_eq!(v["reachable"], false);
    assert_eq!(v["reason"], "out_of_reach");
    let o = rosi3d(&[
        "ik",
        "--robot",
        "IRB2400_16",
        "--pose",
        "4000,0,1000,1,0,0,0",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("out of reach"), "{}", stdout(&o));
}

#[test]
fn bad_input_exits_2() {
    for args in [
        &["fk", "--robot", "IRB1410", "--joints", "0,0,0,0,0,0"][..],
        &["fk", "--robot", "IRB2400_16", "--joints", "0,0,0,0,0"][..],
        &["fk", "--robot", "IRB2400_16", "--joints", "0,0,a,0,0,0"][..],
        &[
            "fk",
            "--robot",
            "IRB2400_16",
            "--joints",
            "0,0,0,0,0,0",
            "--tool",
            "1,2,3",
        ][..],
        &["ik", "--robot", "IRB2400_16", "--pose", "1,2,3,0,0,0,0"][..],
        &["ik", "--robot", "IRB2400_16", "--pose", "1,2,3,1,0,0"][..],
        &["ik", "--robot", "IRB2400_16"][..],
    ] {
        let o = rosi3d(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stdout(&o));
        assert!(stderr(&o).contains("error"), "{args:?}");
    }
}

#[test]
fn csv_batches_one_json_object_per_line() {
    let dir = tempfile::tempdir().unwrap();
    let joints = dir.path().join("joints.csv");
    std::fs::write(
        &joints,
        "j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0\n\n# comment\n10,20,15,30,45,-60\n",
    )
    .unwrap();
    let o = rosi3d(&[
        "fk",
        "--robot",
        "IRB2400_16",
        "--csv",
        joints.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = json_lines(&o);
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["line"], 2);
    assert_eq!(rows[1]["line"], 5);
    // Feed the FK output back as a pose CSV.
    let mut csv = String::from("x,y,z,q1,q2,q3,q4\n");
    for r in &rows {
        let vals: Vec<String> = r["pos_mm"]
            .as_array()
            .unwrap()
            .iter()
            .chain(r["quat"].as_array().unwrap())
            .map(ToString::to_string)
            .collect();
        csv.push_str(&vals.join(","));
        csv.push('\n');
    }
    let poses = dir.path().join("poses.csv");
    std::fs::write(&poses, csv).unwrap();
    let o = rosi3d(&[
        "ik",
        "--robot",
        "IRB2400_16",
        "--csv",
        poses.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = json_lines(&o);
    assert_eq!(rows.len(), 2);
    assert!(rows[1]["solutions"]
        .as_array()
        .unwrap()
        .iter()
        .any(|s| close(
            &s["joints_deg"],
            &[10.0, 20.0, 15.0, 30.0, 45.0, -60.0],
            1e-6
        )));
    // Without --json: a CSV table for fk.
    let o = rosi3d(&[
        "fk",
        "--robot",
        "IRB2400_16",
        "--csv",
        joints.to_str().unwrap(),
    ]);
    assert!(
        stdout(&o).starts_with("line,x,y,z,q1,q2,q3,q4,cf1,cf4,cf6,cfx\n2,940,"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn bad_csv_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.csv");
    std::fs::write(&f, "j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0\n0,0,zero,0,0,0\n").unwrap();
    let o = rosi3d(&["fk", "--robot", "IRB2400_16", "--csv", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.csv:3"), "{}", stderr(&o));
    std::fs::write(&f, "a,b,c\n1,2,3\n").unwrap();
    let o = rosi3d(&["ik", "--robot", "IRB2400_16", "--csv", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.csv:1"), "{}", stderr(&o));
    let o = rosi3d(&[
        "ik",
        "--robot",
        "IRB2400_16",
        "--csv",
        dir.path().join("missing.csv").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.csv"), "{}", stderr(&o));
}
