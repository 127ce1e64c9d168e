//! Host-side tables pass 2 samples: the 1-D TF table, the Ψ table of partial
//! pre-integration and the 3-D pre-integration table.

use ptkit_reference::TransferFunction;
use rayon::prelude::*;

/// Texels of the TF table (DESIGN.md: default 256).
pub const TF_TEXELS: usize = 256;
/// Side of the Ψ table (DESIGN.md: 512² or 1024²).
pub const PSI_SIDE: usize = 512;
/// Pre-integration table: scalar nodes per axis and thickness nodes.
pub const PREINT_SCALARS: usize = 64;
pub const PREINT_THICKNESSES: usize = 32;

/// 20-point Gauss–Legendre nodes and weights on [-1, 1] (positive half).
const GL_X: [f64; 10] = [
    0.076_526_521_133_497_33,
    0.227_785_851_141_645_08,
    0.373_706_088_715_419_56,
    0.510_867_001_950_827_1,
    0.636_053_680_726_515,
    0.746_331_906_460_150_8,
    0.839_116_971_822_218_8,
    0.912_234_428_251_326,
    0.963_971_927_277_913_8,
    0.993_128_599_185_094_9,
];
const GL_W: [f64; 10] = [
    0.152_753_387_130_725_85,
    0.149_172_986_472_603_75,
    0.142_096_109_318_382_05,
    0.131_688_638_449_176_63,
    0.118_194_531_961_518_42,
    0.101_930_119_817_240_44,
    0.083_276_741_576_704_75,
    0.062_672_048_334_109_1,
    0.040_601_429_800_386_94,
    0.017_614_007_139_152_12,
];

fn gauss(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut acc = 0.0;
    for i in 0..10 {
        acc += GL_W[i] * (f(m - h * GL_X[i]) + f(m + h * GL_X[i]));
    }
    acc * h
}

/// Ψ(D_f, D_b) = ∫₀¹ exp(−D_f t − (D_b − D_f) t²/2) dt by Gauss–Legendre on
/// subintervals graded towards t = 0, where the integrand is sharp for large D.
/// Infinite arguments (the table's last node) give 0.
pub fn psi(d_f: f64, d_b: f64) -> f64 {
    if !d_f.is_finite() || !d_b.is_finite() {
        return 0.0;
    }
    let f = |t: f64| (-d_f * t - 0.5 * (d_b - d_f) * t * t).exp();
    // Width over which the integrand falls by e: ~1/D_f or ~1/sqrt(D_b).
    let scale = d_f.max(d_b.max(0.0).sqrt()).max(1.0);
    let mut a = 0.0;
    let mut h = 0.25 / scale;
    let mut acc = 0.0;
    while a < 1.0 {
        let b = (a + h).min(1.0);
        acc += gauss(&f, a, b);
        a = b;
        h *= 2.0;
    }
    acc
}

/// The Ψ table the GPU samples: the oracle's `PsiTable` (exact Ψ, γ nodes), row-major
/// with index `i_b * n + i_f` (x axis = D_f), f32 — the same table `check` gives the
/// oracle for L2. [`psi`] above is this module's own quadrature, kept to test it.
pub fn psi_table(n: usize) -> Vec<f32> {
    ptkit_reference::psi::PsiTable::build(n).data
}

/// Longest tet edge in f64: no chord of a tet is longer, so it bounds the thickness
/// axis of the pre-integration table.
pub fn max_edge(mesh: &ptkit_reference::TetMesh) -> f64 {
    mesh.tets
        .par_iter()
        .map(|t| {
            let p = t.map(|v| mesh.positions[v as usize].map(|c| c as f64));
            let mut m = 0.0f64;
            for a in 0..4 {
                for b in a + 1..4 {
                    let d = [0, 1, 2].map(|k| p[a][k] - p[b][k]);
                    m = m.max((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt());
                }
            }
            m
        })
        .reduce(|| 0.0, f64::max)
}

/// The pre-integration table both paths use: the oracle's exact `PreIntTable` of the
/// TF the GPU sees (`seen_tf` = `tf.table_tf(tf_texels)`), with
/// min(`tf_texels`, [`PREINT_SCALARS`]) scalar nodes, [`PREINT_THICKNESSES`]
/// thickness nodes and l_max = [`max_edge`].
pub fn preint_for(
    seen_tf: &TransferFunction,
    tf_texels: usize,
    mesh: &ptkit_reference::TetMesh,
) -> ptkit_reference::preint::PreIntTable {
    preint_with_l_max(seen_tf, tf_texels, max_edge(mesh))
}

/// [`preint_for`] with the thickness range given: one table can then serve several
/// meshes (no segment is longer than a tet's longest edge).
pub fn preint_with_l_max(
    seen_tf: &TransferFunction,
    tf_texels: usize,
    l_max: f64,
) -> ptkit_reference::preint::PreIntTable {
    ptkit_reference::preint::PreIntTable::build(
        seen_tf,
        tf_texels.clamp(2, PREINT_SCALARS),
        PREINT_THICKNESSES,
        l_max,
    )
}

/// The TF table pass 2 samples: RGBA = (k, τ) at `table_node(i, n)`.
pub fn tf_table(tf: &TransferFunction, n: usize) -> anyhow::Result<Vec<[f32; 4]>> {
    Ok(tf.sample_table(n)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psi_matches_design_values() {
        for (df, db, want) in [
            (0.0, 0.0, 1.0),
            (1.0, 1.0, 0.632_120_558_828_557_7),
            (1.0, 3.0, 0.507_071),
            (3.0, 1.0, 0.370_808),
            (10.0, 0.0, 0.115_705),
        ] {
            let got = psi(df, db);
            assert!(
                (got - want).abs() < 1e-6,
                "psi({df},{db}) = {got}, want {want}"
            );
        }
        // Homogeneous limit (1 − e^{−D})/D at large D.
        let d: f64 = 1e4;
        assert!((psi(d, d) - (1.0 - (-d).exp()) / d).abs() < 1e-12);
    }
}
