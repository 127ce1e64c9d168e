//! Every WGSL source ptkit builds, included here and nowhere else. WGSL has no
//! `#include`: every pass is `common.wgsl` + its own file. naga parses and validates
//! them (at `--shaders DIR` load time, and in the tests below, so a machine with no GPU
//! still fails on a shader error); `gpu::layout` checks the Rust twins against them.

use super::GpuError;

const COMMON: &str = include_str!("../../shaders/common.wgsl");
const PASS2: &str = include_str!("../../shaders/pass2_raster.wgsl");
const CENTROID_KEYS: &str = include_str!("../../shaders/centroid_keys.wgsl");
const RADIX_SORT: &str = include_str!("../../shaders/radix_sort.wgsl");
const COMPACT: &str = include_str!("../../shaders/pass2_compact.wgsl");
const PASS1: &str = include_str!("../../shaders/pass1_classify.wgsl");
/// Not in [`FILES`]: the probe measures the rasterizer, not ptkit's arithmetic, so
/// `--shaders DIR` and `ptkit mutants` leave it alone.
const COVERAGE_PROBE: &str = include_str!("../../shaders/coverage_probe.wgsl");
/// Not in [`FILES`] either: `ptkit bench --floor`'s stand-in for pass 2's shading.
const FLOOR: &str = include_str!("../../shaders/pass2_floor.wgsl");
/// WGSL of pass 1: `shaders/common.wgsl` followed by `shaders/pass1_classify.wgsl` (the
/// shader `cpu::pass1_classify` mirrors).
pub fn pass1_source() -> String {
    format!("{COMMON}\n{PASS1}")
}

pub fn pass2_source() -> String {
    format!("{COMMON}\n{PASS2}")
}

/// The file names of every shader ptkit builds, as `--shaders DIR` reads them.
pub const FILES: [&str; 6] = [
    "common.wgsl",
    "pass1_classify.wgsl",
    "pass2_raster.wgsl",
    "pass2_compact.wgsl",
    "centroid_keys.wgsl",
    "radix_sort.wgsl",
];

/// The built-in text of shader file `name` (one of [`FILES`]).
pub fn built_in_file(name: &str) -> Option<&'static str> {
    Some(match name {
        "common.wgsl" => COMMON,
        "pass1_classify.wgsl" => PASS1,
        "pass2_raster.wgsl" => PASS2,
        "pass2_compact.wgsl" => COMPACT,
        "centroid_keys.wgsl" => CENTROID_KEYS,
        "radix_sort.wgsl" => RADIX_SORT,
        _ => return None,
    })
}

/// Every shader ptkit builds, with files from `dir` replacing the built-in ones where
/// present: `ptkit check --shaders DIR` (and `ptkit mutants`) regression-check edited
/// shaders without a rebuild.
#[derive(Clone, Debug)]
pub struct ShaderSet {
    /// common.wgsl + pass1_classify.wgsl.
    pub pass1: String,
    /// common.wgsl + pass2_raster.wgsl.
    pub pass2: String,
    /// pass2_compact.wgsl alone: the compaction is built from `pass2` + this.
    pub compact: String,
    pub centroid_keys: String,
    pub radix_sort: String,
}

impl ShaderSet {
    pub fn built_in() -> ShaderSet {
        ShaderSet::from_files(|name| Ok(built_in_file(name).expect("known file").to_string()))
            .expect("built-in shaders")
    }

    fn from_files(read: impl Fn(&str) -> super::Result<String>) -> super::Result<ShaderSet> {
        let common = read("common.wgsl")?;
        Ok(ShaderSet {
            pass1: format!("{common}\n{}", read("pass1_classify.wgsl")?),
            pass2: format!("{common}\n{}", read("pass2_raster.wgsl")?),
            compact: read("pass2_compact.wgsl")?,
            centroid_keys: read("centroid_keys.wgsl")?,
            radix_sort: read("radix_sort.wgsl")?,
        })
    }

    /// The composed module sources, by name, as the pipelines compile them.
    pub fn modules(&self) -> Vec<(&'static str, String)> {
        vec![
            ("pass1_classify.wgsl", self.pass1.clone()),
            ("pass2_raster.wgsl", self.pass2.clone()),
            (
                "pass2_compact.wgsl",
                format!("{}\n{}", self.pass2, self.compact),
            ),
            ("centroid_keys.wgsl", self.centroid_keys.clone()),
            ("radix_sort.wgsl", self.radix_sort.clone()),
        ]
    }

    /// Parses and validates every module with naga; the error names the file and
    /// carries naga's message.
    pub fn validate(&self) -> Result<(), String> {
        for (name, src) in self.modules() {
            validate_wgsl(&src).map_err(|e| format!("{name}: {e}"))?;
        }
        Ok(())
    }

    pub fn from_dir(dir: &std::path::Path) -> super::Result<ShaderSet> {
        if !dir.is_dir() {
            return Err(GpuError::NotAShaderDir {
                dir: dir.to_path_buf(),
            });
        }
        let set = ShaderSet::from_files(|name| {
            let path = dir.join(name);
            if path.exists() {
                std::fs::read_to_string(&path).map_err(|cause| GpuError::ShaderRead { path, cause })
            } else {
                Ok(built_in_file(name).expect("known file").to_string())
            }
        })?;
        // Fail on a shader error here, with naga's message, not inside wgpu.
        set.validate().map_err(|message| GpuError::ShaderInvalid {
            dir: dir.to_path_buf(),
            message,
        })?;
        Ok(set)
    }
}

/// naga's WGSL front end and validator (all capabilities: the adapter decides those).
pub fn validate_wgsl(src: &str) -> Result<(), String> {
    module(src).map(|_| ())
}

/// The validated naga module of `src`, or naga's message (the reflection tests read
/// layouts, constants and entry points from it).
pub fn module(src: &str) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(src).map_err(|e| e.emit_to_string(src))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(src))?;
    Ok(module)
}

pub fn centroid_keys_source() -> String {
    CENTROID_KEYS.to_string()
}

pub fn radix_sort_source() -> String {
    RADIX_SORT.to_string()
}

/// `gpu::coverage_probe`'s shader.
pub fn coverage_probe_source() -> String {
    COVERAGE_PROBE.to_string()
}

/// `gpu::floor`'s entry points, composed after pass 2's module (whose fan positions
/// they draw).
pub fn floor_source(pass2: &str) -> String {
    format!("{pass2}\n{FLOOR}")
}

/// Every shader this module owns, for the naga validation test.
pub fn all_sources() -> Vec<(&'static str, String)> {
    let mut all = ShaderSet::built_in().modules();
    all.push(("coverage_probe.wgsl", coverage_probe_source()));
    all.push((
        "pass2_floor.wgsl",
        floor_source(&ShaderSet::built_in().pass2),
    ));
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shader_parses_and_validates() {
        for (what, src) in all_sources() {
            if let Err(e) = module(&src) {
                panic!("{what}: {e}");
            }
        }
    }

    /// The GPU sort runs where a hardware adapter is, so it stays inside WebGPU's
    /// default limits (workgroup memory, storage bindings, invocations per workgroup).
    #[test]
    fn sort_shaders_fit_webgpu_default_limits() {
        let defaults = wgpu::Limits::default();
        for src in [centroid_keys_source(), radix_sort_source()] {
            let module = module(&src).expect("valid");
            let mut layouter = naga::proc::Layouter::default();
            layouter.update(module.to_ctx()).expect("layout");
            let shared: u32 = module
                .global_variables
                .iter()
                .filter(|(_, g)| g.space == naga::AddressSpace::WorkGroup)
                .map(|(_, g)| layouter[g.ty].size)
                .sum();
            assert!(
                shared <= defaults.max_compute_workgroup_storage_size,
                "{shared} B"
            );
            let storage = module
                .global_variables
                .iter()
                .filter(|(_, g)| matches!(g.space, naga::AddressSpace::Storage { .. }))
                .count() as u32;
            assert!(storage <= defaults.max_storage_buffers_per_shader_stage);
            for e in &module.entry_points {
                let n: u32 = e.workgroup_size.iter().product();
                assert!(
                    n <= defaults.max_compute_invocations_per_workgroup,
                    "{}",
                    e.name
                );
            }
        }
    }
}
