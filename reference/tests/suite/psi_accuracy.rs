//! Exact Ψ against 40-digit reference values, adaptive quadrature and its invariants.

use proptest::prelude::*;
use ptkit_reference::psi::{
    dawson, erfcx, expm1_small, piece_terms, piece_terms_series, piece_terms_x2, psi,
    psi_with_complement, SHORT_PIECE,
};

/// Gauss–Kronrod 7/15 on [a, b]: (K15 estimate, |K15 − G7|).
fn gk15(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    const XK: [f64; 8] = [
        0.991_455_371_120_812_6,
        0.949_107_912_342_758_5,
        0.864_864_423_359_769_1,
        0.741_531_185_599_394_4,
        0.586_087_235_467_691_1,
        0.405_845_151_377_397_2,
        0.207_784_955_007_898_5,
        0.0,
    ];
    const WK: [f64; 8] = [
        0.022_935_322_010_529_22,
        0.063_092_092_629_978_55,
        0.104_790_010_322_250_2,
        0.140_653_259_715_525_9,
        0.169_004_726_639_267_9,
        0.190_350_578_064_785_4,
        0.204_432_940_075_298_9,
        0.209_482_141_084_727_8,
    ];
    const WG: [f64; 4] = [
        0.129_484_966_168_869_7,
        0.279_705_391_489_276_7,
        0.381_830_050_505_118_9,
        0.417_959_183_673_469_4,
    ];
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut k = WK[7] * fc;
    let mut g = WG[3] * fc;
    for i in 0..7 {
        let (f1, f2) = (f(c - h * XK[i]), f(c + h * XK[i]));
        k += WK[i] * (f1 + f2);
        if i % 2 == 1 {
            g += WG[i / 2] * (f1 + f2);
        }
    }
    (k * h, ((k - g) * h).abs())
}

/// Adaptive GK15 over the pieces between `breaks`, to a relative tolerance of the total.
/// An interval is accepted once its K15 − G7 estimate is below `rel`·|total| (the
/// total estimated from the pieces first, so a peak no node sees cannot make it 0), or
/// once the estimate is at rounding level.
fn quad(f: &dyn Fn(f64) -> f64, breaks: &[f64], rel: f64) -> f64 {
    let total: f64 = breaks.windows(2).map(|w| gk15(f, w[0], w[1]).0).sum();
    let mut stack: Vec<(f64, f64)> = breaks.windows(2).map(|w| (w[0], w[1])).collect();
    let mut sum = 0.0;
    while let Some((x0, x1)) = stack.pop() {
        let (v, e) = gk15(f, x0, x1);
        if e <= rel * total.abs()
            || e <= 8.0 * f64::EPSILON * v.abs()
            || x1 - x0 < 1e-15 * x1.abs().max(1e-3)
        {
            sum += v;
        } else {
            let m = 0.5 * (x0 + x1);
            stack.push((x0, m));
            stack.push((m, x1));
        }
    }
    sum
}

fn psi_quad(df: f64, db: f64) -> f64 {
    let f = move |t: f64| (-df * t - (db - df) * t * t * 0.5).exp();
    let breaks = [
        0.0, 1e-12, 1e-10, 1e-8, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 0.25, 0.5, 0.75, 1.0,
    ];
    quad(&f, &breaks, 1e-16)
}

/// `shared/reference/NAME` in the nearest ancestor of this crate that has it (the
/// repository's `../shared`), or `$PTKIT_REFERENCE/NAME`. Missing is a loud skip, or a
/// failure under PTKIT_REQUIRE_DATASETS=1.
fn reference_file(name: &str) -> Option<std::path::PathBuf> {
    let found = match std::env::var_os("PTKIT_REFERENCE") {
        Some(dir) => Some(std::path::PathBuf::from(dir).join(name)).filter(|p| p.is_file()),
        None => std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .ancestors()
            .map(|a| a.join("shared").join("reference").join(name))
            .find(|p| p.is_file()),
    };
    if found.is_none() {
        if std::env::var("PTKIT_REQUIRE_DATASETS").as_deref() == Ok("1") {
            panic!("reference file {name} not found (set PTKIT_REFERENCE)");
        }
        eprintln!("SKIPPED: reference file {name} not found (set PTKIT_REFERENCE)");
    }
    found
}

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
    assert_eq!(psi(0.0, 0.0), 1.0);
}

#[test]
fn matches_the_40_digit_reference_rows() {
    let Some(path) = reference_file("psi.json") else {
        return;
    };
    let text = std::fs::read_to_string(&path).expect("psi.json readable");
    let v: serde_json::Value = serde_json::from_str(&text).expect("psi.json parses");
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 316);
    let (mut max_abs, mut max_rel) = (0.0f64, 0.0f64);
    let mut worst = (0.0, 0.0);
    for r in rows {
        let (df, db, want) = (
            r[0].as_f64().unwrap(),
            r[1].as_f64().unwrap(),
            r[2].as_f64().unwrap(),
        );
        let got = psi(df, db);
        let abs = (got - want).abs();
        let rel = abs / want;
        max_abs = max_abs.max(abs);
        if rel > max_rel {
            max_rel = rel;
            worst = (df, db);
        }
    }
    println!("psi.json: 316 rows, max abs {max_abs:.3e}, max rel {max_rel:.3e} at {worst:?}");
    assert!(max_rel < 2e-14, "max rel {max_rel:e} at {worst:?}");
}

fn grid() -> Vec<f64> {
    let mut d = vec![0.0];
    let mut x = 1e-12;
    while x <= 1e6 * 1.0001 {
        for m in [1.0, 3.0] {
            d.push(x * m);
        }
        x *= 10.0;
    }
    d.retain(|&v| v <= 1e6);
    d
}

#[test]
fn matches_adaptive_quadrature_on_a_wide_grid() {
    let g = grid();
    let (mut max_abs, mut max_rel, mut n) = (0.0f64, 0.0f64, 0);
    let mut check = |df: f64, db: f64| {
        let want = psi_quad(df, db);
        let got = psi(df, db);
        let rel = (got - want).abs() / want;
        max_abs = max_abs.max((got - want).abs());
        max_rel = max_rel.max(rel);
        n += 1;
        assert!(
            rel < 1e-12,
            "Ψ({df:e},{db:e}) = {got:e}, quadrature {want:e}"
        );
    };
    for &df in &g {
        for &db in &g {
            check(df, db);
        }
        // |D_b − D_f| down to 1e-14 around every D_f.
        for e in [1e-14, 1e-9, 1e-4, 0.999, 1.001] {
            check(df, df + e * df.max(1.0));
            if df >= e * df.max(1.0) {
                check(df, df - e * df.max(1.0));
            }
        }
    }
    println!("quadrature grid: {n} points, max abs {max_abs:.3e}, max rel {max_rel:.3e}");
}

#[test]
fn special_functions_at_known_points() {
    // Closed-form anchors: erfcx(0) = 1, F(0) = 0, and the asymptotics.
    assert_eq!(erfcx(0.0), 1.0);
    assert_eq!(dawson(0.0), 0.0);
    let x = 1e4;
    assert!((erfcx(x) * x * std::f64::consts::PI.sqrt() - (1.0 - 0.5 / (x * x))).abs() < 1e-15);
    assert!((dawson(x) * 2.0 * x - (1.0 + 0.5 / (x * x))).abs() < 1e-15);
    // erfcx and Dawson against quadrature of their integral forms across the branch
    // switches (0.5, 0.8, 7).
    for &x in &[
        0.1, 0.49, 0.5, 0.51, 0.79, 0.8, 0.81, 1.0, 2.0, 3.5, 6.99, 7.0, 7.01, 12.0,
    ] {
        // erfcx(x) = 2/√π ∫₀^∞ e^{−t²−2xt} dt
        let fe = move |t: f64| (-t * t - 2.0 * x * t).exp();
        let want = std::f64::consts::FRAC_2_SQRT_PI
            * quad(
                &fe,
                &[0.0, 0.01, 0.1, 1.0, 2.0, 4.0, 8.0, 16.0, 40.0],
                1e-17,
            );
        assert!((erfcx(x) - want).abs() / want < 3e-15, "erfcx({x})");
        // F(x) = ∫₀ˣ e^{−u(2x−u)} du (u = x − t keeps the exponent free of cancellation)
        let fd = move |u: f64| (-u * (2.0 * x - u)).exp();
        let want = quad(&fd, &[0.0, 0.01 * x, 0.1 * x, 0.5 * x, x], 1e-17);
        assert!(
            (dawson(x) - want).abs() / want < 3e-15,
            "dawson({x}) = {} vs {want}",
            dawson(x)
        );
    }
}

#[test]
fn complement_is_accurate_for_tiny_depths() {
    // 1 − Ψ = ∫₀¹ (1 − e^{−φ}), φ = a·t + δ·t²/2: ∫φ − ∫φ²/2 + O(D³).
    for &(a, b) in &[
        (1e-12, 3e-12),
        (2e-9, 0.0),
        (0.0, 1e-10),
        (1e-6, 1e-6),
        (1e-5, 3e-6),
    ] {
        let (_, c) = psi_with_complement(a, b);
        let d = b - a;
        let first = a / 2.0 + d / 6.0;
        let second = (a * a / 3.0 + a * d / 4.0 + d * d / 20.0) / 2.0;
        let want = first - second;
        let bound = 4.0 * f64::EPSILON * first + a.max(b).powi(3);
        assert!(
            (c - want).abs() <= bound,
            "1−Ψ({a},{b}) = {c:e} vs {want:e}"
        );
    }
}

/// Units in the last place of `want` that `got` is off by.
fn ulps(got: f64, want: f64) -> f64 {
    if got == want {
        return 0.0;
    }
    let ulp = (want.abs().next_up() - want.abs()).max(f64::MIN_POSITIVE * f64::EPSILON);
    (got - want).abs() / ulp
}

/// The polynomial e^x − 1 of the short pieces against libm's. `expm1_small` is within 2
/// ulps of the true value (truncation ≤ 0.02 ulp, one rounding of the sum, P's rounding
/// scaled by |x|/64) and glibc's `expm1` within 1, so they may differ by 3.
#[test]
fn expm1_small_within_2_ulps() {
    let mut worst = (0.0f64, 0.0f64);
    let mut n = 0;
    let mut xs = vec![
        0.0,
        -0.0,
        1.0 / 32.0,
        -1.0 / 32.0,
        f64::MIN_POSITIVE,
        1e-300,
    ];
    for i in 0..=20_000 {
        let x = -1.0 / 32.0 + (i as f64) * (1.0 / 16.0 / 20_000.0);
        xs.push(x);
    }
    let mut x: f64 = 1e-18;
    while x < 1.0 / 32.0 {
        xs.extend([x, -x, x.next_up(), -x.next_down()]);
        x *= 1.37;
    }
    for x in xs {
        let (got, want) = (expm1_small(x), x.exp_m1());
        let u = ulps(got, want);
        if u > worst.0 {
            worst = (u, x);
        }
        n += 1;
        assert!(
            u <= 3.0,
            "expm1_small({x:e}) = {got:e}, libm {want:e}: {u} ulps"
        );
    }
    println!(
        "expm1_small: {n} points, worst {:.2} ulps at x = {:e}",
        worst.0, worst.1
    );
}

/// (D_f, D_b) pairs over the short pieces' range and its tier ends: m = (D_f + D_b)/2
/// from 1e-15 to past 1/16, and δ/(2m) from −1 (D_b = 0) through 0 to 1 (D_f = 0).
fn short_piece_points() -> Vec<(f64, f64)> {
    let mut ms = vec![1.0 / 512.0, 1.0 / 16.0, 0.02, 0.1];
    for m in [1.0f64 / 512.0, 1.0 / 16.0] {
        ms.extend([m.next_up(), m.next_down(), m * 1.001, m * 0.999]);
    }
    let mut m = 1e-15;
    while m < 0.07 {
        ms.push(m);
        m *= 1.29;
    }
    let mut pts = Vec::new();
    for &m in &ms {
        for i in 0..=40 {
            let r = -1.0 + i as f64 / 20.0; // δ = 2m·r
            let (d_f, d_b) = (m * (1.0 - r), m * (1.0 + r));
            pts.push((d_f, d_b));
        }
        pts.push((m, m * (1.0 + 1e-9)));
    }
    pts
}

/// Two pieces at once are the two scalar calls bit for bit, for every pairing of the
/// short-piece points (both tiers, tier ends, mixed tiers, longer pieces, zero depths),
/// in both lane orders.
#[test]
fn piece_terms_x2_is_two_piece_terms() {
    let mut pts = short_piece_points();
    pts.extend([(0.0, 0.0), (0.0, 0.3), (2.0, 5.0), (1e-300, 0.0)]);
    let bits = |t: (f64, f64, f64)| [t.0.to_bits(), t.1.to_bits(), t.2.to_bits()];
    let stride = 7; // every 7th partner keeps the pairs many but the test short
    for (i, &a) in pts.iter().enumerate() {
        for &b in pts.iter().skip(i % stride).step_by(stride) {
            let [ta, tb] = piece_terms_x2([a.0, b.0], [a.1, b.1]);
            assert_eq!(bits(ta), bits(piece_terms(a.0, a.1)), "{a:?} beside {b:?}");
            assert_eq!(bits(tb), bits(piece_terms(b.0, b.1)), "{b:?} beside {a:?}");
        }
    }
}

/// The short pieces' polynomials against the closed forms and δ-series they replace,
/// component by component, relative. The polynomials are within ≈ 10 ulps of the true
/// values (`piece_terms`' derivation: truncation < 0.01 ulp, two terms at most twice the
/// result, each a few ulps), the series a few ulps, so 16·ε (16 ulps of 1) bounds the
/// difference.
#[test]
fn piece_terms_match_the_series() {
    let mut worst = [(0.0f64, 0.0, 0.0); 3];
    let pts = short_piece_points();
    for &(d_f, d_b) in &pts {
        let new = piece_terms(d_f, d_b);
        let old = piece_terms_series(d_f, d_b);
        let (new, old) = ([new.0, new.1, new.2], [old.0, old.1, old.2]);
        for c in 0..3 {
            let rel = if new[c] == old[c] {
                0.0
            } else {
                (new[c] - old[c]).abs() / old[c].abs()
            };
            if rel > worst[c].0 {
                worst[c] = (rel, d_f, d_b);
            }
            assert!(
                rel <= 16.0 * f64::EPSILON,
                "component {c} at ({d_f:e}, {d_b:e}): polynomial {:e}, series {:e}, rel {rel:e}",
                new[c],
                old[c]
            );
        }
        if 0.5 * (d_f + d_b) > SHORT_PIECE {
            assert_eq!(new, old, "above SHORT_PIECE the series itself is used");
        }
    }
    println!(
        "piece_terms vs series: {} points, worst rel (1−Ψ, Ψ−ζ, α) = {:.2e} at ({:e}, {:e}), {:.2e} at ({:e}, {:e}), {:.2e} at ({:e}, {:e})",
        pts.len(),
        worst[0].0, worst[0].1, worst[0].2,
        worst[1].0, worst[1].1, worst[1].2,
        worst[2].0, worst[2].1, worst[2].2,
    );
}

/// Both forms against quadratures that do not cancel: 1 − Ψ = ∫₀¹ −expm1(−φ(t)) dt and
/// Ψ − ζ = ζ·∫₀¹ expm1(φ(1) − φ(t)) dt with φ(1) − φ(t) = D_f(1 − t)²/2 + D_b(1 − t²)/2,
/// φ(t) = D_f·t + δ·t²/2 (both integrands smooth and positive). The quadrature is good to
/// ≈ 1e-16 relative, so 2e-15 leaves the forms their ≈ 10 ulps.
#[test]
fn piece_terms_match_quadrature() {
    let mut worst = 0.0f64;
    let pts: Vec<(f64, f64)> = short_piece_points().into_iter().step_by(7).collect();
    for &(d_f, d_b) in &pts {
        let delta = d_b - d_f;
        let one_minus = quad(
            &move |t: f64| -(-(d_f * t + 0.5 * delta * t * t)).exp_m1(),
            &[0.0, 0.25, 0.5, 0.75, 1.0],
            1e-17,
        );
        let zeta = (-0.5 * (d_f + d_b)).exp();
        let psi_minus_zeta = zeta
            * quad(
                &move |t: f64| {
                    (0.5 * d_f * (1.0 - t) * (1.0 - t) + 0.5 * d_b * (1.0 - t * t)).exp_m1()
                },
                &[0.0, 0.25, 0.5, 0.75, 1.0],
                1e-17,
            );
        let alpha = -(-0.5 * (d_f + d_b)).exp_m1();
        for (name, got) in [
            ("poly", piece_terms(d_f, d_b)),
            ("series", piece_terms_series(d_f, d_b)),
        ] {
            for (c, (g, w)) in [(got.0, one_minus), (got.1, psi_minus_zeta), (got.2, alpha)]
                .into_iter()
                .enumerate()
            {
                if w == 0.0 {
                    assert_eq!(g, 0.0);
                    continue;
                }
                let rel = (g - w).abs() / w;
                worst = worst.max(rel);
                assert!(
                    rel <= 2e-15,
                    "{name} component {c} at ({d_f:e}, {d_b:e}): {g:e} vs quadrature {w:e}, rel {rel:e}"
                );
            }
        }
    }
    println!(
        "piece_terms vs quadrature: {} points, worst rel {worst:.2e}",
        pts.len()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn bounds_and_monotonicity(lf in -12.0f64..6.0, lb in -12.0f64..6.0, zf in 0u8..8, zb in 0u8..8, scale in 1.0f64..3.0) {
        let df = if zf == 0 { 0.0 } else { 10f64.powf(lf) };
        let db = if zb == 0 { 0.0 } else { 10f64.powf(lb) };
        let p = psi(df, db);
        let zeta = (-(df + db) / 2.0).exp();
        prop_assert!(p > 0.0 && p <= 1.0, "Ψ = {p}");
        prop_assert!(zeta <= p * (1.0 + 1e-15), "ζ = {zeta} > Ψ = {p}");
        // Longer segment (both D scaled): Ψ does not grow.
        let q = psi(df * scale, db * scale);
        prop_assert!(q <= p * (1.0 + 1e-14), "Ψ grew with l: {p} → {q}");
        // More extinction at either end: Ψ does not grow.
        prop_assert!(psi(df * scale, db) <= p * (1.0 + 1e-14));
        prop_assert!(psi(df, db * scale) <= p * (1.0 + 1e-14));
        let (p2, c) = psi_with_complement(df, db);
        prop_assert_eq!(p, p2);
        prop_assert!(c >= 0.0 && (c - (1.0 - p)).abs() <= 1e-15);
    }
}
