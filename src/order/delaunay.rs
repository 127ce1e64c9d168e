//! Delaunay test meshes for the power sort: a small Bowyer–Watson tetrahedralisation
//! (f64 arithmetic on the f32 coordinates the mesh stores, so "Delaunay" holds for the
//! mesh as stored) of seeded random point sets. Quadratic time: meant for a few
//! thousand points. The empty-sphere property is checked by [`delaunay_violations`].

use super::power::circumsphere;
use super::OrderError;
use ptkit_reference::mesh::signed_volume;
use ptkit_reference::TetMesh;
use rand::{Rng, SeedableRng};

struct Cell {
    v: [usize; 4],
    centre: [f64; 3],
    r2: f64,
}

fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]) * (a[i] - b[i])).sum()
}

fn to64(p: [f32; 3]) -> [f64; 3] {
    [p[0] as f64, p[1] as f64, p[2] as f64]
}

fn cell(pts: &[[f64; 3]], mut v: [usize; 4]) -> Result<Cell, OrderError> {
    let mut p = v.map(|i| pts[i]);
    if signed_volume(&p) < 0.0 {
        v.swap(2, 3);
        p.swap(2, 3);
    }
    let (centre, r2) = circumsphere(&p).ok_or(OrderError::FlatTet { tet: v })?;
    Ok(Cell { v, centre, r2 })
}

/// Delaunay tetrahedralisation of `points` (distinct, in general position), as tets
/// of point indices. Errors if the points are too degenerate for the f64 predicates.
pub fn delaunay(points: &[[f32; 3]]) -> Result<Vec<[u32; 4]>, OrderError> {
    let n = points.len();
    if n < 4 {
        return Err(OrderError::TooFewPoints { points: n });
    }
    let mut pts: Vec<[f64; 3]> = points.iter().map(|&p| to64(p)).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &pts {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let mid = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    let r = dist2(lo, hi).sqrt().max(1e-30);
    // A super-tet far enough away that its vertices' spheres do not cut the hull of the
    // points (too near, and hull tets go missing when it is removed).
    let s = 1e3 * r;
    for d in [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ] {
        pts.push([mid[0] + s * d[0], mid[1] + s * d[1], mid[2] + s * d[2]]);
    }
    let mut cells = vec![cell(&pts, [n, n + 1, n + 2, n + 3])?];
    let mut faces: Vec<([usize; 3], [usize; 3])> = Vec::new();
    for (i, &p) in pts.iter().enumerate().take(n) {
        faces.clear();
        let mut k = 0;
        while k < cells.len() {
            if dist2(p, cells[k].centre) < cells[k].r2 {
                let c = cells.swap_remove(k);
                for f in 0..4 {
                    let tri = [c.v[(f + 1) % 4], c.v[(f + 2) % 4], c.v[(f + 3) % 4]];
                    let mut key = tri;
                    key.sort_unstable();
                    faces.push((key, tri));
                }
            } else {
                k += 1;
            }
        }
        if faces.is_empty() {
            return Err(OrderError::OutsideEverySphere { point: i });
        }
        // The cavity's boundary: faces of exactly one removed cell.
        faces.sort_unstable_by_key(|f| f.0);
        let mut j = 0;
        while j < faces.len() {
            let mut e = j + 1;
            while e < faces.len() && faces[e].0 == faces[j].0 {
                e += 1;
            }
            if e - j == 1 {
                let t = faces[j].1;
                cells.push(cell(&pts, [t[0], t[1], t[2], i])?);
            }
            j = e;
        }
    }
    Ok(cells
        .into_iter()
        .filter(|c| c.v.iter().all(|&v| v < n))
        .map(|c| c.v.map(|v| v as u32))
        .collect())
}

/// Tets whose circumsphere holds another mesh vertex strictly inside (relative slack
/// `1e-9` of r², for rounding): 0 for a Delaunay mesh. Brute force.
pub fn delaunay_violations(mesh: &TetMesh) -> usize {
    use rayon::prelude::*;
    (0..mesh.num_tets())
        .into_par_iter()
        .filter(|&t| {
            let Some((c, r2)) = circumsphere(&mesh.tet_positions(t)) else {
                return false;
            };
            let own = mesh.tets[t];
            (0..mesh.num_vertices() as u32)
                .any(|v| !own.contains(&v) && dist2(mesh.position(v), c) < r2 * (1.0 - 1e-9))
        })
        .count()
}

/// A smooth test scalar on the points: a tilted ramp with a bump, range ≈ [0, 1].
fn scalar(p: [f32; 3]) -> f32 {
    let (x, y, z) = (p[0] as f64, p[1] as f64, p[2] as f64);
    (0.5 + 0.25 * (x + 0.5 * y - 0.3 * z) + 0.25 * (-4.0 * (x * x + y * y + z * z)).exp()) as f32
}

fn mesh_of(points: Vec<[f32; 3]>) -> Result<TetMesh, OrderError> {
    let tets = delaunay(&points)?;
    let s = points.iter().map(|&p| scalar(p)).collect();
    Ok(TetMesh::new(points, s, tets)?.0)
}

/// Delaunay mesh of `n` seeded uniform random points in [−1, 1]³.
pub fn jittered_delaunay(n: usize, seed: u64) -> Result<TetMesh, OrderError> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let pts = (0..n)
        .map(|_| std::array::from_fn(|_| rng.random_range(-1.0f32..1.0)))
        .collect();
    mesh_of(pts)
}

/// A mesh built to break the centroid sort: a Delaunay mesh whose tets differ in size
/// by orders of magnitude. `sparse` uniform points in [−1, 1]³ surround `dense` points
/// in a ball of radius 0.2 about (0.1, 0.05, 0); the tets bridging the two are long
/// and thin, and their centroids misorder them against their small neighbours.
pub fn graded_delaunay(sparse: usize, dense: usize, seed: u64) -> Result<TetMesh, OrderError> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut pts: Vec<[f32; 3]> = (0..sparse)
        .map(|_| std::array::from_fn(|_| rng.random_range(-1.0f32..1.0)))
        .collect();
    while pts.len() < sparse + dense {
        let q: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        if q.iter().map(|c| c * c).sum::<f64>() <= 1.0 {
            pts.push([
                (0.1 + 0.2 * q[0]) as f32,
                (0.05 + 0.2 * q[1]) as f32,
                (0.2 * q[2]) as f32,
            ]);
        }
    }
    mesh_of(pts)
}
