//! Inputs found by fuzzing (`fuzz/`), shrunk; each must give an error or a mesh, never a panic or
//! a hang. Named `fuzzing_case_NN` in the order found.

use rosi_io::mesh::{parse_bytes, MeshBuilder, MeshFormat};

/// Parse; return whether it succeeded (the point is that it returns at all).
fn parse(data: &[u8], format: MeshFormat) -> bool {
    parse_bytes(data, format, &mut MeshBuilder::new()).is_ok()
}

/// An element with no properties and a huge count must not loop for ever.
#[test]
fn fuzzing_case_00_empty_element_with_huge_count() {
    let data = b"ply\nformat ascii 1.0\nelement junk 18446744073709551615\nend_header\n";
    assert!(parse(data, MeshFormat::Ply));
}
