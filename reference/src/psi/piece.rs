//! (1 − Ψ, Ψ − ζ, α) of one piece of a segment, what partial pre-integration composites:
//! polynomials for short pieces (the bulk of the exact integral's pieces), the closed forms
//! of [`super::psi_with_complement`] for the rest, and a two-lane form that evaluates two
//! pieces in the instructions of one.

use super::exact::psi_with_complement;
use std::ops::{Add, Mul, Neg, Sub};

/// m = (D_f + D_b)/2 at or below which [`piece_terms`] evaluates its polynomials: the
/// pieces of the exact integral (a 256-node table TF) are nearly all far shorter
/// (comb 512²: 99.9 % of 20.7 M pieces have m < 0.01).
pub const SHORT_PIECE: f64 = 1.0 / 16.0;

/// Highest total degree n + 2k of the terms δⁿ·(m²)ᵏ that [`piece_terms`] keeps.
const G_DEGREE: usize = 8;

/// c_{n,k} = 2^{1−n−2k}·(n+k+1)! / (k!·(2n+2k+2)!), the coefficients of
/// G(m, δ) = Σ c_{n,k}·δⁿ·m^{2k} (see [`piece_terms`]), for n + 2k ≤ G_DEGREE. The
/// factorials are integers below 2⁵³ (the largest is 18!) and so is every product
/// here, so each coefficient is one correctly rounded division.
const G_COEF: [[f64; G_DEGREE / 2 + 1]; G_DEGREE + 1] = {
    const fn fact(n: usize) -> f64 {
        let mut f = 1.0;
        let mut i = 2;
        while i <= n {
            f *= i as f64;
            i += 1;
        }
        f
    }
    let mut c = [[0.0; G_DEGREE / 2 + 1]; G_DEGREE + 1];
    let mut n = 0;
    while n <= G_DEGREE {
        let mut k = 0;
        while n + 2 * k <= G_DEGREE {
            // 2^{1−n−2k}: exact powers of two.
            let mut pow2 = 2.0;
            let mut j = 0;
            while j < n + 2 * k {
                pow2 *= 0.5;
                j += 1;
            }
            c[n][k] = pow2 * fact(n + k + 1) / (fact(k) * fact(2 * n + 2 * k + 2));
            k += 1;
        }
        n += 1;
    }
    c
};

/// 1/j! for j < 10.
const INV_FACT: [f64; 10] = {
    let mut t = [1.0; 10];
    let mut f = 1.0;
    let mut j = 2;
    while j < 10 {
        f *= j as f64; // exact: 9! < 2⁵³
        t[j] = 1.0 / f;
        j += 1;
    }
    t
};

/// Σ_{j<N} a[j]·xʲ for N ≤ 9 by Estrin's scheme (pairs a[2i] + x·a[2i+1], then pairs
/// of pairs with x², x⁴, x⁸): the products and sums of Horner's rule regrouped into a
/// dependency chain of ⌈log₂ N⌉ steps instead of N, which is what the short pieces'
/// polynomials wait on. Written out: a loop over the levels was not unrolled.
#[inline(always)]
fn estrin<const N: usize, L: Lane>(a: [L; N], x: L) -> L {
    let mut c = [L::splat(0.0); 9];
    c[..N].copy_from_slice(&a);
    let x2 = x * x;
    let x4 = x2 * x2;
    // An odd N's last coefficient has no partner (N is a constant: these fold).
    let pair = |i: usize| {
        if 2 * i + 1 < N {
            c[2 * i] + x * c[2 * i + 1]
        } else {
            c[2 * i]
        }
    };
    let l1 = [pair(0), pair(1), pair(2), pair(3)];
    let l2 = [l1[0] + x2 * l1[1], l1[2] + x2 * l1[3]];
    match N {
        0 => L::splat(0.0),
        1 => c[0],
        2 => l1[0],
        3 | 4 => l2[0],
        5 | 6 => l2[0] + x4 * l1[2],
        7 | 8 => l2[0] + x4 * l2[1],
        _ => l2[0] + x4 * l2[1] + (x4 * x4) * c[8],
    }
}

/// e^x − 1 by its Taylor polynomial through x^N/N! (N = 5 or 8), for |x| small: the
/// omitted terms relative to |x| sum to about |x|^N/(N+1)!. For |x| ≤ 1/32 and N = 8
/// that is 2.5e-18 (0.02 ulp), for |x| ≤ 2⁻¹⁰ and N = 5 1.2e-18; x²·P(x) is at most
/// |x|/64 beside x, so the rounding of P adds little to the final sum's: within 2 ulps
/// of e^x − 1 (`psi_accuracy::expm1_small_within_2_ulps` measures it against libm).
#[inline(always)]
fn expm1_taylor<const N: usize, L: Lane>(x: L) -> L {
    // P(x) = Σ_{j=2}^{N} xʲ⁻²/j!, N − 1 coefficients.
    let f = INV_FACT.map(L::splat);
    let p = match N {
        5 => estrin([f[2], f[3], f[4], f[5]], x),
        8 => estrin([f[2], f[3], f[4], f[5], f[6], f[7], f[8]], x),
        _ => unreachable!("expm1_taylor is instantiated for N = 5 and 8"),
    };
    x + x * x * p
}

/// e^x − 1 for |x| ≤ 1/32 (through x⁸/8!, see [`expm1_taylor`]): within 2 ulps.
pub fn expm1_small(x: f64) -> f64 {
    debug_assert!(x.abs() <= 1.0 / 32.0);
    expm1_taylor::<8, f64>(x)
}

/// G(m, δ) − 1 by the double series of [`piece_terms`], the terms with n + 2k ≤ D
/// (D ≤ G_DEGREE), μ = m².
#[inline(always)]
fn g_minus_one<const D: usize, L: Lane>(mu: L, delta: L) -> L {
    let c = &G_COEF;
    // P_n(μ) = Σ_{k ≤ (D − n)/2} c_{n,k}·μᵏ (for n = 0 without c_{0,0} = 1): short
    // chains, as μ ≤ 2⁻⁸ needs few powers.
    let mut p = [L::splat(0.0); G_DEGREE + 1];
    for (n, pn) in p.iter_mut().enumerate().take(D + 1) {
        let (k0, top) = (usize::from(n == 0), (D - n) / 2);
        let mut acc = L::splat(c[n][top]);
        for k in (k0..top).rev() {
            acc = acc * mu + L::splat(c[n][k]);
        }
        *pn = if n == 0 { acc * mu } else { acc };
    }
    match D {
        5 => estrin([p[0], p[1], p[2], p[3], p[4], p[5]], delta),
        G_DEGREE => estrin(p, delta),
        _ => unreachable!("g_minus_one is instantiated for D = 5 and G_DEGREE"),
    }
}

/// m at or below which [`piece_terms`] uses the cheaper of its two polynomial tiers
/// (terms n + 2k ≤ 5, e^x − 1 through x⁵): comb 512² has at least 65 % of its
/// pieces here.
const SHORTER_PIECE: f64 = 1.0 / 512.0;

/// The short-piece arithmetic of [`piece_terms`] with G through total degree D and
/// e^{−m/2} − 1 through degree N.
#[inline(always)]
fn short_piece<const D: usize, const N: usize, L: Lane>(m: L, delta: L) -> (L, L, L) {
    let one = L::splat(1.0);
    let e = expm1_taylor::<N, L>(L::splat(-0.5) * m);
    let q = one + e;
    let g = g_minus_one::<D, L>(m * m, delta);
    ((-e - q * g).max0(), (q * (g - e)).max0(), -e * (one + q))
}

/// What the short-piece polynomials compute on: one f64, or two pieces at once
/// ([`F64x2`]). Both run the same generic code, so each lane performs exactly the IEEE
/// operations of the scalar form, in the same order, and gets the same bits.
trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    fn splat(x: f64) -> Self;
    /// `f64::max(x, 0.0)` per lane.
    fn max0(self) -> Self;
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn max0(self) -> f64 {
        self.max(0.0)
    }
}

/// Two f64 lanes, operated on lane by lane (the compiler packs them into one SSE2
/// register): the short-piece arithmetic of two pieces in the instructions of one.
#[derive(Clone, Copy, Debug, PartialEq)]
struct F64x2([f64; 2]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F64x2 {
            type Output = F64x2;
            #[inline(always)]
            fn $f(self, o: F64x2) -> F64x2 {
                F64x2([self.0[0] $op o.0[0], self.0[1] $op o.0[1]])
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

impl Neg for F64x2 {
    type Output = F64x2;
    #[inline(always)]
    fn neg(self) -> F64x2 {
        F64x2([-self.0[0], -self.0[1]])
    }
}

impl Lane for F64x2 {
    #[inline(always)]
    fn splat(x: f64) -> F64x2 {
        F64x2([x, x])
    }
    #[inline(always)]
    fn max0(self) -> F64x2 {
        F64x2([self.0[0].max(0.0), self.0[1].max(0.0)])
    }
}

/// (1 − Ψ, Ψ − ζ, α = 1 − ζ) of a piece with optical depths D_f, D_b at its ends: what
/// partial pre-integration's C = k_f·(1 − Ψ) + k_b·(Ψ − ζ) needs, each to a few ulps
/// relative.
///
/// Short pieces (m = (D_f + D_b)/2 ≤ [`SHORT_PIECE`], both D ≥ 0) use polynomials and
/// no library call but one polynomial e^x − 1. With δ = D_b − D_f, the exponent of Ψ is
/// D_f·t + δ·t²/2 = m·t − (δ/2)·t(1 − t), and with t = ½ + x,
///   Ψ = e^{−m/2}·G,  G = ∫_{−½}^{½} cosh(m·x)·e^{(δ/2)(¼ − x²)} dx
///     = Σ_{n,k} (δ/2)ⁿ/n! · m^{2k}/(2k)! · ∫ x^{2k}(¼ − x²)ⁿ dx = Σ c_{n,k}·δⁿ·m^{2k}
/// (the integral is a Beta function; [`G_COEF`]). With E = e^{−m/2} − 1, q = 1 + E:
///   1 − Ψ = −E − q·(G − 1),  Ψ − ζ = q·((G − 1) − E),  α = 1 − q² = −E·(1 + q).
/// Error: |δ| ≤ 2m, so every omitted term is at most c_{n,k}(2m)ⁿm^{2k}. Both 1 − Ψ and
/// Ψ − ζ are at least m·e^{−2m}/3 ≥ m/4 here (the exponent differences are ≥ m·t² and
/// ≥ m·(1 − t)²), and the omitted sum over m/4 grows with m: at the tiers' ends it is
/// 8.8e-19 (terms n + 2k ≤ 8, m = 1/16) and 6.9e-19 (n + 2k ≤ 5, m = 2⁻⁹), so
/// truncation costs < 0.01 ulp relative in both tiers (sums of exact rationals). −E ≈ m/2 and |G − 1| ≲ m/6, so the two terms
/// of each difference are at most twice the result: the rounding of E (2 ulps), of
/// G − 1 (a few ulps of its own size) and of the products stays under ≈ 10 ulps
/// relative, typically 1–2 (`psi_accuracy::piece_terms_match_the_series` checks them
/// against the series below at many points).
///
/// Other pieces: the closed forms and δ-series of [`psi_with_complement`], α from
/// libm's e^x − 1 ([`piece_terms_series`]).
#[inline(always)]
pub fn piece_terms(d_f: f64, d_b: f64) -> (f64, f64, f64) {
    let m = 0.5 * (d_f + d_b);
    if d_f >= 0.0 && d_b >= 0.0 {
        if m <= SHORTER_PIECE {
            return short_piece::<5, 5, f64>(m, d_b - d_f);
        }
        if m <= SHORT_PIECE {
            return short_piece::<G_DEGREE, 8, f64>(m, d_b - d_f);
        }
    }
    piece_terms_series(d_f, d_b)
}

/// [`piece_terms`] of two pieces, (D_f, D_b) = (d_f[i], d_b[i]): bit for bit the two
/// scalar calls. When both pieces fall in the same polynomial tier, their arithmetic
/// runs in two lanes of one register ([`F64x2`]); otherwise piece by piece.
#[inline(always)]
pub fn piece_terms_x2(d_f: [f64; 2], d_b: [f64; 2]) -> [(f64, f64, f64); 2] {
    let m = [0.5 * (d_f[0] + d_b[0]), 0.5 * (d_f[1] + d_b[1])];
    let short = |i: usize| d_f[i] >= 0.0 && d_b[i] >= 0.0 && m[i] <= SHORT_PIECE;
    if short(0) && short(1) {
        let shorter = [m[0] <= SHORTER_PIECE, m[1] <= SHORTER_PIECE];
        if shorter[0] == shorter[1] {
            let (m2, delta) = (F64x2(m), F64x2([d_b[0] - d_f[0], d_b[1] - d_f[1]]));
            let (a, b, c) = if shorter[0] {
                short_piece::<5, 5, F64x2>(m2, delta)
            } else {
                short_piece::<G_DEGREE, 8, F64x2>(m2, delta)
            };
            return [(a.0[0], b.0[0], c.0[0]), (a.0[1], b.0[1], c.0[1])];
        }
    }
    [piece_terms(d_f[0], d_b[0]), piece_terms(d_f[1], d_b[1])]
}

/// [`piece_terms`] by the closed forms of [`psi_with_complement`] at every length: the
/// reference the short-piece polynomials are checked against.
#[inline(never)]
pub fn piece_terms_series(d_f: f64, d_b: f64) -> (f64, f64, f64) {
    let alpha = -(-0.5 * (d_f + d_b)).exp_m1();
    let (_, c) = psi_with_complement(d_f, d_b);
    // Ψ − ζ = (1 − ζ) − (1 − Ψ): both precise, and their difference is at least a
    // third of either for short pieces, so no cancellation.
    (c, (alpha - c).max(0.0), alpha)
}
