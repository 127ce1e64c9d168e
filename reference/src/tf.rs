//! Transfer functions: piecewise-linear maps from scalar to chromaticity k (RGB) and
//! extinction τ (per world unit), DESIGN.md "Transfer function".
//!
//! Outside its control points a TF is extended by its end values (clamped), as the
//! GPU's clamped 1-D table lookup does.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One control point: scalar `s`, chromaticity `k` (linear RGB) and extinction `tau`
/// (per world unit, ≥ 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TfPoint {
    pub s: f64,
    pub k: [f64; 3],
    pub tau: f64,
}

/// A validated piecewise-linear transfer function: at least one point, strictly
/// increasing scalars, finite values, τ ≥ 0.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransferFunction {
    points: Vec<TfPoint>,
    /// (n − 1)/(s_last − s_first): where [`TransferFunction::first_above`] starts
    /// looking, a function of `points` (0 for a single point).
    #[serde(skip)]
    guess_scale: f64,
}

#[derive(Clone, Debug, Error, PartialEq)]
pub enum TfError {
    #[error("transfer function has no control points")]
    Empty,
    #[error("control point {index}: non-finite value")]
    NonFinite { index: usize },
    #[error("control point {index}: negative extinction tau = {tau}")]
    NegativeTau { index: usize, tau: f64 },
    #[error("control point {index}: negative colour component {value}")]
    NegativeColour { index: usize, value: f64 },
    #[error("control point {index}: scalar {s} is not greater than the previous one ({prev}); points must be sorted and distinct")]
    Unsorted { index: usize, s: f64, prev: f64 },
    #[error("table size {0} is too small (need at least 2 texels)")]
    TableTooSmall(usize),
}

impl TransferFunction {
    pub fn new(points: Vec<TfPoint>) -> Result<Self, TfError> {
        if points.is_empty() {
            return Err(TfError::Empty);
        }
        for (index, p) in points.iter().enumerate() {
            if !(p.s.is_finite() && p.tau.is_finite() && p.k.iter().all(|c| c.is_finite())) {
                return Err(TfError::NonFinite { index });
            }
            if p.tau < 0.0 {
                return Err(TfError::NegativeTau { index, tau: p.tau });
            }
            if let Some(&value) = p.k.iter().find(|&&c| c < 0.0) {
                return Err(TfError::NegativeColour { index, value });
            }
            if index > 0 && p.s <= points[index - 1].s {
                return Err(TfError::Unsorted {
                    index,
                    s: p.s,
                    prev: points[index - 1].s,
                });
            }
        }
        let n = points.len();
        let span = points[n - 1].s - points[0].s;
        let guess_scale = if n > 1 { (n - 1) as f64 / span } else { 0.0 };
        Ok(Self {
            points,
            guess_scale,
        })
    }

    pub fn points(&self) -> &[TfPoint] {
        &self.points
    }

    /// `points().partition_point(|p| p.s <= s)`: the index of the first point above `s`.
    ///
    /// The same index as the binary search, found faster for the tables the oracle
    /// integrates by default (uniform nodes, DESIGN.md "Transfer function"): start where
    /// `s` would fall if the nodes were uniform, step at most a few nodes to where the
    /// predicate changes, and fall back to the binary search if that does not settle
    /// it. The predicate is checked on both sides, so the answer never depends on the
    /// guess. Inlined: the exact integral calls it twice per segment and waited on
    /// the call's result.
    #[inline(always)]
    pub fn first_above(&self, s: f64) -> usize {
        let p = &self.points;
        let n = p.len();
        let (s0, s1) = (p[0].s, p[n - 1].s);
        if !(s > s0 && s < s1) {
            // Outside (or NaN): the binary search's answer is 0 or n at once.
            return p.partition_point(|q| q.s <= s);
        }
        // A start only (the predicate decides below), so its rounding does not matter;
        // an infinite scale (a tiny span) saturates the cast and is clamped. The guess is
        // ≥ 0 here, so the signed cast (one instruction; the unsigned one is a dozen on
        // x86-64) saturates where the unsigned one would.
        let guess = ((s - s0) * self.guess_scale) as i64;
        // s0 < s < s1, so the answer lies in 1..n: p[i - 1].s <= s < p[i].s.
        let mut i = guess.clamp(1, n as i64 - 1) as usize;
        for _ in 0..4 {
            if p[i - 1].s > s {
                i -= 1;
            } else if p[i].s <= s {
                i += 1;
            } else {
                return i;
            }
            if i == 0 || i == n {
                break;
            }
        }
        p.partition_point(|q| q.s <= s)
    }

    /// The scalar range spanned by the control points.
    pub fn domain(&self) -> (f64, f64) {
        (self.points[0].s, self.points[self.points.len() - 1].s)
    }

    /// (k, τ) at scalar `s`, linear between control points, clamped outside.
    ///
    /// Inlined (also across crates): the integrators and `ptkit check`'s budget call it
    /// twice per segment, and as a call each evaluation's division waited on its own
    /// while the other's could run beside it; the result also came back through memory.
    #[inline]
    pub fn eval(&self, s: f64) -> ([f64; 3], f64) {
        let p = &self.points;
        let (first, last) = (&p[0], &p[p.len() - 1]);
        if s <= first.s {
            return (first.k, first.tau);
        }
        if s >= last.s {
            return (last.k, last.tau);
        }
        // Inside the domain (or NaN, which `first_above` sends to 0 and the lerp's
        // index check rejects, as before).
        self.lerp_at(s, self.first_above(s))
    }

    /// [`TransferFunction::eval`] given `i = self.first_above(s)` (read only when `s`
    /// lies strictly inside the domain), for callers that need the index too. Inlined
    /// for the same reason as [`TransferFunction::first_above`].
    #[inline(always)]
    pub fn eval_at(&self, s: f64, i: usize) -> ([f64; 3], f64) {
        let p = &self.points;
        if s <= p[0].s {
            return (p[0].k, p[0].tau);
        }
        let last = p.len() - 1;
        if s >= p[last].s {
            return (p[last].k, p[last].tau);
        }
        self.lerp_at(s, i)
    }

    /// The interpolation of [`TransferFunction::eval_at`] for `s` strictly inside the
    /// domain, `i = self.first_above(s)`.
    #[inline(always)]
    fn lerp_at(&self, s: f64, i: usize) -> ([f64; 3], f64) {
        let p = &self.points;
        // First point with p.s > s; s lies in [p[i-1].s, p[i].s).
        debug_assert_eq!(i, self.first_above(s));
        let (a, b) = (&p[i - 1], &p[i]);
        let w = (s - a.s) / (b.s - a.s);
        let lerp = |x: f64, y: f64| x + (y - x) * w;
        (
            [
                lerp(a.k[0], b.k[0]),
                lerp(a.k[1], b.k[1]),
                lerp(a.k[2], b.k[2]),
            ],
            lerp(a.tau, b.tau),
        )
    }

    /// The scalars of the control points strictly between `a` and `b` (either order),
    /// in the direction from `a` to `b`: where the exact integral splits a segment.
    pub fn nodes_between(&self, a: f64, b: f64) -> Vec<f64> {
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let mut v: Vec<f64> = self
            .points
            .iter()
            .map(|p| p.s)
            .filter(|&s| s > lo && s < hi)
            .collect();
        if a > b {
            v.reverse();
        }
        v
    }

    /// Scalar of texel `i` of an `n`-texel table: texels are the nodes of a uniform
    /// grid over the domain, first and last on the end points.
    pub fn table_node(&self, i: usize, n: usize) -> f64 {
        let (s0, s1) = self.domain();
        if n < 2 || s1 == s0 {
            return s0;
        }
        s0 + (s1 - s0) * (i as f64 / (n - 1) as f64)
    }

    /// The `n`-texel table the GPU samples: RGBA = (k, τ), rounded to f32.
    pub fn sample_table(&self, n: usize) -> Result<Vec<[f32; 4]>, TfError> {
        if n < 2 {
            return Err(TfError::TableTooSmall(n));
        }
        Ok((0..n)
            .map(|i| {
                let (k, tau) = self.eval(self.table_node(i, n));
                [k[0] as f32, k[1] as f32, k[2] as f32, tau as f32]
            })
            .collect())
    }

    /// The TF the GPU actually sees through an `n`-texel table with linear
    /// interpolation: the piecewise-linear interpolant of the f32 table values at the
    /// texel nodes. The oracle integrates this by default (DESIGN.md), so measured
    /// errors are the integration's, not the table's.
    pub fn table_tf(&self, n: usize) -> Result<TransferFunction, TfError> {
        let table = self.sample_table(n)?;
        let (s0, s1) = self.domain();
        if s1 == s0 {
            return Ok(self.clone());
        }
        let points = table
            .iter()
            .enumerate()
            .map(|(i, t)| TfPoint {
                s: self.table_node(i, n),
                k: [t[0] as f64, t[1] as f64, t[2] as f64],
                tau: t[3] as f64,
            })
            .collect();
        TransferFunction::new(points)
    }

    /// Same TF with every τ multiplied by `factor` (an opacity-scale sweep).
    pub fn scale_tau(&self, factor: f64) -> Result<TransferFunction, TfError> {
        TransferFunction::new(
            self.points
                .iter()
                .map(|p| TfPoint {
                    tau: p.tau * factor,
                    ..*p
                })
                .collect(),
        )
    }

    /// Same shape with the scalar axis mapped affinely from the current domain onto
    /// `[lo, hi]` (presets defined on [0,1] applied to a mesh's scalar range).
    pub fn rescaled(&self, lo: f64, hi: f64) -> Result<TransferFunction, TfError> {
        let (s0, s1) = self.domain();
        let w = if s1 > s0 { (hi - lo) / (s1 - s0) } else { 0.0 };
        TransferFunction::new(
            self.points
                .iter()
                .map(|p| TfPoint {
                    s: lo + (p.s - s0) * w,
                    ..*p
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(s: f64, r: f64, tau: f64) -> TfPoint {
        TfPoint {
            s,
            k: [r, 0.5, 1.0 - r],
            tau,
        }
    }

    #[test]
    fn first_above_is_the_binary_search() {
        // Uniform nodes (the table TF), clustered nodes (the guess walks and gives up),
        // and one or two nodes; probes at, between and beside every node.
        let uniform: Vec<TfPoint> = (0..257).map(|i| pt(i as f64 / 256.0, 0.5, 1.0)).collect();
        let clustered: Vec<TfPoint> = (0..40)
            .map(|i| pt((i as f64 / 39.0).powi(6) * 3.0 - 1.0, 0.5, 1.0))
            .collect();
        for pts in [
            uniform,
            clustered,
            vec![pt(0.5, 0.5, 1.0)],
            vec![pt(0.0, 0.0, 0.0), pt(1.0, 1.0, 1.0)],
        ] {
            let tf = TransferFunction::new(pts.clone()).unwrap();
            let mut probes = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -5.0, 5.0];
            for w in pts.windows(2) {
                probes.extend([0.25, 0.5, 0.999999].map(|u| w[0].s + (w[1].s - w[0].s) * u));
            }
            for p in &pts {
                probes.extend([p.s, p.s.next_up(), p.s.next_down()]);
            }
            for s in probes {
                assert_eq!(
                    tf.first_above(s),
                    pts.partition_point(|q| q.s <= s),
                    "s = {s}"
                );
            }
        }
    }

    #[test]
    fn eval_is_linear_and_clamped() {
        let tf = TransferFunction::new(vec![pt(0.0, 0.0, 1.0), pt(2.0, 1.0, 3.0)]).unwrap();
        assert_eq!(tf.eval(1.0), ([0.5, 0.5, 0.5], 2.0));
        assert_eq!(tf.eval(-5.0).1, 1.0);
        assert_eq!(tf.eval(9.0).1, 3.0);
        assert_eq!(tf.eval(2.0).1, 3.0);
    }

    #[test]
    fn validation_rejects_bad_points() {
        assert_eq!(TransferFunction::new(vec![]), Err(TfError::Empty));
        assert!(matches!(
            TransferFunction::new(vec![pt(1.0, 0.0, 1.0), pt(1.0, 0.0, 1.0)]),
            Err(TfError::Unsorted { index: 1, .. })
        ));
        assert!(matches!(
            TransferFunction::new(vec![pt(0.0, 0.0, -1.0)]),
            Err(TfError::NegativeTau { index: 0, .. })
        ));
        assert!(matches!(
            TransferFunction::new(vec![pt(f64::NAN, 0.0, 1.0)]),
            Err(TfError::NonFinite { index: 0 })
        ));
    }

    #[test]
    fn table_tf_interpolates_the_texels() {
        let tf = TransferFunction::new(vec![
            pt(0.0, 0.0, 0.0),
            pt(0.3, 1.0, 5.0),
            pt(1.0, 0.0, 0.0),
        ])
        .unwrap();
        let t = tf.table_tf(11).unwrap();
        assert_eq!(t.points().len(), 11);
        assert_eq!(t.points()[3].tau, 5.0);
        assert!((t.points()[10].s - 1.0).abs() < 1e-15);
        assert_eq!(tf.nodes_between(1.0, 0.0), vec![0.3]);
        assert!(tf.nodes_between(0.0, 0.3).is_empty());
    }
}
