//! `rosi3d import`: run the real binary (it hosts its own CAD worker).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const CAD_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/cad");

#[expect(clippy::print_stderr, reason = "tests say why they skip")]
fn sample(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(CAD_DIR).join(name);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("skipped: sample CAD file {} not found", p.display());
        None
    }
}

fn rosi3d(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rosi3d"))
        .args(args)
        .env_remove("ROSI3D_CAD_WORKER")
        .output()
        .expect("rosi3d runs")
}

fn os(s: &Path) -> &std::ffi::OsStr {
    s.as_os_str()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn imports_step_to_stl_with_json_report() {
    let Some(input) = sample("featuretype.STEP") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("part.stl");
    let o = rosi3d(&[
        "import".as_ref(),
        os(&input),
        "-o".as_ref(),
        os(&out),
        "--json".as_ref(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    let r = &v["report"];
    assert_eq!(r["format"], "step");
    assert_eq!(r["cad_faces"], 96);
    assert_eq!(r["solids"], 1);
    assert!(
        r["area_deviation"].as_f64().is_some_and(|d| d.abs() < 5e-3),
        "{r}"
    );
    let tris = r["triangles"].as_u64().expect("triangles");
    // Binary STL: 84-byte header + 50 bytes per triangle.
    let len = std::fs::metadata(&out).expect("written").len();
    assert_eq!(len, 84 + 50 * tris, "STL size");
    for key in ["read_s", "transfer_s", "mesh_s", "weld_s", "total_s"] {
        assert!(r["times"][key].as_f64().is_some(), "missing time {key}");
    }
}

#[test]
fn imports_iges_to_ply_with_options_and_text_report() {
    let Some(input) = sample("OCC8842_cylinder_CATIA.igs") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("cyl.ply");
    let o = rosi3d(&[
        "import".as_ref(),
        os(&input),
        "-o".as_ref(),
        os(&out),
        "--linear-deflection".as_ref(),
        "0.05".as_ref(),
        "--angular-deflection".as_ref(),
        "10".as_ref(),
        "--timeout".as_ref(),
        "60".as_ref(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("4 CAD faces"), "{text}");
    assert!(text.contains("deflection 0.0500 mm, 10.0°"), "{text}");
    assert!(text.contains("1 solids (1 from sewing)"), "{text}");
    let head = std::fs::read(&out).expect("ply written");
    assert!(head.starts_with(b"ply"), "not a PLY file");
}

#[test]
fn bad_inputs_exit_2_with_a_message() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("x.stl");
    let garbage = dir.path().join("garbage.step");
    std::fs::write(
        &garbage,
        b"\x00\x01 definitely not STEP \xff\xfe".repeat(100),
    )
    .expect("write");
    let empty = dir.path().join("empty.igs");
    std::fs::write(&empty, b"").expect("write");
    let wrong = dir.path().join("model.dxf");
    std::fs::write(&wrong, b"0\nSECTION\n").expect("write");
    let missing = dir.path().join("missing.stp");
    for (input, needle) in [
        (&garbage, "reader failed"),
        (&empty, "empty"),
        (&wrong, "not a STEP or IGES"),
        (&missing, "cannot read"),
    ] {
        let o = rosi3d(&["import".as_ref(), os(input), "-o".as_ref(), os(&out)]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{}: {}",
            input.display(),
            stderr(&o)
        );
        let err = stderr(&o);
        assert!(
            err.contains(needle) && err.contains(&*input.to_string_lossy()),
            "{err}"
        );
    }
    assert!(!out.exists(), "an output was written for a bad input");
}

#[test]
fn bad_output_extension_and_options_exit_2() {
    let Some(input) = sample("OCC8842_cylinder_CATIA.igs") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let o = rosi3d(&[
        "import".as_ref(),
        os(&input),
        "-o".as_ref(),
        os(&dir.path().join("x.step")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = rosi3d(&[
        "import".as_ref(),
        os(&input),
        "-o".as_ref(),
        os(&dir.path().join("x.stl")),
        "--linear-deflection".as_ref(),
        "-1".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
