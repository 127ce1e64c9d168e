//! The cameras of the fuzz cases: the exact top-down one and cameras fitted to a tet.

use ptkit_reference::{Camera, Projection};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Image side of every fuzz camera (pixels): small, so a case's pixels can be ray cast.
pub const IMAGE: u32 = 16;

/// Orthographic, looking along −z from z = 64; 1 px per world unit, image centre at
/// world (0, 0): screen (8 + x, 8 − y), depth 64 − z, all exact for dyadic inputs.
pub fn top_camera() -> Camera {
    Camera::look_at(
        [0.0, 0.0, 64.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        IMAGE,
        IMAGE,
        Projection::Orthographic {
            half_height: 0.5 * IMAGE as f64,
        },
    )
}

fn bounds(p: &[[f32; 3]; 4]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in p {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k] as f64);
            hi[k] = hi[k].max(v[k] as f64);
        }
    }
    (lo, hi)
}

/// A camera fitted to the tet from a random direction, orthographic or perspective.
fn fitted_camera(rng: &mut ChaCha8Rng, p: &[[f32; 3]; 4], perspective: bool) -> Camera {
    let az = rng.random_range(0.0..360.0);
    let el = rng.random_range(-80.0..80.0);
    let (mut lo, mut hi) = bounds(p);
    // A tet that is one point has no box to fit (Camera::fit would divide by a zero
    // radius): fit a box around the point instead.
    if lo == hi {
        let pad = lo.iter().fold(1.0f64, |a, &x| a.max(1e-3 * x.abs()));
        lo = lo.map(|x| x - pad);
        hi = hi.map(|x| x + pad);
    }
    Camera::fit((lo, hi), az, el, 1.0, IMAGE, IMAGE, perspective)
}

/// The top camera, a fitted orthographic one or a fitted perspective one.
pub(super) fn any_camera(rng: &mut ChaCha8Rng, p: &[[f32; 3]; 4]) -> Camera {
    match rng.random_range(0..3) {
        0 => top_camera(),
        1 => fitted_camera(rng, p, false),
        _ => fitted_camera(rng, p, true),
    }
}
