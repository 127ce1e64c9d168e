//! What a fuzz case puts on the screen: the integrated colour of both records at the
//! thick vertex, the oracle's ray-cast image of the tet alone, and the exact Ψ across
//! its branch switches.
//!
//! Colours use the oracle's exact integration ([`exact_segment`]) for both records, so
//! any difference comes from the records; the tolerance is the Lipschitz bound of the
//! emission integral in (l, s_front, s_back) applied to the records' actual
//! differences, plus the exact integral's own accuracy (docs/fuzz.md "Tolerances").

use super::families::{Case, Family};
use super::outcome::{Outcome, Tolerances};
use crate::cpu::pass1_classify::TetRecordF64;
use ptkit_reference::integrate::{exact_segment, Rgba};
use ptkit_reference::psi::{psi, SERIES_DELTA};
use ptkit_reference::raycast::{render, RenderSettings};
use ptkit_reference::record::OracleRecord;
use ptkit_reference::{TetMesh, TransferFunction};

/// Absolute accuracy of one exact segment integral (C, α ≤ 1): Ψ is verified to 1e-12
/// against quadrature (DESIGN.md), the rest is a few f64 operations.
pub const INTEGRAL_ACCURACY: f64 = 2e-12;

/// Largest τ, the TF's largest |dτ/ds| and the largest |dk/ds| over its pieces.
fn tf_bounds(tf: &TransferFunction) -> (f64, f64, f64) {
    let p = tf.points();
    let tau_max = p.iter().map(|q| q.tau).fold(0.0, f64::max);
    let mut l_tau: f64 = 0.0;
    let mut l_k: f64 = 0.0;
    for w in p.windows(2) {
        let ds = w[1].s - w[0].s;
        l_tau = l_tau.max((w[1].tau - w[0].tau).abs() / ds);
        for c in 0..3 {
            l_k = l_k.max((w[1].k[c] - w[0].k[c]).abs() / ds);
        }
    }
    (tau_max, l_tau, l_k)
}

fn colour_ok(c: &Rgba) -> bool {
    c.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x))
}

/// Integration checks of one case whose records passed [`super::checks::judge`].
pub fn check(
    case: &Case,
    twin: &TetRecordF64,
    oracle: &OracleRecord,
    tol: &Tolerances,
    sliver: bool,
    out: &mut Outcome,
) {
    let tf = match TransferFunction::new(case.tf.clone()) {
        Ok(tf) => tf,
        Err(e) => {
            out.fail(format!("tf: the case's TF is invalid: {e}"));
            return;
        }
    };
    if case.family == Family::PsiBranch {
        psi_continuity(case, out);
    }
    let (tau_max, l_tau, l_k) = tf_bounds(&tf);
    let c_twin =
        (twin.class_id != 0).then(|| exact_segment(&tf, twin.thickness, twin.s_front, twin.s_back));
    let c_oracle = (oracle.class_id != 0)
        .then(|| exact_segment(&tf, oracle.thickness, oracle.s_front, oracle.s_back));
    for (name, c) in [("table path", &c_twin), ("oracle", &c_oracle)] {
        if let Some(c) = c {
            if !colour_ok(c) {
                out.fail(format!("colour: {name} record integrates to {c:?}"));
            }
        }
    }
    if let (Some(a), Some(b)) = (&c_twin, &c_oracle) {
        if twin.class_id == oracle.class_id {
            // |Δ∫τ| ≤ τ_max·|Δl| + l·L_τ·|Δs|; C moves by at most twice that plus the
            // chromaticity's own change l·τ_max·L_k·|Δs| (k ≤ 1).
            let dl = (twin.thickness - oracle.thickness).abs();
            let ds = (twin.s_front - oracle.s_front)
                .abs()
                .max((twin.s_back - oracle.s_back).abs());
            let l = twin.thickness.max(oracle.thickness);
            let bound =
                2.0 * (tau_max * dl + l * (l_tau + tau_max * l_k) * ds) + 2.0 * INTEGRAL_ACCURACY;
            let d = (0..4).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
            out.disagreement = out.disagreement.max(d / bound);
            if d > bound {
                out.fail(format!(
                    "colour: thick-vertex colours differ by {d:e} > {bound:e} (table {a:?}, oracle {b:?})"
                ));
            }
        }
    }
    image(case, &tf, oracle, tol, tau_max, sliver, out);
}

/// The oracle ray caster's 16×16 image of the tet alone.
fn image(
    case: &Case,
    tf: &TransferFunction,
    oracle: &OracleRecord,
    tol: &Tolerances,
    tau_max: f64,
    sliver: bool,
    out: &mut Outcome,
) {
    let Ok((mesh, _)) = TetMesh::new(
        case.positions.to_vec(),
        case.scalars.to_vec(),
        vec![[0, 1, 2, 3]],
    ) else {
        out.fail("image: the case's mesh is rejected".into());
        return;
    };
    let img = match render(&mesh, &case.camera, tf, &RenderSettings::exact(), None) {
        Ok(i) => i,
        Err(e) => {
            out.fail(format!("image: ray caster error {e}"));
            return;
        }
    };
    let mut alpha_max: f32 = 0.0;
    for px in &img.pixels {
        if !px.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)) {
            out.fail(format!("image: oracle pixel {px:?}"));
            return;
        }
        alpha_max = alpha_max.max(px[3]);
    }
    // A tet both PT paths discard must leave the image empty, except inside the
    // ε-sliver of rule 2 and for tets crossing the eye plane (the ray caster keeps
    // their front part; PT discards them).
    let behind = !case.camera.is_orthographic()
        && mesh
            .tet_positions(0)
            .iter()
            .any(|&v| case.camera.view_depth(v) <= 0.0);
    if oracle.class_id == 0 && !behind && !sliver {
        let allowed = (tau_max * tol.length) as f32;
        if alpha_max > allowed {
            out.fail(format!(
                "discard: a discarded tet shows in the oracle image (α up to {alpha_max:e} > {allowed:e})"
            ));
        }
    }
}

/// Ψ is continuous across its branch switches: at the case's (D_f, D_b) (its TF's two
/// τ, read at unit length) and at the nearest switch point, Ψ may differ by at most
/// |ΔD_f|/2 + |Δδ|/6 (|∂Ψ/∂D_f| ≤ ∫t = 1/2, |∂Ψ/∂δ| ≤ ∫t²/2 = 1/6 for D_b ≥ 0) plus
/// twice the verified accuracy.
fn psi_continuity(case: &Case, out: &mut Outcome) {
    let (Some(f), Some(b)) = (case.tf.first(), case.tf.last()) else {
        return;
    };
    let (a, d) = (f.tau, b.tau - f.tau);
    let sd = SERIES_DELTA;
    let d_star = [0.0, sd, -sd]
        .into_iter()
        .min_by(|x, y| (d - x).abs().total_cmp(&(d - y).abs()))
        .unwrap_or(0.0);
    let a_star = [0.5, 100.0]
        .into_iter()
        .min_by(|x, y| (a - x).abs().total_cmp(&(a - y).abs()))
        .unwrap_or(a);
    for (a2, d2) in [(a, d_star), (a_star, d), (a_star, d_star)] {
        if a2 + d2 < 0.0 {
            continue;
        }
        let (p1, p2) = (psi(a, a + d), psi(a2, a2 + d2));
        let bound =
            (a - a2).abs() / 2.0 + (d - d2).abs() / 6.0 + 2.0 * INTEGRAL_ACCURACY * p1.max(p2);
        out.disagreement = out.disagreement.max((p1 - p2).abs() / bound);
        if !(p1.is_finite() && p2.is_finite()) || (p1 - p2).abs() > bound {
            out.fail(format!(
                "psi: Ψ({a:e}, {:e}) = {p1:e} but Ψ({a2:e}, {:e}) = {p2:e}: jump {:e} > {bound:e}",
                a + d,
                a2 + d2,
                (p1 - p2).abs()
            ));
            return;
        }
    }
}
