//! Fuzz families through the wgpu pipeline (`ptkit fuzz --gpu`'s checks). Without an
//! adapter the test says loudly that it skipped; `PTKIT_REQUIRE_GPU=1` makes that a
//! failure.

use ptkit::fuzz::families::Family;
use ptkit::fuzz::gpu::run_family;
use ptkit::gpu::GpuContext;

#[test]
fn fuzz_families_on_the_gpu() {
    let ctx = match GpuContext::new() {
        Ok(c) => c,
        Err(e) => {
            let msg = format!("SKIPPED fuzz_families_on_the_gpu: {e}");
            if std::env::var("PTKIT_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("{msg}");
            }
            eprintln!("{msg}");
            return;
        }
    };
    println!("adapter: {:?}", ctx.adapter);
    for f in Family::ALL {
        let st = run_family(&ctx, f, 300, 11, &|_| {}).expect("GPU run");
        assert_eq!(st.cases, 300);
        if f == Family::Scales {
            // Only cases beyond f32's range may fail (docs/fuzz.md "GPU"), and some are.
            assert_eq!(st.failures, st.beyond_f32, "{:?}", st.failing.first());
            assert!(st.failure_kinds.keys().all(|k| k.contains("[f32-")));
        } else {
            assert_eq!(st.failures, 0, "{}: {:?}", f.name(), st.failing.first());
        }
        println!(
            "{}: {} near-degenerate, {} discarded, worst ratio {:.3e}",
            f.name(),
            st.near_degenerate,
            st.discarded,
            st.worst_disagreement
        );
    }
}
