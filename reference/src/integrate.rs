//! Segment integration (DESIGN.md "Integration methods"): one ray segment
//! (l, s_front, s_back) becomes premultiplied RGBA `[C_r, C_g, C_b, α]` in f64, and
//! segments composite front to back or back to front.
//!
//! Emission model: C = ∫₀ˡ k(s(t))·τ(s(t))·e^{−∫₀ᵗ τ} dt, α = 1 − e^{−∫₀ˡ τ}. When k and τ
//! are linear along the segment, integrating by parts gives exactly
//! C = k_f·(1 − Ψ) + k_b·(Ψ − ζ), α = 1 − ζ (docs/integration.md).
//!
//! The method dispatch ([`Integrator`]) lives in [`crate::integrator`], above the
//! pre-integration table these integrals build; it is re-exported here.

pub use crate::integrator::{IntegrateError, Integrator};
use crate::psi::{
    expm1_small, piece_terms, piece_terms_series, piece_terms_x2, PsiLookup, PsiTable,
};
use crate::tf::TransferFunction;

/// Premultiplied (C_r, C_g, C_b, α).
pub type Rgba = [f64; 4];

/// Where partial pre-integration gets Ψ.
#[derive(Clone, Copy, Debug)]
pub enum PsiSource<'a> {
    /// The closed forms of [`crate::psi`], f64.
    Exact,
    /// A γ-indexed table read the way the GPU (Bilinear) or VTK (Floor) reads it.
    Table(&'a PsiTable, PsiLookup),
}

/// (C, α) of a piece on which k and τ are linear: partial pre-integration with Ψ from
/// `source`. Clamped to non-negative colour (a table Ψ may fall below ζ; the GPU clamps
/// the same way).
pub fn linear_piece(kf: [f64; 3], d_f: f64, kb: [f64; 3], d_b: f64, source: PsiSource) -> Rgba {
    match source {
        PsiSource::Exact => exact_piece(kf, d_f, kb, d_b),
        PsiSource::Table(table, mode) => {
            let half = 0.5 * (d_f + d_b);
            let p = table.lookup(d_f, d_b, mode);
            combine(kf, kb, 1.0 - p, p - (-half).exp(), -(-half).exp_m1())
        }
    }
}

/// [`linear_piece`] with exact Ψ: polynomials for short pieces, the closed forms
/// otherwise ([`piece_terms`]). Inlined into the exact integral's loop.
#[inline(always)]
fn exact_piece(kf: [f64; 3], d_f: f64, kb: [f64; 3], d_b: f64) -> Rgba {
    let (one_minus_psi, psi_minus_zeta, alpha) = piece_terms(d_f, d_b);
    combine(kf, kb, one_minus_psi, psi_minus_zeta, alpha)
}

#[inline(always)]
fn combine(
    kf: [f64; 3],
    kb: [f64; 3],
    one_minus_psi: f64,
    psi_minus_zeta: f64,
    alpha: f64,
) -> Rgba {
    let mut out = [0.0, 0.0, 0.0, alpha];
    for i in 0..3 {
        out[i] = (kf[i] * one_minus_psi + kb[i] * psi_minus_zeta).max(0.0);
    }
    out
}

/// A segment's ends in the TF: (k, τ) at s_front and s_back, and the control points
/// strictly between them, indices [first, end). One node search per end, which also
/// serves the end values (`eval_at` with its index is `eval`): first =
/// partition_point(|p| p.s <= lo) and end = partition_point(|p| p.s < hi); the nodes
/// are strictly increasing, so end is the first node above hi unless hi is itself a
/// node.
struct NodeSpan {
    front: ([f64; 3], f64),
    back: ([f64; 3], f64),
    first: usize,
    end: usize,
}

impl NodeSpan {
    fn of(tf: &TransferFunction, s_front: f64, s_back: f64) -> NodeSpan {
        let pts = tf.points();
        let i_front = tf.first_above(s_front);
        let i_back = tf.first_above(s_back);
        let (first, above_hi, hi) = if s_front <= s_back {
            (i_front, i_back, s_back)
        } else {
            (i_back, i_front, s_front)
        };
        let end = match above_hi {
            i if i > 0 && pts[i - 1].s == hi => i - 1,
            i => i,
        };
        NodeSpan {
            front: tf.eval_at(s_front, i_front),
            back: tf.eval_at(s_back, i_back),
            first,
            end,
        }
    }
}

/// The exact integral: split at every TF node strictly between the end scalars (on each
/// piece k and τ are linear in t), exact Ψ per piece, pieces composited front to back.
/// The opacity comes from the summed optical depth, α = 1 − e^{−Σ}, so it stays exact
/// for very short segments; the transmittance in front of each piece is the running
/// product of the pieces' (1 − α), accurate to a few ulps relative.
///
/// A piece's length is |Δs|·(l/|s_b − s_f|), one rounding from l·|Δs/(s_b − s_f)|; the
/// node search runs once per end.
pub fn exact_segment(tf: &TransferFunction, l: f64, s_front: f64, s_back: f64) -> Rgba {
    let pts = tf.points();
    let NodeSpan {
        front: (k0, t0),
        back: (k1, t1),
        first,
        end,
    } = NodeSpan::of(tf, s_front, s_back);
    if first >= end {
        return exact_piece(k0, t0 * l, k1, t1 * l);
    }
    let per_s = l / (s_back - s_front).abs();
    let mut acc = [0.0; 3];
    let mut depth = 0.0; // optical depth in front of the current piece
    let mut trans = 1.0; // transmittance in front of the current piece
    let mut prev = (s_front, k0, t0);
    let descending = s_front > s_back;
    let inner = end - first;
    // Piece j ends at boundary j: the inner nodes, then the back end.
    let boundary = |j: usize| {
        if j < inner {
            let p = &pts[if descending { end - 1 - j } else { first + j }];
            (p.s, p.k, p.tau)
        } else {
            (s_back, k1, t1)
        }
    };
    // Composited in order, one piece after the other, exactly as piece by piece.
    let mut add_piece = |kf: [f64; 3], kb: [f64; 3], d: (f64, f64), terms: (f64, f64, f64)| {
        let piece = combine(kf, kb, terms.0, terms.1, terms.2);
        for i in 0..3 {
            acc[i] += trans * piece[i];
        }
        trans *= 1.0 - piece[3];
        depth += 0.5 * (d.0 + d.1);
    };
    // The pieces two at a time: their Ψ terms are independent, and two in one
    // register's lanes ([`piece_terms_x2`]) cost about what one did.
    let mut j = 0;
    while j < inner {
        let (mid, next) = (boundary(j), boundary(j + 1));
        let (la, lb) = (
            (mid.0 - prev.0).abs() * per_s,
            (next.0 - mid.0).abs() * per_s,
        );
        let a = (prev.2 * la, mid.2 * la);
        let b = (mid.2 * lb, next.2 * lb);
        let [ta, tb] = piece_terms_x2([a.0, b.0], [a.1, b.1]);
        add_piece(prev.1, mid.1, a, ta);
        add_piece(mid.1, next.1, b, tb);
        prev = next;
        j += 2;
    }
    if j == inner {
        let next = boundary(j);
        let lp = (next.0 - prev.0).abs() * per_s;
        let d = (prev.2 * lp, next.2 * lp);
        add_piece(prev.1, next.1, d, piece_terms(d.0, d.1));
    }
    let alpha = if depth <= 1.0 / 32.0 {
        -expm1_small(-depth)
    } else {
        -(-depth).exp_m1()
    };
    [acc[0], acc[1], acc[2], alpha]
}

/// [`exact_segment`] without the short-piece polynomials: the same pieces with Ψ from
/// the closed forms and δ-series at every length ([`piece_terms_series`]), piece lengths
/// l·|Δs/(s_b − s_f)|, binary node search. The reference the faster form is measured
/// against (tests, `oracle_f64`).
pub fn exact_segment_series(tf: &TransferFunction, l: f64, s_front: f64, s_back: f64) -> Rgba {
    let l = l.max(0.0);
    if l == 0.0 {
        return [0.0; 4];
    }
    let pts = tf.points();
    let (lo, hi) = if s_front <= s_back {
        (s_front, s_back)
    } else {
        (s_back, s_front)
    };
    let first = pts.partition_point(|p| p.s <= lo);
    let end = pts.partition_point(|p| p.s < hi);
    let piece = |kf: [f64; 3], d_f: f64, kb: [f64; 3], d_b: f64| {
        let (one_minus_psi, psi_minus_zeta, alpha) = piece_terms_series(d_f, d_b);
        combine(kf, kb, one_minus_psi, psi_minus_zeta, alpha)
    };
    let (k0, t0) = tf.eval(s_front);
    let (k1, t1) = tf.eval(s_back);
    if first >= end {
        return piece(k0, t0 * l, k1, t1 * l);
    }
    let ds = s_back - s_front;
    let mut acc = [0.0; 3];
    let mut depth = 0.0;
    let mut trans = 1.0;
    let mut prev = (s_front, k0, t0);
    let mut nodes: Vec<(f64, [f64; 3], f64)> =
        pts[first..end].iter().map(|p| (p.s, p.k, p.tau)).collect();
    if s_front > s_back {
        nodes.reverse();
    }
    nodes.push((s_back, k1, t1));
    for next in nodes {
        let lp = l * ((next.0 - prev.0) / ds).abs();
        let c = piece(prev.1, prev.2 * lp, next.1, next.2 * lp);
        for i in 0..3 {
            acc[i] += trans * c[i];
        }
        trans *= 1.0 - c[3];
        depth += 0.5 * (prev.2 + next.2) * lp;
        prev = next;
    }
    [acc[0], acc[1], acc[2], -(-depth).exp_m1()]
}

/// Partial pre-integration split at the TF's nodes, the CPU twin of the
/// `METHOD_SPLIT_PARTIAL_PRE` arm of `shaders/pass2_raster.wgsl` (same loop, same
/// names, f64): every control point strictly between the end scalars starts a new
/// piece, on which k and τ are linear; each piece is [`linear_piece`] with Ψ from
/// `source`; pieces composite front to back with the running product of their ζ, and
/// α = 1 − e^{−Σ D} from the summed optical depth. With `PsiSource::Exact` this is the
/// exact integral ([`exact_segment`], bit for bit apart from summation order).
pub fn split_segment(
    tf: &TransferFunction,
    l: f64,
    s_front: f64,
    s_back: f64,
    source: PsiSource,
) -> Rgba {
    let pts = tf.points();
    // The GPU scans the tet's node range instead, which contains these nodes.
    let NodeSpan {
        front: (k0, t0),
        back: (k1, t1),
        first,
        end,
    } = NodeSpan::of(tf, s_front, s_back);
    if first >= end {
        return linear_piece(k0, t0 * l, k1, t1 * l, source);
    }
    let ds = s_back - s_front;
    let mut acc = [0.0; 3];
    let mut trans = 1.0; // transmittance in front of the current piece
    let mut depth = 0.0; // optical depth in front of the current piece
    let mut prev = (s_front, k0, t0);
    let mut piece = |prev: (f64, [f64; 3], f64), next: (f64, [f64; 3], f64)| {
        let lp = l * ((next.0 - prev.0) / ds).abs();
        let (d_f, d_b) = (prev.2 * lp, next.2 * lp);
        let c = linear_piece(prev.1, d_f, next.1, d_b, source);
        for i in 0..3 {
            acc[i] += trans * c[i];
        }
        trans *= (-0.5 * (d_f + d_b)).exp();
        depth += 0.5 * (d_f + d_b);
    };
    let descending = s_front > s_back;
    for j in 0..end - first {
        let i = if descending { end - 1 - j } else { first + j };
        let p = &pts[i];
        let next = (p.s, p.k, p.tau);
        piece(prev, next);
        prev = next;
    }
    piece(prev, (s_back, k1, t1));
    [acc[0], acc[1], acc[2], -(-depth).exp_m1()]
}

/// One front-to-back step: `acc` is what lies in front, `seg` the next segment behind
/// it. C_acc += (1 − A)·C, A += (1 − A)·α.
pub fn front_to_back(acc: Rgba, seg: Rgba) -> Rgba {
    let t = 1.0 - acc[3];
    [
        acc[0] + t * seg[0],
        acc[1] + t * seg[1],
        acc[2] + t * seg[2],
        acc[3] + t * seg[3],
    ]
}

/// One back-to-front step (the GPU's blend, src = One, dst = OneMinusSrcAlpha):
/// `behind` is what was composited so far, `seg` the next segment in front of it.
/// I ← C + (1 − α)·I.
pub fn back_to_front(behind: Rgba, seg: Rgba) -> Rgba {
    let t = 1.0 - seg[3];
    [
        seg[0] + t * behind[0],
        seg[1] + t * behind[1],
        seg[2] + t * behind[2],
        seg[3] + t * behind[3],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::Method;
    use crate::tf::TfPoint;

    fn peaks() -> TransferFunction {
        let pt = |s: f64, k: [f64; 3], tau: f64| TfPoint { s, k, tau };
        TransferFunction::new(vec![
            pt(0.0, [0.1, 0.2, 1.0], 0.0),
            pt(0.3, [1.0, 1.0, 0.2], 6.0),
            pt(0.35, [0.2, 1.0, 0.2], 0.1),
            pt(0.7, [1.0, 0.1, 0.0], 9.0),
            pt(1.0, [0.5, 0.5, 0.5], 0.5),
        ])
        .unwrap()
    }

    /// With exact Ψ the split method is the exact integral (same pieces, same Ψ; only
    /// the transmittance product is formed from e^{−D} instead of 1 − α): a few ulps.
    #[test]
    fn split_with_exact_psi_is_the_exact_integral() {
        let tf = peaks();
        for &(l, a, b) in &[
            (0.8, 0.1, 0.9),
            (0.8, 0.9, 0.1),
            (2.0, 0.31, 0.34),
            (1e-6, 0.2, 0.8),
            (3.0, 0.5, 0.5),
            (1.0, -1.0, 2.0),
        ] {
            let s = split_segment(&tf, l, a, b, PsiSource::Exact);
            let e = exact_segment(&tf, l, a, b);
            for c in 0..4 {
                assert!(
                    (s[c] - e[c]).abs() <= 1e-14 * e[c].abs().max(1e-300),
                    "l={l} {a}->{b} ch {c}: split {} exact {}",
                    s[c],
                    e[c]
                );
            }
        }
    }

    /// With the GPU's table it is within the table's bilinear error of exact, and far
    /// closer than one-piece partial pre-integration on a segment that spans peaks.
    #[test]
    fn split_with_table_psi_beats_one_piece() {
        let tf = peaks();
        let table = PsiTable::build(512);
        let src = PsiSource::Table(&table, PsiLookup::Bilinear);
        let split = Integrator::new(Method::SplitPartialPre, src, None).unwrap();
        let plain = Integrator::new(Method::PartialPre, src, None).unwrap();
        assert_eq!(split.method(), Method::SplitPartialPre);
        let e = exact_segment(&tf, 0.8, 0.1, 0.9);
        let s = split.segment(&tf, 0.8, 0.1, 0.9);
        let p = plain.segment(&tf, 0.8, 0.1, 0.9);
        let err = |x: Rgba| (0..4).map(|c| (x[c] - e[c]).abs()).fold(0.0, f64::max);
        // Four pieces, each within 5.5e-6 in Ψ (512², D ≤ 10), colour k ≤ 1.
        assert!(err(s) < 4.0 * 5.5e-6, "split error {}", err(s));
        assert!(err(p) > 1e-2, "one piece error {}", err(p));
    }
}
