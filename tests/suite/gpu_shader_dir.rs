//! `GpuContext::with_shader_dir`: files present replace the built-in shaders, a broken
//! one is a naga error naming the file, one that does not fit the pipelines is an error
//! (not a wgpu panic), a missing folder is an error.

use ptkit::gpu::GpuContext;

#[test]
fn shader_dir_overrides_and_validates() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return;
    }
    let dir = std::env::temp_dir().join(format!("ptkit-shaders-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Empty folder: every shader built in.
    let ctx = GpuContext::with_shader_dir(&dir).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ctx.shaders().pass2, ptkit::gpu::shaders::pass2_source());
    // A replacement pass 2 that does not compile.
    std::fs::write(dir.join("pass2_raster.wgsl"), "fn broken( {").unwrap();
    let err = GpuContext::with_shader_dir(&dir)
        .err()
        .expect("broken shader accepted")
        .to_string();
    assert!(err.contains("pass2_raster.wgsl"), "{err}");
    // A valid replacement is used as given.
    let src =
        include_str!("../../shaders/pass2_raster.wgsl").replace("0.5 * (f.rgb + b.rgb)", "f.rgb");
    std::fs::write(dir.join("pass2_raster.wgsl"), &src).unwrap();
    let ctx = GpuContext::with_shader_dir(&dir).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        ctx.shaders().pass2.contains("* alpha, alpha);") && ctx.shaders().pass2.ends_with(&src)
    );
    // Valid WGSL that does not fit ptkit's pipelines is an error, not a wgpu panic: its
    // parameters in a uniform buffer (the bind group layout says storage), or its method
    // a plain constant (the pipelines set it as an override).
    let built_in = include_str!("../../shaders/pass2_raster.wgsl");
    for (from, to) in [
        ("var<storage, read> params", "var<uniform> params"),
        ("override METHOD: u32", "const METHOD: u32"),
    ] {
        assert!(built_in.contains(from));
        std::fs::write(dir.join("pass2_raster.wgsl"), built_in.replace(from, to)).unwrap();
        let err = GpuContext::with_shader_dir(&dir)
            .err()
            .unwrap_or_else(|| panic!("shader with `{to}` accepted"))
            .to_string();
        assert!(err.contains("do not fit ptkit's pipelines"), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(GpuContext::with_shader_dir(&dir).is_err());
}
