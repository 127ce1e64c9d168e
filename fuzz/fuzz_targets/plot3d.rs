//! libFuzzer target: the PLOT3D reader on an XYZ file and a Q file cut from one input
//! (the first two bytes, big-endian, give the XYZ file's length).
#![no_main]

use libfuzzer_sys::fuzz_target;
use ptkit::io::{read_plot3d_bytes, ReadOptions};

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let n = (u16::from_be_bytes([data[0], data[1]]) as usize).min(data.len() - 2);
    let (xyz, q) = data[2..].split_at(n);
    let _ = read_plot3d_bytes("fuzzxyz.bin", xyz, q, &ReadOptions::default());
});
