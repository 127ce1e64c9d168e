//! The single-tet cases' common parts: their cameras (orthographic and perspective),
//! their TF family and vertex scalars, and a table row's integer witness placed on the
//! image.

use super::Case;
use crate::reference::{Camera, Projection, TetMesh, TfPoint, TransferFunction};

/// Longer than any edge of the single-tet cases: witnesses span 24 px (= world units)
/// on screen and depths span 16, so no edge exceeds √(2·24² + 16²) < 37.
pub const TET_L_MAX: f64 = 40.0;

/// Image size of the single-tet cases.
pub const TET_IMAGE: u32 = 64;
/// Pixels per witness unit: the table's integer witnesses span [−2, 2].
const WITNESS_SCALE: f64 = 6.0;
/// Offset of the tet from the pixel grid, so vertices sit off pixel centres and
/// corners; dyadic, so every screen coordinate and orientation test stays exact in f32.
pub(super) const GRID_OFFSET: f64 = 0.25;

/// The camera of the single-tet cases: orthographic along −z, one pixel per world
/// unit, so world (x, y) maps to screen (32 + x, 32 − y) exactly in f32.
pub fn tet_camera() -> Camera {
    tet_camera_sized(TET_IMAGE, TET_IMAGE)
}

/// [`tet_camera`] on a `width`×`height` image: one pixel per world unit, world (x, y)
/// at screen (width/2 + x, height/2 − y).
pub(super) fn tet_camera_sized(width: u32, height: u32) -> Camera {
    Camera::look_at(
        [0.0, 0.0, 100.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        width,
        height,
        Projection::Orthographic {
            half_height: height as f64 / 2.0,
        },
    )
}

/// A TF with colour and τ varying over [0.5, 2.5], τ per world unit sized so a
/// 12-pixel tet has optical depth about 1. The domain is neither [0, 1] nor of width 1,
/// so a shader that multiplies by the width instead of dividing, or forgets the offset,
/// draws a different picture.
pub fn tet_tf() -> TransferFunction {
    tet_tf_scaled(1.0)
}

/// [`tet_tf`] with τ × `tau_scale`: at 128, a 12-pixel tet has optical depth above 200,
/// so Ψ and α are looked up near γ = D/(D + 1) → 1 and e^{−x} → 0 (opaque fragments).
pub fn tet_tf_scaled(tau_scale: f64) -> TransferFunction {
    let p = |s: f64, k: [f64; 3], tau: f64| TfPoint {
        s: TET_S0 + TET_S_WIDTH * s,
        k,
        tau: tau * tau_scale,
    };
    TransferFunction::new(vec![
        p(0.0, [0.1, 0.2, 0.9], 0.02),
        p(0.3, [0.2, 0.9, 0.3], 0.12),
        p(0.6, [0.9, 0.8, 0.1], 0.05),
        p(1.0, [0.9, 0.1, 0.1], 0.15),
    ])
    .expect("the built-in check TF is valid")
}

/// The single-tet TF's domain: [TET_S0, TET_S0 + TET_S_WIDTH].
const TET_S0: f64 = 0.5;
const TET_S_WIDTH: f64 = 2.0;

/// A scalar at `u` of the single-tet TF's domain (0 its start, 1 its end).
pub(super) fn tet_s(u: f64) -> f32 {
    (TET_S0 + TET_S_WIDTH * u) as f32
}

/// The vertex scalars and the TF of a single-tet case. Variant 0 spans the TF's domain
/// exactly; variant 1 reaches a quarter of it beyond both ends, as when a user narrows
/// the colour map's range (every TF lookup near the two outer vertices clamps to an end
/// node), and is opaque ([`tet_tf_scaled`] 128). Variant 2 has variant 0's scalars and
/// is nearly transparent (τ × 2⁻¹²: optical depth below 10⁻³ everywhere, where α comes
/// from `one_minus_exp_neg`'s series and its error is relative). `turn` rotates which
/// vertex gets which scalar, so the smallest and largest are not always vertices 0
/// and 3.
pub(super) fn tet_scalars(variant: u32, turn: usize) -> ([f32; 4], TransferFunction) {
    let (mut s, tf) = match variant {
        0 => ([0.0, 0.35, 0.7, 1.0].map(tet_s), tet_tf()),
        1 => ([-0.25, 0.35, 0.7, 1.25].map(tet_s), tet_tf_scaled(128.0)),
        _ => (
            [0.0, 0.35, 0.7, 1.0].map(tet_s),
            tet_tf_scaled(f64::powi(2.0, -12)),
        ),
    };
    s.rotate_left(turn % 4);
    (s, tf)
}

/// A row's integer witness on the single-tet image: rotated by `rot` quarter turns
/// (rotations keep every orientation test's sign), scaled and placed off the pixel grid.
pub(super) fn witness_screen(w: &[[i64; 2]; 4], rot: u32) -> [[f64; 2]; 4] {
    let centre = TET_IMAGE as f64 / 2.0 + GRID_OFFSET;
    w.map(|p| {
        let (mut x, mut y) = (p[0] as f64, p[1] as f64);
        for _ in 0..rot {
            (x, y) = (-y, x);
        }
        [centre + WITNESS_SCALE * x, centre + WITNESS_SCALE * y]
    })
}

/// Screen point → world point at depth `z` under [`tet_camera`].
pub(super) fn world(screen: [f64; 2], z: f64) -> [f32; 3] {
    let half = TET_IMAGE as f64 / 2.0;
    [
        (screen[0] - half) as f32,
        (half - screen[1]) as f32,
        z as f32,
    ]
}

pub(super) fn single_tet(screen: [[f64; 2]; 4], z: [f64; 4], s: [f32; 4]) -> Option<TetMesh> {
    let positions: Vec<[f32; 3]> = (0..4).map(|i| world(screen[i], z[i])).collect();
    let (mesh, report) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]).ok()?;
    // Re-orientation would permute the vertices and so change the row.
    (report.reoriented == 0 && report.zero_volume == 0).then_some(mesh)
}

/// A single-tet case of the built-in TF family, its pre-integration table sized by
/// [`TET_L_MAX`] (shared by every single-tet case with that TF).
pub(super) fn tet_case(
    name: String,
    mesh: TetMesh,
    camera: Camera,
    tf: &TransferFunction,
    row: Option<usize>,
) -> Case {
    Case {
        name,
        mesh,
        camera,
        tf: tf.clone(),
        row,
        preint_l_max: Some(TET_L_MAX),
    }
}

/// The perspective camera of the single-tet cases: the eye at the origin looking along
/// −z, a 90° field of view (focal length 32 px on the 64-px image).
pub fn tet_camera_perspective() -> Camera {
    Camera::look_at(
        [0.0, 0.0, 0.0],
        [0.0, 0.0, -1.0],
        [0.0, 1.0, 0.0],
        TET_IMAGE,
        TET_IMAGE,
        Projection::Perspective { fov_y_deg: 90.0 },
    )
}

/// A tet in front of [`tet_camera_perspective`] with its centroid on the view axis
/// (the vertices' x and y sum to 0, dyadic so exactly): `eye-axis-centroid`, and the
/// tet `tf-below-zero` shades.
pub(super) const AXIS_TET: [[f32; 3]; 4] = [
    [1.0, 0.5, -3.0],
    [-1.0, 0.5, -4.0],
    [0.5, -1.0, -5.0],
    [-0.5, 0.0, -6.0],
];
