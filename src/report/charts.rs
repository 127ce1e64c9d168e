//! The report's charts as SVG strings (plotters' SVG backend), for inlining in HTML.

use super::error::{ReportError, Result};
use plotters::prelude::*;

/// A named series of (x, y) points.
pub type Series = (String, Vec<(f64, f64)>);

/// Smallest error drawn on a log axis (an exact zero would have no place there).
pub const FLOOR: f64 = 1e-9;

fn y_range(series: &[Series]) -> (f64, f64) {
    let ys = series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|&(_, y)| y))
        // Zeros sit on the floor without stretching the axis down to it.
        .filter(|y| y.is_finite() && *y > 0.0);
    let (lo, hi) = ys.fold((f64::INFINITY, 0.0f64), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    if !(lo.is_finite() && hi > 0.0) {
        return (FLOOR, 1.0);
    }
    ((lo / 2.0).max(FLOOR), hi * 2.0)
}

fn err(e: impl std::fmt::Display) -> ReportError {
    ReportError::Chart(e.to_string())
}

/// Log–log (or lin-x, log-y) lines with markers and a legend.
pub fn line_chart(
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    log_x: bool,
) -> Result<String> {
    let (y0, y1) = y_range(series);
    let xs: Vec<f64> = series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|&(x, _)| x))
        .collect();
    let x0 = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let x1 = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        if log_x {
            (x0 / 1.2, x1 * 1.2)
        } else {
            let pad = 0.05 * (x1 - x0);
            (x0 - pad, x1 + pad)
        }
    } else {
        (0.5, 2.0)
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 380)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(x_desc)
                    .y_desc(y_desc)
                    .y_label_formatter(&|v| format!("{v:.0e}"))
                    .draw()
                    .map_err(err)?;
                for (i, (name, pts)) in series.iter().enumerate() {
                    let colour = Palette99::pick(i).to_rgba();
                    let pts: Vec<(f64, f64)> = pts
                        .iter()
                        .filter(|(x, y)| x.is_finite() && y.is_finite())
                        .map(|&(x, y)| (x, y.max(y0)))
                        .collect();
                    chart
                        .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                        .map_err(err)?
                        .label(name.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                        });
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                        .map_err(err)?;
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::LowerRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 11))
                    .draw()
                    .map_err(err)?;
            }};
        }
        if log_x {
            draw!(builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(err)?);
        } else {
            draw!(builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(err)?);
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Error per method as horizontal bars: one row per method, named on the y axis (first
/// method at the top), one bar per data set, error on a log x axis.
pub fn per_method_chart(
    title: &str,
    x_desc: &str,
    labels: &[String],
    series: &[Series],
) -> Result<String> {
    let (x0, x1) = y_range(series);
    let n = labels.len().max(1);
    let nf = n as f64;
    // Rows of 26 px and a label column wide enough for the longest method name.
    let label_px = 16 + 6 * labels.iter().map(|l| l.chars().count()).max().unwrap_or(8) as u32;
    let height = 120 + 26 * n as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720 + label_px, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        // Row i (method i) is centred on y = n − 1 − i, so the table's first row is on top.
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(label_px)
            .build_cartesian_2d((x0..x1).log_scale(), -0.5f64..nf - 0.5)
            .map_err(err)?;
        let name_of = |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
                labels[n - 1 - i as usize].clone()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .y_labels(n + 1)
            .y_label_formatter(&name_of)
            .x_desc(x_desc)
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err)?;
        let k = series.len().max(1) as f64;
        for (si, (name, pts)) in series.iter().enumerate() {
            let colour = Palette99::pick(si).to_rgba();
            // Bars side by side within the method's row, from the floor out, one per series.
            let w = 0.8 / k;
            let bars: Vec<Rectangle<(f64, f64)>> = pts
                .iter()
                .filter(|(_, e)| e.is_finite())
                .map(|&(i, e)| {
                    let row = nf - 1.0 - i;
                    let top = row + 0.4 - w * si as f64;
                    Rectangle::new([(x0, top), (e.max(x0), top - w * 0.9)], colour.filled())
                })
                .collect();
            chart
                .draw_series(bars)
                .map_err(err)?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 11))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
