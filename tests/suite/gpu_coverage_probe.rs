//! The rasterizer probe on this adapter: lavapipe (CI's) snaps to the nearest 1/256 px
//! and sets its attribute planes up from the unsnapped vertices, so the probe must find
//! exactly that there, with no decided pixel contradicted; elsewhere it must at least
//! decide pixels and report honestly.

use ptkit::gpu::coverage_probe::{probe_rasterizer, probe_rule};
use ptkit::gpu::GpuContext;
use ptkit::raster_rule::{CoverageRule, PlaneSetup, Source};

#[test]
fn coverage_probe_finds_the_nearest_rule() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return;
    }
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", ctx.adapter);
    let probe = probe_rasterizer(&ctx).expect("probe");
    for line in probe.describe() {
        eprintln!("{line}");
    }
    let first = probe.tried[0];
    assert!(first.decided > 10_000, "{probe:?}");
    for p in &probe.tried {
        assert_eq!(
            p.rule == CoverageRule::Unknown,
            p.mismatches > 0 || p.sensitive < 100,
            "{probe:?}"
        );
    }
    assert!(probe.plane_deviation.is_none(), "{probe:?}");
    if ctx.adapter.name.contains("llvmpipe") {
        let props = probe.properties;
        assert_eq!(
            props.coverage,
            CoverageRule::Nearest { bits: 8 },
            "{probe:?}"
        );
        assert_eq!(
            (props.subpixel_bits, props.subpixel_bits_from),
            (8, Source::Probe)
        );
        assert_eq!(
            (props.planes, props.planes_from),
            (PlaneSetup::Unsnapped, Source::Probe)
        );
        assert_eq!(first.plane_off, 0, "{probe:?}");
        // The probe's power: a grid one bit coarser or finer is contradicted.
        for bits in [7, 9] {
            let other = probe_rule(&ctx, CoverageRule::Nearest { bits }).expect("probe");
            eprintln!("{bits} bits: {}", other.summary());
            assert!(other.mismatches > 50, "{bits} bits: {other:?}");
            assert_eq!(other.rule, CoverageRule::Unknown);
        }
    }
}
