//! Image metrics between two renders: max-abs, RMSE, PSNR, pixels over a threshold and
//! FLIP, plus difference images and heat maps. Definitions: `docs/compare.md`.
//!
//! Every numeric metric is taken on the stored floats (linear, premultiplied RGBA) and
//! summed in f64; only FLIP looks at the displayed images (composited over a background,
//! sRGB 8-bit), because that is what it models. `ptkit check` and `ptkit report` build
//! on [`compare`]; `ptkit compare` prints it.

use crate::image_io::{display_rgb8, Background};
use crate::Image;
use serde::{Serialize, Serializer};

mod files;
mod maps;
pub use files::{write_error_maps, ErrorMapFiles, ErrorMapsError};
pub use maps::{effective_scale, heat_map, magma, max_abs_map, ErrorMap};

/// Channel names in storage order.
pub const CHANNELS: [&str; 4] = ["r", "g", "b", "a"];

/// How to compare.
#[derive(Clone, Debug, Serialize)]
pub struct CompareOptions {
    /// A pixel counts as "over" when its max-abs error over the four channels is
    /// strictly greater than this.
    #[serde(serialize_with = "json_f64_from_f32")]
    pub threshold: f32,
    /// What FLIP's displayed images are composited over.
    pub background: Background,
    /// Run FLIP (an image-sized C++ pass; skip it where only the float metrics matter).
    pub flip: bool,
    /// Viewing condition for FLIP; its default, 67, is a 0.7 m distance from a 24" 4K
    /// monitor (NVlabs/flip).
    pub pixels_per_degree: f32,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            // A tenth of an 8-bit step of linear intensity: far above f32 rounding of a
            // composite (~1e-7), far below what a PNG can show. Gates set their own.
            threshold: 0.1 / 255.0,
            background: Background::Black,
            flip: true,
            pixels_per_degree: nv_flip::DEFAULT_PIXELS_PER_DEGREE,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CompareError {
    #[error("image sizes differ: {}x{} vs {}x{}", a.0, a.1, b.0, b.1)]
    SizeMismatch { a: (u32, u32), b: (u32, u32) },
    #[error("image claims {width}x{height} but holds {pixels} pixels")]
    PixelCount {
        width: u32,
        height: u32,
        pixels: usize,
    },
    #[error("images are empty (0 pixels)")]
    Empty,
}

/// Max-abs and RMSE of one channel (or of all four together).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ChannelError {
    #[serde(serialize_with = "json_f64")]
    pub max_abs: f64,
    #[serde(serialize_with = "json_f64")]
    pub rmse: f64,
}

/// Per-channel values in storage order.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Rgba<T> {
    pub r: T,
    pub g: T,
    pub b: T,
    pub a: T,
}

impl<T: Copy> Rgba<T> {
    pub fn from_array(v: [T; 4]) -> Self {
        Rgba {
            r: v[0],
            g: v[1],
            b: v[2],
            a: v[3],
        }
    }
    pub fn to_array(self) -> [T; 4] {
        [self.r, self.g, self.b, self.a]
    }
}

/// The pixel with the largest max-abs error (first in row-major order on ties).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WorstPixel {
    pub x: u32,
    pub y: u32,
    /// Its max-abs error over the four channels.
    #[serde(serialize_with = "json_f64")]
    pub error: f64,
    #[serde(serialize_with = "json_f32x4")]
    pub a: [f32; 4],
    #[serde(serialize_with = "json_f32x4")]
    pub b: [f32; 4],
}

/// The float metrics, on linear premultiplied RGBA.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    pub width: u32,
    pub height: u32,
    pub per_channel: Rgba<ChannelError>,
    /// Over all four channels: max of the per-channel max-abs; RMSE over all 4·W·H samples.
    pub overall: ChannelError,
    /// 10·log10(1 / MSE_overall) in dB, peak 1.0. `None` when the images are identical
    /// (infinite PSNR); JSON writes it as `null`.
    #[serde(serialize_with = "json_opt_f64")]
    pub psnr_db: Option<f64>,
    pub worst: WorstPixel,
    /// Pixels whose max-abs error exceeds the threshold.
    pub over_threshold: usize,
    /// `over_threshold / (W·H)`.
    pub over_threshold_fraction: f64,
    #[serde(serialize_with = "json_f64_from_f32")]
    pub threshold: f32,
    /// Pixels where a sample differs and either is NaN or ±∞: their error counts as +∞.
    pub non_finite_pixels: usize,
}

/// FLIP (Andersson et al. 2020) between the displayed images.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlipMetrics {
    /// Mean of the per-pixel FLIP error (each in [0, 1]), summed in f64.
    pub mean: f64,
    /// Unweighted percentiles of the per-pixel error (nearest rank).
    pub p50: f64,
    pub p90: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
    pub background: Background,
    pub pixels_per_degree: f32,
}

/// Everything [`compare`] measures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    pub metrics: Metrics,
    /// `None` when FLIP was not asked for.
    pub flip: Option<FlipMetrics>,
}

fn check_pair(a: &Image, b: &Image) -> Result<(), CompareError> {
    for im in [a, b] {
        let n = im.width as usize * im.height as usize;
        if im.pixels.len() != n {
            return Err(CompareError::PixelCount {
                width: im.width,
                height: im.height,
                pixels: im.pixels.len(),
            });
        }
    }
    if (a.width, a.height) != (b.width, b.height) {
        return Err(CompareError::SizeMismatch {
            a: (a.width, a.height),
            b: (b.width, b.height),
        });
    }
    if a.pixels.is_empty() {
        return Err(CompareError::Empty);
    }
    Ok(())
}

/// |a − b| of one sample in f64; +∞ where they differ and either is not finite, so a
/// NaN never hides as a small or missing error.
fn sample_error(a: f32, b: f32) -> f64 {
    if a == b {
        return 0.0;
    }
    let d = (f64::from(a) - f64::from(b)).abs();
    if d.is_finite() {
        d
    } else {
        f64::INFINITY
    }
}

/// Compares `a` (reference) with `b` (test).
pub fn compare(a: &Image, b: &Image, options: &CompareOptions) -> Result<Comparison, CompareError> {
    check_pair(a, b)?;
    let n = a.pixels.len();
    let mut max_abs = [0f64; 4];
    let mut sum_sq = [0f64; 4];
    let mut worst: Option<(usize, f64)> = None;
    let mut over = 0usize;
    let mut non_finite = 0usize;
    for (i, (pa, pb)) in a.pixels.iter().zip(&b.pixels).enumerate() {
        let mut pixel_max = 0f64;
        for c in 0..4 {
            let e = sample_error(pa[c], pb[c]);
            max_abs[c] = max_abs[c].max(e);
            sum_sq[c] += e * e;
            pixel_max = pixel_max.max(e);
        }
        if pixel_max == f64::INFINITY {
            non_finite += 1;
        }
        if pixel_max > f64::from(options.threshold) {
            over += 1;
        }
        if worst.is_none_or(|(_, w)| pixel_max > w) {
            worst = Some((i, pixel_max));
        }
    }
    let rmse: [f64; 4] = std::array::from_fn(|c| (sum_sq[c] / n as f64).sqrt());
    let per_channel = Rgba::from_array(std::array::from_fn(|c| ChannelError {
        max_abs: max_abs[c],
        rmse: rmse[c],
    }));
    let mse_all = sum_sq.iter().sum::<f64>() / (4 * n) as f64;
    let overall = ChannelError {
        max_abs: max_abs.iter().copied().fold(0.0, f64::max),
        rmse: mse_all.sqrt(),
    };
    // Peak 1.0: linear premultiplied values of a physically blended image lie in [0, 1].
    let psnr_db = (mse_all > 0.0).then(|| -10.0 * mse_all.log10());
    let (wi, werr) = worst.unwrap_or((0, 0.0));
    let width = a.width;
    let worst = WorstPixel {
        x: (wi % width as usize) as u32,
        y: (wi / width as usize) as u32,
        error: werr,
        a: a.pixels[wi],
        b: b.pixels[wi],
    };
    let metrics = Metrics {
        width,
        height: a.height,
        per_channel,
        overall,
        psnr_db,
        worst,
        over_threshold: over,
        over_threshold_fraction: over as f64 / n as f64,
        threshold: options.threshold,
        non_finite_pixels: non_finite,
    };
    let flip = if options.flip {
        let map = flip_error_map(a, b, options.background, options.pixels_per_degree)?;
        Some(flip_metrics(&map, options))
    } else {
        None
    };
    Ok(Comparison { metrics, flip })
}

fn flip_metrics(map: &ErrorMap, options: &CompareOptions) -> FlipMetrics {
    let mut sorted: Vec<f32> = map.values.clone();
    sorted.sort_by(f32::total_cmp);
    // Nearest rank: the smallest value with at least p·n values at or below it.
    let pct = |p: f64| {
        let rank = (p * sorted.len() as f64).ceil() as usize;
        f64::from(sorted[rank.clamp(1, sorted.len()) - 1])
    };
    let mean = sorted.iter().map(|&v| f64::from(v)).sum::<f64>() / sorted.len() as f64;
    FlipMetrics {
        mean,
        p50: pct(0.50),
        p90: pct(0.90),
        p95: pct(0.95),
        p99: pct(0.99),
        max: f64::from(*sorted.last().unwrap_or(&0.0)),
        background: options.background,
        pixels_per_degree: options.pixels_per_degree,
    }
}

/// Per-pixel FLIP error of the displayed images ([`display_rgb8`] over `background`);
/// `a` is FLIP's reference. Each value lies in [0, 1].
pub fn flip_error_map(
    a: &Image,
    b: &Image,
    background: Background,
    pixels_per_degree: f32,
) -> Result<ErrorMap, CompareError> {
    check_pair(a, b)?;
    let to_flip = |im: &Image| {
        let rgb = display_rgb8(im, background);
        nv_flip::FlipImageRgb8::with_data(im.width, im.height, rgb.as_raw())
    };
    let map = nv_flip::flip(to_flip(a), to_flip(b), pixels_per_degree);
    Ok(ErrorMap {
        width: a.width,
        height: a.height,
        values: map.to_vec(),
    })
}

/// |a − b| per channel, as an image (write it as EXR to keep the exact values). A NaN
/// or infinite difference is stored as +∞.
pub fn difference_image(a: &Image, b: &Image) -> Result<Image, CompareError> {
    check_pair(a, b)?;
    let pixels = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(pa, pb)| std::array::from_fn(|c| sample_error(pa[c], pb[c]) as f32))
        .collect();
    Ok(Image {
        width: a.width,
        height: a.height,
        pixels,
    })
}

// JSON has no infinity or NaN: non-finite numbers are written as the strings "inf",
// "-inf" and "nan" rather than serde_json's silent `null`.
fn json_f64<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else if v.is_nan() {
        s.serialize_str("nan")
    } else if *v > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

fn json_f64_from_f32<S: Serializer>(v: &f32, s: S) -> Result<S::Ok, S::Error> {
    json_f64(&f64::from(*v), s)
}

fn json_opt_f64<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => json_f64(v, s),
        None => s.serialize_none(),
    }
}

fn json_f32x4<S: Serializer>(v: &[f32; 4], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeTuple;
    let mut t = s.serialize_tuple(4)?;
    for x in v {
        t.serialize_element(&JsonF64(f64::from(*x)))?;
    }
    t.end()
}

struct JsonF64(f64);
impl Serialize for JsonF64 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        json_f64(&self.0, s)
    }
}
