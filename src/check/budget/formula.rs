//! The f32 rounding of the fragment's integration formula on exact inputs, per method
//! (docs/tolerances.md "Inside the fragment").

use super::terms::{ulps, Context, TfBounds, U};
use crate::reference::integrate::Rgba;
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
                // Trilinear over eight table corners, each ≤ k_max·α_max of the tet.
                _ => {
                    let corner = bounds.k_max[c].max(1.0);
                    ulps::EVAL * U * (f[c].abs() + corner * f[3].max(U))
                }
            }
        })
    }
}
