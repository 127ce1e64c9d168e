//! The four report files: `report.md` (linking `img/` and `charts/`), a self-contained
//! `report.html` (images as base64 PNG, charts as inline SVG), `report.json` (everything)
//! and `report.csv` (one line per measurement).
//!
//! The document is built once as [`Block`]s (`sections.rs`, one builder per section)
//! and rendered as Markdown and HTML (`render.rs`, beside the CSV writers).

mod render;
mod sections;
mod thumbs;

use super::Report;
use crate::report::error::{ReportError, Result};
use std::path::Path;

pub use thumbs::THUMB_SIDE;

/// A table as rows of cells; the first row is the header.
struct Table {
    rows: Vec<Vec<String>>,
}

/// A document built once and rendered both as Markdown and as HTML.
enum Block {
    H(u8, String),
    P(String),
    T(Table),
    /// (title, svg file stem, svg text).
    Chart(String, String, String),
    /// Figures: (caption, relative PNG path).
    Images(Vec<(String, String)>),
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(ReportError::file(path, "cannot write"))
}

/// Writes report.{md,html,json,csv}, orders.csv and charts/*.svg into `out`.
pub fn write_all(r: &Report, out: &Path) -> Result<()> {
    let blocks = sections::blocks(r, out)?;
    std::fs::create_dir_all(out.join("charts"))
        .map_err(ReportError::file(&out.join("charts"), "cannot create"))?;
    for b in &blocks {
        if let Block::Chart(_, stem, svg) = b {
            write(&out.join(format!("charts/{stem}.svg")), svg)?;
        }
    }
    write(&out.join("report.md"), &render::md(&blocks))?;
    write(&out.join("report.html"), &render::html(&blocks, out)?)?;
    write(&out.join("report.json"), &serde_json::to_string_pretty(r)?)?;
    write(&out.join("report.csv"), &render::csv(r))?;
    write(&out.join("orders.csv"), &render::orders_csv(r))?;
    Ok(())
}
