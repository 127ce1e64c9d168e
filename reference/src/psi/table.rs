//! The γ-indexed 2-D Ψ table the GPU samples, built from exact Ψ, and its two lookups
//! (the GPU's bilinear one and VTK's floor).

use super::exact::psi;
use crate::digest_memo::DigestMemo;

/// How a Ψ table is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PsiLookup {
    /// Manual bilinear interpolation between the four surrounding nodes (the GPU path).
    Bilinear,
    /// VTK's lookup: the nearest node at or below the coordinate on each axis.
    Floor,
}

/// The γ-indexed Ψ table: γ = D/(D+1) per axis, nodes γᵢ = i/(N−1), the γ = 1 nodes
/// holding the D → ∞ limit 0. `data[i_b·N + i_f]` (D_f fastest), f32 as uploaded as an
/// R32Float 2-D texture with x = D_f axis and y = D_b axis.
#[derive(Clone, Debug, PartialEq)]
pub struct PsiTable {
    pub n: usize,
    pub data: Vec<f32>,
    /// The memo of `data`'s content digest, which the oracle cache's key reads.
    pub digest: DigestMemo,
}

/// γ = D/(D+1), mapping [0, ∞] onto [0, 1]; never NaN (a NaN D gives 0).
#[inline]
pub fn gamma_of(d: f64) -> f64 {
    if d.is_infinite() {
        1.0
    } else {
        let d = d.max(0.0);
        d / (d + 1.0)
    }
}

/// D of a γ node; γ = 1 is D = ∞.
pub fn d_of_gamma(g: f64) -> f64 {
    if g >= 1.0 {
        f64::INFINITY
    } else {
        g / (1.0 - g)
    }
}

impl PsiTable {
    /// Builds an `n`×`n` table (n ≥ 2) from exact Ψ.
    pub fn build(n: usize) -> PsiTable {
        use rayon::prelude::*;
        let n = n.max(2);
        let d: Vec<f64> = (0..n)
            .map(|i| d_of_gamma(i as f64 / (n - 1) as f64))
            .collect();
        let data = (0..n * n)
            .into_par_iter()
            .map(|idx| {
                let (ib, i_f) = (idx / n, idx % n);
                psi(d[i_f], d[ib]) as f32
            })
            .collect();
        PsiTable::from_data(n, data)
    }

    /// A table of `n`×`n` values in [`PsiTable`]'s layout.
    pub fn from_data(n: usize, data: Vec<f32>) -> PsiTable {
        PsiTable {
            n,
            data,
            digest: Default::default(),
        }
    }

    /// Value at node (i_f, i_b).
    #[inline]
    pub fn node(&self, i_f: usize, i_b: usize) -> f64 {
        self.data[i_b * self.n + i_f] as f64
    }

    /// Ψ(d_f, d_b) read from the table; coordinates clamp to it.
    ///
    /// Inlined: partial pre-integration calls it once per segment, beside two TF
    /// evaluations it can overlap with.
    #[inline]
    pub fn lookup(&self, d_f: f64, d_b: f64, mode: PsiLookup) -> f64 {
        let last = (self.n - 1) as f64;
        let xf = (gamma_of(d_f) * last).clamp(0.0, last);
        let xb = (gamma_of(d_b) * last).clamp(0.0, last);
        // γ is never NaN (`gamma_of`), so xf, xb ∈ [0, last], where truncation is
        // ⌊x⌋: the cast instead of `floor`, which the baseline x86-64 target calls in
        // libm (two calls were a quarter of the lookup).
        match mode {
            PsiLookup::Floor => self.node(xf as usize, xb as usize),
            PsiLookup::Bilinear => {
                let i0 = (xf as usize).min(self.n - 2);
                let j0 = (xb as usize).min(self.n - 2);
                let (wf, wb) = (xf - i0 as f64, xb - j0 as f64);
                let lo = self.node(i0, j0) * (1.0 - wf) + self.node(i0 + 1, j0) * wf;
                let hi = self.node(i0, j0 + 1) * (1.0 - wf) + self.node(i0 + 1, j0 + 1) * wf;
                lo * (1.0 - wb) + hi * wb
            }
        }
    }
}
