//! The special functions behind Ψ's closed forms, in f64: the scaled complementary error
//! function erfcx(x) = e^{x²}·erfc(x) (for δ > 1) and Dawson's integral F(x) (for δ < −1).
//! Both are evaluated in scaled form so that the closed forms never build e^{x²}·erf(x).

use std::f64::consts::PI;

const FRAC_2_SQRT_PI: f64 = std::f64::consts::FRAC_2_SQRT_PI;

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
