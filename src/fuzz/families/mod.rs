//! Generators of degenerate and near-degenerate tetrahedra, one named family each.
//!
//! Every case is drawn from its own ChaCha8 stream seeded by (run seed, family, case
//! index), so a case is reproducible from those three numbers alone, and the
//! reproducer files store the drawn data as well. Positions and scalars are f32 because
//! that is what a [`TetMesh`](ptkit_reference::TetMesh) stores; both paths see them
//! widened to f64. Families that need *exact* zero tests use dyadic coordinates and the
//! top-down camera [`top_camera`], whose projection is exact for them (1 px per world
//! unit, translation by 8 px, depth = 64 − z).

use ptkit_reference::{Camera, Projection, TfPoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Image side of every fuzz camera (pixels): small, so a case's pixels can be ray cast.
pub const IMAGE: u32 = 16;

/// One generated tet: its data, the camera and TF it is checked under, and where it
/// came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub family: Family,
    /// The case's own stream seed (see [`case_seed`]).
    pub seed: u64,
    pub positions: [[f32; 3]; 4],
    pub scalars: [f32; 4],
    pub camera: Camera,
    pub tf: Vec<TfPoint>,
}

/// The families. `NonFinite` cases are not tets to render: they check that NaN and Inf
/// are rejected at input (mesh construction and every text reader).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Random well-shaped tets under random cameras: the baseline.
    Generic,
    /// Four coplanar points: plane facing the view, containing it, or random.
    Coplanar,
    /// Two crossing edges whose heights differ by 10⁻ᵏ: flat quadrilateral slivers.
    Sliver,
    /// Three vertices within 10⁻ᵏ of each other, the fourth far away.
    Needle,
    /// A fourth vertex 10⁻ᵏ above the interior of the opposite face.
    Cap,
    /// One edge shrunk to 10⁻ᵏ: a wedge.
    Wedge,
    /// Two or more vertices at exactly the same 3-D point.
    Coincident,
    /// Exactly coincident projections (class 4): a vertex straight above another.
    Class4Exact,
    /// A vertex projecting exactly onto a projected edge (class 3), dyadic.
    Class3Exact,
    /// An edge or a face parallel to the view direction under a rotated camera.
    ParallelView,
    /// Three or more exact zero tests: all four projections collinear, or more than one
    /// coincident pair.
    MultiZero,
    /// Coordinates from 1e-30 to 1e30, and mixed scales inside one tet.
    Scales,
    /// Enormous τ·l: γ = D/(D+1) rounds to 1 in f32.
    TauHuge,
    /// |τ_b − τ_f|·l around the switch between Ψ's homogeneous limit and its erfcx /
    /// Dawson branches.
    PsiBranch,
    /// Perspective cameras with vertices behind, on or just in front of the eye plane.
    BehindEye,
    /// NaN and Inf in positions or scalars: must be rejected at input.
    NonFinite,
}

impl Family {
    pub const ALL: [Family; 16] = [
        Family::Generic,
        Family::Coplanar,
        Family::Sliver,
        Family::Needle,
        Family::Cap,
        Family::Wedge,
        Family::Coincident,
        Family::Class4Exact,
        Family::Class3Exact,
        Family::ParallelView,
        Family::MultiZero,
        Family::Scales,
        Family::TauHuge,
        Family::PsiBranch,
        Family::BehindEye,
        Family::NonFinite,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Family::Generic => "generic",
            Family::Coplanar => "coplanar",
            Family::Sliver => "sliver",
            Family::Needle => "needle",
            Family::Cap => "cap",
            Family::Wedge => "wedge",
            Family::Coincident => "coincident",
            Family::Class4Exact => "class4-exact",
            Family::Class3Exact => "class3-exact",
            Family::ParallelView => "parallel-view",
            Family::MultiZero => "multi-zero",
            Family::Scales => "scales",
            Family::TauHuge => "tau-huge",
            Family::PsiBranch => "psi-branch",
            Family::BehindEye => "behind-eye",
            Family::NonFinite => "non-finite",
        }
    }

    fn index(self) -> u64 {
        Family::ALL.iter().position(|&f| f == self).unwrap_or(0) as u64
    }
}

/// SplitMix64 finaliser: decorrelates (seed, family, index) into one stream seed.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The stream seed of case `index` of `family` in a run with seed `seed`.
pub fn case_seed(seed: u64, family: Family, index: u64) -> u64 {
    mix(mix(seed ^ mix(family.index())) ^ index)
}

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
fn any_camera(rng: &mut ChaCha8Rng, p: &[[f32; 3]; 4]) -> Camera {
    match rng.random_range(0..3) {
        0 => top_camera(),
        1 => fitted_camera(rng, p, false),
        _ => fitted_camera(rng, p, true),
    }
}

/// A dyadic number k/2^e with |k| < 2^bits: exact in f32 and in every product the
/// paths form.
fn dyadic(rng: &mut ChaCha8Rng, max: i32, denominator_log2: i32) -> f32 {
    let k = rng.random_range(-max..=max);
    k as f32 / (1 << denominator_log2) as f32
}

fn dyadic3(rng: &mut ChaCha8Rng) -> [f32; 3] {
    [dyadic(rng, 24, 2), dyadic(rng, 24, 2), dyadic(rng, 24, 2)]
}

fn uniform3(rng: &mut ChaCha8Rng, r: f32) -> [f32; 3] {
    [0, 1, 2].map(|_| rng.random_range(-r..r))
}

fn add(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [f32; 3], s: f32) -> [f32; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// 10^−k for k uniform in `lo..=hi`.
fn tiny(rng: &mut ChaCha8Rng, lo: i32, hi: i32) -> f32 {
    10f32.powi(-rng.random_range(lo..=hi))
}

fn scalars(rng: &mut ChaCha8Rng) -> [f32; 4] {
    [0; 4].map(|_| dyadic(rng, 16, 2))
}

/// A TF over [−4, 4] with τ of order `tau`, or, when `branch` is given, τ = `tau` at
/// s = −4 and τ = `branch` at s = 4 (for Ψ's branch switch).
fn tf(rng: &mut ChaCha8Rng, tau: f64, branch: Option<f64>) -> Vec<TfPoint> {
    let k = |rng: &mut ChaCha8Rng| [0; 3].map(|_| rng.random_range(0.0..1.0));
    match branch {
        Some(rel) => vec![
            TfPoint {
                s: -4.0,
                k: k(rng),
                tau,
            },
            TfPoint {
                s: 4.0,
                k: k(rng),
                tau: rel,
            },
        ],
        None => {
            let n = rng.random_range(2..5);
            (0..n)
                .map(|i| TfPoint {
                    s: -4.0 + 8.0 * i as f64 / (n - 1) as f64,
                    k: k(rng),
                    tau: tau * rng.random_range(0.0..1.0),
                })
                .collect()
        }
    }
}

/// Draws case `index` of `family` for run seed `seed`.
pub fn generate(family: Family, seed: u64, index: u64) -> Case {
    generate_from_stream(family, case_seed(seed, family, index))
}

/// The case of `family` drawn from stream seed `cs` (a [`Case::seed`]).
pub fn generate_from_stream(family: Family, cs: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(cs);
    let r = &mut rng;
    let d = match family {
        Family::Generic => generic(r),
        Family::Coplanar => coplanar(r),
        Family::Sliver => sliver(r),
        Family::Needle => needle(r),
        Family::Cap => cap(r),
        Family::Wedge => wedge(r),
        Family::Coincident => coincident(r),
        Family::Class4Exact => class4_exact(r),
        Family::Class3Exact => class3_exact(r),
        Family::ParallelView => parallel_view(r),
        Family::MultiZero => multi_zero(r),
        Family::Scales => scales(r),
        Family::TauHuge => tau_huge(r),
        Family::PsiBranch => psi_branch(r),
        Family::BehindEye => behind_eye(r),
        Family::NonFinite => non_finite(r),
    };
    let Draw {
        positions,
        camera,
        tau,
        branch,
        scalars: fixed_scalars,
    } = d;
    let s = fixed_scalars.unwrap_or_else(|| scalars(r));
    let camera = camera.unwrap_or_else(|| {
        if family == Family::Scales && positions.iter().flatten().any(|c| !c.is_finite()) {
            top_camera()
        } else {
            any_camera(r, &positions)
        }
    });
    Case {
        family,
        seed: cs,
        positions,
        scalars: s,
        camera,
        tf: tf(r, tau, branch),
    }
}

/// What one family's generator draws: the vertices and, where the family fixes them,
/// the camera, the τ scale, the Ψ branch point and the scalars. The rest is drawn after
/// it from the same stream, in that order.
struct Draw {
    positions: [[f32; 3]; 4],
    camera: Option<Camera>,
    tau: f64,
    branch: Option<f64>,
    scalars: Option<[f32; 4]>,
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
fn generic(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    for v in &mut draw.positions {
        *v = uniform3(r, 4.0);
    }
    draw
}

/// [`Family::Coplanar`].
fn coplanar(r: &mut ChaCha8Rng) -> Draw {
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
fn sliver(r: &mut ChaCha8Rng) -> Draw {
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
fn needle(r: &mut ChaCha8Rng) -> Draw {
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
fn cap(r: &mut ChaCha8Rng) -> Draw {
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
fn wedge(r: &mut ChaCha8Rng) -> Draw {
    let mut draw = Draw::default();
    let d = tiny(r, 1, 12);
    draw.positions[0] = uniform3(r, 4.0);
    draw.positions[1] = add(draw.positions[0], uniform3(r, d));
    draw.positions[2] = uniform3(r, 4.0);
    draw.positions[3] = uniform3(r, 4.0);
    draw
}

/// [`Family::Coincident`].
fn coincident(r: &mut ChaCha8Rng) -> Draw {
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
fn class4_exact(r: &mut ChaCha8Rng) -> Draw {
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
fn class3_exact(r: &mut ChaCha8Rng) -> Draw {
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
fn parallel_view(r: &mut ChaCha8Rng) -> Draw {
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
fn multi_zero(r: &mut ChaCha8Rng) -> Draw {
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
fn scales(r: &mut ChaCha8Rng) -> Draw {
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
fn tau_huge(r: &mut ChaCha8Rng) -> Draw {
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
fn psi_branch(r: &mut ChaCha8Rng) -> Draw {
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
fn behind_eye(r: &mut ChaCha8Rng) -> Draw {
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
fn non_finite(r: &mut ChaCha8Rng) -> Draw {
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
