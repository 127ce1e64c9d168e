//! PLOT3D whole-grid binary files: big-endian, float32, no record markers, optional
//! int32 IBLANK after z (the NASA blunt fin, combustion chamber and oxygen post).

use super::error::{MeshIoError, Result};
use super::grid::structured_tets;
use super::loaded::{finish, LoadedMesh, ReadOptions};
use crate::file_error::FileError;
use std::path::{Path, PathBuf};

/// The quantities a Q file yields, by name.
pub const QUANTITIES: [&str; 7] = [
    "density",
    "momentum-x",
    "momentum-y",
    "momentum-z",
    "energy",
    "momentum-magnitude",
    "velocity-magnitude",
];

fn be_i32(b: &[u8], at: usize) -> i32 {
    i32::from_be_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}
fn be_f32(b: &[u8], at: usize) -> f32 {
    f32::from_be_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// The Q file beside an XYZ file: the last `xyz` of the file name replaced by `q`.
pub fn q_path(xyz: &Path) -> Option<PathBuf> {
    let name = xyz.file_name()?.to_str()?;
    let at = name.rfind("xyz")?;
    Some(xyz.with_file_name(format!("{}q{}", &name[..at], &name[at + 3..])))
}

fn read_dims(path: &Path, b: &[u8]) -> Result<([usize; 3], usize)> {
    if b.len() < 12 {
        return Err(MeshIoError::at_byte(
            path.display(),
            b.len(),
            format!(
                "truncated PLOT3D header (need 12 bytes of nx ny nz, file has {})",
                b.len()
            ),
        ));
    }
    let d = [be_i32(b, 0), be_i32(b, 4), be_i32(b, 8)];
    if d.iter().any(|&n| n < 2) {
        return Err(MeshIoError::at_byte(path.display(), 0, format!("PLOT3D dimensions {:?} are not all ≥ 2 (is this a big-endian whole-grid file without record markers?)", d)));
    }
    let n = (d[0] as usize)
        .checked_mul(d[1] as usize)
        .and_then(|n| n.checked_mul(d[2] as usize))
        .filter(|&n| n <= u32::MAX as usize)
        .ok_or_else(|| {
            MeshIoError::at_byte(path.display(), 0, format!("dimensions {:?} overflow", d))
        })?;
    Ok((d.map(|x| x as usize), n))
}

pub fn read(path: &Path, opts: &ReadOptions) -> Result<LoadedMesh> {
    let xyz = std::fs::read(path).map_err(|cause| FileError::Read {
        path: path.to_path_buf(),
        cause,
    })?;
    read_bytes(path, &xyz, opts, || {
        let qp = q_path(path).ok_or_else(|| {
            MeshIoError::in_file(
                path.display(),
                "cannot derive the Q file name (no `xyz` in the file name)",
            )
        })?;
        let q = std::fs::read(&qp).map_err(|e| {
            MeshIoError::in_file(
                path.display(),
                format!("cannot read the Q file {}: {e}", qp.display()),
            )
        })?;
        Ok((qp, q))
    })
}

/// What an XYZ file holds.
struct Xyz {
    positions: Vec<[f32; 3]>,
    /// Empty when the file has none.
    iblank: Vec<i32>,
    /// Counts of the IBLANK kinds, when there are IBLANK values.
    iblank_note: Option<String>,
}

/// The grid's points (x block, y block, z block of big-endian f32), and its IBLANK
/// values with a note that counts them.
fn xyz_points(path: &Path, xyz: &[u8], dims: [usize; 3], n: usize) -> Result<Xyz> {
    let plain = 12 + 12 * n as u128;
    let blanked = 12 + 16 * n as u128;
    let has_iblank = if xyz.len() as u128 == plain {
        false
    } else if xyz.len() as u128 == blanked {
        true
    } else {
        return Err(MeshIoError::in_file(
            path.display(),
            format!(
                "file is {} bytes; a {}×{}×{} grid needs {} (xyz) or {} (xyz + IBLANK)",
                xyz.len(),
                dims[0],
                dims[1],
                dims[2],
                plain,
                blanked
            ),
        ));
    };
    let mut positions = Vec::with_capacity(n);
    for p in 0..n {
        let at = |c: usize| 12 + 4 * (c * n + p);
        let v = [be_f32(xyz, at(0)), be_f32(xyz, at(1)), be_f32(xyz, at(2))];
        if !v.iter().all(|c| c.is_finite()) {
            return Err(MeshIoError::at_byte(
                path.display(),
                at(0),
                format!("point {p}: non-finite coordinate {v:?}"),
            ));
        }
        positions.push(v);
    }
    if !has_iblank {
        return Ok(Xyz {
            positions,
            iblank: Vec::new(),
            iblank_note: None,
        });
    }
    let base = 12 + 12 * n;
    let mut iblank = Vec::with_capacity(n);
    let (mut neg, mut zero) = (0usize, 0usize);
    for p in 0..n {
        let v = be_i32(xyz, base + 4 * p);
        // 1 = field point, 0 = blanked (hole), < 0 = fringe point interpolated
        // from grid |v| of an overset set; > 1 = in the overlap of grid v.
        if v == 0 {
            zero += 1;
        } else if v < 0 {
            neg += 1;
        }
        iblank.push(v);
    }
    let note = format!(
        "IBLANK read: {} points, {zero} blanked (0), {neg} fringe (< 0), {} field (> 0)",
        n,
        n - zero - neg
    );
    Ok(Xyz {
        positions,
        iblank,
        iblank_note: Some(note),
    })
}

/// The chosen quantity of the Q file (density, momentum, energy or a magnitude) per
/// point, with its name.
fn q_scalars(
    qp: &Path,
    q: &[u8],
    dims: [usize; 3],
    n: usize,
    opts: &ReadOptions,
    notes: &mut Vec<String>,
) -> Result<(String, Vec<f32>)> {
    let (qdims, qn) = read_dims(qp, q)?;
    if qdims != dims {
        return Err(MeshIoError::at_byte(
            qp.display(),
            0,
            format!("Q dimensions {:?} differ from the grid's {:?}", qdims, dims),
        ));
    }
    let need = 12 + 16 + 20 * qn as u128;
    if (q.len() as u128) < need {
        return Err(MeshIoError::at_byte(
            qp.display(),
            q.len(),
            format!("truncated Q file (a {:?} grid needs {} bytes)", dims, need),
        ));
    }
    if q.len() as u128 > need {
        notes.push(format!(
            "Q file has {} trailing bytes after the 5 blocks (ignored)",
            q.len() as u128 - need
        ));
    }
    let name = match &opts.scalar {
        Some(s) => s.clone(),
        None => {
            // The oxygen post's density is 1.0 everywhere: default to a quantity that varies.
            let d0 = be_f32(q, 28);
            let constant = (0..n).all(|p| be_f32(q, 28 + 4 * p) == d0);
            if constant { "energy" } else { "density" }.to_string()
        }
    };
    let qa = |c: usize, p: usize| be_f32(q, 28 + 4 * (c * n + p)) as f64;
    let mut scalars = Vec::with_capacity(n);
    for p in 0..n {
        let v = match name.as_str() {
            "density" => qa(0, p),
            "momentum-x" => qa(1, p),
            "momentum-y" => qa(2, p),
            "momentum-z" => qa(3, p),
            "energy" => qa(4, p),
            "momentum-magnitude" | "velocity-magnitude" => {
                let m = (qa(1, p).powi(2) + qa(2, p).powi(2) + qa(3, p).powi(2)).sqrt();
                if name == "momentum-magnitude" {
                    m
                } else {
                    m / qa(0, p)
                }
            }
            _ => {
                return Err(MeshIoError::in_file(
                    qp.display(),
                    format!(
                        "unknown PLOT3D quantity `{name}` (expected one of {})",
                        QUANTITIES.join(", ")
                    ),
                ))
            }
        } as f32;
        if !v.is_finite() {
            return Err(MeshIoError::in_file(
                qp.display(),
                format!("point {p}: {name} is not finite ({v})"),
            ));
        }
        scalars.push(v);
    }
    Ok((name, scalars))
}

/// Reads an XYZ file already in memory; `load_q` supplies the Q file (its name for
/// messages, and its bytes) once the grid has been read, so XYZ errors come first.
pub fn read_bytes(
    path: &Path,
    xyz: &[u8],
    opts: &ReadOptions,
    load_q: impl FnOnce() -> Result<(PathBuf, Vec<u8>)>,
) -> Result<LoadedMesh> {
    let (dims, n) = read_dims(path, xyz)?;
    let Xyz {
        positions,
        iblank,
        iblank_note,
    } = xyz_points(path, xyz, dims, n)?;
    let has_iblank = iblank_note.is_some();
    let mut notes: Vec<String> = iblank_note.into_iter().collect();
    let (qp, q) = load_q()?;
    let (name, scalars) = q_scalars(&qp, &q, dims, n, opts, &mut notes)?;
    let (tets, dropped) = structured_tets(dims, &positions, opts.split, |c| {
        iblank.is_empty() || c.iter().all(|&v| iblank[v as usize] != 0)
    });
    if has_iblank {
        notes.push(format!(
            "{dropped} cells dropped for having a blanked (0) corner"
        ));
    }
    let cells = (dims[0] - 1) * (dims[1] - 1) * (dims[2] - 1);
    let mut m = finish(&path.display().to_string(), positions, scalars, tets, name)?;
    m.source_cells = cells;
    m.skipped_cells = dropped;
    m.notes = notes;
    Ok(m)
}
