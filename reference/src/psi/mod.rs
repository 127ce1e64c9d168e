//! Ψ(D_f, D_b) = ∫₀¹ exp(−D_f·t − (D_b−D_f)·t²/2) dt, the mean transmittance to the
//! front of a segment whose extinction varies linearly (Moreland & Angel 2004), exact in
//! f64, and the γ-indexed 2-D Ψ table the GPU samples.
//!
//! Branches (δ = D_b − D_f; docs/integration.md derives each):
//! * |δ| ≤ 1: the δ-series Σₙ (−δ/2)ⁿ/n! · M₂ₙ(D_f), M_m(a) = ∫₀¹ tᵐ e^{−at} dt, with
//!   M from a positive-term series and the (positive-term) downward recurrence. It covers
//!   the homogeneous limit and D → 0, and is conditioned to within e^{|δ|} for every D_f.
//! * δ > 1: Ψ = √π/(2σ)·[erfcx(D_f/2σ) − ζ·erfcx(D_b/2σ)], σ = √(δ/2).
//! * δ < −1: Ψ = 1/σ·[F(D_f/2σ) − ζ·F(D_b/2σ)], σ = √(−δ/2), F = Dawson's integral.
//!
//! ζ = e^{−(D_f+D_b)/2}. Neither closed form ever builds e^{x²}·erf(x).
//!
//! One module each: `exact` (Ψ and 1 − Ψ by branch), `special` (erfcx, Dawson's
//! integral), `piece` (a piece's 1 − Ψ, Ψ − ζ and α, with polynomials for short pieces)
//! and `table` (the γ-indexed table and its lookups).

mod exact;
mod piece;
mod special;
mod table;

pub use exact::{psi, psi_with_complement, SERIES_DELTA};
pub use piece::{expm1_small, piece_terms, piece_terms_series, piece_terms_x2, SHORT_PIECE};
pub use special::{dawson, erfcx};
pub use table::{d_of_gamma, gamma_of, PsiLookup, PsiTable};
