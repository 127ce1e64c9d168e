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

use std::f64::consts::PI;
use std::ops::{Add, Mul, Neg, Sub};

const FRAC_2_SQRT_PI: f64 = std::f64::consts::FRAC_2_SQRT_PI;

/// |δ| at or below which the δ-series is used.
pub const SERIES_DELTA: f64 = 1.0;
/// D_f above which M₂ₙ(D_f) comes from the incomplete-gamma form instead of the series.
const M_LARGE_A: f64 = 100.0;
/// Both D at or below this: 1 − Ψ is summed directly (it would cancel otherwise).
const SMALL_D: f64 = 0.5;

/// erfcx(x) = e^{x²}·erfc(x) for x ≥ 0 (and any x via the reflection for x < 0).
pub fn erfcx(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        // erfcx(−x) = 2e^{x²} − erfcx(x); overflows to +∞ for large |x| as it should.
        return 2.0 * (x * x).exp() - erfcx(-x);
    }
    if x < 0.8 {
        // erfc = 1 − erf with erf's Maclaurin series: no cancellation below 0.8
        // (erfc(0.8) ≈ 0.26).
        let x2 = x * x;
        let mut term = x; // x^{2n+1} (−1)^n / n!
        let mut sum = x;
        let mut n = 0.0;
        loop {
            n += 1.0;
            term *= -x2 / n;
            let add = term / (2.0 * n + 1.0);
            sum += add;
            if add.abs() <= 1e-17 * sum.abs() {
                break;
            }
        }
        return x2.exp() * (1.0 - FRAC_2_SQRT_PI * sum);
    }
    if x > 5e7 {
        // The continued fraction's first term, to working precision.
        return 1.0 / (PI.sqrt() * x) * (1.0 - 0.5 / (x * x));
    }
    // Laplace's continued fraction erfcx(x) = 1/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + …)))),
    // evaluated backward. The term count was fixed by comparing with 40-digit values:
    // 320 terms reach 2e-16 at x = 1 and the count needed falls like 1/x².
    let n = (40.0 + 420.0 / (x * x)).ceil() as usize;
    let mut f = x;
    for k in (1..=n).rev() {
        f = x + (k as f64 * 0.5) / f;
    }
    1.0 / (PI.sqrt() * f)
}

/// Dawson's integral F(x) = e^{−x²}∫₀ˣ e^{t²} dt.
pub fn dawson(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return -dawson(-x);
    }
    if x < 0.5 {
        // Maclaurin series Σ (−2x²)ⁿ x/(2n+1)!!; terms alternate and shrink fast here.
        let x2 = x * x;
        let mut term = x;
        let mut sum = x;
        let mut n = 0.0;
        loop {
            n += 1.0;
            term *= -2.0 * x2 / (2.0 * n + 1.0);
            sum += term;
            if term.abs() <= 1e-17 * sum.abs() {
                break;
            }
        }
        return sum;
    }
    if x >= 7.0 {
        // Asymptotic series 1/(2x)·Σ (2k−1)!!/(2x²)ᵏ; its smallest term is ~e^{−x²} < 1e-21.
        let r = 1.0 / (2.0 * x * x);
        let mut term = 1.0;
        let mut sum = 1.0;
        let mut k = 0.0;
        loop {
            k += 1.0;
            let next = term * (2.0 * k - 1.0) * r;
            if next >= term || next <= 1e-18 * sum {
                break;
            }
            term = next;
            sum += term;
        }
        return sum / (2.0 * x);
    }
    // Rybicki's sampling formula F(x) = lim_{h→0} 1/√π Σ_{n odd} e^{−(x−nh)²}/n, shifted
    // so the largest Gaussians sit near the centre of the sum. Its error is of order
    // e^{−(π/2h)²} ≈ 1e-27 for h = 0.2.
    const H: f64 = 0.2;
    const HALF_TERMS: i32 = 40;
    let n0 = 2.0 * (x / (2.0 * H)).round();
    let xp = x - n0 * H;
    let mut sum = 0.0;
    let mut m = -HALF_TERMS + 1;
    while m < HALF_TERMS {
        let d = xp - m as f64 * H;
        sum += (-d * d).exp() / (m as f64 + n0);
        m += 2;
    }
    sum / PI.sqrt()
}

/// 1/j for j < INV_LEN: the series below multiply by these instead of dividing (the
/// divisions dominated the exact ray caster's profile).
const INV_LEN: usize = 512;
static INV: [f64; INV_LEN] = {
    let mut t = [0.0; INV_LEN];
    let mut j = 1;
    while j < INV_LEN {
        t[j] = 1.0 / j as f64;
        j += 1;
    }
    t
};

fn inv(j: usize) -> f64 {
    if j < INV_LEN {
        INV[j]
    } else {
        1.0 / j as f64
    }
}

/// M_top(a) = ∫₀¹ t^top e^{−at} dt for a ≥ 0: a positive series, or the
/// incomplete-gamma form for large a.
fn top_moment(a: f64, top: usize, ea: f64) -> f64 {
    if a <= M_LARGE_A {
        // e^{−a} Σ_k a^k m!/(m+k+1)!
        let mut term = inv(top + 1);
        let mut sum = term;
        let mut k = 0;
        loop {
            term *= a * inv(top + k + 2);
            k += 1;
            sum += term;
            if term <= 1e-17 * sum {
                break;
            }
        }
        ea * sum
    } else {
        // m!/a^{m+1} · (1 − e^{−a} Σ_{j≤m} a^j/j!); the Poisson tail is < 1e-13 here.
        let mut fact_over_pow = 1.0 / a;
        let mut q_term = ea;
        let mut q = ea;
        for j in 1..=top {
            fact_over_pow *= j as f64 / a;
            q_term *= a / j as f64;
            q += q_term;
        }
        fact_over_pow * (1.0 - q)
    }
}

/// Number of δ-series terms: (|δ|/2)ⁿ/n! < 1e-17 (relative to Ψ, since M₂ₙ ≤ M₀ and
/// Ψ ≥ e^{−|δ|/2}·M₀).
fn series_terms(delta: f64) -> usize {
    let h = 0.5 * delta.abs();
    let mut c = 1.0;
    let mut n = 0;
    while c >= 1e-17 && n < 40 {
        n += 1;
        c *= h * inv(n);
    }
    n
}

/// Ψ and 1 − Ψ by the δ-series (|δ| ≤ SERIES_DELTA): Ψ = Σₙ cₙ·M₂ₙ(a), cₙ = (−δ/2)ⁿ/n!.
/// The even moments come from M_top by the two-step downward recurrence
/// M_{m−2} = [a²·M_m + e^{−a}·(a + m)] / (m(m−1)), whose terms are all positive, so the
/// relative error does not grow (and the dependency chain is one FMA per step).
fn psi_series(a: f64, delta: f64) -> (f64, f64) {
    let n = series_terms(delta);
    // The coefficient buffer is sized to the terms needed: zeroing all 41 slots on
    // every call was a measurable share of the exact ray caster's profile.
    if n < 12 {
        psi_series_n::<12>(a, delta, n)
    } else {
        psi_series_n::<41>(a, delta, n)
    }
}

fn psi_series_n<const N: usize>(a: f64, delta: f64, n: usize) -> (f64, f64) {
    let ea = (-a).exp();
    let mut c = [0.0f64; N];
    c[0] = 1.0;
    for j in 1..=n {
        c[j] = c[j - 1] * (-0.5 * delta) * inv(j);
    }
    let mut m = top_moment(a, 2 * n, ea);
    let mut tail = 0.0; // Σ_{n≥1} c_n M_{2n}
    let a2 = a * a;
    for j in (0..n).rev() {
        tail += c[j + 1] * m;
        let mm = 2 * j + 2;
        let r = inv(mm) * inv(mm - 1);
        m = m * (a2 * r) + ea * (a + mm as f64) * r;
    }
    let psi = m + tail;
    let one_minus = if a <= SMALL_D {
        // 1 − M₀(a) = Σ_{k≥1} (−1)^{k+1} a^k/(k+1)!, summed without forming 1 − M₀.
        let mut term = 1.0;
        let mut s = 0.0;
        let mut k = 0;
        loop {
            k += 1;
            term *= -a * inv(k + 1);
            s -= term;
            if term.abs() <= 1e-18 * s.abs() || term == 0.0 {
                break;
            }
        }
        s - tail
    } else {
        1.0 - psi
    };
    (psi, one_minus)
}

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
/// libm's e^x − 1, exactly as before.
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
/// oracle's arithmetic before the short-piece polynomials, kept as their reference.
#[inline(never)]
pub fn piece_terms_series(d_f: f64, d_b: f64) -> (f64, f64, f64) {
    let alpha = -(-0.5 * (d_f + d_b)).exp_m1();
    let (_, c) = psi_with_complement(d_f, d_b);
    // Ψ − ζ = (1 − ζ) − (1 − Ψ): both precise, and their difference is at least a
    // third of either for short pieces, so no cancellation.
    (c, (alpha - c).max(0.0), alpha)
}

/// Exact Ψ(D_f, D_b) for D_f, D_b ≥ 0 (negative inputs are treated as 0, +∞ gives 0).
pub fn psi(d_f: f64, d_b: f64) -> f64 {
    psi_with_complement(d_f, d_b).0
}

/// (Ψ, 1 − Ψ), the second computed without cancellation for short segments (both D
/// small), where C = k_f·(1 − Ψ) + k_b·(Ψ − ζ) needs it.
pub fn psi_with_complement(d_f: f64, d_b: f64) -> (f64, f64) {
    let a = d_f.max(0.0);
    let b = d_b.max(0.0);
    if a == 0.0 && b == 0.0 {
        return (1.0, 0.0);
    }
    if a.is_infinite() || b.is_infinite() {
        return (0.0, 1.0);
    }
    let delta = b - a;
    if delta == 0.0 {
        // Homogeneous segment: (1 − e^{−D})/D.
        let p = -(-a).exp_m1() / a;
        let c = if a <= SMALL_D {
            psi_series(a, 0.0).1
        } else {
            1.0 - p
        };
        return (p, c);
    }
    if delta.abs() <= SERIES_DELTA {
        return psi_series(a, delta);
    }
    let zeta = (-0.5 * (a + b)).exp();
    let p = if delta > 0.0 {
        let sigma = (0.5 * delta).sqrt();
        let r = 0.5 / sigma;
        0.5 * PI.sqrt() / sigma * (erfcx(a * r) - zeta * erfcx(b * r))
    } else {
        let sigma = (-0.5 * delta).sqrt();
        let r = 0.5 / sigma;
        (dawson(a * r) - zeta * dawson(b * r)) / sigma
    };
    // Here max(D) > 1, so Ψ < 0.86 and 1 − Ψ does not cancel.
    let p = p.clamp(zeta, 1.0);
    (p, 1.0 - p)
}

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
    /// The oracle cache's memo of `data`'s digest ([`crate::cache::DigestMemo`]).
    pub digest: crate::cache::DigestMemo,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_check_values() {
        for (f, b, v) in [
            (0.0, 0.0, 1.0),
            (1.0, 1.0, 0.632121),
            (1.0, 3.0, 0.507071),
            (3.0, 1.0, 0.370808),
            (10.0, 0.0, 0.115705),
        ] {
            assert!((psi(f, b) - v).abs() < 5e-7, "Ψ({f},{b}) = {}", psi(f, b));
        }
    }
}
