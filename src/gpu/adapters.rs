//! Which adapter a run uses: `--adapter NAME` (every GPU command), the environment's
//! `WGPU_ADAPTER_NAME`, or wgpu's default; and the list `ptkit adapters` prints.
//!
//! SwiftShader, the second conformant Vulkan implementation on a Debian machine, ships
//! inside the `chromium` package with its ICD file outside the loader's search path.
//! A run that names it (or asks for every adapter) adds that file to the loader's
//! drivers through `VK_ADD_DRIVER_FILES`, unless the user has chosen the drivers
//! (`VK_ICD_FILENAMES`, `VK_DRIVER_FILES`). Without such a request nothing is added, so
//! the default adapter stays the one the loader alone finds.

use std::fmt;
use std::sync::Mutex;

/// SwiftShader's ICD file as Debian's `chromium` package installs it.
pub const SWIFTSHADER_ICD: &str = "/usr/lib/chromium/vk_swiftshader_icd.json";

/// The adapter name chosen by the command line, which wins over `WGPU_ADAPTER_NAME`.
static CHOSEN: Mutex<Option<String>> = Mutex::new(None);

/// Makes the loader see every Vulkan driver this machine has that it would not find
/// itself (SwiftShader's ICD), unless the user chose the drivers. Call before the
/// first GPU context: the loader reads the variable when an instance is made.
pub fn add_known_drivers() {
    let chosen = ["VK_ICD_FILENAMES", "VK_DRIVER_FILES"]
        .iter()
        .any(|v| std::env::var_os(v).is_some());
    if chosen || !std::path::Path::new(SWIFTSHADER_ICD).is_file() {
        return;
    }
    let mut files = std::env::var("VK_ADD_DRIVER_FILES").unwrap_or_default();
    if files.split(':').any(|f| f == SWIFTSHADER_ICD) {
        return;
    }
    if !files.is_empty() {
        files.push(':');
    }
    files.push_str(SWIFTSHADER_ICD);
    std::env::set_var("VK_ADD_DRIVER_FILES", files);
}

/// Chooses the adapter every later GPU context opens: a case-insensitive substring
/// of its name (`None`: back to `WGPU_ADAPTER_NAME` or wgpu's default). A name that
/// mentions SwiftShader also makes its driver visible (`add_known_drivers`).
pub fn choose(name: Option<&str>) {
    if name.is_some_and(|n| n.to_lowercase().contains("swiftshader")) {
        add_known_drivers();
    }
    *CHOSEN.lock().unwrap_or_else(|e| e.into_inner()) = name.map(str::to_owned);
}

/// The adapter name wanted: `--adapter`, else `WGPU_ADAPTER_NAME`.
pub fn wanted() -> Option<String> {
    CHOSEN
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clone()
        .or_else(|| std::env::var("WGPU_ADAPTER_NAME").ok())
}

/// The instance every context and listing uses: Vulkan, Metal, DX12 unless
/// `WGPU_BACKEND` says otherwise (the GL backend's probing is noisy on headless
/// machines and it is not what CI validates).
pub fn instance() -> wgpu::Instance {
    wgpu::Instance::new(
        wgpu::InstanceDescriptor {
            backends: wgpu::Backends::PRIMARY,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        }
        .with_env(),
    )
}

/// Every adapter the instance finds, in the loader's order, once per name (a driver
/// that both the loader and `VK_ADD_DRIVER_FILES` name is listed once).
pub fn enumerate() -> Vec<AdapterSummary> {
    let adapters = pollster::block_on(instance().enumerate_adapters(wgpu::Backends::all()));
    let mut out: Vec<AdapterSummary> = Vec::new();
    for a in adapters {
        let s = summary(&a.get_info());
        if !out
            .iter()
            .any(|o| o.name == s.name && o.backend == s.backend)
        {
            out.push(s);
        }
    }
    out
}

/// Which adapter produced a result. Every output that shows GPU numbers prints it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct AdapterSummary {
    pub name: String,
    pub backend: String,
    pub driver: String,
    pub driver_info: String,
    pub device_type: String,
}

impl fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({}, {}, driver {} {})",
            self.name, self.backend, self.device_type, self.driver, self.driver_info
        )
    }
}

pub(crate) fn summary(info: &wgpu::AdapterInfo) -> AdapterSummary {
    AdapterSummary {
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        driver: info.driver.clone(),
        driver_info: info.driver_info.clone(),
        device_type: format!("{:?}", info.device_type),
    }
}
