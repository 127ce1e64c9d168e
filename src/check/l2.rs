//! Level L2: the GPU image against the oracle image with the same method, the GPU's
//! own visibility order, the same TF table and the same Ψ / pre-integration tables.
//!
//! The gate is a per-pixel error budget derived from the error sources
//! (`check::budget`, docs/tolerances.md), not a tuned number. Besides pass/fail, every
//! comparison reports the budget's **tightness**: error/budget over the covered pixels.

use crate::reference::Image;
use serde::Serialize;

#[derive(Clone, Debug, Default, Serialize)]
pub struct L2Outcome {
    /// Worst per-pixel max-abs error over channels.
    pub worst_error: f64,
    /// Tolerance at that pixel.
    pub tolerance_there: f64,
    pub worst_pixel: [u32; 2],
    /// Worst error / tolerance over all pixels (≤ 1 passes).
    pub worst_ratio: f64,
    pub ratio_pixel: [u32; 2],
    pub failing_pixels: usize,
    pub covered_pixels: usize,
    pub max_segments: u32,
    pub non_finite: usize,
    /// Median over covered pixels of error / budget (DESIGN.md: a budget is only as good
    /// as its tightness).
    pub median_tightness: f64,
    /// Fraction of covered pixels whose budget exceeds 100× their error.
    pub loose_fraction: f64,
    /// Covered pixels whose budget includes a coverage term (near a projected fan edge).
    pub edge_pixels: usize,
}

impl L2Outcome {
    pub fn pass(&self) -> bool {
        self.failing_pixels == 0 && self.non_finite == 0
    }
}

/// Compares `gpu` with `oracle` pixel by pixel against `budget`.
pub fn compare_images(gpu: &Image, oracle: &Image, budget: &Image) -> L2Outcome {
    let mut out = L2Outcome::default();
    let mut ratios = Vec::new();
    for y in 0..gpu.height {
        for x in 0..gpu.width {
            let (g, o, b) = (gpu.get(x, y), oracle.get(x, y), budget.get(x, y));
            if g.iter().any(|v| !v.is_finite()) {
                out.non_finite += 1;
                continue;
            }
            if b[1] > 0.0 {
                out.covered_pixels += 1;
            }
            out.max_segments = out.max_segments.max(b[1] as u32);
            let err = (0..4)
                .map(|c| (g[c] as f64 - o[c] as f64).abs())
                .fold(0.0, f64::max);
            let tol = b[0] as f64;
            if err > out.worst_error {
                out.worst_error = err;
                out.tolerance_there = tol;
                out.worst_pixel = [x, y];
            }
            let ratio = if tol > 0.0 {
                err / tol
            } else if err > 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
            if ratio > out.worst_ratio {
                out.worst_ratio = ratio;
                out.ratio_pixel = [x, y];
            }
            if err > tol {
                out.failing_pixels += 1;
            }
            if b[1] > 0.0 {
                ratios.push(ratio);
                if b[3] > 0.0 {
                    out.edge_pixels += 1;
                }
            }
        }
    }
    if !ratios.is_empty() {
        let loose = ratios.iter().filter(|&&r| r < 0.01).count();
        out.loose_fraction = loose as f64 / ratios.len() as f64;
        let mid = ratios.len() / 2;
        ratios.select_nth_unstable_by(mid, f64::total_cmp);
        out.median_tightness = ratios[mid];
    }
    out
}
