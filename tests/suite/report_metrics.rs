//! Sanity of the report's measurements on small Marschner–Lobb meshes: the exact
//! method against itself is zero, partial pre-integration with exact Ψ is exact where
//! k and τ are linear in s, and averaging loses to a fine pre-integration table on a
//! sharp TF.

use ptkit::report::measure::{Engine, Measurement};
use ptkit::report::plan::{Case, TfSpec, Variant};
use ptkit::Method;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "ptkit-report-metrics-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn case(tf: TfSpec, texels: usize) -> Case {
    Case {
        mesh: "builtin:marschner-lobb:9".into(),
        tf,
        size: 40,
        tf_texels: texels,
        tau_scale: 1.0,
    }
}

fn measure(name: &str, case: &Case, variants: &[Variant]) -> Vec<Measurement> {
    let dir = tmp(name);
    let mut engine = Engine::new(&dir, false).expect("engine");
    let (m, _) = engine
        .measure(case, variants, false, &|| {})
        .expect("measure");
    let _ = std::fs::remove_dir_all(&dir);
    m
}

#[test]
fn exact_against_exact_is_zero() {
    let c = case(TfSpec::Named("builtin:peaks".into()), 256);
    let m = measure("zero", &c, &[Variant::method(Method::Exact)]);
    assert_eq!(m[0].max_abs, 0.0);
    assert_eq!(m[0].rmse, 0.0);
    assert_eq!(m[0].psnr_db, None);
}

#[test]
fn partial_pre_with_exact_psi_is_exact_on_a_linear_tf() {
    // grey-ramp: k = s, τ ∝ s, linear over the whole domain, so every table node lies on
    // one line and Moreland–Angel's formula with exact Ψ is the exact integral; the
    // average of scalars is not.
    let c = case(TfSpec::Named("builtin:grey-ramp".into()), 256);
    let m = measure(
        "linear",
        &c,
        &[
            Variant::method(Method::PartialPre),
            Variant::method(Method::AverageScalar),
        ],
    );
    let (pp, avg) = (&m[0], &m[1]);
    assert!(pp.max_abs < 1e-5, "partial-pre max-abs {}", pp.max_abs);
    assert!(avg.max_abs > 1e-4, "average-scalar max-abs {}", avg.max_abs);
    assert!(avg.rmse > 10.0 * pp.rmse, "{} vs {}", avg.rmse, pp.rmse);
}

#[test]
fn averaging_is_worse_than_a_fine_preintegration_table_on_sharp_peaks() {
    let c = case(TfSpec::Peaks { half_width: 0.02 }, 128);
    let m = measure(
        "sharp",
        &c,
        &[
            Variant::method(Method::AverageScalar),
            Variant::method(Method::AverageColour),
            Variant::preint(128, 64),
        ],
    );
    let pre = m[2].rmse;
    for avg in &m[..2] {
        assert!(avg.rmse.is_finite() && pre.is_finite());
        assert!(
            avg.rmse > 2.0 * pre,
            "{} RMSE {} not worse than pre-integration {}",
            avg.label,
            avg.rmse,
            pre
        );
    }
}
