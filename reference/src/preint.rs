//! The 3-D pre-integration table of Engel et al. 2001 / Röttger et al.: (C, α) of a
//! segment tabulated over (s_front, s_back, l) from the exact integral, read with
//! trilinear interpolation as the GPU reads an RGBA32Float 3-D texture.
//!
//! Axes: s on the TF's domain [s0, s1] at the nodes sᵢ = s0 + (s1 − s0)·i/(n_s − 1)
//! (the same nodes as an n_s-texel TF table, `TransferFunction::table_node`); l on
//! [0, l_max] at l_j = l_max·j/(n_l − 1). Layout: `data[(j·n_s + i_b)·n_s + i_f]`
//! (s_front fastest, then s_back, then l), i.e. texture x = s_front, y = s_back,
//! z = l. Lookups clamp to the table on every axis.

use crate::digest_memo::DigestMemo;
use crate::integrate::{exact_segment, Rgba};
use crate::tf::TransferFunction;
use rayon::prelude::*;

#[derive(Clone, Debug, PartialEq)]
pub struct PreIntTable {
    pub n_s: usize,
    pub n_l: usize,
    pub s0: f64,
    pub s1: f64,
    pub l_max: f64,
    pub data: Vec<[f32; 4]>,
    /// The memo of the table's content digest, which the oracle cache's key reads.
    pub digest: DigestMemo,
}

impl PreIntTable {
    /// Builds the table from the exact integral of `tf` (rayon over entries). `n_s`,
    /// `n_l` are raised to at least 2; a non-positive `l_max` gives an all-zero table.
    pub fn build(tf: &TransferFunction, n_s: usize, n_l: usize, l_max: f64) -> PreIntTable {
        let (n_s, n_l, l_max) = Self::axes(n_s, n_l, l_max);
        let data = (0..n_s * n_s * n_l)
            .into_par_iter()
            .map(|idx| {
                let i_f = idx % n_s;
                let i_b = (idx / n_s) % n_s;
                let j = idx / (n_s * n_s);
                let l = l_max * j as f64 / (n_l - 1) as f64;
                let c = exact_segment(tf, l, tf.table_node(i_f, n_s), tf.table_node(i_b, n_s));
                [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32]
            })
            .collect();
        Self::from_nodes(tf, n_s, n_l, l_max, data).expect("one node per entry")
    }

    /// The axes `build` uses: at least 2 nodes each, `l_max` finite and ≥ 0.
    fn axes(n_s: usize, n_l: usize, l_max: f64) -> (usize, usize, f64) {
        let l_max = if l_max.is_finite() {
            l_max.max(0.0)
        } else {
            0.0
        };
        (n_s.max(2), n_l.max(2), l_max)
    }

    /// The table [`PreIntTable::build`] makes for these inputs, from its nodes as
    /// `build` stores them (the oracle cache's entry); `None` when `data` has the wrong
    /// length for them.
    pub fn from_nodes(
        tf: &TransferFunction,
        n_s: usize,
        n_l: usize,
        l_max: f64,
        data: Vec<[f32; 4]>,
    ) -> Option<PreIntTable> {
        let (n_s, n_l, l_max) = Self::axes(n_s, n_l, l_max);
        let (s0, s1) = tf.domain();
        (data.len() == n_s * n_s * n_l).then(|| PreIntTable {
            n_s,
            n_l,
            s0,
            s1,
            l_max,
            data,
            digest: Default::default(),
        })
    }

    pub fn node(&self, i_f: usize, i_b: usize, j: usize) -> [f32; 4] {
        self.data[(j * self.n_s + i_b) * self.n_s + i_f]
    }

    /// Trilinear lookup in f64 of the f32 nodes.
    pub fn lookup(&self, s_front: f64, s_back: f64, l: f64) -> Rgba {
        self.over_corners(s_front, s_back, l, |cj, ck, ci| cj * ck * ci, f64::from)
    }

    /// Σ over the eight nodes [`PreIntTable::lookup`] mixes at these inputs of |node|
    /// times the sum of the pairwise products of its weight's three factors,
    /// f₂f₃ + f₁f₃ + f₁f₂ (each factor 1 − w or w along one axis), per channel: an
    /// absolute error δ in one factor moves that node's weight by δ times the other
    /// two, so this bounds what the rounding of the factors does to the mix
    /// (`ptkit check`'s budget).
    pub fn corner_pair_sum(&self, s_front: f64, s_back: f64, l: f64) -> Rgba {
        self.over_corners(
            s_front,
            s_back,
            l,
            |cj, ck, ci| ck * ci + cj * ci + cj * ck,
            |v| f64::from(v).abs(),
        )
    }

    /// Σ over the eight nodes the lookup mixes of `weight(f_l, f_b, f_f)`, the node's
    /// factors 1 − w or w along l, s_back and s_front, times `value(node)`, per channel.
    #[inline(always)]
    fn over_corners(
        &self,
        s_front: f64,
        s_back: f64,
        l: f64,
        weight: impl Fn(f64, f64, f64) -> f64,
        value: impl Fn(f32) -> f64,
    ) -> Rgba {
        let [(i0, wf), (k0, wb), (j0, wl)] = self.cells(s_front, s_back, l);
        let mut out = [0.0; 4];
        for (dj, cj) in [(0, 1.0 - wl), (1, wl)] {
            for (dk, ck) in [(0, 1.0 - wb), (1, wb)] {
                for (di, ci) in [(0, 1.0 - wf), (1, wf)] {
                    let w = weight(cj, ck, ci);
                    let v = self.node(i0 + di, k0 + dk, j0 + dj);
                    for c in 0..4 {
                        out[c] += w * value(v[c]);
                    }
                }
            }
        }
        out
    }

    /// The lookup's cells: (first node, weight) along s_front, s_back and l.
    #[inline(always)]
    fn cells(&self, s_front: f64, s_back: f64, l: f64) -> [(usize, f64); 3] {
        let ls = (self.n_s - 1) as f64;
        let ll = (self.n_l - 1) as f64;
        let span = self.s1 - self.s0;
        let to_s = |s: f64| {
            if span > 0.0 {
                ((s - self.s0) / span * ls).clamp(0.0, ls)
            } else {
                0.0
            }
        };
        let xl = if self.l_max > 0.0 {
            (l / self.l_max * ll).clamp(0.0, ll)
        } else {
            0.0
        };
        // x is clamped to [0, n − 1] or NaN, where truncation is ⌊x⌋ (and both casts
        // give 0 for NaN): the cast instead of `floor`, which the baseline x86-64 target
        // calls in libm, three times a lookup.
        let cell = |x: f64, n: usize| {
            let i = (x as usize).min(n - 2);
            (i, x - i as f64)
        };
        [
            cell(to_s(s_front), self.n_s),
            cell(to_s(s_back), self.n_s),
            cell(xl, self.n_l),
        ]
    }
}
