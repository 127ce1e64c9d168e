//! Every valid row of the classification table seen in perspective, at three eye
//! distances.

use super::tet::{tet_camera_perspective, tet_case, tet_scalars, witness_screen, TET_IMAGE};
use super::Case;
use crate::reference::TetMesh;
use crate::table::table_rows;
use rand::{Rng, SeedableRng};

/// Focal length of the perspective single-tet camera in pixels: a power of two, so the
/// projection `32 + f·x/z` of a point built on a pixel's ray is exact in f32.
const PERSPECTIVE_FOCAL: f64 = TET_IMAGE as f64 / 2.0;

/// The point at view depth `z` on the ray of screen point `screen` under
/// [`tet_camera_perspective`]: dyadic in, dyadic out, so its projection is `screen`
/// exactly in f32 and the row's zero tests stay zero.
fn world_perspective(screen: [f64; 2], z: f64) -> [f32; 3] {
    let half = TET_IMAGE as f64 / 2.0;
    [
        ((screen[0] - half) * z / PERSPECTIVE_FOCAL) as f32,
        ((half - screen[1]) * z / PERSPECTIVE_FOCAL) as f32,
        (-z) as f32,
    ]
}

/// Eye distances of the perspective single-tet cases: the range of view depths the
/// four vertices are drawn from (quarter steps). Near: depth varies by 3× over the tet,
/// strongly perspective; mid; far: nearly orthographic.
pub const PERSPECTIVE_DEPTHS: [(&str, f64, f64); 3] = [
    ("near", 2.0, 6.0),
    ("mid", 12.0, 20.0),
    ("far", 100.0, 116.0),
];

/// Every valid row seen in perspective: each row's witness on screen, rotated by 0° and
/// 90° (with the scalars and TFs of [`tet_scalars`] variants 2 and 1), at each of [`PERSPECTIVE_DEPTHS`] (`distances` of them: the quick corpus takes
/// one), its vertices on their pixels' rays at random depths in that range.
pub fn perspective_tet_cases(seed: u64, distances: usize) -> Vec<Case> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x7065_7273);
    let cam = tet_camera_perspective();
    let mut cases = Vec::new();
    for info in table_rows().iter() {
        let Some(w) = info.witness else { continue };
        if info.gpu.class_id == 0 {
            continue;
        }
        for rot in 0..2 {
            for &(label, z_lo, z_hi) in PERSPECTIVE_DEPTHS.iter().take(distances) {
                let screen = witness_screen(&w, rot);
                // Rotation 0 nearly transparent, 90° clamped and opaque.
                let (s, tf) = tet_scalars(2 - rot, info.row + 1);
                let steps = ((z_hi - z_lo) * 4.0) as i64;
                let mut found = None;
                for _ in 0..64 {
                    let z: [f64; 4] =
                        std::array::from_fn(|_| z_lo + rng.random_range(0..=steps) as f64 * 0.25);
                    let positions: Vec<[f32; 3]> =
                        (0..4).map(|i| world_perspective(screen[i], z[i])).collect();
                    if let Ok((mesh, report)) =
                        TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]])
                    {
                        if report.reoriented == 0 && report.zero_volume == 0 {
                            found = Some(mesh);
                            break;
                        }
                    }
                }
                if let Some(mesh) = found {
                    cases.push(tet_case(
                        format!(
                            "persp-row{:02}-c{}-rot{}-{label}",
                            info.row,
                            info.gpu.class_id,
                            rot * 90
                        ),
                        mesh,
                        cam,
                        &tf,
                        Some(info.row),
                    ));
                }
            }
        }
    }
    cases
}
