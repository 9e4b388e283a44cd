//! Bad inputs give the right error, never a crash or a hang.

use std::path::Path;
use std::time::{Duration, Instant};

use rosi_cad::{import_path, CadError, CadImportOptions, WorkerCommand};

use crate::util::{opts, sample};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write");
    p
}

fn err(path: &Path, o: &CadImportOptions) -> CadError {
    match import_path(path, o) {
        Ok(c) => panic!(
            "{} imported ({} triangles)",
            path.display(),
            c.mesh.face_count()
        ),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(&*path.to_string_lossy()),
                "message does not name the file: {msg}"
            );
            e
        }
    }
}

#[test]
fn missing_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let e = err(&dir.path().join("nope.step"), &opts());
    assert!(matches!(e, CadError::Io { .. }), "{e:?}");
}

#[test]
fn empty_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["empty.step", "empty.igs"] {
        let e = err(&write(dir.path(), name, b""), &opts());
        assert!(matches!(e, CadError::Empty { .. }), "{e:?}");
    }
    let e = err(&write(dir.path(), "blank.stp", b"  \n\n "), &opts());
    assert!(matches!(e, CadError::Empty { .. }), "{e:?}");
}

#[test]
fn wrong_extension() {
    let dir = tempfile::tempdir().expect("tempdir");
    let e = err(
        &write(dir.path(), "part.stl", b"solid x\nendsolid x\n"),
        &opts(),
    );
    assert!(
        matches!(e, CadError::UnsupportedExtension { ref extension, .. } if extension == "stl"),
        "{e:?}"
    );
    let e = err(&write(dir.path(), "noext", b"ISO-10303-21;\n"), &opts());
    assert!(matches!(e, CadError::UnsupportedExtension { .. }), "{e:?}");
}

#[test]
fn garbage() {
    let dir = tempfile::tempdir().expect("tempdir");
    let junk: Vec<u8> = (0u32..20_000)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    for name in ["junk.step", "junk.igs"] {
        let e = err(&write(dir.path(), name, &junk), &opts());
        assert!(
            matches!(e, CadError::Parse { .. } | CadError::NoShape { .. }),
            "{name}: {e:?}"
        );
    }
    let text = b"hello, this is not a CAD file\nat all\n".repeat(50);
    for name in ["text.stp", "text.iges"] {
        let e = err(&write(dir.path(), name, &text), &opts());
        assert!(
            matches!(e, CadError::Parse { .. } | CadError::NoShape { .. }),
            "{name}: {e:?}"
        );
    }
}

#[test]
fn truncated_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (name, frac) in [
        ("featuretype.STEP", 0.4),
        ("rounded_cube_igesio.igs", 0.5),
        ("as1-oc-214.stp", 0.05),
    ] {
        let Some(src) = sample(name) else { return };
        let bytes = std::fs::read(&src).expect("read");
        let cut = &bytes[..(bytes.len() as f64 * frac) as usize];
        let path = write(dir.path(), &format!("cut-{name}"), cut);
        // A truncated file is either rejected or yields a partial model, with warnings; never a
        // crash, a hang or a silent success.
        match import_path(&path, &opts()) {
            Err(e) => {
                assert!(
                    !matches!(
                        e,
                        CadError::Crashed { .. }
                            | CadError::TimedOut { .. }
                            | CadError::Internal { .. }
                    ),
                    "{name}: {e}"
                );
                assert!(e.to_string().contains("cut-"), "{e}");
            }
            Ok(c) => assert!(
                !c.warnings.is_empty(),
                "{name}: truncated file imported without warnings"
            ),
        }
    }
}

#[test]
fn step_header_only_transfers_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let text = b"ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nFILE_NAME('x','',(''),(''),'','','');\nFILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\n#1=CARTESIAN_POINT('',(0.,0.,0.));\nENDSEC;\nEND-ISO-10303-21;\n";
    let e = err(&write(dir.path(), "points.step", text), &opts());
    assert!(
        matches!(e, CadError::NoShape { .. } | CadError::NoFaces { .. }),
        "{e:?}"
    );
}

/// An IGES record of 80 columns: 72 data, the section letter, a 7-digit sequence number.
fn iges_line(data: &str, section: char, seq: usize) -> String {
    format!("{data:<72}{section}{seq:>7}\n")
}

#[test]
fn wireframe_only_iges_has_no_faces() {
    // One line entity (110) between two points.
    let mut s = String::new();
    s += &iges_line("wireframe test", 'S', 1);
    s += &iges_line(
        "1H,,1H;,4Hline,8Hline.igs,4Htest,4Htest,32,38,6,308,15,4Hline,1.,2,2HMM,1,",
        'G',
        1,
    );
    s += &iges_line(
        "1.,15H20240101.000000,1E-06,100.,4Htest,4Htest,11,0,15H20240101.000000;",
        'G',
        2,
    );
    s += &iges_line(
        "     110       1       0       0       0       0       0       000000000",
        'D',
        1,
    );
    s += &iges_line(
        "     110       0       0       1       0                               0",
        'D',
        2,
    );
    s += &iges_line(
        "110,0.,0.,0.,10.,0.,0.;                                               1",
        'P',
        1,
    );
    s += &iges_line("S      1G      2D      2P      1", 'T', 1);
    let dir = tempfile::tempdir().expect("tempdir");
    let e = err(&write(dir.path(), "line.igs", s.as_bytes()), &opts());
    assert!(
        matches!(e, CadError::NoFaces { .. } | CadError::NoShape { .. }),
        "{e:?}"
    );
    if let CadError::NoFaces { message, .. } = &e {
        assert!(message.contains("edges"), "{message}");
    }
}

#[test]
fn content_decides_between_step_and_iges() {
    let Some(src) = sample("OCC8842_cylinder_CATIA.igs") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let path = write(
        dir.path(),
        "really-iges.step",
        &std::fs::read(src).expect("read"),
    );
    let cad = import_path(&path, &opts()).expect("import");
    assert_eq!(cad.report.format, rosi_cad::CadFormat::Iges);
    assert!(cad
        .warnings
        .items()
        .iter()
        .any(|w| w.code == "format-mismatch"));
}

#[test]
fn worker_crash_is_an_error() {
    let Some(src) = sample("OCC8842_cylinder_CATIA.igs") else {
        return;
    };
    let o = CadImportOptions {
        worker: Some(WorkerCommand::new("/bin/sh").with_args(["-c", "kill -SEGV $$", "sh"])),
        ..CadImportOptions::default()
    };
    let e = err(&src, &o);
    assert!(
        matches!(e, CadError::Crashed { ref status, .. } if status.contains("SIGSEGV")),
        "{e:?}"
    );
}

#[test]
fn worker_hang_times_out() {
    let Some(src) = sample("OCC8842_cylinder_CATIA.igs") else {
        return;
    };
    let o = CadImportOptions {
        worker: Some(WorkerCommand::new("/bin/sh").with_args(["-c", "exec sleep 30", "sh"])),
        timeout: Duration::from_millis(300),
        ..CadImportOptions::default()
    };
    let t0 = Instant::now();
    let e = err(&src, &o);
    assert!(matches!(e, CadError::TimedOut { .. }), "{e:?}");
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "took {:?}",
        t0.elapsed()
    );
}

#[test]
fn worker_without_result_is_an_error() {
    let Some(src) = sample("OCC8842_cylinder_CATIA.igs") else {
        return;
    };
    let o = CadImportOptions {
        worker: Some(WorkerCommand::new("/bin/sh").with_args([
            "-c",
            "echo oops >&2; exit 0",
            "sh",
        ])),
        ..CadImportOptions::default()
    };
    assert!(matches!(err(&src, &o), CadError::Crashed { .. }));
    let o = CadImportOptions {
        worker: Some(WorkerCommand::new("/nonexistent/worker")),
        ..CadImportOptions::default()
    };
    assert!(matches!(
        import_path(&src, &o),
        Err(CadError::WorkerSpawn { .. })
    ));
}

#[test]
fn invalid_options() {
    let Some(src) = sample("OCC8842_cylinder_CATIA.igs") else {
        return;
    };
    let o = CadImportOptions {
        angular_deflection_rad: f64::NAN,
        ..opts()
    };
    assert!(matches!(
        import_path(&src, &o),
        Err(CadError::InvalidOptions(_))
    ));
    let o = CadImportOptions {
        linear_deflection_m: Some(-1.0),
        ..opts()
    };
    assert!(matches!(
        import_path(&src, &o),
        Err(CadError::InvalidOptions(_))
    ));
}

#[test]
fn default_worker_is_found_next_to_the_test_binary() {
    if std::env::var_os(rosi_cad::WORKER_ENV).is_some() {
        return; // the developer chose a worker; the lookup below would not be exercised
    }
    // Test binaries live in target/*/deps, the worker one folder up.
    let w = rosi_cad::find_worker().expect("worker found");
    let want = std::fs::canonicalize(env!("CARGO_BIN_EXE_rosi3d-cad-worker")).expect("canonical");
    assert_eq!(std::fs::canonicalize(&w.program).expect("canonical"), want);
    let Some(src) = sample("rounded_cube_igesio.igs") else {
        return;
    };
    let cad =
        import_path(&src, &CadImportOptions::default()).expect("import with the default worker");
    assert_eq!(cad.report.solids, 1);
}
