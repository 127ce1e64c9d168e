//! Exact Ψ(D_f, D_b) and 1 − Ψ in f64, by branch (see the parent module's docs): the
//! δ-series for |δ| ≤ 1, the erfcx and Dawson closed forms beyond.

use super::special::{dawson, erfcx};
use std::f64::consts::PI;

/// |δ| at or below which the δ-series is used.
pub const SERIES_DELTA: f64 = 1.0;
/// D_f above which M₂ₙ(D_f) comes from the incomplete-gamma form instead of the series.
const M_LARGE_A: f64 = 100.0;
/// Both D at or below this: 1 − Ψ is summed directly (it would cancel otherwise).
const SMALL_D: f64 = 0.5;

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
