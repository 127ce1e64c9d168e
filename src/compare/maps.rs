//! Error maps and how they are shown: per-pixel scalar errors, the magma heat map, and
//! the files a failed comparison leaves for people. Scale conventions: `docs/compare.md`.

use crate::Image;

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
