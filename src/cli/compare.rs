//! `ptkit compare A B`: measures the difference between two images (see
//! `docs/compare.md`). It measures, it does not gate: exit 0 unless `--fail-above` is
//! given and exceeded.

use crate::compare::{
    compare, difference_image, effective_scale, flip_error_map, heat_map, max_abs_map,
    CompareOptions, Comparison, ErrorMap, CHANNELS,
};
use crate::image_io::{read_image, save_rgb8_png, write_exr, Background, LoadedImage};
use anyhow::{bail, Context};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Reference image (.exr, or .png where that is all there is).
    pub a: PathBuf,
    /// Test image, same size and channels as A.
    pub b: PathBuf,
    /// Count pixels whose max-abs error over R, G, B, A exceeds this (linear units).
    #[arg(long, default_value_t = CompareOptions::default().threshold)]
    pub threshold: f32,
    /// Background the displayed images (FLIP) are composited over.
    #[arg(long, value_enum, default_value_t = Background::Black)]
    pub background: Background,
    /// Write |A − B| per channel as an RGBA f32 EXR.
    #[arg(long, value_name = "OUT.exr")]
    pub diff: Option<PathBuf>,
    /// Write a heat map (magma) of the per-pixel max-abs error as PNG.
    #[arg(long, value_name = "OUT.png")]
    pub heat: Option<PathBuf>,
    /// Error shown at full brightness in the heat map; default: the largest error.
    #[arg(long, value_name = "E")]
    pub heat_scale: Option<f32>,
    /// Write FLIP's per-pixel error (magma, 0 to 1) as PNG.
    #[arg(long, value_name = "OUT.png")]
    pub flip_map: Option<PathBuf>,
    /// Skip FLIP.
    #[arg(long)]
    pub no_flip: bool,
    /// Print one JSON document instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Exit 1 when the overall max-abs error exceeds T.
    #[arg(long, value_name = "T")]
    pub fail_above: Option<f64>,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    a: InputInfo<'a>,
    b: InputInfo<'a>,
    options: &'a CompareOptions,
    #[serde(flatten)]
    comparison: &'a Comparison,
    /// Heat-map scale actually used, when a heat map was written.
    heat_scale: Option<f32>,
    fail_above: Option<f64>,
    failed: bool,
}

#[derive(serde::Serialize)]
struct InputInfo<'a> {
    path: &'a Path,
    format: crate::image_io::ImageFormat,
    channels: u8,
}

fn load(path: &Path) -> anyhow::Result<LoadedImage> {
    Ok(read_image(path)?)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(args.threshold.is_finite() && args.threshold >= 0.0) {
        bail!(
            "--threshold must be a finite number >= 0, got {}",
            args.threshold
        );
    }
    if let Some(s) = args.heat_scale {
        if !(s.is_finite() && s > 0.0) {
            bail!("--heat-scale must be a finite number > 0, got {s}");
        }
    }
    if let Some(t) = args.fail_above {
        if !(t.is_finite() && t >= 0.0) {
            bail!("--fail-above must be a finite number >= 0, got {t}");
        }
    }
    let a = load(&args.a)?;
    let b = load(&args.b)?;
    if a.channels != b.channels {
        bail!(
            "channel counts differ: {} has {} channels, {} has {}",
            args.a.display(),
            a.channels,
            args.b.display(),
            b.channels
        );
    }
    let options = CompareOptions {
        threshold: args.threshold,
        background: args.background,
        flip: !args.no_flip,
        ..CompareOptions::default()
    };
    let comparison = compare(&a.image, &b.image, &options)
        .with_context(|| format!("comparing {} with {}", args.a.display(), args.b.display()))?;

    // Everything is computed before anything is written, so an error leaves no files.
    let diff = difference_image(&a.image, &b.image)?;
    let mut heat_scale = None;
    let heat = args.heat.as_ref().map(|_| {
        let map = max_abs_map(&diff);
        let scale = effective_scale(&map, args.heat_scale.unwrap_or(0.0));
        heat_scale = Some(scale);
        heat_map(&map, scale)
    });
    let flip_png = match &args.flip_map {
        Some(_) => {
            let map: ErrorMap = flip_error_map(
                &a.image,
                &b.image,
                options.background,
                options.pixels_per_degree,
            )?;
            Some(heat_map(&map, 1.0))
        }
        None => None,
    };
    if let Some(path) = &args.diff {
        write_exr(path, &diff)?;
    }
    if let (Some(path), Some(img)) = (&args.heat, &heat) {
        save_rgb8_png(path, img)?;
    }
    if let (Some(path), Some(img)) = (&args.flip_map, &flip_png) {
        save_rgb8_png(path, img)?;
    }

    let failed = args
        .fail_above
        .is_some_and(|t| comparison.metrics.overall.max_abs > t);
    if args.json {
        let report = Report {
            a: InputInfo {
                path: &args.a,
                format: a.format,
                channels: a.channels,
            },
            b: InputInfo {
                path: &args.b,
                format: b.format,
                channels: b.channels,
            },
            options: &options,
            comparison: &comparison,
            heat_scale,
            fail_above: args.fail_above,
            failed,
        };
        emit(&(serde_json::to_string_pretty(&report)? + "\n"))?;
    } else {
        emit(&table(&args, &comparison, heat_scale, failed)?)?;
    }
    Ok(if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn table(
    args: &Args,
    c: &Comparison,
    heat_scale: Option<f32>,
    failed: bool,
) -> Result<String, std::fmt::Error> {
    use std::fmt::Write;
    let mut out = String::new();
    let m = &c.metrics;
    writeln!(out, "A: {}", args.a.display())?;
    writeln!(out, "B: {}", args.b.display())?;
    writeln!(
        out,
        "{}x{} pixels, linear premultiplied RGBA",
        m.width, m.height
    )?;
    writeln!(out, "{:<8} {:>14} {:>14}", "channel", "max-abs", "RMSE")?;
    for (name, e) in CHANNELS.iter().zip(m.per_channel.to_array()) {
        writeln!(out, "{:<8} {:>14.6e} {:>14.6e}", name, e.max_abs, e.rmse)?;
    }
    writeln!(
        out,
        "{:<8} {:>14.6e} {:>14.6e}",
        "overall", m.overall.max_abs, m.overall.rmse
    )?;
    match m.psnr_db {
        Some(p) => writeln!(out, "PSNR (peak 1): {p:.3} dB")?,
        None => writeln!(out, "PSNR (peak 1): inf (identical)")?,
    }
    let w = &m.worst;
    writeln!(
        out,
        "worst pixel: ({}, {}) error {:.6e}  A = {:?}  B = {:?}",
        w.x, w.y, w.error, w.a, w.b
    )?;
    writeln!(
        out,
        "over threshold {:.3e}: {} pixels ({:.4}%)",
        m.threshold,
        m.over_threshold,
        100.0 * m.over_threshold_fraction
    )?;
    if m.non_finite_pixels > 0 {
        writeln!(out, "non-finite (NaN/inf) pixels: {}", m.non_finite_pixels)?;
    }
    if let Some(f) = &c.flip {
        writeln!(
            out,
            "FLIP over {} ({} px/deg): mean {:.6} p50 {:.6} p95 {:.6} p99 {:.6} max {:.6}",
            format!("{:?}", f.background).to_lowercase(),
            f.pixels_per_degree,
            f.mean,
            f.p50,
            f.p95,
            f.p99,
            f.max
        )?;
    }
    if let Some(s) = heat_scale {
        writeln!(out, "heat map scale: {s:.6e} = brightest colour")?;
    }
    if let Some(t) = args.fail_above {
        writeln!(
            out,
            "fail-above {t:.3e}: {}",
            if failed { "FAILED" } else { "ok" }
        )?;
    }
    Ok(out)
}

/// Writes to stdout; a closed pipe (`| head`) ends the output quietly instead of panicking.
fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
