//! Thumbnails of the report's images (the full-size PNGs stay in `img/`).

use crate::report::error::{ReportError, Result};
use std::path::Path;

/// Side of the images shown in the report (the full-size PNGs stay in `img/`).
pub const THUMB_SIDE: u32 = 128;

/// Writes `thumbs/NAME` for `img/NAME`: at most [`THUMB_SIDE`] per side, by block
/// averages for an image and by the brightest pixel of each block for a heat map (so
/// a one-pixel error stays visible). Returns its path relative to `out`.
pub(super) fn thumb(out: &Path, rel: &str, heat: bool) -> Result<String> {
    let name = Path::new(rel)
        .file_name()
        .ok_or_else(|| ReportError::Plan(format!("{rel}: no file name")))?;
    let dst_rel = format!("thumbs/{}", name.to_string_lossy());
    let src = image::open(out.join(rel))
        .map_err(|cause| ReportError::Decode {
            path: out.join(rel),
            cause,
        })?
        .to_rgb8();
    let f = src.width().max(src.height()).div_ceil(THUMB_SIDE).max(1);
    let (w, h) = (src.width().div_ceil(f), src.height().div_ceil(f));
    let mut dst = image::RgbImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u32; 3];
            let mut n = 0u32;
            let mut best = [0u8; 3];
            for yy in y * f..((y + 1) * f).min(src.height()) {
                for xx in x * f..((x + 1) * f).min(src.width()) {
                    let p = src.get_pixel(xx, yy).0;
                    for c in 0..3 {
                        sum[c] += p[c] as u32;
                    }
                    n += 1;
                    let lum = |q: [u8; 3]| q.iter().map(|&v| v as u32).sum::<u32>();
                    if lum(p) > lum(best) {
                        best = p;
                    }
                }
            }
            let px = if heat {
                best
            } else {
                let n = n.max(1);
                [
                    ((sum[0] + n / 2) / n) as u8,
                    ((sum[1] + n / 2) / n) as u8,
                    ((sum[2] + n / 2) / n) as u8,
                ]
            };
            dst.put_pixel(x, y, image::Rgb(px));
        }
    }
    std::fs::create_dir_all(out.join("thumbs"))
        .map_err(ReportError::file(&out.join("thumbs"), "cannot create"))?;
    crate::image_io::save_rgb8_png(&out.join(&dst_rel), &dst)?;
    Ok(dst_rel)
}
