//! An adapter name that matches nothing is a `NoAdapter` error with the install hint.
//! Own test binary: it sets WGPU_ADAPTER_NAME for the whole process.

#[test]
fn unmatched_adapter_name_is_no_adapter() {
    // As `ptkit`'s main does, so the probe prints no false "error:" line.
    ptkit::gpu::headless::quiet_wayland_probe();
    std::env::set_var("WGPU_ADAPTER_NAME", "no-such-adapter-ptkit-test");
    match ptkit::gpu::GpuContext::new() {
        Ok(ctx) => panic!("got adapter {}", ctx.adapter),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains("no-such-adapter-ptkit-test"), "{msg}");
            assert!(msg.contains("mesa-vulkan-drivers"), "{msg}");
        }
    }
}
