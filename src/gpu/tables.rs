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

/// D at node i of an n-node γ axis, γ = D/(D+1), γ_i = i/(n−1).
fn psi_node(i: usize, n: usize) -> f64 {
    let g = i as f64 / (n - 1) as f64;
    if i == n - 1 {
        f64::INFINITY
    } else {
        g / (1.0 - g)
    }
}

/// The Ψ table, row-major with index `i_b * n + i_f` (x axis = D_f), as f32.
pub fn psi_table(n: usize) -> Vec<f32> {
    (0..n * n)
        .into_par_iter()
        .map(|idx| psi(psi_node(idx % n, n), psi_node(idx / n, n)) as f32)
        .collect()
}

/// The TF table pass 2 samples: RGBA = (k, τ) at `table_node(i, n)`.
pub fn tf_table(tf: &TransferFunction, n: usize) -> anyhow::Result<Vec<[f32; 4]>> {
    Ok(tf.sample_table(n)?)
}

/// Pre-integration table over (s_f, s_b, l): `ns` scalar nodes per axis on the TF's
/// domain, `nl` thickness nodes l_j = l_max·j/(nl−1). Each entry composites, front to
/// back, `STEPS` equal sub-segments of the table TF (k, τ at each sub-segment's
/// midpoint scalar); layout x = s_f, y = s_b, z = l, RGBA = (C, α).
pub fn preint_table(
    tf: &TransferFunction,
    tf_texels: usize,
    ns: usize,
    nl: usize,
    l_max: f64,
) -> anyhow::Result<Vec<[f32; 4]>> {
    const STEPS: usize = 256;
    let table_tf = tf.table_tf(tf_texels)?;
    // The sub-segment scalars depend on (s_f, s_b) only, so the TF is evaluated once
    // per pair and reused for every thickness.
    let columns: Vec<Vec<[f32; 4]>> = (0..ns * ns)
        .into_par_iter()
        .map(|pair| {
            let s_f = tf.table_node(pair % ns, ns);
            let s_b = tf.table_node(pair / ns, ns);
            let samples: Vec<([f64; 3], f64)> = (0..STEPS)
                .map(|step| {
                    let t = (step as f64 + 0.5) / STEPS as f64;
                    table_tf.eval(s_f + (s_b - s_f) * t)
                })
                .collect();
            (0..nl)
                .map(|i_l| {
                    let dl = l_max * i_l as f64 / (nl - 1) as f64 / STEPS as f64;
                    let (mut c, mut a) = ([0.0f64; 3], 0.0f64);
                    for &(k, tau) in &samples {
                        let alpha = -(-tau * dl).exp_m1();
                        for ch in 0..3 {
                            c[ch] += (1.0 - a) * k[ch] * alpha;
                        }
                        a += (1.0 - a) * alpha;
                    }
                    [c[0] as f32, c[1] as f32, c[2] as f32, a as f32]
                })
                .collect()
        })
        .collect();
    let mut out = vec![[0.0f32; 4]; ns * ns * nl];
    for (pair, column) in columns.iter().enumerate() {
        for (i_l, v) in column.iter().enumerate() {
            out[i_l * ns * ns + pair] = *v;
        }
    }
    Ok(out)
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

    #[test]
    fn preint_table_is_the_exact_integral_of_a_linear_tf() {
        // One linear TF piece: the exact segment is the partial-pre-integration
        // formula with the exact Ψ (DESIGN.md "exact"). 256 midpoint steps: error
        // O((τ l / 256)²) ≈ 1e-5 for τ l ≤ 4.
        let tf = TransferFunction::new(vec![
            ptkit_reference::TfPoint {
                s: 0.0,
                k: [1.0, 0.2, 0.0],
                tau: 1.0,
            },
            ptkit_reference::TfPoint {
                s: 1.0,
                k: [0.0, 0.6, 1.0],
                tau: 4.0,
            },
        ])
        .unwrap();
        let (ns, nl, l_max) = (8, 5, 1.0);
        let t = preint_table(&tf, 256, ns, nl, l_max).unwrap();
        let table_tf = tf.table_tf(256).unwrap();
        let mut worst = 0.0f64;
        for i_l in 0..nl {
            for i_b in 0..ns {
                for i_f in 0..ns {
                    let (s_f, s_b) = (tf.table_node(i_f, ns), tf.table_node(i_b, ns));
                    let l = l_max * i_l as f64 / (nl - 1) as f64;
                    let ((k_f, t_f), (k_b, t_b)) = (table_tf.eval(s_f), table_tf.eval(s_b));
                    let (d_f, d_b) = (t_f * l, t_b * l);
                    let zeta = (-(d_f + d_b) / 2.0).exp();
                    let p = psi(d_f, d_b);
                    let got = t[i_f + ns * (i_b + ns * i_l)];
                    for c in 0..3 {
                        let want = k_f[c] * (1.0 - p) + k_b[c] * (p - zeta);
                        worst = worst.max((got[c] as f64 - want).abs());
                    }
                    worst = worst.max((got[3] as f64 - (1.0 - zeta)).abs());
                }
            }
        }
        assert!(worst < 2e-5, "worst {worst}");
    }
}
