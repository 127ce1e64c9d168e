//! One generator per family: what each draws of its tet (vertices, and where the
//! family fixes them the camera, τ scale, Ψ branch point and scalars).

use super::camera::{top_camera, IMAGE};
use ptkit_reference::{Camera, Projection};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A dyadic number k/2^e with |k| < 2^bits: exact in f32 and in every product the
/// paths form.
pub(super) fn dyadic(rng: &mut ChaCha8Rng, max: i32, denominator_log2: i32) -> f32 {
    let k = rng.random_range(-max..=max);
    k as f32 / (1 << denominator_log2) as f32
}

fn dyadic3(rng: &mut ChaCha8Rng) -> [f32; 3] {
    [dyadic(rng, 24, 2), dyadic(rng, 24, 2), dyadic(rng, 24, 2)]
}

pub(super) fn uniform3(rng: &mut ChaCha8Rng, r: f32) -> [f32; 3] {
    [0, 1, 2].map(|_| rng.random_range(-r..r))
}

pub(super) fn add(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(super) fn scale(a: [f32; 3], s: f32) -> [f32; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// 10^−k for k uniform in `lo..=hi`.
pub(super) fn tiny(rng: &mut ChaCha8Rng, lo: i32, hi: i32) -> f32 {
    10f32.powi(-rng.random_range(lo..=hi))
}

/// The four vertex scalars, where the family does not fix them.
pub(super) fn scalars(rng: &mut ChaCha8Rng) -> [f32; 4] {
    [0; 4].map(|_| dyadic(rng, 16, 2))
}

/// What one family's generator draws: the vertices and, where the family fixes them,
/// the camera, the τ scale, the Ψ branch point and the scalars. The rest is drawn after
/// it from the same stream, in that order.
pub(super) struct Draw {
    pub positions: [[f32; 3]; 4],
    pub camera: Option<Camera>,
    pub tau: f64,
    pub branch: Option<f64>,
    pub scalars: Option<[f32; 4]>,
}

impl Default for Draw {
    fn default() -> Self {
        Draw {
            positions: [[0.0; 3]; 4],
            camera: None,
            tau: 1.0,
            branch: None,
            scalars: None,
        }
    }
}

/// [`Family::Generic`].
pub(super) fn generic(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    for v in &mut draw.positions {
        *v = uniform3(r, 4.0);
    }
    draw
}

/// [`Family::Coplanar`].
pub(super) fn coplanar(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    match r.random_range(0..3) {
        // Plane z = const facing the view: projected area > 0, thickness 0.
        0 => {
            let z = dyadic(r, 16, 2);
            for v in &mut draw.positions {
                *v = [dyadic(r, 24, 2), dyadic(r, 24, 2), z];
            }
            draw.camera = Some(top_camera());
        }
        // Plane x = const containing the view: the projection is a segment.
        1 => {
            let x = dyadic(r, 16, 2);
            for v in &mut draw.positions {
                *v = [x, dyadic(r, 24, 2), dyadic(r, 24, 2)];
            }
            draw.camera = Some(top_camera());
        }
        // A random plane: the fourth point an affine combination (rounded).
        _ => {
            for v in draw.positions.iter_mut().take(3) {
                *v = uniform3(r, 4.0);
            }
            let a: f32 = r.random_range(-1.0..2.0);
            let b: f32 = r.random_range(-1.0..2.0);
            let c = 1.0 - a - b;
            let [p0, p1, p2] = [draw.positions[0], draw.positions[1], draw.positions[2]];
            draw.positions[3] = add(add(scale(p0, a), scale(p1, b)), scale(p2, c));
        }
    }
    draw
}

/// [`Family::Sliver`].
pub(super) fn sliver(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    let h = tiny(r, 1, 12);
    let (a, b) = (r.random_range(0.5..4.0), r.random_range(0.5..4.0));
    draw.positions = [[-a, 0.0, 0.0], [a, 0.0, 0.0], [0.0, -b, h], [0.0, b, h]];
    let centre = uniform3(r, 2.0);
    for v in &mut draw.positions {
        *v = add(*v, centre);
    }
    draw
}

/// [`Family::Needle`].
pub(super) fn needle(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    let d = tiny(r, 1, 12);
    let c = uniform3(r, 2.0);
    for v in draw.positions.iter_mut().take(3) {
        *v = add(c, uniform3(r, d));
    }
    draw.positions[3] = add(c, uniform3(r, 4.0));
    draw
}

/// [`Family::Cap`].
pub(super) fn cap(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    let h = tiny(r, 1, 12);
    for v in draw.positions.iter_mut().take(3) {
        *v = uniform3(r, 4.0);
    }
    let (a, b) = (r.random_range(0.05..0.9f32), r.random_range(0.05..0.9f32));
    let (a, b) = if a + b < 0.95 {
        (a, b)
    } else {
        (1.0 - a, 1.0 - b)
    };
    let [p0, p1, p2] = [draw.positions[0], draw.positions[1], draw.positions[2]];
    let inside = add(
        p0,
        add(
            scale(add(p1, scale(p0, -1.0)), a),
            scale(add(p2, scale(p0, -1.0)), b),
        ),
    );
    draw.positions[3] = add(inside, [0.0, 0.0, h]);
    draw
}

/// [`Family::Wedge`].
pub(super) fn wedge(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    let d = tiny(r, 1, 12);
    draw.positions[0] = uniform3(r, 4.0);
    draw.positions[1] = add(draw.positions[0], uniform3(r, d));
    draw.positions[2] = uniform3(r, 4.0);
    draw.positions[3] = uniform3(r, 4.0);
    draw
}

/// [`Family::Coincident`].
pub(super) fn coincident(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    for v in &mut draw.positions {
        *v = uniform3(r, 4.0);
    }
    let n = r.random_range(1..=3);
    for _ in 0..n {
        let (i, j) = (r.random_range(0..4), r.random_range(0..4));
        draw.positions[j] = draw.positions[i];
    }
    let paired = (0..4).any(|i| (i + 1..4).any(|j| draw.positions[i] == draw.positions[j]));
    if !paired {
        draw.positions[1] = draw.positions[0];
    }
    draw
}

/// [`Family::Class4Exact`].
pub(super) fn class4_exact(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    for v in &mut draw.positions {
        *v = dyadic3(r);
    }
    let (i, j) = (r.random_range(0..4), r.random_range(1..4));
    let j = (i + j) % 4;
    draw.positions[j] = [draw.positions[i][0], draw.positions[i][1], dyadic(r, 24, 2)];
    draw.camera = Some(top_camera());
    draw
}

/// [`Family::Class3Exact`].
pub(super) fn class3_exact(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    for v in &mut draw.positions {
        *v = dyadic3(r);
    }
    let k = r.random_range(0..4);
    let others: Vec<usize> = (0..4).filter(|&i| i != k).collect();
    let (a, b) = (others[0], others[1]);
    // t = m/8 in (0, 1): a + t(b − a) is exact in f32 for these dyadics.
    let t = r.random_range(1..8) as f32 / 8.0;
    let (pa, pb) = (draw.positions[a], draw.positions[b]);
    draw.positions[k] = [
        pa[0] + t * (pb[0] - pa[0]),
        pa[1] + t * (pb[1] - pa[1]),
        dyadic(r, 24, 2),
    ];
    draw.camera = Some(top_camera());
    draw
}

/// [`Family::ParallelView`].
pub(super) fn parallel_view(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    // Build the tet in the frame of a random fitted camera: (right, up, forward).
    let cam = Camera::fit(
        ([-4.0; 3], [4.0; 3]),
        r.random_range(0.0..360.0),
        r.random_range(-80.0..80.0),
        1.0,
        IMAGE,
        IMAGE,
        r.random_bool(0.5),
    );
    let mut local = [[0f64; 3]; 4];
    for v in &mut local {
        *v = [0, 1, 2].map(|_| r.random_range(-3.0..3.0));
    }
    if r.random_bool(0.5) {
        // Edge 01 along the view: same (right, up).
        local[1][0] = local[0][0];
        local[1][1] = local[0][1];
    } else {
        // Face 012 contains the view direction: collinear in (right, up).
        let t = r.random_range(-1.0..2.0);
        local[2][0] = local[0][0] + t * (local[1][0] - local[0][0]);
        local[2][1] = local[0][1] + t * (local[1][1] - local[0][1]);
    }
    let centre = [0.0f64; 3];
    for (v, l) in draw.positions.iter_mut().zip(local) {
        *v = [0, 1, 2].map(|k| {
            (centre[k] + l[0] * cam.right[k] + l[1] * cam.up[k] + l[2] * cam.forward[k]) as f32
        });
    }
    draw.camera = Some(cam);
    draw
}

/// [`Family::MultiZero`].
pub(super) fn multi_zero(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    match r.random_range(0..3) {
        // All four on one projected line (x = y·m + c), any heights.
        0 => {
            let (m, c) = (dyadic(r, 4, 1), dyadic(r, 8, 1));
            for v in &mut draw.positions {
                let y = dyadic(r, 16, 2);
                *v = [m * y + c, y, dyadic(r, 16, 2)];
            }
        }
        // Two coincident pairs of projections.
        1 => {
            let (a, b) = (dyadic3(r), dyadic3(r));
            draw.positions = [a, [a[0], a[1], dyadic(r, 24, 2)], b, [b[0], b[1], 0.5]];
        }
        // Three vertices on one projected point.
        _ => {
            let a = dyadic3(r);
            draw.positions = [
                a,
                [a[0], a[1], a[2] + 1.0],
                [a[0], a[1], a[2] - 2.0],
                dyadic3(r),
            ];
        }
    }
    draw.camera = Some(top_camera());
    draw
}

/// [`Family::Scales`].
pub(super) fn scales(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    let e = r.random_range(-30..=30);
    let s = 10f32.powi(e);
    if r.random_bool(0.5) {
        for v in &mut draw.positions {
            *v = scale(uniform3(r, 4.0), s);
        }
    } else {
        // Mixed: each vertex at its own magnitude, or a tiny tet far off-origin.
        if r.random_bool(0.5) {
            for v in &mut draw.positions {
                let e = r.random_range(-30..=30);
                *v = scale(uniform3(r, 4.0), 10f32.powi(e));
            }
        } else {
            let offset = scale(uniform3(r, 4.0), s);
            let size = 10f32.powi(r.random_range(-30..=e.max(-29)));
            for v in &mut draw.positions {
                *v = add(offset, scale(uniform3(r, 4.0), size));
            }
        }
    }
    draw
}

/// [`Family::TauHuge`].
pub(super) fn tau_huge(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    for v in &mut draw.positions {
        *v = uniform3(r, 4.0);
    }
    // Up to 1e36 τ·l stays finite in f32 (l < 14 here); the last decade reaches
    // f32's overflow on the GPU (τ·l > 3.4e38).
    draw.tau = 10f64.powi(r.random_range(7..=38));
    draw
}

/// [`Family::PsiBranch`].
pub(super) fn psi_branch(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    for v in &mut draw.positions {
        *v = uniform3(r, 4.0);
    }
    // (D_f, D_b) at unit length, around the switches of the exact Ψ: δ = D_b − D_f
    // near 0 (homogeneous limit) and near ±SERIES_DELTA (series vs. erfcx /
    // Dawson), D_f near SMALL_D and M_LARGE_A (moment recurrences).
    let near = |r: &mut ChaCha8Rng, x: f64| {
        let e = 10f64.powi(-r.random_range(1..=16));
        if r.random_bool(0.5) {
            x * (1.0 + e)
        } else {
            x * (1.0 - e)
        }
    };
    let a = match r.random_range(0..4) {
        0 => near(r, 0.5),
        1 => near(r, 100.0),
        _ => 10f64.powi(r.random_range(-3..=3)) * r.random_range(1.0..10.0),
    };
    let sd = ptkit_reference::psi::SERIES_DELTA;
    let delta = match r.random_range(0..3) {
        0 => 10f64.powi(-r.random_range(1..=300)),
        _ => near(r, sd),
    };
    let delta = if r.random_bool(0.5) { delta } else { -delta };
    let b = (a + delta).max(0.0);
    draw.tau = a;
    draw.branch = Some(b);
    draw
}

/// [`Family::BehindEye`].
pub(super) fn behind_eye(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    // Eye at the origin looking along −z; some vertices at z ≥ 0 (behind or on
    // the eye plane, exact), the others in front.
    let cam = Camera::look_at(
        [0.0; 3],
        [0.0, 0.0, -1.0],
        [0.0, 1.0, 0.0],
        IMAGE,
        IMAGE,
        Projection::Perspective { fov_y_deg: 60.0 },
    );
    for v in &mut draw.positions {
        *v = [
            dyadic(r, 16, 2),
            dyadic(r, 16, 2),
            -dyadic(r, 16, 2).abs() - 1.0,
        ];
    }
    let n = r.random_range(1..=4);
    for v in draw.positions.iter_mut().take(n) {
        v[2] = match r.random_range(0..3) {
            0 => 0.0,
            1 => dyadic(r, 16, 2).abs(),
            _ => tiny(r, 1, 30),
        };
    }
    draw.camera = Some(cam);
    draw
}

/// [`Family::NonFinite`].
pub(super) fn non_finite(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    for v in &mut draw.positions {
        *v = uniform3(r, 4.0);
    }
    let bad = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][r.random_range(0..3)];
    let v = r.random_range(0..4);
    if r.random_bool(0.5) {
        draw.positions[v][r.random_range(0..3)] = bad;
    } else {
        let mut s = scalars(r);
        s[v] = bad;
        draw.scalars = Some(s);
    }
    draw.camera = Some(top_camera());
    draw
}
