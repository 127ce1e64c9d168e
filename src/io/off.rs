//! The tet `.off` layout of the PT literature (PTINT's offVol.h): `nv nt`, then
//! `x y z s` per vertex, then `i j k l` (0-based) per tet. No magic word. Unlike
//! PTINT we keep coordinates and scalars as stored (no rescaling to [−1,1] / [0,1]).

use super::error::{MeshIoError, Result};
use super::loaded::{finish, LoadedMesh};
use super::text::Cursor;
use ptkit_reference::TetMesh;
use std::fmt::Write;
use std::path::Path;

pub fn read(path: &Path, data: &[u8]) -> Result<LoadedMesh> {
    let mut c = Cursor::new(path, data);
    // Each vertex needs at least 8 bytes of text (4 numbers and separators), each tet 8.
    let nv = c.count("the vertex count", data.len() / 8)?;
    let nt = c.count("the tet count", data.len() / 8)?;
    let mut positions = Vec::with_capacity(nv);
    let mut scalars = Vec::with_capacity(nv);
    for v in 0..nv {
        c.skip_ws();
        let line = c.line;
        let p = [c.f32("x")?, c.f32("y")?, c.f32("z")?];
        let s = c.f32("scalar")?;
        if !p.iter().all(|x| x.is_finite()) || !s.is_finite() {
            return Err(MeshIoError::at_line(
                path.display(),
                line,
                format!("vertex {v}: non-finite value ({p:?}, {s})"),
            ));
        }
        positions.push(p);
        scalars.push(s);
    }
    let mut tets = Vec::with_capacity(nt);
    for t in 0..nt {
        c.skip_ws();
        let line = c.line;
        let mut q = [0u32; 4];
        for slot in &mut q {
            let i = c.i64("a vertex index")?;
            if i < 0 || i as u64 >= nv as u64 {
                return Err(MeshIoError::at_line(
                    path.display(),
                    line,
                    format!("tet {t}: vertex index {i} out of range (0..{nv})"),
                ));
            }
            *slot = i as u32;
        }
        tets.push(q);
    }
    if !c.at_end() {
        return Err(c.err(format!("unexpected data after {nv} vertices and {nt} tets")));
    }
    finish(
        &path.display().to_string(),
        positions,
        scalars,
        tets,
        "scalar".into(),
    )
}

/// Floats are printed in Rust's shortest round-trip form, so reading gives back
/// every bit.
pub fn write(mesh: &TetMesh) -> Vec<u8> {
    let mut s = String::with_capacity(mesh.num_vertices() * 40 + mesh.num_tets() * 30);
    let _ = writeln!(s, "{} {}", mesh.num_vertices(), mesh.num_tets());
    for (p, v) in mesh.positions.iter().zip(&mesh.scalars) {
        let _ = writeln!(s, "{:?} {:?} {:?} {:?}", p[0], p[1], p[2], v);
    }
    for t in &mesh.tets {
        let _ = writeln!(s, "{} {} {} {}", t[0], t[1], t[2], t[3]);
    }
    s.into_bytes()
}
