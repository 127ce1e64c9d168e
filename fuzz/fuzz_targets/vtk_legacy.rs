//! libFuzzer target: the vtk_legacy mesh reader on arbitrary bytes must return Ok or a clean
//! error, never panic, hang or allocate without bound.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ptkit::io::{read_mesh_bytes, MeshFormat, ReadOptions};

fuzz_target!(|data: &[u8]| {
    let _ = read_mesh_bytes("fuzz-input", data, MeshFormat::VtkLegacy, &ReadOptions::default());
});
