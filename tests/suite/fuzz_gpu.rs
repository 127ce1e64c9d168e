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
        // Scales included: in the mesh frame no case of 10^-30..10^30 is beyond f32
        // (docs/fuzz.md "GPU").
        assert_eq!(st.failures, 0, "{}: {:?}", f.name(), st.failing.first());
        println!(
            "{}: {} near-degenerate, {} discarded, worst ratio {:.3e}",
            f.name(),
            st.near_degenerate,
            st.discarded,
            st.worst_disagreement
        );
    }
}

/// The GPU reproducers (`fixtures/fuzz/gpu/`): `scales` cases whose squared lengths
/// overflowed or underflowed f32 in world units, before the mesh frame
/// (`ptkit::frame`). Each must now pass every GPU check on its own mesh.
#[test]
fn gpu_reproducers_pass() {
    use ptkit::fuzz::gpu::replay_gpu;
    let Some(ctx) = crate::gpu_support::gpu() else {
        return;
    };
    crate::fuzz_fixtures::every_reproducer_passes("fuzz/gpu", |f, r| {
        replay_gpu(&ctx, &r.case).unwrap_or_else(|e| panic!("{}: {e:#}", f.display()))
    });
}
