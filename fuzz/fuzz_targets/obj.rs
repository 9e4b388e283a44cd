//! Fuzz the obj reader: any input gives a mesh or an error, never a panic, a hang or a huge
//! allocation, and never a mesh that breaks the TriMesh invariants. Both the raw reader (no
//! welding) and the full import (units, welding) run on every input.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rosi_io::mesh::{read_mesh, MeshFormat, MeshIoError, ReadOptions};

fuzz_target!(|data: &[u8]| {
    for weld in [false, true] {
        let opts = ReadOptions::default().with_weld(weld);
        if let Err(MeshIoError::Mesh { source, .. }) = read_mesh(data, MeshFormat::Obj, &opts) {
            panic!("reader produced an invalid mesh: {source}");
        }
    }
});
