//! Image files: OpenEXR for the exact floats, PNG for people (DESIGN.md "Image").
//!
//! An [`Image`] is linear, premultiplied RGBA f32 with row 0 at the top. EXR files hold
//! exactly those floats (RGBA, f32 samples, lossless compression), so an EXR round trip is
//! bit-exact, NaN payloads included. PNG files are *displayed* images: the premultiplied
//! colour is composited over a stated [`Background`], clamped to [0, 1], sRGB-encoded and
//! rounded to 8 bits. That is lossy (alpha is flattened, values quantised); reading a PNG
//! back decodes sRGB to linear, takes alpha as stored and premultiplies it in, which
//! recovers the composite to within half an 8-bit sRGB step, never the original image.
//! See `docs/compare.md`.

use crate::Image;
use std::path::{Path, PathBuf};

/// What a PNG (or FLIP, which sees displayed images) shows behind the volume.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Background {
    /// Linear 0: the transparent-black background of the render, shown as is.
    #[default]
    Black,
    /// Linear 1.
    White,
    /// 8×8-pixel squares of linear 0.2 and 0.5, starting with 0.2 at (0, 0): shows where
    /// alpha is low whatever the colour.
    Checker,
}

/// Side of one checker square in pixels.
pub const CHECKER_SIZE: u32 = 8;
/// Linear grey of the checker squares: (x/8 + y/8) even, odd.
pub const CHECKER_LEVELS: [f32; 2] = [0.2, 0.5];

impl Background {
    /// Linear grey level behind pixel (x, y).
    pub fn level(self, x: u32, y: u32) -> f32 {
        match self {
            Background::Black => 0.0,
            Background::White => 1.0,
            Background::Checker => {
                CHECKER_LEVELS[((x / CHECKER_SIZE + y / CHECKER_SIZE) % 2) as usize]
            }
        }
    }
}

/// The file formats ptkit reads and writes images in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ImageFormat {
    Exr,
    Png,
}

impl ImageFormat {
    /// From the file extension (case-insensitive).
    pub fn from_path(path: &Path) -> Option<ImageFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "exr" => Some(ImageFormat::Exr),
            "png" => Some(ImageFormat::Png),
            _ => None,
        }
    }
}

/// An image read from a file, with what the file held.
#[derive(Clone, Debug)]
pub struct LoadedImage {
    pub image: Image,
    pub format: ImageFormat,
    /// Channels the file stored: 4 for RGBA, 3 for RGB (alpha then reads as 1),
    /// 2 for grey + alpha, 1 for grey.
    pub channels: u8,
}

#[derive(Debug, thiserror::Error)]
pub enum ImageIoError {
    #[error("{}: unknown image format (expected a .exr or .png file name)", path.display())]
    UnknownFormat { path: PathBuf },
    #[error("{}: {source}", path.display())]
    Exr {
        path: PathBuf,
        #[source]
        source: exr::error::Error,
    },
    #[error("{}: {source}", path.display())]
    Png {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
    #[error("{}: EXR has no usable colour channels: expected R, G, B (and optionally A) or Y, found [{found}]", path.display())]
    ExrChannels { path: PathBuf, found: String },
    #[error("{}: image size {width}x{height} is impossible (empty or too large)", path.display())]
    BadSize {
        path: PathBuf,
        width: usize,
        height: usize,
    },
    #[error("image has {pixels} pixels but claims to be {width}x{height}")]
    PixelCount {
        width: u32,
        height: u32,
        pixels: usize,
    },
}

fn check_pixel_count(image: &Image) -> Result<(), ImageIoError> {
    let expected = image.width as usize * image.height as usize;
    if image.pixels.len() != expected {
        return Err(ImageIoError::PixelCount {
            width: image.width,
            height: image.height,
            pixels: image.pixels.len(),
        });
    }
    Ok(())
}

/// Writes the exact floats as an RGBA f32 EXR.
pub fn write_exr(path: &Path, image: &Image) -> Result<(), ImageIoError> {
    check_pixel_count(image)?;
    let w = image.width as usize;
    exr::prelude::write_rgba_file(path, w, image.height as usize, |x, y| {
        let p = image.pixels[y * w + x];
        (p[0], p[1], p[2], p[3])
    })
    .map_err(|source| ImageIoError::Exr {
        path: path.to_owned(),
        source,
    })
}

/// Reads the first layer of an EXR. f16 and u32 samples are widened to f32; a file
/// without A reads as opaque (alpha 1), a grey (Y) file as R = G = B = Y.
pub fn read_exr(path: &Path) -> Result<LoadedImage, ImageIoError> {
    let exr_err = |source| ImageIoError::Exr {
        path: path.to_owned(),
        source,
    };
    let file = exr::prelude::read_first_flat_layer_from_file(path).map_err(exr_err)?;
    let layer = &file.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let n = w * h;
    if n == 0 || u32::try_from(w).is_err() || u32::try_from(h).is_err() {
        return Err(ImageIoError::BadSize {
            path: path.to_owned(),
            width: w,
            height: h,
        });
    }
    let find = |name: &str| {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.eq(name))
            .map(|c| widen(&c.sample_data))
    };
    let (r, g, b, a) = (find("R"), find("G"), find("B"), find("A"));
    let (colour, colour_channels): ([Vec<f32>; 3], u8) = match (r, g, b) {
        (Some(r), Some(g), Some(b)) => ([r, g, b], 3),
        _ => match find("Y") {
            Some(y) => ([y.clone(), y.clone(), y], 1),
            None => {
                let found: Vec<String> = layer
                    .channel_data
                    .list
                    .iter()
                    .map(|c| c.name.to_string())
                    .collect();
                return Err(ImageIoError::ExrChannels {
                    path: path.to_owned(),
                    found: found.join(", "),
                });
            }
        },
    };
    let channels = colour_channels + u8::from(a.is_some());
    let pixels = (0..n)
        .map(|i| {
            [
                colour[0][i],
                colour[1][i],
                colour[2][i],
                a.as_ref().map_or(1.0, |a| a[i]),
            ]
        })
        .collect();
    Ok(LoadedImage {
        image: Image {
            width: w as u32,
            height: h as u32,
            pixels,
        },
        format: ImageFormat::Exr,
        channels,
    })
}

fn widen(samples: &exr::image::FlatSamples) -> Vec<f32> {
    use exr::image::FlatSamples;
    match samples {
        FlatSamples::F16(v) => v.iter().map(|s| s.to_f32()).collect(),
        FlatSamples::F32(v) => v.clone(),
        // u32 channels (object ids) have no colour meaning; widen them as numbers.
        FlatSamples::U32(v) => v.iter().map(|&s| s as f32).collect(),
    }
}

/// The sRGB transfer function (IEC 61966-2-1), linear [0, 1] → encoded [0, 1].
pub fn srgb_encode(linear: f32) -> f32 {
    // In f64 so that the end points map exactly (1.055 − 0.055 is not 1 in f32).
    let c = f64::from(linear.clamp(0.0, 1.0));
    let e = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    e as f32
}

/// Inverse of [`srgb_encode`].
pub fn srgb_decode(encoded: f32) -> f32 {
    let e = f64::from(encoded.clamp(0.0, 1.0));
    let c = if e <= 0.040_45 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    };
    c as f32
}

/// The displayed image: premultiplied colour over the background,
/// C + (1 − α)·background, clamped and sRGB-encoded to 8 bits per channel (RGB, row 0
/// at the top). Non-finite samples display as 0 (black) so they stay visible on white.
pub fn display_rgb8(image: &Image, background: Background) -> image::RgbImage {
    let mut out = image::RgbImage::new(image.width, image.height);
    for (x, y, px) in out.enumerate_pixels_mut() {
        let p = image.get(x, y);
        let bg = background.level(x, y);
        let alpha = if p[3].is_finite() { p[3] } else { 1.0 };
        let mut rgb = [0u8; 3];
        for c in 0..3 {
            let v = p[c] + (1.0 - alpha) * bg;
            let v = if v.is_finite() { v } else { 0.0 };
            rgb[c] = to_u8(srgb_encode(v));
        }
        *px = image::Rgb(rgb);
    }
    out
}

fn to_u8(encoded: f32) -> u8 {
    (encoded.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Writes the displayed image (see [`display_rgb8`]) as an 8-bit RGB PNG. Lossy.
pub fn write_png(path: &Path, image: &Image, background: Background) -> Result<(), ImageIoError> {
    check_pixel_count(image)?;
    save_rgb8_png(path, &display_rgb8(image, background))
}

/// Writes an 8-bit RGB image (a heat map, a FLIP error map) as PNG.
pub fn save_rgb8_png(path: &Path, rgb: &image::RgbImage) -> Result<(), ImageIoError> {
    rgb.save_with_format(path, image::ImageFormat::Png)
        .map_err(|source| ImageIoError::Png {
            path: path.to_owned(),
            source,
        })
}

/// Reads a PNG (8 or 16 bit, grey or colour, with or without alpha) as linear
/// premultiplied RGBA: colour is sRGB-decoded, alpha taken as stored (PNG alpha is
/// straight, so the decoded colour is multiplied by it).
pub fn read_png(path: &Path) -> Result<LoadedImage, ImageIoError> {
    let png_err = |source| ImageIoError::Png {
        path: path.to_owned(),
        source,
    };
    let decoded = image::ImageReader::open(path)
        .map_err(|e| png_err(image::ImageError::IoError(e)))?
        .with_guessed_format()
        .map_err(|e| png_err(image::ImageError::IoError(e)))?
        .decode()
        .map_err(png_err)?;
    let channels = decoded.color().channel_count();
    let (w, h) = (decoded.width(), decoded.height());
    // to_rgba32f only rescales the stored integers to [0, 1]; the sRGB decode is ours.
    let rgba = decoded.to_rgba32f();
    let pixels = rgba
        .pixels()
        .map(|p| {
            let a = p[3];
            [
                srgb_decode(p[0]) * a,
                srgb_decode(p[1]) * a,
                srgb_decode(p[2]) * a,
                a,
            ]
        })
        .collect();
    Ok(LoadedImage {
        image: Image {
            width: w,
            height: h,
            pixels,
        },
        format: ImageFormat::Png,
        channels,
    })
}

/// Reads an EXR or PNG, chosen by the file extension.
pub fn read_image(path: &Path) -> Result<LoadedImage, ImageIoError> {
    match ImageFormat::from_path(path) {
        Some(ImageFormat::Exr) => read_exr(path),
        Some(ImageFormat::Png) => read_png(path),
        None => Err(ImageIoError::UnknownFormat {
            path: path.to_owned(),
        }),
    }
}
