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
            // product of three factors 1 − w or w, picked by `mix(1 − w, w, o)`, which
            // an implementation may form as a + o·(b − a): with the rounding of 1 − w,
            // each factor is then off by ≤ 3U absolute, and the product rounds twice,
            // so |Δw_i| ≤ 9U + 2U·w_i. Each term w_i·v_i rounds once and the running sum
            // of eight ≤ 7 times relative to Σ w_i|v_i| (Higham's γ₇). The table holds
            // integrals, C ≥ 0 and α ≥ 0, so Σ w_i|v_i| is the lookup itself: the error
            // is at most 9U·Σ|v_i| + 10U·f, relative to the table near the segment,
            // where the other methods' α = 1 − e^{−x} carries an absolute U.
            let corners = table.corner_sum(sf, sb, l);
            return std::array::from_fn(|c| {
                ulps::MIX_FACTORS * U * corners[c] + ulps::TRILINEAR * U * f[c].abs()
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
