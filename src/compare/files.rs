//! The files a failed comparison leaves for people: the difference image and the error
//! maps as heat maps (`docs/compare.md`).

use super::maps::{effective_scale, heat_map, max_abs_map};
use super::{difference_image, flip_error_map, CompareError, CompareOptions};
use crate::Image;
use serde::Serialize;

/// Files [`write_error_maps`] wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ErrorMapFiles {
    /// `<stem>_a.exr`, `<stem>_b.exr`: the two images, exact.
    pub a: std::path::PathBuf,
    pub b: std::path::PathBuf,
    /// `<stem>_diff.exr`: [`difference_image`].
    pub diff: std::path::PathBuf,
    /// `<stem>_heat.png`: [`heat_map`] of [`max_abs_map`] at `heat_scale`.
    pub heat: std::path::PathBuf,
    pub heat_scale: f32,
    /// `<stem>_flip.png`: [`flip_error_map`] through magma, scale 1 (only if options.flip).
    pub flip: Option<std::path::PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum ErrorMapsError {
    #[error(transparent)]
    Compare(#[from] CompareError),
    #[error(transparent)]
    Io(#[from] crate::image_io::ImageIoError),
}

/// Writes what a person needs to see a failed comparison: both images, the difference
/// EXR, the heat map and (if `options.flip`) the FLIP map, as `<stem>_*.{exr,png}` next
/// to `stem`. Everything is computed before anything is written. `heat_scale` as in
/// [`heat_map`] (≤ 0: the largest error).
pub fn write_error_maps(
    stem: &std::path::Path,
    a: &Image,
    b: &Image,
    options: &CompareOptions,
    heat_scale: f32,
) -> Result<ErrorMapFiles, ErrorMapsError> {
    use crate::image_io::{save_rgb8_png, write_exr};
    let diff = difference_image(a, b)?;
    let map = max_abs_map(&diff);
    let heat_scale = effective_scale(&map, heat_scale);
    let heat = heat_map(&map, heat_scale);
    let flip = if options.flip {
        let f = flip_error_map(a, b, options.background, options.pixels_per_degree)?;
        Some(heat_map(&f, 1.0))
    } else {
        None
    };
    let named = |suffix: &str| {
        let mut name = stem.file_name().unwrap_or_default().to_os_string();
        name.push(suffix);
        stem.with_file_name(name)
    };
    let files = ErrorMapFiles {
        a: named("_a.exr"),
        b: named("_b.exr"),
        diff: named("_diff.exr"),
        heat: named("_heat.png"),
        heat_scale,
        flip: flip.as_ref().map(|_| named("_flip.png")),
    };
    write_exr(&files.a, a)?;
    write_exr(&files.b, b)?;
    write_exr(&files.diff, &diff)?;
    save_rgb8_png(&files.heat, &heat)?;
    if let (Some(path), Some(img)) = (&files.flip, &flip) {
        save_rgb8_png(path, img)?;
    }
    Ok(files)
}
