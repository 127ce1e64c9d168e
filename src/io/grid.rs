//! Structured grids (PLOT3D, the built-in lattices) split into tets.

use super::loaded::HexSplit;
use ptkit_reference::mesh::signed_volume;

/// Corners of cell (i,j,k) in the datasets README numbering: v0=(i,j,k), v1=(i+1,j,k),
/// v2=(i+1,j+1,k), v3=(i,j+1,k), v4..v7 the same at k+1.
const CORNER: [[usize; 3]; 8] = [
    [0, 0, 0],
    [1, 0, 0],
    [1, 1, 0],
    [0, 1, 0],
    [0, 0, 1],
    [1, 0, 1],
    [1, 1, 1],
    [0, 1, 1],
];

/// Even-parity 5-tet split (README): its face diagonals match the odd split's.
const FIVE_EVEN: [[usize; 4]; 5] = [
    [0, 1, 3, 4],
    [1, 2, 3, 6],
    [1, 4, 5, 6],
    [3, 4, 6, 7],
    [1, 3, 4, 6],
];
const FIVE_ODD: [[usize; 4]; 5] = [
    [0, 1, 2, 5],
    [0, 2, 3, 7],
    [0, 4, 5, 7],
    [2, 5, 6, 7],
    [0, 2, 7, 5],
];
/// Six tets around the 0–6 diagonal; every cell uses the same diagonals, so faces
/// conform without parity.
const SIX: [[usize; 4]; 6] = [
    [0, 1, 2, 6],
    [0, 2, 3, 6],
    [0, 3, 7, 6],
    [0, 7, 4, 6],
    [0, 4, 5, 6],
    [0, 5, 1, 6],
];

/// Tets of an `nx×ny×nz` point grid (i fastest). `keep(cell_corner_ids)` may drop a
/// cell (blanked points). Each tet is written with positive volume when the grid is
/// left-handed too (the orientation of a split is ours to choose), so only genuinely
/// degenerate cells show up in validation.
pub fn structured_tets(
    dims: [usize; 3],
    positions: &[[f32; 3]],
    split: HexSplit,
    mut keep: impl FnMut(&[u32; 8]) -> bool,
) -> (Vec<[u32; 4]>, usize) {
    let [nx, ny, nz] = dims;
    let cells = nx.saturating_sub(1) * ny.saturating_sub(1) * nz.saturating_sub(1);
    let per = match split {
        HexSplit::Five => 5,
        HexSplit::Six => 6,
    };
    let mut tets = Vec::with_capacity(cells * per);
    let mut dropped = 0;
    let id = |i: usize, j: usize, k: usize| (i + nx * (j + ny * k)) as u32;
    for k in 0..nz.saturating_sub(1) {
        for j in 0..ny.saturating_sub(1) {
            for i in 0..nx.saturating_sub(1) {
                let v: [u32; 8] = CORNER.map(|c| id(i + c[0], j + c[1], k + c[2]));
                if !keep(&v) {
                    dropped += 1;
                    continue;
                }
                let pattern: &[[usize; 4]] = match split {
                    HexSplit::Five if (i + j + k) % 2 == 0 => &FIVE_EVEN,
                    HexSplit::Five => &FIVE_ODD,
                    HexSplit::Six => &SIX,
                };
                for t in pattern {
                    tets.push(oriented(positions, t.map(|c| v[c])));
                }
            }
        }
    }
    (tets, dropped)
}

/// The tet with its last two vertices swapped if its signed volume is negative.
pub(crate) fn oriented(positions: &[[f32; 3]], mut t: [u32; 4]) -> [u32; 4] {
    let p = t.map(|v| {
        let q = positions[v as usize];
        [q[0] as f64, q[1] as f64, q[2] as f64]
    });
    if signed_volume(&p) < 0.0 {
        t.swap(2, 3);
    }
    t
}
