//! Error maps and how they are shown: per-pixel scalar errors, the magma heat map, and
//! the files a failed comparison leaves for people. Scale conventions: `docs/compare.md`.

use super::{difference_image, flip_error_map, CompareError, CompareOptions};
use crate::Image;
use serde::Serialize;

/// A per-pixel scalar error (max-abs over channels, FLIP, ...), row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorMap {
    pub width: u32,
    pub height: u32,
    pub values: Vec<f32>,
}

impl ErrorMap {
    /// Largest finite value (0 for an empty or all-zero map).
    pub fn max_finite(&self) -> f32 {
        self.values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f32::max)
    }
}

/// Per-pixel max over the four channels of a difference image: the error the threshold
/// counts and the heat map shows.
pub fn max_abs_map(difference: &Image) -> ErrorMap {
    ErrorMap {
        width: difference.width,
        height: difference.height,
        values: difference
            .pixels
            .iter()
            .map(|p| p.iter().copied().fold(0.0, f32::max))
            .collect(),
    }
}

/// The 256-entry magma colour map (NVlabs FLIP's, from `nv-flip`), RGB8.
pub fn magma() -> Vec<[u8; 3]> {
    nv_flip::magma_lut()
        .to_vec()
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect()
}

/// Heat map of a per-pixel error: error e maps to magma entry round(255·min(e/scale, 1));
/// exactly zero error is pure black, and anything at or above `scale` (including +∞ and
/// NaN) is the brightest entry. `scale` must be positive and finite; otherwise the map's
/// largest finite value is used (1 when that is 0).
pub fn heat_map(errors: &ErrorMap, scale: f32) -> image::RgbImage {
    let scale = effective_scale(errors, scale);
    let lut = magma();
    let mut out = image::RgbImage::new(errors.width, errors.height);
    for (px, &e) in out.pixels_mut().zip(&errors.values) {
        let rgb = if e == 0.0 {
            [0, 0, 0]
        } else {
            let t = if e.is_nan() {
                1.0
            } else {
                (e / scale).min(1.0)
            };
            lut[(t * 255.0).round() as usize]
        };
        *px = image::Rgb(rgb);
    }
    out
}

/// The scale [`heat_map`] uses for `requested`.
pub fn effective_scale(errors: &ErrorMap, requested: f32) -> f32 {
    if requested.is_finite() && requested > 0.0 {
        return requested;
    }
    let m = errors.max_finite();
    if m > 0.0 {
        m
    } else {
        1.0
    }
}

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
