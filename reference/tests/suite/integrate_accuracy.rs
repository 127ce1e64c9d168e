//! Segment integration against closed forms and brute-force quadrature of the
//! emission–absorption ODE.

use approx::assert_relative_eq;
use proptest::prelude::*;
use ptkit_reference::integrate::{
    back_to_front, exact_segment, exact_segment_series, front_to_back, Integrator, PsiSource,
};
use ptkit_reference::preint::PreIntTable;
use ptkit_reference::psi::{PsiLookup, PsiTable};
use ptkit_reference::{Method, TfPoint, TransferFunction};

fn constant_tf(k: [f64; 3], tau: f64) -> TransferFunction {
    TransferFunction::new(vec![
        TfPoint { s: 0.0, k, tau },
        TfPoint { s: 0.4, k, tau },
        TfPoint { s: 1.0, k, tau },
    ])
    .unwrap()
}

/// Brute force: RK4 on dC/dt = e^{−u}·k(s(t))·τ(s(t)), du/dt = τ(s(t)) (u the optical
/// depth, so α = 1 − e^{−u} keeps its relative precision for thin rays) along each
/// segment, front to back, with the steps aligned to the TF's kinks so RK4 keeps its order.
fn ode_ray(tf: &TransferFunction, segments: &[[f64; 3]], steps_per_piece: usize) -> [f64; 4] {
    let mut c = [0.0f64; 3];
    let mut t = 0.0f64;
    for &[l, sf, sb] in segments {
        let mut cuts = vec![0.0];
        for n in tf.nodes_between(sf, sb) {
            cuts.push(l * (n - sf) / (sb - sf));
        }
        cuts.push(l);
        let s_at = |x: f64| if l > 0.0 { sf + (sb - sf) * x / l } else { sf };
        // State y = (C_r, C_g, C_b, T).
        let f = |x: f64, y: [f64; 4]| -> [f64; 4] {
            let (k, tau) = tf.eval(s_at(x));
            let tr = (-y[3]).exp();
            [tr * k[0] * tau, tr * k[1] * tau, tr * k[2] * tau, tau]
        };
        for w in cuts.windows(2) {
            let h = (w[1] - w[0]) / steps_per_piece as f64;
            for i in 0..steps_per_piece {
                let x = w[0] + h * i as f64;
                let y = [c[0], c[1], c[2], t];
                let add = |y: [f64; 4], k: [f64; 4], s: f64| {
                    [
                        y[0] + s * k[0],
                        y[1] + s * k[1],
                        y[2] + s * k[2],
                        y[3] + s * k[3],
                    ]
                };
                let k1 = f(x, y);
                let k2 = f(x + h / 2.0, add(y, k1, h / 2.0));
                let k3 = f(x + h / 2.0, add(y, k2, h / 2.0));
                let k4 = f(x + h, add(y, k3, h));
                for j in 0..3 {
                    c[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
                t += h / 6.0 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]);
            }
        }
    }
    [c[0], c[1], c[2], -(-t).exp_m1()]
}

#[test]
fn constant_tf_closed_form_for_every_method() {
    let k = [0.9, 0.4, 0.1];
    let tau = 2.5;
    let tf = constant_tf(k, tau);
    let psi_table = PsiTable::build(512);
    let preint = PreIntTable::build(&tf, 16, 32, 4.0);
    let exact_psi = [PsiSource::Exact];
    for &l in &[1e-9, 1e-4, 0.01, 0.3, 1.0, 3.9] {
        let alpha = -(-tau * l).exp_m1();
        for (sf, sb) in [(0.1, 0.9), (0.5, 0.5), (0.95, 0.05)] {
            let mut integrators = vec![
                Integrator::AverageColour,
                Integrator::AverageScalar,
                Integrator::Exact,
            ];
            integrators.extend(exact_psi.iter().map(|&p| Integrator::PartialPre(p)));
            for ig in integrators {
                let r = ig.segment(&tf, l, sf, sb);
                assert!(
                    (r[3] - alpha).abs() <= 1e-15 * alpha.max(1e-300) * 4.0 + 1e-17,
                    "{:?} α",
                    ig.method()
                );
                for i in 0..3 {
                    assert!(
                        (r[i] - k[i] * alpha).abs() <= 4e-16 * alpha + 1e-300,
                        "{:?} C",
                        ig.method()
                    );
                }
            }
            // Ψ table: bilinear in γ, error below 6e-6 for D ≤ 10 (measured below).
            let ig = Integrator::PartialPre(PsiSource::Table(&psi_table, PsiLookup::Bilinear));
            let r = ig.segment(&tf, l, sf, sb);
            assert!((r[3] - alpha).abs() < 1e-15);
            for i in 0..3 {
                assert!((r[i] - k[i] * alpha).abs() < 1e-5, "Ψ table C");
            }
            // Pre-integration: exact (to f32) on the l nodes, since a constant TF makes
            // the s axes irrelevant; between l nodes it interpolates 1 − e^{−τl} linearly.
            let j = (l / 4.0 * 31.0).round();
            let lj = 4.0 * j / 31.0;
            let r = Integrator::PreIntegrated(&preint).segment(&tf, lj, sf, sb);
            let aj = -(-tau * lj).exp_m1();
            assert!(
                (r[3] - aj).abs() < 1e-7 && (r[0] - k[0] * aj).abs() < 1e-7,
                "pre-integrated at l = {lj}"
            );
        }
    }
}

#[test]
fn pre_integration_table_nodes_hold_the_exact_integral() {
    let tf = TransferFunction::new(vec![
        TfPoint {
            s: 0.0,
            k: [1.0, 0.0, 0.0],
            tau: 0.0,
        },
        TfPoint {
            s: 0.3,
            k: [0.0, 1.0, 0.0],
            tau: 8.0,
        },
        TfPoint {
            s: 1.0,
            k: [0.0, 0.0, 1.0],
            tau: 1.0,
        },
    ])
    .unwrap();
    let t = PreIntTable::build(&tf, 11, 5, 2.0);
    assert_eq!(t.data.len(), 11 * 11 * 5);
    for &(i_f, i_b, j) in &[(0, 10, 4), (3, 7, 2), (10, 0, 1), (5, 5, 3), (2, 9, 0)] {
        let (sf, sb, l) = (i_f as f64 / 10.0, i_b as f64 / 10.0, 2.0 * j as f64 / 4.0);
        let want = exact_segment(&tf, l, sf, sb);
        let got = t.lookup(sf, sb, l);
        let node = t.data[(j * 11 + i_b) * 11 + i_f];
        for c in 0..4 {
            assert_eq!(node[c], want[c] as f32);
            assert!((got[c] - want[c]).abs() < 1e-7);
        }
    }
    // Clamped beyond l_max and the scalar domain.
    assert_eq!(t.lookup(-1.0, 2.0, 9.0), t.lookup(0.0, 1.0, 2.0));
    // `corner_pair_sum` weighs the eight nodes the lookup mixes by their factors'
    // pairwise products: at a point inside cell (2, 6, 1), nodes 2–3 along s_front
    // (weight 0.3 on node 3), 6–7 along s_back (0.1 on 7), 1–2 along l (0.4 on 2).
    let (sf, sb, l) = (0.23, 0.61, 0.7);
    let mut want = [0.0f64; 4];
    let mut nodes = [0.0f64; 4];
    for (i_f, i_b, j) in
        (2..4).flat_map(|a| (6..8).flat_map(move |b| (1..3).map(move |c| (a, b, c))))
    {
        let factor = |w: f64, upper: bool| if upper { w } else { 1.0 - w };
        let (a, b, c) = (
            factor(0.3, i_f == 3),
            factor(0.1, i_b == 7),
            factor(0.4, j == 2),
        );
        let node = t.data[(j * 11 + i_b) * 11 + i_f];
        for k in 0..4 {
            want[k] += (b * c + a * c + a * b) * f64::from(node[k]).abs();
            nodes[k] += f64::from(node[k]).abs();
        }
    }
    let pair_sum = t.corner_pair_sum(sf, sb, l);
    for c in 0..4 {
        assert_relative_eq!(pair_sum[c], want[c], max_relative = 1e-12);
        // Each pairwise product is below 1: at most the nodes' plain sum.
        assert!(pair_sum[c] <= nodes[c]);
    }
    let got = t.lookup(sf, sb, l);
    for c in 0..4 {
        assert!(
            got[c] <= nodes[c],
            "a mix of eight non-negative nodes is below their sum"
        );
    }
}

#[test]
fn psi_table_layout_and_lookups() {
    let t = PsiTable::build(512);
    assert_eq!(t.data.len(), 512 * 512);
    // γ = 1 row and column: D → ∞.
    assert_eq!(t.node(511, 0), 0.0);
    assert_eq!(t.node(0, 511), 0.0);
    assert_eq!(t.node(0, 0), 1.0);
    // Node (i_f, i_b) = (1, 2) sits at D_f = γ/(1−γ) with γ = 1/511, D_b with γ = 2/511,
    // stored at index i_b·N + i_f.
    let d = |i: f64| (i / 511.0) / (1.0 - i / 511.0);
    let want = ptkit_reference::psi::psi(d(1.0), d(2.0)) as f32;
    assert_eq!(t.data[2 * 512 + 1], want);
    assert_eq!(t.lookup(d(1.0), d(2.0), PsiLookup::Bilinear), want as f64);
    // Floor takes the node below; bilinear interpolates between neighbours.
    let mid = d(1.5);
    assert_eq!(t.lookup(mid, d(2.0), PsiLookup::Floor), t.node(1, 2));
    let bl = t.lookup(mid, d(2.0), PsiLookup::Bilinear);
    assert!((bl - 0.5 * (t.node(1, 2) + t.node(2, 2))).abs() < 1e-12);
    assert_eq!(t.lookup(f64::INFINITY, 0.0, PsiLookup::Bilinear), 0.0);
    // Interpolation error over a sweep of D (printed for the note). Near γ = 1 the last
    // cell interpolates towards the D = ∞ node, so large D are reported separately.
    for n in [512, 1024] {
        let t = if n == 512 {
            t.clone()
        } else {
            PsiTable::build(1024)
        };
        let worst = |hi: f64, mode: PsiLookup| {
            let mut w = 0.0f64;
            for i in 0..200 {
                for j in 0..200 {
                    let d = |i: usize| 10f64.powf(-3.0 + (hi + 3.0) * i as f64 / 199.0);
                    let (df, db) = (d(i), d(j));
                    let e = (t.lookup(df, db, mode) - ptkit_reference::psi::psi(df, db)).abs();
                    w = w.max(e);
                }
            }
            w
        };
        let (w10, w1000) = (
            worst(1.0, PsiLookup::Bilinear),
            worst(3.0, PsiLookup::Bilinear),
        );
        let f10 = worst(1.0, PsiLookup::Floor);
        println!("Ψ table {n}²: bilinear max abs error {w10:.3e} on D ∈ [1e-3, 10]², {w1000:.3e} on [1e-3, 1e3]²; floor {f10:.3e} on [1e-3, 10]²");
        // Bilinear error ≤ h²/8·|Ψ''| with h = 1/(N−1) in γ; |∂²Ψ/∂γ²| stays below ~8
        // for D ≤ 10 (γ ≤ 0.91).
        let h = 1.0 / (n - 1) as f64;
        assert!(w10 < h * h / 8.0 * 8.0 * 2.0, "{w10}");
        assert!(f10 > w10);
    }
}

#[test]
fn compositing_orders_agree() {
    let segs = [
        [0.2, 0.1, 0.3, 0.5],
        [0.05, 0.0, 0.6, 0.9],
        [0.3, 0.3, 0.3, 0.4],
    ];
    let ftb = segs.iter().fold([0.0; 4], |a, &s| front_to_back(a, s));
    let btf = segs
        .iter()
        .rev()
        .fold([0.0; 4], |a, &s| back_to_front(a, s));
    for c in 0..4 {
        assert!((ftb[c] - btf[c]).abs() < 1e-15);
    }
    // Hand value: α = 1 − (0.5·0.1·0.6).
    assert!((ftb[3] - (1.0 - 0.5 * 0.1 * 0.6)).abs() < 1e-15);
}

fn tf_from(raw: &[(f64, [f64; 3], f64)]) -> TransferFunction {
    let mut s = 0.0;
    let pts = raw
        .iter()
        .map(|&(ds, k, tau)| {
            s += ds;
            TfPoint { s, k, tau }
        })
        .collect();
    TransferFunction::new(pts).unwrap()
}

#[test]
fn short_segments_across_many_nodes() {
    // A 256-node table TF with spiky τ, crossed by rays of 1e-7 … 1e-2 world units: many
    // pieces per segment, each tiny. This is where float integrators go negative.
    let base = tf_from(&[
        (0.0, [1.0, 0.2, 0.0], 0.0),
        (0.1, [0.0, 1.0, 0.3], 400.0),
        (0.05, [0.5, 0.0, 1.0], 0.0),
        (0.3, [1.0, 1.0, 1.0], 50.0),
        (0.55, [0.0, 0.1, 1.0], 1000.0),
    ]);
    let tf = base.table_tf(256).unwrap();
    let mut worst_rel = 0.0f64;
    for &l in &[1e-7, 1e-5, 1e-3, 1e-2] {
        for (sf, sb) in [
            (0.0, 1.0),
            (1.0, 0.0),
            (0.12, 0.16),
            (0.149, 0.151),
            (0.7, 0.2),
        ] {
            let r = exact_segment(&tf, l, sf, sb);
            let want = ode_ray(&tf, &[[l, sf, sb]], 64);
            for c in 0..4 {
                assert!(r[c] >= 0.0, "negative component {c} for l = {l}, {sf}→{sb}");
                let rel = (r[c] - want[c]).abs() / want[c].max(1e-300);
                worst_rel = worst_rel.max(rel);
                assert!(
                    rel < 1e-10,
                    "l = {l}, {sf}→{sb}, c{c}: {} vs {}",
                    r[c],
                    want[c]
                );
            }
        }
    }
    println!("short segments: max rel error vs RK4 {worst_rel:.3e}");
}

/// The exact integral against its series form (the oracle's arithmetic before the
/// short-piece polynomials) on the 256-node table of a rainbow-like TF, over segment
/// lengths whose pieces fall in both polynomial tiers and beyond. Every piece's C and α
/// agree to 16·ε relative (`psi_accuracy::piece_terms_match_the_series`), the pieces'
/// sums have positive terms, and the transmittance in front of a piece carries the
/// relative errors of the α before it (≤ 16·ε·Σα): 32·ε relative to the segment's α.
#[test]
fn exact_segment_matches_its_series_form() {
    use rand::{Rng, SeedableRng};
    let base = tf_from(&[
        (0.0, [0.0, 0.0, 1.0], 0.1),
        (0.25, [0.0, 1.0, 1.0], 0.325),
        (0.25, [0.0, 1.0, 0.0], 0.55),
        (0.25, [1.0, 1.0, 0.0], 0.775),
        (0.25, [1.0, 0.0, 0.0], 1.0),
    ]);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
    let mut worst = 0.0f64;
    for scale in [1.0, 30.0, 1000.0] {
        let tf = base.scale_tau(scale).unwrap().table_tf(256).unwrap();
        for _ in 0..20_000 {
            let l = 10f64.powf(rng.random_range(-9.0..0.0));
            let sf = rng.random_range(-0.1..1.1);
            let sb = if rng.random_bool(0.1) {
                sf
            } else {
                sf + rng.random_range(-0.3..0.3)
            };
            let got = exact_segment(&tf, l, sf, sb);
            let want = exact_segment_series(&tf, l, sf, sb);
            for c in 0..4 {
                let err = (got[c] - want[c]).abs();
                worst = worst.max(err / want[3].max(f64::MIN_POSITIVE));
                assert!(
                    err <= 32.0 * f64::EPSILON * want[3],
                    "l = {l:e}, {sf} → {sb}, τ×{scale}, c{c}: {:e} vs series {:e}",
                    got[c],
                    want[c]
                );
            }
        }
    }
    println!("exact vs series form: worst |difference|/α = {worst:.2e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn exact_ray_matches_the_ode(
        raw in prop::collection::vec((0.01f64..0.5, prop::array::uniform3(0.0f64..1.0), 0.0f64..20.0), 2..9),
        segs in prop::collection::vec((0.0f64..0.6, -0.2f64..4.5, -0.2f64..4.5), 1..6),
    ) {
        let tf = tf_from(&raw);
        let segs: Vec<[f64; 3]> = segs.iter().map(|&(l, a, b)| [l, a, b]).collect();
        let got = Integrator::Exact.ray(&tf, &segs);
        let want = ode_ray(&tf, &segs, 512);
        for c in 0..4 {
            // k ∈ [0, 1]³, so every component, colour included, lies in [0, α] ⊂ [0, 1].
            prop_assert!(got[c] >= 0.0 && got[c] <= got[3] + 1e-12 && got[3] <= 1.0);
            prop_assert!((got[c] - want[c]).abs() < 1e-9, "c{}: {} vs {}", c, got[c], want[c]);
        }
    }

    #[test]
    fn methods_agree_with_exact_on_constant_tf(l in 0.0f64..5.0, tau in 0.0f64..50.0, sf in -1.0f64..2.0, sb in -1.0f64..2.0) {
        let tf = constant_tf([0.3, 0.6, 0.9], tau);
        let e = Integrator::Exact.segment(&tf, l, sf, sb);
        for m in [Method::AverageColour, Method::AverageScalar, Method::PartialPre] {
            let r = Integrator::new(m, PsiSource::Exact, None).unwrap().segment(&tf, l, sf, sb);
            for c in 0..4 {
                prop_assert!((r[c] - e[c]).abs() < 1e-14, "{:?}", m);
            }
        }
    }
}

#[test]
fn pre_integrated_without_a_table_is_an_error() {
    assert!(Integrator::new(Method::PreIntegrated, PsiSource::Exact, None).is_err());
}
