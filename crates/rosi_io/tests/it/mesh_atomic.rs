//! Atomic replacement by `write_mesh_path` and `write_atomic`.

use rosi_io::mesh::{read_mesh_path, write_atomic, write_mesh_path, ReadOptions, WriteOptions};

use crate::mesh_common::octahedron;

fn dir_entries(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("read_dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_failed_write_leaves_the_existing_file_untouched_and_no_temp_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = dir.path().join("part.stl");
    write_mesh_path(&p, &octahedron(0.1), &WriteOptions::default()).expect("write");
    let before = std::fs::read(&p).expect("read");
    // A writer that fails half-way, after writing plenty of bytes.
    let r = write_atomic(&p, |w| {
        w.write_all(&[0u8; 100_000])?;
        Err(std::io::Error::other("disk on fire"))
    });
    assert_eq!(r.expect_err("must fail").to_string(), "disk on fire");
    assert_eq!(std::fs::read(&p).expect("read"), before, "old file intact");
    assert_eq!(
        dir_entries(dir.path()),
        vec!["part.stl".to_owned()],
        "temp file removed"
    );
    let m = read_mesh_path(&p, &ReadOptions::default()).expect("still readable");
    assert_eq!(m.face_count(), 8);
}

#[test]
fn a_successful_write_replaces_the_file_completely() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = dir.path().join("part.ply");
    std::fs::write(&p, vec![b'x'; 1_000_000]).expect("seed a long file");
    write_mesh_path(&p, &octahedron(0.1), &WriteOptions::default()).expect("write");
    let data = std::fs::read(&p).expect("read");
    assert!(
        data.len() < 10_000,
        "not the old long file with new data on top"
    );
    assert!(data.starts_with(b"ply\n"));
    assert_eq!(dir_entries(dir.path()), vec!["part.ply".to_owned()]);
    assert_eq!(
        read_mesh_path(&p, &ReadOptions::default())
            .expect("read")
            .face_count(),
        8
    );
}

#[cfg(unix)]
#[test]
fn permissions_of_an_existing_file_are_kept() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().expect("tempdir");
    let p = dir.path().join("part.obj");
    std::fs::write(&p, "old").expect("write");
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o640)).expect("chmod");
    write_mesh_path(&p, &octahedron(0.1), &WriteOptions::default()).expect("write");
    assert_eq!(
        std::fs::metadata(&p).expect("meta").permissions().mode() & 0o777,
        0o640
    );
    let q = dir.path().join("new.obj");
    write_mesh_path(&q, &octahedron(0.1), &WriteOptions::default()).expect("write");
    assert_eq!(
        std::fs::metadata(&q).expect("meta").permissions().mode() & 0o777,
        0o644
    );
}
