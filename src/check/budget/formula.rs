//! The f32 rounding of the fragment's integration formula on exact inputs, per method
//! (docs/tolerances.md "Inside the fragment").

use super::terms::{ulps, Context, TfBounds, U};
use crate::reference::integrate::{Integrator, Rgba};
use crate::reference::Method;

impl Context<'_> {
    /// The f32 rounding of the fragment's integration formula on exact inputs (the
    /// rounding of its table coordinates is an input perturbation, `item_error`).
    pub(super) fn integration_rounding(
        &self,
        f: &Rgba,
        l: f64,
        sf: f64,
        sb: f64,
        bounds: &TfBounds,
    ) -> Rgba {
        if let Integrator::PreIntegrated(table) = self.integrator {
            // Trilinear over eight table corners v_i (`preint_lookup`). Each weight is a
            // product of three factors f_k, each 1 − w or w picked by `mix(1 − w, w, o)`
            // with o ∈ {0, 1}, off by at most MIX_FACTOR·U absolute (however `mix` is
            // formed; `ulps::MIX_FACTOR`). A factor's error δ_k moves the weight by δ_k
            // times the other two factors, and the two products round relative to the
            // weight (2U·w_i), so |Δw_i| ≤ MIX_FACTOR·U·(f₂f₃ + f₁f₃ + f₁f₂) + 2U·w_i
            // (`corner_pair_sum`). Each term w_i·v_i rounds once and the running sum of
            // eight ≤ 7 times relative to Σ w_i|v_i| (Higham's γ₇). The table holds
            // integrals, C ≥ 0 and α ≥ 0, so Σ w_i|v_i| is the lookup itself: the error
            // is at most MIX_FACTOR·U·Σ|v_i|·(pairs) + 10U·f, relative to the table near
            // the segment, where the other methods' α = 1 − e^{−x} carries an absolute U.
            // A bound of 3U per factor and 9U + 2U·w_i per weight would count a corner
            // far above the lookup (an opaque node beside a thin segment) whole.
            let pairs = table.corner_pair_sum(sf, sb, l);
            return std::array::from_fn(|c| {
                ulps::MIX_FACTOR * U * pairs[c] + ulps::TRILINEAR * U * f[c].abs()
            });
        }
        let (kf, tf) = self.tf.eval(sf);
        let (kb, tb) = self.tf.eval(sb);
        // α = 1 − e^{−x} (`one_minus_exp_neg`): at x ≥ 10⁻³, WGSL's exp is within
        // 3 + 2|x| ulps of e^{−x} ≤ 1, then the subtraction: an absolute error of the
        // order of U. Below, the three-term series x(1 − x(1/2 − x/6)) has relative
        // error ≤ 4 roundings plus its truncation x³/24 (< U), so the error is relative
        // to α. A band of 1 % around the switch takes the larger, for an x that f32
        // puts on the other side.
        let x = 0.5 * (tf + tb) * l;
        let e_alpha = if x < 0.99e-3 {
            5.0 * U * x
        } else {
            U * (4.0 + 2.0 * x)
        } + ulps::EVAL * U * f[3];
        let method = self.integrator.method();
        // Split-partial-pre's pieces: one per control point strictly inside the segment,
        // plus one.
        let pieces = if method == Method::SplitPartialPre {
            (self.tf.nodes_between(sf, sb).len() + 1) as f64
        } else {
            1.0
        };
        std::array::from_fn(|c| {
            if c == 3 {
                // The summed optical depth: one rounding per piece, through e^{−x}.
                return e_alpha + (pieces - 1.0) * 2.0 * U * x * (1.0 - f[3]).max(0.0);
            }
            match method {
                // C = k·α: the product and the mix of the two texels.
                Method::AverageColour | Method::AverageScalar => {
                    ulps::EVAL * U * f[c].abs() + kf[c].max(kb[c]) * e_alpha
                }
                // C = k_f(1 − Ψ) + k_b(Ψ − ζ): Ψ and ζ near 1 cancel, so their absolute
                // errors (the bilinear mix: 3 ulps of Ψ ≤ 1, its γ coordinates' rounding
                // through |∂Ψ/∂γ| ≤ 1 per axis: 2·LOOKUP; ζ = 1 − α) meet k_f and k_b.
                Method::PartialPre => {
                    let e_psi = U * (3.0 + 2.0 * ulps::LOOKUP);
                    kf[c] * (e_psi + U)
                        + kb[c] * (e_psi + e_alpha + U)
                        + ulps::EVAL * U * f[c].abs()
                }
                // Per piece, the partial-pre formula's rounding above with the piece's
                // own end colours (≤ k_max of the tet) and α error; the piece's length
                // l·|Δs/ds| (three roundings: a relative input error of 3 ulps, worth
                // ≤ 3U·k_max·α); and the compositing C += T·C_piece, T *= ζ_piece: a
                // rounding of C and of T per piece.
                Method::SplitPartialPre => {
                    let e_psi = U * (3.0 + 2.0 * ulps::LOOKUP);
                    let k = bounds.k_max[c];
                    pieces * k * (2.0 * e_psi + e_alpha + 2.0 * U + 3.0 * U * f[3])
                        + (ulps::EVAL + 3.0 * pieces) * U * f[c].abs()
                }
                // Pre-integration returned above; the exact integral is no GPU method.
                _ => ulps::EVAL * U * f[c].abs(),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::preint::PreIntTable;
    use crate::reference::TfPoint;
    use crate::reference::TransferFunction;
    use rand::{Rng, SeedableRng};

    /// `mix(x, y, o)` as an implementation may form it.
    #[derive(Clone, Copy, Debug)]
    enum Mix {
        /// x·(1 − o) + y·o.
        Weighted,
        /// x + o·(y − x).
        Lerp,
        /// fma(o, y − x, x).
        Fused,
    }

    fn mix(form: Mix, x: f32, y: f32, o: f32) -> f32 {
        match form {
            Mix::Weighted => x * (1.0 - o) + y * o,
            Mix::Lerp => x + o * (y - x),
            Mix::Fused => o.mul_add(y - x, x),
        }
    }

    /// Pass 2's `preint_lookup` after its coordinates, in f32: the eight corners'
    /// weights from `mix(1 − w, w, o)`, multiplied left to right, and the running sum
    /// (with or without a fused multiply-add).
    fn gpu_trilinear(
        table: &PreIntTable,
        c: [usize; 3],
        w: [f32; 3],
        form: Mix,
        fused_sum: bool,
    ) -> [f32; 4] {
        let mut acc = [0.0f32; 4];
        for corner in 0..8usize {
            let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let f = |k: usize| mix(form, 1.0 - w[k], w[k], o[k] as f32);
            let wt = f(0) * f(1) * f(2);
            let v = table.node(c[0] + o[0], c[1] + o[1], c[2] + o[2]);
            for ch in 0..4 {
                acc[ch] = if fused_sum {
                    wt.mul_add(v[ch], acc[ch])
                } else {
                    acc[ch] + wt * v[ch]
                };
            }
        }
        acc
    }

    /// The pre-integrated lookup's rounding bound (`integration_rounding`) against an
    /// f32 trilinear lookup formed each way an implementation may form `mix` and the
    /// sum, on tables whose nodes span six decades and include zeros (where a corner
    /// far larger than the lookup sits beside it, as at an opaque TF node, the
    /// factors' rounding is all there is).
    #[test]
    fn preint_rounding_bounds_an_f32_trilinear_lookup() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let (n_s, n_l) = (16, 8);
        let tf = TransferFunction::new(vec![
            TfPoint {
                s: 0.0,
                k: [1.0; 3],
                tau: 1.0,
            },
            TfPoint {
                s: 1.0,
                k: [1.0; 3],
                tau: 1.0,
            },
        ])
        .expect("two control points");
        let (mut worst, mut worst_old, mut lookups) = (0.0f64, 0.0f64, 0usize);
        for _ in 0..40 {
            let data: Vec<[f32; 4]> = (0..n_s * n_s * n_l)
                .map(|_| {
                    std::array::from_fn(|_| {
                        if rng.random_bool(0.2) {
                            0.0
                        } else {
                            10f32.powf(rng.random_range(-6.0..0.6))
                        }
                    })
                })
                .collect();
            let table = PreIntTable::from_nodes(&tf, n_s, n_l, 2.0, data).expect("sized");
            for _ in 0..200 {
                // A cell and f32 weights; the lookup's inputs at exactly those weights
                // (the coordinates' own rounding is the budget's input error).
                let c = [
                    rng.random_range(0..n_s - 1),
                    rng.random_range(0..n_s - 1),
                    rng.random_range(0..n_l - 1),
                ];
                let w: [f32; 3] = std::array::from_fn(|_| match rng.random_range(0..4) {
                    0 => rng.random_range(0.0..1e-3),
                    1 => 1.0 - rng.random_range(0.0..1e-3f32),
                    _ => rng.random_range(0.0..1.0),
                });
                let sf = (c[0] as f64 + w[0] as f64) / (n_s - 1) as f64;
                let sb = (c[1] as f64 + w[1] as f64) / (n_s - 1) as f64;
                let l = 2.0 * (c[2] as f64 + w[2] as f64) / (n_l - 1) as f64;
                let exact = table.lookup(sf, sb, l);
                let pairs = table.corner_pair_sum(sf, sb, l);
                let corners = {
                    // The per-corner bound, for comparison: 9U of every corner.
                    let mut s = [0.0f64; 4];
                    for k in 0..8usize {
                        let v = table.node(
                            c[0] + (k & 1),
                            c[1] + ((k >> 1) & 1),
                            c[2] + ((k >> 2) & 1),
                        );
                        for ch in 0..4 {
                            s[ch] += f64::from(v[ch]);
                        }
                    }
                    s
                };
                for form in [Mix::Weighted, Mix::Lerp, Mix::Fused] {
                    for fused_sum in [false, true] {
                        let got = gpu_trilinear(&table, c, w, form, fused_sum);
                        for ch in 0..4 {
                            let err = (f64::from(got[ch]) - exact[ch]).abs();
                            let bound = ulps::MIX_FACTOR * U * pairs[ch]
                                + ulps::TRILINEAR * U * exact[ch].abs();
                            assert!(
                                err <= bound,
                                "{form:?} (fused sum {fused_sum}): error {err:e} > bound {bound:e} at cell {c:?}, weights {w:?}"
                            );
                            if bound > 0.0 {
                                worst = worst.max(err / bound);
                                let old = 9.0 * U * corners[ch] + 10.0 * U * exact[ch].abs();
                                worst_old = worst_old.max(err / old);
                            }
                        }
                        lookups += 1;
                    }
                }
            }
        }
        println!("{lookups} f32 lookups: worst error/bound {worst:.3} (the per-corner bound 9U: {worst_old:.3})");
        assert!(lookups == 40 * 200 * 6);
        // The bound is not a loose one: some lookup comes near it.
        assert!(worst > 0.4, "worst error/bound {worst:.3}");
    }
}
