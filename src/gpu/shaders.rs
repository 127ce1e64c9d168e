//! WGSL sources. WGSL has no `#include`: every pass is `common.wgsl` + its own file.

const COMMON: &str = include_str!("../../shaders/common.wgsl");
const PASS2: &str = include_str!("../../shaders/pass2_raster.wgsl");
const GATHER: &str = include_str!("../../shaders/gather_tets.wgsl");
/// Pass 1 is the table path's shader (`shaders/pass1_classify.wgsl`).
pub fn pass1_source() -> String {
    crate::table_path::pass1_source()
}

pub fn pass2_source() -> String {
    format!("{COMMON}\n{PASS2}")
}

pub fn gather_source() -> String {
    GATHER.to_string()
}

/// Every shader this module owns, for the naga validation test.
pub fn all_sources() -> Vec<(&'static str, String)> {
    vec![
        ("pass1", pass1_source()),
        ("pass2_raster", pass2_source()),
        ("gather_tets", gather_source()),
    ]
}
