//! Generators of degenerate and near-degenerate tetrahedra, one named family each.
//!
//! Every case is drawn from its own ChaCha8 stream seeded by (run seed, family, case
//! index), so a case is reproducible from those three numbers alone, and the
//! reproducer files store the drawn data as well. Positions and scalars are f32 because
//! that is what a [`TetMesh`](ptkit_reference::TetMesh) stores; both paths see them
//! widened to f64. Families that need *exact* zero tests use dyadic coordinates and the
//! top-down camera [`top_camera`], whose projection is exact for them (1 px per world
//! unit, translation by 8 px, depth = 64 − z).

use ptkit_reference::{Camera, TfPoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

mod camera;
mod draws;

use camera::any_camera;
pub use camera::{top_camera, IMAGE};
use draws::*;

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
