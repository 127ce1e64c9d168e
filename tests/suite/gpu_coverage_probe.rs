//! The coverage probe on this adapter: lavapipe (CI's) snaps to the nearest 1/256 px,
//! so the probe must find `CoverageRule::Nearest { bits: 8 }` there with no decided
//! pixel contradicted; elsewhere it must at least decide pixels and report honestly.

use ptkit::gpu::coverage_probe::{probe_coverage, probe_rule};
use ptkit::gpu::GpuContext;
use ptkit::raster_rule::CoverageRule;

#[test]
fn coverage_probe_finds_the_nearest_rule() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return;
    }
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", ctx.adapter);
    let probe = probe_coverage(&ctx).expect("probe");
    eprintln!("{}", probe.summary());
    assert!(probe.decided > 10_000, "{probe:?}");
    assert_eq!(
        probe.rule == CoverageRule::Unknown,
        probe.mismatches > 0 || probe.sensitive < 100,
        "{probe:?}"
    );
    if ctx.adapter.name.contains("llvmpipe") {
        assert_eq!(probe.mismatches, 0, "{probe:?}");
        assert_eq!(probe.rule, CoverageRule::Nearest { bits: 8 }, "{probe:?}");
        // The probe's power: a grid one bit coarser or finer is contradicted.
        for bits in [7, 9] {
            let other = probe_rule(&ctx, CoverageRule::Nearest { bits }).expect("probe");
            eprintln!("{bits} bits: {}", other.summary());
            assert!(other.mismatches > 50, "{bits} bits: {other:?}");
            assert_eq!(other.rule, CoverageRule::Unknown);
        }
    }
}
