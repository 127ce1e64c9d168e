//! VTK cells to tets, and data arrays to the per-vertex scalar.
//!
//! Non-tet cells are split conformingly by the minimum-vertex-index rule (Dompierre et
//! al. 1999): every quadrilateral face is cut along the diagonal through its smallest
//! global vertex index, which both cells sharing the face agree on; the cell is then
//! the cone from its smallest-index vertex `v` over the (triangulated) faces that do
//! not contain `v`. Faces through `v` are cut through `v` by the cone, which is the
//! same diagonal the rule picks, so the split conforms across cells.

use super::error::{MeshIoError, Result};
use super::grid::oriented;
use super::loaded::{finish, CellDataMode, LoadedMesh, ReadOptions};

/// VTK cell type numbers this reader knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellType {
    Tet,
    Voxel,
    Hex,
    Wedge,
    Pyramid,
    /// Not a volume cell (vertex, line, triangle, polygon, …): skipped.
    Skipped,
}

impl CellType {
    /// The cell kind for a VTK type id and how many corner nodes it uses; quadratic
    /// and higher-order cells are read by their corner nodes, which VTK stores first.
    pub fn from_vtk(t: u8) -> Option<(CellType, usize)> {
        Some(match t {
            10 | 24 | 71 => (CellType::Tet, 4),
            11 => (CellType::Voxel, 8),
            12 | 25 | 29 | 33 | 72 => (CellType::Hex, 8),
            13 | 26 | 32 | 73 => (CellType::Wedge, 6),
            14 | 27 | 74 => (CellType::Pyramid, 5),
            1..=9 | 21 | 22 | 23 | 28 | 30 | 31 | 34 | 35 | 36 | 37 | 68 | 69 | 70 => {
                (CellType::Skipped, 0)
            }
            _ => return None,
        })
    }
}

/// Tets made from one cell of each kind (for counting).
pub fn split_cell_count(t: CellType) -> usize {
    match t {
        CellType::Tet => 1,
        CellType::Voxel | CellType::Hex => 6,
        CellType::Wedge => 3,
        CellType::Pyramid => 2,
        CellType::Skipped => 0,
    }
}

// Faces as outward counter-clockwise loops of local corners (VTK ordering).
const HEX_FACES: [&[usize]; 6] = [
    &[0, 3, 2, 1],
    &[4, 5, 6, 7],
    &[0, 1, 5, 4],
    &[1, 2, 6, 5],
    &[2, 3, 7, 6],
    &[3, 0, 4, 7],
];
const WEDGE_FACES: [&[usize]; 5] = [
    &[0, 1, 2],
    &[3, 5, 4],
    &[0, 3, 4, 1],
    &[1, 4, 5, 2],
    &[2, 5, 3, 0],
];
const PYRAMID_FACES: [&[usize]; 5] = [
    &[0, 3, 2, 1],
    &[0, 1, 4],
    &[1, 2, 4],
    &[2, 3, 4],
    &[3, 0, 4],
];

/// Appends the tets of one cell (global vertex ids `v`, corners only).
pub fn split_cell(kind: CellType, v: &[u32], positions: &[[f32; 3]], out: &mut Vec<[u32; 4]>) {
    let faces: &[&[usize]] = match kind {
        CellType::Tet => {
            out.push([v[0], v[1], v[2], v[3]]);
            return;
        }
        CellType::Voxel => {
            // Voxel corners are in x-fastest lattice order; reorder to hex order.
            let h = [v[0], v[1], v[3], v[2], v[4], v[5], v[7], v[6]];
            split_cell(CellType::Hex, &h, positions, out);
            return;
        }
        CellType::Hex => &HEX_FACES,
        CellType::Wedge => &WEDGE_FACES,
        CellType::Pyramid => &PYRAMID_FACES,
        CellType::Skipped => return,
    };
    let apex = v.iter().copied().min().unwrap_or(0);
    for f in faces {
        if f.iter().any(|&l| v[l] == apex) {
            continue;
        }
        if f.len() == 3 {
            out.push(oriented(positions, [apex, v[f[0]], v[f[1]], v[f[2]]]));
        } else {
            // Rotate so the smallest index comes first; cut along its diagonal.
            let r = (0..4).min_by_key(|&i| v[f[i]]).unwrap_or(0);
            let q = [
                v[f[r]],
                v[f[(r + 1) % 4]],
                v[f[(r + 2) % 4]],
                v[f[(r + 3) % 4]],
            ];
            out.push(oriented(positions, [apex, q[0], q[1], q[2]]));
            out.push(oriented(positions, [apex, q[0], q[2], q[3]]));
        }
    }
}

/// A named data array: `ncomp` components per tuple, values as f64.
#[derive(Clone, Debug)]
pub struct DataArray {
    pub name: String,
    pub ncomp: usize,
    pub values: Vec<f64>,
}

impl DataArray {
    /// The scalar of tuple `i`: the value, or the magnitude of a vector.
    pub fn scalar(&self, i: usize) -> f64 {
        if self.ncomp == 1 {
            self.values[i]
        } else {
            let t = &self.values[i * self.ncomp..(i + 1) * self.ncomp];
            t.iter().map(|x| x * x).sum::<f64>().sqrt()
        }
    }
}

/// An unstructured grid as a VTK file holds it.
pub struct Unstructured {
    pub points: Vec<[f32; 3]>,
    /// `offsets[c]..offsets[c+1]` indexes `connectivity` for cell c.
    pub offsets: Vec<usize>,
    pub connectivity: Vec<i64>,
    pub types: Vec<u8>,
    pub point_data: Vec<DataArray>,
    pub cell_data: Vec<DataArray>,
}

/// Counts, finite points and array sizes agree with the cells.
fn validate(what: &str, u: &Unstructured) -> Result<()> {
    let ncells = u.types.len();
    let npts = u.points.len();
    if u.offsets.len() != ncells + 1 {
        return Err(MeshIoError::in_file(
            what,
            format!(
                "{} cell types but {} cells in the connectivity",
                ncells,
                u.offsets.len().saturating_sub(1)
            ),
        ));
    }
    if npts > u32::MAX as usize {
        return Err(MeshIoError::in_file(
            what,
            format!("{npts} points do not fit 32-bit vertex indices"),
        ));
    }
    for (i, p) in u.points.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(MeshIoError::in_file(
                what,
                format!("point {i}: non-finite coordinate {p:?}"),
            ));
        }
    }
    for (arrays, kind, n) in [
        (&u.point_data, "point", npts),
        (&u.cell_data, "cell", ncells),
    ] {
        for a in arrays.iter() {
            if a.values.len() != n * a.ncomp {
                return Err(MeshIoError::in_file(
                    what,
                    format!(
                        "{kind} array `{}` has {} values, expected {}×{}",
                        a.name,
                        a.values.len(),
                        n,
                        a.ncomp
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The array the scalar comes from.
#[derive(Clone, Copy)]
enum Pick<'a> {
    Point(&'a DataArray),
    Cell(&'a DataArray),
    Zero,
}

/// By name (point data first), else the first point array, else the first cell array,
/// else zero.
fn pick_array<'a>(what: &str, u: &'a Unstructured, opts: &ReadOptions) -> Result<Pick<'a>> {
    let Some(n) = &opts.scalar else {
        return Ok(match (u.point_data.first(), u.cell_data.first()) {
            (Some(a), _) => Pick::Point(a),
            (None, Some(a)) => Pick::Cell(a),
            _ => Pick::Zero,
        });
    };
    if let Some(a) = u.point_data.iter().find(|a| &a.name == n) {
        return Ok(Pick::Point(a));
    }
    if let Some(a) = u.cell_data.iter().find(|a| &a.name == n) {
        return Ok(Pick::Cell(a));
    }
    let names: Vec<String> = u
        .point_data
        .iter()
        .map(|a| format!("`{}` (point)", a.name))
        .chain(u.cell_data.iter().map(|a| format!("`{}` (cell)", a.name)))
        .collect();
    Err(MeshIoError::in_file(
        what,
        format!(
            "no array named `{n}`; arrays: {}",
            if names.is_empty() {
                "none".into()
            } else {
                names.join(", ")
            }
        ),
    ))
}

/// The tets of every volume cell, and what the scalar needs to know of them.
#[derive(Default)]
struct Split {
    tets: Vec<[u32; 4]>,
    /// The source cell of each tet (only when the scalar is cell data).
    cell_of_tet: Vec<u32>,
    /// Per-cell mode: every cell's own copies of its corners, and their (constant) scalar.
    dup_points: Vec<[f32; 3]>,
    dup_scalars: Vec<f32>,
    /// Non-volume cells skipped.
    skipped: usize,
    /// Some points may be unused (skipped cells, higher-order nodes).
    reduced: bool,
}

/// Splits every cell into tets; with `per_cell`, each cell gets its own vertices.
fn split_cells(what: &str, u: &Unstructured, pick: Pick, per_cell: bool) -> Result<Split> {
    let ncells = u.types.len();
    let npts = u.points.len();
    let mut corner_ids = [0u32; 8];
    let mut s = Split {
        tets: Vec::with_capacity(ncells * 2),
        ..Split::default()
    };
    let track_cells = matches!(pick, Pick::Cell(_));
    let mut cell_tets: Vec<[u32; 4]> = Vec::with_capacity(8);
    for c in 0..ncells {
        let (lo, hi) = (u.offsets[c], u.offsets[c + 1]);
        if lo > hi || hi > u.connectivity.len() {
            return Err(MeshIoError::in_file(
                what,
                format!(
                    "cell {c}: offsets {lo}..{hi} outside the connectivity (length {})",
                    u.connectivity.len()
                ),
            ));
        }
        let (kind, corners) = CellType::from_vtk(u.types[c]).ok_or_else(|| {
            MeshIoError::in_file(
                what,
                format!("cell {c}: unknown VTK cell type {}", u.types[c]),
            )
        })?;
        if kind == CellType::Skipped {
            s.skipped += 1;
            s.reduced = true;
            continue;
        }
        if hi - lo < corners {
            return Err(MeshIoError::in_file(
                what,
                format!(
                    "cell {c}: type {} needs at least {corners} nodes, has {}",
                    u.types[c],
                    hi - lo
                ),
            ));
        }
        if hi - lo > corners {
            s.reduced = true;
        }
        for k in 0..corners {
            let i = u.connectivity[lo + k];
            if i < 0 || i as u64 >= npts as u64 {
                return Err(MeshIoError::in_file(
                    what,
                    format!("cell {c}: point index {i} out of range (0..{npts})"),
                ));
            }
            corner_ids[k] = i as u32;
        }
        let before = s.tets.len();
        if per_cell {
            // Each cell gets its own copies of its corners, so the scalar is constant on it.
            let base = s.dup_points.len() as u32;
            let mut local = [0u32; 8];
            for k in 0..corners {
                s.dup_points.push(u.points[corner_ids[k] as usize]);
                local[k] = base + k as u32;
            }
            let value = match pick {
                Pick::Cell(a) => a.scalar(c) as f32,
                _ => 0.0,
            };
            s.dup_scalars.extend(std::iter::repeat_n(value, corners));
            // Split with global ids to keep the conforming diagonals, then relabel.
            cell_tets.clear();
            split_cell(kind, &corner_ids[..corners], &u.points, &mut cell_tets);
            for t in cell_tets.iter() {
                s.tets.push(t.map(|g| {
                    let k = corner_ids[..corners]
                        .iter()
                        .position(|&x| x == g)
                        .unwrap_or(0);
                    local[k]
                }));
            }
        } else {
            split_cell(kind, &corner_ids[..corners], &u.points, &mut s.tets);
        }
        if track_cells {
            s.cell_of_tet
                .extend(std::iter::repeat_n(c as u32, s.tets.len() - before));
        }
    }
    Ok(s)
}

/// The per-vertex scalar on the shared points: the point array, the volume-weighted
/// average of the cell values around each point, or zero.
fn point_scalars(pick: Pick, positions: &[[f32; 3]], split: &Split) -> (String, Vec<f32>) {
    let npts = positions.len();
    match pick {
        Pick::Point(a) => (
            a.name.clone(),
            (0..npts).map(|i| a.scalar(i) as f32).collect(),
        ),
        Pick::Cell(a) => {
            let mut sum = vec![0f64; npts];
            let mut w = vec![0f64; npts];
            for (t, tet) in split.tets.iter().enumerate() {
                let p = tet.map(|v| {
                    let q = positions[v as usize];
                    [q[0] as f64, q[1] as f64, q[2] as f64]
                });
                let vol = ptkit_reference::mesh::signed_volume(&p).abs();
                let val = a.scalar(split.cell_of_tet[t] as usize);
                for &v in tet {
                    sum[v as usize] += vol * val;
                    w[v as usize] += vol;
                }
            }
            let scalars = (0..npts)
                .map(|i| {
                    if w[i] > 0.0 {
                        (sum[i] / w[i]) as f32
                    } else {
                        0.0
                    }
                })
                .collect();
            (a.name.clone(), scalars)
        }
        Pick::Zero => ("(none)".into(), vec![0.0; npts]),
    }
}

/// Drops points no tet uses (mid-edge nodes, points of skipped cells), renumbering the
/// rest in the order the tets first use them.
fn drop_unused(
    positions: &[[f32; 3]],
    scalars: &[f32],
    tets: &mut [[u32; 4]],
) -> (Vec<[f32; 3]>, Vec<f32>) {
    let mut map = vec![u32::MAX; positions.len()];
    let mut next = 0u32;
    for t in tets.iter_mut() {
        for v in t.iter_mut() {
            let m = &mut map[*v as usize];
            if *m == u32::MAX {
                *m = next;
                next += 1;
            }
            *v = *m;
        }
    }
    let mut np = vec![[0f32; 3]; next as usize];
    let mut ns = vec![0f32; next as usize];
    for (old, &new) in map.iter().enumerate() {
        if new != u32::MAX {
            np[new as usize] = positions[old];
            ns[new as usize] = scalars[old];
        }
    }
    (np, ns)
}

/// Splits, picks the scalar and validates.
pub fn assemble(what: &str, u: Unstructured, opts: &ReadOptions) -> Result<LoadedMesh> {
    validate(what, &u)?;
    let ncells = u.types.len();
    let pick = pick_array(what, &u, opts)?;
    let per_cell = matches!(pick, Pick::Cell(_)) && opts.cell_data == CellDataMode::PerCell;
    let mut split = split_cells(what, &u, pick, per_cell)?;
    let (scalar_name, positions, scalars) = if per_cell {
        let name = match pick {
            Pick::Cell(a) => a.name.clone(),
            _ => String::new(),
        };
        let (p, s) = (
            std::mem::take(&mut split.dup_points),
            std::mem::take(&mut split.dup_scalars),
        );
        (name, p, s)
    } else {
        let (name, s) = point_scalars(pick, &u.points, &split);
        if split.reduced {
            let (p, s) = drop_unused(&u.points, &s, &mut split.tets);
            (name, p, s)
        } else {
            (name, u.points, s)
        }
    };
    let (tets, skipped) = (split.tets, split.skipped);
    if let Some((i, s)) = scalars.iter().enumerate().find(|(_, s)| !s.is_finite()) {
        return Err(MeshIoError::in_file(
            what,
            format!("array `{scalar_name}`: value {s} at vertex {i} is not finite"),
        ));
    }
    let mut m = finish(what, positions, scalars, tets, scalar_name)?;
    m.source_cells = ncells;
    m.skipped_cells = skipped;
    if skipped > 0 {
        m.notes.push(format!("{skipped} non-volume cells skipped"));
    }
    Ok(m)
}
