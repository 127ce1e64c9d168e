//! WGSL sources. WGSL has no `#include`: every pass is `common.wgsl` + its own file.

const COMMON: &str = include_str!("../../shaders/common.wgsl");
const PASS2: &str = include_str!("../../shaders/pass2_raster.wgsl");
const CENTROID_KEYS: &str = include_str!("../../shaders/centroid_keys.wgsl");
const RADIX_SORT: &str = include_str!("../../shaders/radix_sort.wgsl");
/// Pass 1 is the table path's shader (`shaders/pass1_classify.wgsl`).
pub fn pass1_source() -> String {
    crate::table_path::pass1_source()
}

pub fn pass2_source() -> String {
    format!("{COMMON}\n{PASS2}")
}

/// The pass sources with files from `dir` (`common.wgsl`, `pass1_classify.wgsl`,
/// `pass2_raster.wgsl`) replacing the built-in ones where present: `ptkit check
/// --shaders DIR` regression-checks edited shaders without a rebuild.
#[derive(Clone, Debug)]
pub struct ShaderSet {
    pub pass1: String,
    pub pass2: String,
}

impl ShaderSet {
    pub fn built_in() -> ShaderSet {
        ShaderSet {
            pass1: pass1_source(),
            pass2: pass2_source(),
        }
    }

    pub fn from_dir(dir: &std::path::Path) -> anyhow::Result<ShaderSet> {
        let read = |name: &str, built_in: &str| -> anyhow::Result<String> {
            let path = dir.join(name);
            if path.exists() {
                std::fs::read_to_string(&path)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
            } else {
                Ok(built_in.to_string())
            }
        };
        if !dir.is_dir() {
            anyhow::bail!("{}: not a directory of WGSL shaders", dir.display());
        }
        let common = read("common.wgsl", COMMON)?;
        let pass1 = read(
            "pass1_classify.wgsl",
            include_str!("../../shaders/pass1_classify.wgsl"),
        )?;
        let pass2 = read("pass2_raster.wgsl", PASS2)?;
        let set = ShaderSet {
            pass1: format!("{common}\n{pass1}"),
            pass2: format!("{common}\n{pass2}"),
        };
        // Fail on a shader error here, with naga's message, not inside wgpu.
        for (name, src) in [
            ("pass1_classify.wgsl", &set.pass1),
            ("pass2_raster.wgsl", &set.pass2),
        ] {
            let module = naga::front::wgsl::parse_str(src).map_err(|e| {
                anyhow::anyhow!("{} ({name}): {}", dir.display(), e.emit_to_string(src))
            })?;
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .map_err(|e| {
                anyhow::anyhow!("{} ({name}): {}", dir.display(), e.emit_to_string(src))
            })?;
        }
        Ok(set)
    }
}

pub fn centroid_keys_source() -> String {
    CENTROID_KEYS.to_string()
}

pub fn radix_sort_source() -> String {
    RADIX_SORT.to_string()
}

/// Every shader this module owns, for the naga validation test.
pub fn all_sources() -> Vec<(&'static str, String)> {
    vec![
        ("pass1", pass1_source()),
        ("pass2_raster", pass2_source()),
        ("centroid_keys", centroid_keys_source()),
        ("radix_sort", radix_sort_source()),
    ]
}
