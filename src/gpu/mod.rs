//! The wgpu pipeline (to be written).

/// No usable GPU adapter: the CLI maps this to exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("no GPU adapter found ({detail}). On Debian/Ubuntu without a GPU, install Mesa's software Vulkan driver: `apt-get install -y mesa-vulkan-drivers libvulkan1`")]
pub struct NoAdapter {
    pub detail: String,
}
