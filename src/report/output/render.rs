//! Rendering the blocks: Markdown and self-contained HTML; the CSV files.

use super::{Block, Table};
use crate::report::error::{ReportError, Result};
use crate::report::Report;
use base64::Engine as _;
use std::fmt::Write as _;
use std::path::Path;

impl Table {
    fn md(&self) -> String {
        let mut s = String::new();
        for (i, r) in self.rows.iter().enumerate() {
            let _ = writeln!(s, "| {} |", r.join(" | "));
            if i == 0 {
                let _ = writeln!(s, "|{}", "---|".repeat(r.len()));
            }
        }
        s
    }
    fn html(&self) -> String {
        let mut s = String::from("<table>\n");
        for (i, r) in self.rows.iter().enumerate() {
            let tag = if i == 0 { "th" } else { "td" };
            s.push_str("<tr>");
            for c in r {
                let _ = write!(s, "<{tag}>{}</{tag}>", esc(c));
            }
            s.push_str("</tr>\n");
        }
        s.push_str("</table>\n");
        s
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub(super) fn md(blocks: &[Block]) -> String {
    let mut s = String::new();
    for b in blocks {
        match b {
            Block::H(l, t) => {
                let _ = writeln!(s, "{} {t}\n", "#".repeat(*l as usize));
            }
            Block::P(t) => {
                let _ = writeln!(s, "{t}\n");
            }
            Block::T(t) => {
                let _ = writeln!(s, "{}", t.md());
            }
            Block::Chart(title, stem, _) => {
                let _ = writeln!(s, "![{title}](charts/{stem}.svg)\n");
            }
            Block::Images(imgs) => {
                for (cap, path) in imgs {
                    let _ = writeln!(s, "![{cap}]({path}) ");
                }
                s.push('\n');
            }
        }
    }
    s
}

pub(super) fn html(blocks: &[Block], out: &Path) -> Result<String> {
    let mut s = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>ptkit report</title>\n<style>\
body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:0.5em 0;font-size:13px}td,th{border:1px solid #bbb;padding:2px 6px;text-align:left}\
th{background:#eee}figure{display:inline-block;margin:4px;vertical-align:top;width:200px}figure img{width:192px;height:192px;image-rendering:pixelated;background:#000}\
figcaption{font-size:11px}.chart{display:inline-block;margin:6px}</style></head><body>\n",
    );
    for b in blocks {
        match b {
            Block::H(l, t) => {
                let _ = writeln!(s, "<h{l}>{}</h{l}>", esc(t));
            }
            Block::P(t) => {
                let _ = writeln!(s, "<p>{}</p>", esc(t));
            }
            Block::T(t) => s.push_str(&t.html()),
            Block::Chart(title, stem, svg) => {
                let _ = writeln!(
                    s,
                    "<div class=\"chart\" id=\"chart-{stem}\" title=\"{}\">{svg}</div>",
                    esc(title)
                );
            }
            Block::Images(imgs) => {
                s.push_str("<div>\n");
                for (cap, path) in imgs {
                    let bytes = std::fs::read(out.join(path))
                        .map_err(ReportError::file(&out.join(path), "cannot read"))?;
                    let _ = writeln!(
                        s,
                        "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>",
                        esc(cap),
                        base64::engine::general_purpose::STANDARD.encode(bytes),
                        esc(cap)
                    );
                }
                s.push_str("</div>\n");
            }
        }
    }
    s.push_str("</body></html>\n");
    Ok(s)
}

/// A CSV text field: quoted, inner quotes doubled.
fn csv_quote(t: &str) -> String {
    format!("\"{}\"", t.replace('"', "\"\""))
}

pub(super) fn csv(r: &Report) -> String {
    let mut s = String::from(
        "sweep,param,mesh,tf,size,tf_texels,tau_scale,level,variant,max_abs,rmse,psnr_db,flip_mean,oracle_s,table_s\n",
    );
    let q = csv_quote;
    let o = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for x in &r.rows {
        let c = &x.m.case;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            q(&x.sweep),
            x.param,
            q(&c.mesh),
            q(&c.tf.label()),
            c.size,
            c.tf_texels,
            c.tau_scale,
            q(&x.m.level),
            q(&x.m.label),
            x.m.max_abs,
            x.m.rmse,
            o(x.m.psnr_db),
            o(x.m.flip_mean),
            x.m.oracle_s,
            o(x.m.table_s)
        );
    }
    s
}

/// The visibility-order section, one line per (data set, order): its columns are not a
/// measurement's, so it is a file of its own beside `report.csv`.
pub(super) fn orders_csv(r: &Report) -> String {
    let mut s = String::from("mesh,tets,order,tf,size,max_abs,rmse,wrong_fraction,cycles,sort_s\n");
    let q = csv_quote;
    for o in &r.orders.rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{}",
            q(&o.mesh),
            o.tets,
            q(o.order.name()),
            q(&r.orders.tf),
            r.orders.size,
            o.max_abs,
            o.rmse,
            o.wrong_fraction,
            o.cycles,
            o.sort_s
        );
    }
    s
}
