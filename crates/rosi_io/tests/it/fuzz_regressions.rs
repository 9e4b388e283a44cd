//! Inputs found by fuzzing (`fuzz/`), shrunk; each must give an error or a mesh, never a panic or
//! a hang. Named `fuzzing_case_NN` in the order found.

use rosi_io::mesh::{parse_bytes, MeshBuilder, MeshFormat};

/// Parse; return whether it succeeded (the point is that it returns at all).
fn parse(data: &[u8], format: MeshFormat) -> bool {
    parse_bytes(data, format, &mut MeshBuilder::new()).is_ok()
}

/// An element with no properties and a huge count must not loop for ever (found in review
/// while writing the fuzz targets, before the first run; kept here with the fuzz cases).
#[test]
fn fuzzing_case_00_empty_element_with_huge_count() {
    let data = b"ply\nformat ascii 1.0\nelement junk 18446744073709551615\nend_header\n";
    assert!(parse(data, MeshFormat::Ply));
}

/// The committed seed corpus is made of valid files: each reads into a non-empty mesh.
#[test]
fn seed_corpus_files_are_valid_meshes() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus");
    let mut seen = 0;
    for (dir, format) in [
        ("stl", MeshFormat::Stl),
        ("obj", MeshFormat::Obj),
        ("ply", MeshFormat::Ply),
    ] {
        for entry in std::fs::read_dir(root.join(dir)).expect("corpus dir") {
            let path = entry.expect("entry").path();
            let data = std::fs::read(&path).expect("read seed");
            let mut b = MeshBuilder::new();
            parse_bytes(&data, format, &mut b)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(b.triangle_count() > 0, "{}", path.display());
            seen += 1;
        }
    }
    assert!(seen >= 9, "only {seen} seeds");
}
