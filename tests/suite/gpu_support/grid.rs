//! The jittered grid of the GPU tests, also the grid the GPU benchmark times
//! (`benches/gpu.rs` includes this file), so that both run on one mesh.

use ptkit::TetMesh;

/// n³ cubes of the unit cube [-1, 1]³, six tets each (Freudenthal split), vertices
/// jittered by a deterministic hash so that no projection is degenerate; scalar
/// x + y² − z.
pub fn jittered_grid(n: u32) -> TetMesh {
    let m = n + 1;
    let idx = |i: u32, j: u32, k: u32| (i * m + j) * m + k;
    let h = 2.0 / n as f32;
    let mut positions = Vec::with_capacity((m * m * m) as usize);
    let mut scalars = Vec::with_capacity((m * m * m) as usize);
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                let mut hash = idx(i, j, k).wrapping_mul(2_654_435_761);
                let mut jitter = || {
                    hash ^= hash >> 13;
                    hash = hash.wrapping_mul(0x5bd1_e995);
                    ((hash >> 8) as f32 / (1u32 << 24) as f32 - 0.5) * 0.3 * h
                };
                let interior = |a: u32| a > 0 && a < n;
                let p = [
                    -1.0 + i as f32 * h + if interior(i) { jitter() } else { 0.0 },
                    -1.0 + j as f32 * h + if interior(j) { jitter() } else { 0.0 },
                    -1.0 + k as f32 * h + if interior(k) { jitter() } else { 0.0 },
                ];
                scalars.push(p[0] + p[1] * p[1] - p[2]);
                positions.push(p);
            }
        }
    }
    let mut tets = Vec::with_capacity((6 * n * n * n) as usize);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c = |d: u32| idx(i + (d & 1), j + ((d >> 1) & 1), k + ((d >> 2) & 1));
                // The six paths from corner 0 to corner 7 along the axes.
                for (a, b) in [(1, 3), (1, 5), (2, 3), (2, 6), (4, 5), (4, 6)] {
                    tets.push([c(0), c(a), c(b), c(7)]);
                }
            }
        }
    }
    TetMesh::new(positions, scalars, tets)
        .expect("valid grid")
        .0
}
