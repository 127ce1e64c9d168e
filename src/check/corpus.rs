//! The built-in corpus of `ptkit check`: single tets landing in each of the 50 valid
//! rows of the classification table in several orientations, degenerate tets, and
//! meshes.

use crate::reference::{Camera, Projection, TetMesh, TfPoint, TransferFunction};
use crate::table::table_rows;
use rand::{Rng, SeedableRng};

/// One thing to check: a mesh seen by a camera through a TF.
pub struct Case {
    pub name: String,
    pub mesh: TetMesh,
    pub camera: Camera,
    pub tf: TransferFunction,
    /// The table row the case was built to land in (single-tet cases).
    pub row: Option<usize>,
    /// Thickness range of the pre-integration table; cases sharing a TF and this value
    /// share the table. `None`: the mesh's longest edge.
    pub preint_l_max: Option<f64>,
}

/// Longer than any edge of the single-tet cases: witnesses span 24 px (= world units)
/// on screen and depths span 16, so no edge exceeds √(2·24² + 16²) < 37.
pub const TET_L_MAX: f64 = 40.0;

/// Image size of the single-tet cases.
pub const TET_IMAGE: u32 = 64;
/// Pixels per witness unit: the table's integer witnesses span [−2, 2].
const WITNESS_SCALE: f64 = 6.0;
/// Offset of the tet from the pixel grid, so vertices sit off pixel centres and
/// corners; dyadic, so every screen coordinate and orientation test stays exact in f32.
const GRID_OFFSET: f64 = 0.25;

/// The camera of the single-tet cases: orthographic along −z, one pixel per world
/// unit, so world (x, y) maps to screen (32 + x, 32 − y) exactly in f32.
pub fn tet_camera() -> Camera {
    Camera::look_at(
        [0.0, 0.0, 100.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        TET_IMAGE,
        TET_IMAGE,
        Projection::Orthographic {
            half_height: TET_IMAGE as f64 / 2.0,
        },
    )
}

/// A TF with colour and τ varying over [0, 1], τ per world unit sized so a 12-pixel
/// tet has optical depth about 1.
pub fn tet_tf() -> TransferFunction {
    let p = |s: f64, k: [f64; 3], tau: f64| TfPoint { s, k, tau };
    TransferFunction::new(vec![
        p(0.0, [0.1, 0.2, 0.9], 0.02),
        p(0.3, [0.2, 0.9, 0.3], 0.12),
        p(0.6, [0.9, 0.8, 0.1], 0.05),
        p(1.0, [0.9, 0.1, 0.1], 0.15),
    ])
    .expect("the built-in check TF is valid")
}

/// Screen point → world point at depth `z` under [`tet_camera`].
fn world(screen: [f64; 2], z: f64) -> [f32; 3] {
    let half = TET_IMAGE as f64 / 2.0;
    [
        (screen[0] - half) as f32,
        (half - screen[1]) as f32,
        z as f32,
    ]
}

fn single_tet(screen: [[f64; 2]; 4], z: [f64; 4], s: [f32; 4]) -> Option<TetMesh> {
    let positions: Vec<[f32; 3]> = (0..4).map(|i| world(screen[i], z[i])).collect();
    let (mesh, report) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]).ok()?;
    // Re-orientation would permute the vertices and so change the row.
    (report.reoriented == 0 && report.zero_volume == 0).then_some(mesh)
}

/// Tets in every valid row: each row's integer witness, rotated by 0°, 90°, 180°, 270°
/// (rotations keep every orientation test's sign), at two sets of random dyadic depths
/// (negated when the volume comes out negative: that keeps the projection).
pub fn single_tet_cases(seed: u64) -> Vec<Case> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let cam = tet_camera();
    let tf = tet_tf();
    let centre = TET_IMAGE as f64 / 2.0 + GRID_OFFSET;
    let mut cases = Vec::new();
    for info in table_rows().iter() {
        let Some(w) = info.witness else { continue };
        if info.gpu.class_id == 0 {
            continue;
        }
        for rot in 0..4 {
            for variant in 0..2 {
                let screen = w.map(|p| {
                    let (mut x, mut y) = (p[0] as f64, p[1] as f64);
                    for _ in 0..rot {
                        (x, y) = (-y, x);
                    }
                    [centre + WITNESS_SCALE * x, centre + WITNESS_SCALE * y]
                });
                let s = [0.0, 0.35, 0.7, 1.0].map(|v: f32| v);
                let mut found = None;
                for _ in 0..64 {
                    let z: [f64; 4] =
                        std::array::from_fn(|_| rng.random_range(-32..=32) as f64 * 0.25);
                    let flipped = z.map(|v| -v);
                    found = single_tet(screen, z, s).or_else(|| single_tet(screen, flipped, s));
                    if found.is_some() {
                        break;
                    }
                }
                if let Some(mesh) = found {
                    cases.push(Case {
                        name: format!(
                            "row{:02}-c{}-rot{}-{}",
                            info.row,
                            info.gpu.class_id,
                            rot * 90,
                            variant
                        ),
                        mesh,
                        camera: cam,
                        tf: tf.clone(),
                        row: Some(info.row),
                        preint_l_max: Some(TET_L_MAX),
                    });
                }
            }
        }
    }
    cases
}

/// Tets that must contribute nothing: zero volume with a projection onto a line
/// (≥ 3 zero tests), three vertices projecting onto one point, and a flat tet seen
/// face-on (non-degenerate projection, zero thickness everywhere).
pub fn degenerate_cases() -> Vec<Case> {
    let cam = tet_camera();
    let tf = tet_tf();
    let c = TET_IMAGE as f64 / 2.0 + GRID_OFFSET;
    let s = vec![0.0f32, 0.4, 0.8, 1.0];
    let mk = |name: &str, screen: [[f64; 2]; 4], z: [f64; 4]| {
        let positions = (0..4).map(|i| world(screen[i], z[i])).collect();
        TetMesh::new(positions, s.clone(), vec![[0, 1, 2, 3]])
            .ok()
            .map(|(mesh, _)| Case {
                name: name.to_string(),
                mesh,
                camera: cam,
                tf: tf.clone(),
                row: None,
                preint_l_max: Some(TET_L_MAX),
            })
    };
    [
        mk(
            "degenerate-line",
            [[c - 10.0, c], [c - 3.0, c], [c + 4.0, c], [c + 9.0, c]],
            [0.0, 5.0, -3.0, 2.0],
        ),
        mk(
            "degenerate-three-coincident",
            [[c, c], [c, c], [c, c], [c + 9.0, c + 5.0]],
            [0.0, 4.0, -4.0, 1.0],
        ),
        mk(
            "degenerate-flat-face-on",
            [
                [c - 10.0, c - 8.0],
                [c + 9.0, c - 6.0],
                [c + 1.0, c + 10.0],
                [c - 1.0, c - 2.0],
            ],
            [3.0, 3.0, 3.0, 3.0],
        ),
    ]
    .into_iter()
    .flatten()
    .collect()
}
