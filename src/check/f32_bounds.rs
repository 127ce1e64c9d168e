//! The f32 error bounds of pass 1's arithmetic, on the host: how far an f32 orientation
//! test, projection or view depth may lie from its f64 value. Both pass-1 gates use them:
//! `check` L1 (`check::l1`, the consistency rule of docs/classification.md) and
//! `fuzz --gpu` (`fuzz::gpu`). They live with the other tolerances of `check/`, and each
//! names its error source and derivation (docs/tolerances.md).

use ptkit_reference::Camera;

/// Absolute error bound of an orientation test computed in f32 by pass 1, for projected
/// points whose coordinates are at most `max_abs` in magnitude (pixels): the f32
/// projection puts each coordinate within a few ulps (≤ 4u·M, u = 2^-24), each
/// difference then carries ≤ 10u·M, and the cross product of two differences of size
/// ≤ 2M adds rounding of its own; 32u·M² covers the sum with margin.
pub fn f32_test_error_bound(max_abs: f64) -> f64 {
    32.0 * f64::powi(2.0, -24) * max_abs * max_abs
}

/// The M of [`f32_test_error_bound`] for a tet `p` seen by `cam`: the largest |screen
/// coordinate| M, or, when larger, R·(pixels per world unit), R the largest of |pᵢ|,
/// |eye|, |pᵢ − eye|. The f32 projection rounds world positions and the eye by ~u·R
/// before it scales them to pixels, which exceeds u·M when the coordinates are large
/// next to the view (a small tet far from the origin, looked at closely; found by the
/// fuzzer, docs/fuzz.md "GPU"). Both pass-1 gates (`check` L1 and `fuzz --gpu`) use it.
pub fn f32_projection_magnitude(cam: &Camera, p: &[[f64; 3]; 4]) -> f64 {
    let m = p
        .iter()
        .map(|&v| cam.project(v))
        .fold(0.0f64, |a, q| a.max(q[0].abs()).max(q[1].abs()));
    m.max(world_magnitude(cam, p) * px_per_unit(cam, p))
}

/// R of the f32 error bounds: the largest of |pᵢ|, |eye|, |pᵢ − eye|.
pub fn world_magnitude(cam: &Camera, p: &[[f64; 3]; 4]) -> f64 {
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let e = cam.eye;
    p.iter().fold(norm(e), |a, &v| {
        a.max(norm(v))
            .max(norm([v[0] - e[0], v[1] - e[1], v[2] - e[2]]))
    })
}

/// Pixels per world unit at the tet: the scale itself (orthographic), or the focal
/// length over the nearest vertex's view depth (perspective).
pub fn px_per_unit(cam: &Camera, p: &[[f64; 3]; 4]) -> f64 {
    if cam.is_orthographic() {
        cam.pixel_scale()
    } else {
        let f = p
            .iter()
            .map(|&v| cam.view_depth(v))
            .fold(f64::INFINITY, f64::min);
        cam.pixel_scale() / f.max(f64::MIN_POSITIVE)
    }
}

/// The largest L1 distance of a vertex from the eye: the magnitude of the f32 rounding of
/// a view depth, `dot(p − eye, forward)`, and of a straddler's edge lengths.
pub fn eye_reach(cam: &Camera, p: &[[f64; 3]; 4]) -> f64 {
    p.iter()
        .map(|v| (0..3).map(|k| (v[k] - cam.eye[k]).abs()).sum::<f64>())
        .fold(0.0, f64::max)
}
