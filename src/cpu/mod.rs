//! CPU twins of the shaders, one file per shader and named after it (vello's `cpu/`
//! mirrors its `shader/` folder the same way): `pass1_classify.rs` ↔
//! `shaders/pass1_classify.wgsl`, same stages, function and field names, in f64.
//!
//! A twin is not the oracle: it follows the shader's method (the 81-row table, the
//! thick vertex), so the twin against the oracle measures the method and the shader
//! against the twin measures f32 (docs/classification.md). The layouts both sides share
//! are in `gpu::layout`, the WGSL sources in `gpu::shaders`; the twins depend on those
//! two wgpu-free leaves and on nothing else of `gpu`.

pub mod pass1_classify;
