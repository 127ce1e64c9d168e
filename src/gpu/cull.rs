//! Exact empty-space culling (the seed's "remove tetrahedra without information").
//!
//! A tet whose fragments can only see τ = 0 adds (0, 0, 0, 0) to every pixel it covers
//! and blends as `dst = 0 + dst·(1 − 0)`: bit-identical to not drawing it. Pass 2
//! samples the TF table linearly between texels (pre-integration: trilinearly between
//! the 3-D table's scalar nodes), so τ is zero on a scalar interval iff every table
//! node whose cell meets the interval has τ = 0. A prefix count of non-zero-τ nodes
//! answers that per tet in O(1).
//!
//! Fragment scalars are interpolated from the tet's own vertex scalars (and the thick
//! vertex's, a convex combination of them), so they lie in [min sᵢ, max sᵢ] up to f32
//! rounding; the test widens the interval by one table cell on each side to absorb it.
//!
//! The cull depends on the TF, pass-1 records do not: the cull filters the visibility
//! order *before* pass 1 (O(n) on the host per TF), so pass 1 and pass 2 both see only
//! the tets that can contribute. A TF change that reuses a [`super::Pass1Output`] must
//! therefore come from an unculled order (or re-run pass 1 on the new TF's cull).

use ptkit_reference::{TetMesh, TransferFunction};
use rayon::prelude::*;

/// Which scalar nodes a τ-zero answer must cover.
#[derive(Clone, Copy, Debug)]
pub struct PreintGrid {
    /// Scalar nodes of the pre-integration table on the TF's domain.
    pub n_s: usize,
}

/// "Is τ zero on this scalar interval" for one TF table, exactly as pass 2 samples it.
pub struct EmptySpace {
    s0: f64,
    s1: f64,
    /// Texels of the TF table.
    n: usize,
    /// `nonzero[i]` = number of texel nodes < i with τ ≠ 0 (length n + 1).
    nonzero: Vec<u32>,
    preint: Option<PreintGrid>,
    /// Split-partial-pre: the scalars of the TF's control points, which it integrates
    /// instead of the table (`nonzero` then counts control points, not texels).
    points: Option<Vec<f64>>,
}

impl EmptySpace {
    /// From the texels pass 2 reads (`tables::tf_table`), the TF's domain and, for
    /// pre-integration, the 3-D table's scalar grid.
    pub fn new(texels: &[[f32; 4]], domain: (f64, f64), preint: Option<PreintGrid>) -> EmptySpace {
        let mut nonzero = Vec::with_capacity(texels.len() + 1);
        let mut acc = 0u32;
        nonzero.push(0);
        for t in texels {
            // NaN counts as non-zero: never cull on a value we cannot reason about.
            if t[3] != 0.0 {
                acc += 1;
            }
            nonzero.push(acc);
        }
        EmptySpace {
            s0: domain.0,
            s1: domain.1,
            n: texels.len(),
            nonzero,
            preint,
            points: None,
        }
    }

    /// For split-partial-pre, which reads the control points themselves: τ is linear
    /// between them, so τ is zero on an interval iff every control point from the last
    /// at or below it to the first at or above it has τ = 0. The interval is first
    /// widened by 2⁻¹⁶ of its magnitude, far more than f32 rounding of fragment scalars
    /// and node positions (2⁻²⁴ relative), so they cannot step past the bracket.
    pub fn for_control_points(tf: &TransferFunction) -> EmptySpace {
        let pts = tf.points();
        let mut nonzero = Vec::with_capacity(pts.len() + 1);
        let mut acc = 0u32;
        nonzero.push(0);
        for p in pts {
            // As f32, as the GPU reads it.
            if p.tau as f32 != 0.0 {
                acc += 1;
            }
            nonzero.push(acc);
        }
        EmptySpace {
            s0: tf.domain().0,
            s1: tf.domain().1,
            n: pts.len(),
            nonzero,
            preint: None,
            points: Some(pts.iter().map(|p| p.s).collect()),
        }
    }

    pub fn for_tf(
        tf: &TransferFunction,
        texels: usize,
        preint: Option<PreintGrid>,
    ) -> super::Result<EmptySpace> {
        let t = super::tables::tf_table(tf, texels)?;
        Ok(Self::new(&t, tf.domain(), preint))
    }

    /// Table coordinate of scalar `s` on an `n`-node grid over the domain, clamped.
    fn coord(&self, s: f64, n: usize) -> f64 {
        if self.s1 > self.s0 {
            ((s - self.s0) / (self.s1 - self.s0)).clamp(0.0, 1.0) * (n - 1) as f64
        } else {
            0.0
        }
    }

    /// Cells (lo..=hi, cell i spans nodes i and i + 1) of an `n`-node grid that
    /// [lo, hi] meets, widened by one cell on each side.
    fn cells(&self, lo: f64, hi: f64, n: usize) -> (usize, usize) {
        let last = n.saturating_sub(2);
        let a = (self.coord(lo, n).floor() as usize).min(last);
        let b = (self.coord(hi, n).floor() as usize).min(last);
        (a.saturating_sub(1), (b + 1).min(last))
    }

    fn node_scalar(&self, i: usize, n: usize) -> f64 {
        self.s0 + (self.s1 - self.s0) * i as f64 / (n - 1) as f64
    }

    /// No texel node has τ = 0: nothing can be culled.
    pub fn culls_nothing(&self) -> bool {
        self.nonzero.last().is_some_and(|&c| c as usize == self.n)
    }

    /// True iff every fragment of a tet with vertex scalars in [lo, hi] sees τ = 0.
    pub fn is_empty(&self, lo: f64, hi: f64) -> bool {
        // NaN bounds compare false: never cull what cannot be reasoned about.
        if self.n < 2 || lo.is_nan() || hi.is_nan() || lo > hi {
            return false;
        }
        if let Some(points) = &self.points {
            let margin = lo.abs().max(hi.abs()) * 2f64.powi(-16);
            let (lo, hi) = (lo - margin, hi + margin);
            // Nodes a..=b: the bracket of [lo, hi] (clamped ends: the end node).
            let a = points.partition_point(|&s| s <= lo).saturating_sub(1);
            let b = points.partition_point(|&s| s < hi).min(self.n - 1);
            return self.nonzero[b + 1] == self.nonzero[a];
        }
        let (mut lo, mut hi) = (lo, hi);
        if let Some(g) = self.preint {
            if g.n_s < 2 {
                return false;
            }
            // A pre-integration lookup blends the entries of the scalar cells around
            // s_f and s_b; each entry integrates the TF between its two nodes.
            let (a, b) = self.cells(lo, hi, g.n_s);
            lo = self.node_scalar(a, g.n_s);
            hi = self.node_scalar(b + 1, g.n_s);
        }
        let (a, b) = self.cells(lo, hi, self.n);
        // Nodes a..=b+1.
        self.nonzero[b + 2] == self.nonzero[a]
    }
}

/// The tets of `order` that can contribute, in the same order (rayon's indexed
/// collect keeps it).
pub fn cull_order(mesh: &TetMesh, order: &[u32], space: &EmptySpace) -> Vec<u32> {
    order
        .par_iter()
        .copied()
        .filter(|&t| {
            let Some(tet) = mesh.tets.get(t as usize) else {
                return true;
            };
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for &v in tet {
                let s = mesh.scalars.get(v as usize).map_or(f64::NAN, |&s| s as f64);
                lo = lo.min(s);
                hi = hi.max(s);
            }
            !space.is_empty(lo, hi)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texels(tau: &[f32]) -> Vec<[f32; 4]> {
        tau.iter().map(|&t| [1.0, 1.0, 1.0, t]).collect()
    }

    #[test]
    fn zero_run_is_empty_only_away_from_its_edges() {
        // 11 nodes on [0, 10]: node i at s = i; τ = 0 on nodes 2..=7.
        let tau = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let e = EmptySpace::new(&texels(&tau), (0.0, 10.0), None);
        // Cells 3..4 widened to 2..5: nodes 2..=6, all zero.
        assert!(e.is_empty(3.2, 4.9));
        // Cells 3..5 widened to 2..6: nodes 2..=7, all zero.
        assert!(e.is_empty(3.0, 5.5));
        // Cell 6 widened to 5..7: node 8 has τ ≠ 0.
        assert!(!e.is_empty(6.5, 6.6));
        // Crossing into τ ≠ 0.
        assert!(!e.is_empty(1.5, 4.0));
        assert!(!e.is_empty(-5.0, 20.0));
        assert!(!e.culls_nothing());
        let full = EmptySpace::new(&texels(&[1.0, 0.5, 2.0]), (0.0, 1.0), None);
        assert!(full.culls_nothing());
        assert!(!full.is_empty(0.2, 0.3));
    }

    #[test]
    fn clamped_ends_and_bad_input() {
        // τ = 0 on the first four nodes: scalars below the domain clamp onto them.
        let tau = [0.0, 0.0, 0.0, 0.0, 1.0];
        let e = EmptySpace::new(&texels(&tau), (0.0, 4.0), None);
        assert!(e.is_empty(-100.0, 0.5));
        assert!(!e.is_empty(-100.0, 2.5));
        assert!(!e.is_empty(f64::NAN, 0.5));
        let nan = EmptySpace::new(&texels(&[0.0, f32::NAN, 0.0]), (0.0, 2.0), None);
        assert!(!nan.is_empty(0.0, 0.1));
    }

    #[test]
    fn control_points_cull_on_their_own_nodes() {
        use ptkit_reference::TfPoint;
        let pt = |s: f64, tau: f64| TfPoint {
            s,
            k: [1.0; 3],
            tau,
        };
        // A narrow peak at 0.505 that a 3-texel table (nodes 0, 0.5, 1) never sees.
        let tf = TransferFunction::new(vec![
            pt(0.0, 0.0),
            pt(0.2, 0.0),
            pt(0.3, 0.0),
            pt(0.5, 0.0),
            pt(0.505, 9.0),
            pt(0.51, 0.0),
            pt(1.0, 0.0),
        ])
        .unwrap();
        let table = EmptySpace::for_tf(&tf, 3, None).unwrap();
        assert!(table.is_empty(0.4, 0.6), "the table sees no τ");
        let nodes = EmptySpace::for_control_points(&tf);
        assert!(!nodes.is_empty(0.4, 0.6));
        assert!(
            !nodes.is_empty(0.51, 0.52),
            "widened by the margin below 0.51"
        );
        assert!(nodes.is_empty(0.52, 0.9), "bracket 0.51..=1.0, all zero");
        // Bracket 0.2..=0.5: all zero; past 0.5 the peak's slope begins.
        assert!(nodes.is_empty(0.21, 0.29));
        assert!(nodes.is_empty(0.21, 0.49));
        assert!(!nodes.is_empty(0.21, 0.501));
        assert!(nodes.is_empty(-1.0, 0.1), "clamped below the domain");
    }

    #[test]
    fn preint_grid_widens_to_its_cells() {
        // TF nodes at s = 0..=10; pre-integration nodes at s = 0, 5, 10.
        let tau = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let plain = EmptySpace::new(&texels(&tau), (0.0, 10.0), None);
        assert!(plain.is_empty(1.0, 2.0));
        // Pre-integration cell 0 spans [0, 5] but its neighbour [5, 10] is blended in.
        let pre = EmptySpace::new(&texels(&tau), (0.0, 10.0), Some(PreintGrid { n_s: 3 }));
        assert!(!pre.is_empty(1.0, 2.0));
        let pre = EmptySpace::new(&texels(&tau), (0.0, 10.0), Some(PreintGrid { n_s: 21 }));
        assert!(pre.is_empty(1.0, 2.0));
    }
}
