//! The report's sections as blocks: what is measured, the headline, per-method and
//! table-resolution charts, one part per data set and TF, the sweeps, the visibility
//! orders and the costs.

use super::thumbs::{thumb, THUMB_SIDE};
use super::{Block, Table};
use crate::report::charts::{self, Series};
use crate::report::error::Result;
use crate::report::plan::Variant;
use crate::report::{Report, Row};
use std::path::Path;

fn fmt_e(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.is_finite() {
        format!("{v:.2e}")
    } else {
        "—".into()
    }
}

fn fmt_opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "—".into())
}

fn psnr(v: Option<f64>) -> String {
    fmt_opt(v, |p| format!("{p:.1}"))
}

fn secs(v: f64) -> String {
    if v < 1.0 {
        format!("{:.1} ms", v * 1e3)
    } else {
        format!("{v:.2} s")
    }
}

fn main_rows<'a>(r: &'a Report, mesh: &str, tf: &str) -> Vec<&'a Row> {
    r.rows
        .iter()
        .filter(|x| x.sweep == "main" && x.m.case.mesh == mesh && x.m.case.tf.label() == tf)
        .collect()
}

fn headline(r: &Report) -> Table {
    let mut head = vec!["#".to_string(), "method vs exact (level)".to_string()];
    for c in &r.main_cases {
        head.push(format!("{} / {}: RMSE / max", c.mesh, c.tf));
    }
    let mut rows = vec![head];
    for (i, v) in r.plan.main_variants().iter().enumerate() {
        let mut line = vec![
            (i + 1).to_string(),
            format!("{} ({})", v.label(), v.level()),
        ];
        for c in &r.main_cases {
            let cell = main_rows(r, &c.mesh, &c.tf)
                .into_iter()
                .find(|x| x.m.variant == *v)
                .map(|x| format!("{} / {}", fmt_e(x.m.rmse), fmt_e(x.m.max_abs)))
                .unwrap_or_else(|| "—".into());
            line.push(cell);
        }
        rows.push(line);
    }
    Table { rows }
}

fn case_table(rows: &[&Row]) -> Table {
    let mut t = vec![vec![
        "method".to_string(),
        "level".into(),
        "max-abs".into(),
        "RMSE".into(),
        "PSNR dB".into(),
        "FLIP mean".into(),
        "oracle time".into(),
        "table build".into(),
    ]];
    for x in rows {
        t.push(vec![
            x.m.label.clone(),
            x.m.level.clone(),
            fmt_e(x.m.max_abs),
            fmt_e(x.m.rmse),
            psnr(x.m.psnr_db),
            fmt_opt(x.m.flip_mean, |f| format!("{f:.4}")),
            secs(x.m.oracle_s),
            fmt_opt(x.m.table_s, secs),
        ]);
    }
    Table { rows: t }
}

fn sweep_names(r: &Report) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for x in &r.rows {
        if x.sweep != "main" && !names.contains(&x.sweep) {
            names.push(x.sweep.clone());
        }
    }
    names
}

fn sweep_series(r: &Report, sweep: &str, metric: fn(&Row) -> f64) -> Vec<Series> {
    r.plan
        .sweep_variants()
        .iter()
        .map(|v| {
            let pts = r
                .rows
                .iter()
                .filter(|x| x.sweep == sweep && x.m.variant == *v)
                .map(|x| (x.param, metric(x)))
                .collect();
            (v.label(), pts)
        })
        .collect()
}

fn sweep_table(r: &Report, sweep: &str) -> Table {
    let variants = r.plan.sweep_variants();
    let mut head = vec![sweep_param_name(sweep).to_string()];
    head.extend(
        variants
            .iter()
            .map(|v| format!("{}: RMSE / max", v.label())),
    );
    let mut params: Vec<f64> = Vec::new();
    for x in r.rows.iter().filter(|x| x.sweep == sweep) {
        if !params.contains(&x.param) {
            params.push(x.param);
        }
    }
    let mut rows = vec![head];
    for p in params {
        let mut line = vec![format!("{}", (p * 1000.0).round() / 1000.0)];
        for v in &variants {
            line.push(
                r.rows
                    .iter()
                    .find(|x| x.sweep == sweep && x.param == p && x.m.variant == *v)
                    .map(|x| format!("{} / {}", fmt_e(x.m.rmse), fmt_e(x.m.max_abs)))
                    .unwrap_or_else(|| "—".into()),
            );
        }
        rows.push(line);
    }
    Table { rows }
}

fn sweep_param_name(sweep: &str) -> &'static str {
    match sweep {
        "image size" => "image side (px)",
        "TF sharpness" => "sharpness 1/half-width",
        "TF table size" => "TF texels",
        "opacity scale" => "τ scale",
        _ => "parameter",
    }
}

/// The whole document, section by section.
pub(super) fn blocks(r: &Report, out: &Path) -> Result<Vec<Block>> {
    let mut b = Vec::new();
    intro(r, &mut b);
    method_charts(r, &mut b)?;
    resolution_chart(r, &mut b)?;
    per_case(r, out, &mut b)?;
    sweeps(r, &mut b)?;
    orders(r, &mut b);
    costs(r, &mut b);
    gpu_costs(r, &mut b);
    Ok(b)
}

/// The title, what is measured and how, and the headline table.
fn intro(r: &Report, b: &mut Vec<Block>) {
    let p = &r.plan;
    b.push(Block::H(
        1,
        "ptkit report: integration-method error and cost".into(),
    ));
    b.push(Block::P(format!(
        "Level L4 (method error): the oracle with exact per-ray order and method M against the oracle with the exact integral; \
level L3 (sort error): the oracle compositing in the GPU's centroid order against exact per-ray order, both exact; \
and the TF table's own error (exact integral of the control points against that of the {}-texel table the GPU sees). \
The oracle integrates the TF table the GPU sees, except for split-partial-pre, which integrates the control points themselves \
(on the GPU too) and is measured against their exact integral: its error is its whole error against the TF the user gave. Images {}×{} premultiplied linear RGBA, orthographic camera fitted at azimuth 30°, elevation 20°. \
Metrics over all four channels: max-abs and RMSE of linear values, PSNR (peak 1), mean FLIP of the images over black. \
Ψ tables: {:?} per side, read bilinear and floor; pre-integration tables (scalar nodes² × thickness nodes) {:?}, l_max = the mesh's longest edge. \
This run: {:.0} s (measurements found in cache/ are reused and keep the timings of the run that made them).",
        p.tf_texels,
        p.size,
        p.size,
        p.psi_sides,
        p.preint_sizes,
        r.elapsed_s
    )));
    b.push(Block::H(
        2,
        "Headline: each method vs exact, per data set".into(),
    ));
    b.push(Block::T(headline(r)));
}

/// RMSE per method, one chart per TF.
fn method_charts(r: &Report, b: &mut Vec<Block>) -> Result<()> {
    let variants = r.plan.main_variants();
    let labels: Vec<String> = variants.iter().map(Variant::label).collect();
    for tf in dedup(r.main_cases.iter().map(|c| c.tf.clone())) {
        let series: Vec<Series> = r
            .main_cases
            .iter()
            .filter(|c| c.tf == tf)
            .map(|c| {
                let rows = main_rows(r, &c.mesh, &c.tf);
                let pts = variants
                    .iter()
                    .enumerate()
                    .filter_map(|(i, v)| {
                        rows.iter()
                            .find(|x| x.m.variant == *v)
                            .map(|x| (i as f64, x.m.rmse))
                    })
                    .collect();
                (c.mesh.clone(), pts)
            })
            .collect();
        let title = format!("RMSE per method, TF {tf}");
        let svg = charts::per_method_chart(&title, "RMSE vs exact", &labels, &series)?;
        b.push(Block::Chart(
            title,
            format!("per-method-{}", crate::report::plan::slug(&tf)),
            svg,
        ));
    }
    Ok(())
}

/// RMSE against the Ψ and pre-integration table sizes on the sweep mesh.
fn resolution_chart(r: &Report, b: &mut Vec<Block>) -> Result<()> {
    let p = &r.plan;
    let mut res_series: Vec<Series> = Vec::new();
    for c in r.main_cases.iter().filter(|c| c.mesh == r.sweep_mesh) {
        let rows = main_rows(r, &c.mesh, &c.tf);
        for floor in [false, true] {
            let pts = p
                .psi_sides
                .iter()
                .filter_map(|&side| {
                    rows.iter()
                        .find(|x| x.m.variant == Variant::psi(side, floor))
                        .map(|x| (side as f64, x.m.rmse))
                })
                .collect();
            let how = if floor { "floor" } else { "bilinear" };
            res_series.push((format!("Ψ table {how}, {}", c.tf), pts));
        }
        let pts = p
            .preint_sizes
            .iter()
            .filter_map(|&(n_s, n_l)| {
                rows.iter()
                    .find(|x| x.m.variant == Variant::preint(n_s, n_l))
                    .map(|x| (n_s as f64, x.m.rmse))
            })
            .collect();
        res_series.push((format!("pre-integration (scalar nodes), {}", c.tf), pts));
    }
    let title = format!("RMSE vs table resolution ({})", r.sweep_mesh);
    let svg = charts::line_chart(&title, "table side", "RMSE vs exact", &res_series, true)?;
    b.push(Block::Chart(title, "table-resolution".into(), svg));
    Ok(())
}

/// One part per data set and TF: its table, the exact image and the heat maps.
fn per_case(r: &Report, out: &Path, b: &mut Vec<Block>) -> Result<()> {
    b.push(Block::H(2, "Per data set and TF".into()));
    b.push(Block::P(format!(
        "Images are shown at most {THUMB_SIDE}² (heat maps of |method − exact|, max over RGBA, magma scale from black = 0 to white = the stated error, keep each block's largest error; full size in img/)."
    )));
    for c in &r.main_cases {
        b.push(Block::H(
            3,
            format!("{} ({} tets), TF {}", c.mesh, c.tets, c.tf),
        ));
        let rows = main_rows(r, &c.mesh, &c.tf);
        b.push(Block::T(case_table(&rows)));
        let mut imgs = Vec::new();
        if let Some(e) = &c.exact_png {
            imgs.push(("exact (over black)".to_string(), thumb(out, e, false)?));
        }
        for x in &rows {
            if let (Some(h), Some(s)) = (&x.m.heat, x.m.heat_scale) {
                let cap = if x.m.max_abs == 0.0 {
                    format!("{}: no difference", x.m.label)
                } else {
                    format!("{}: |error|, white = {}", x.m.label, fmt_e(s))
                };
                imgs.push((cap, thumb(out, h, true)?));
            }
        }
        b.push(Block::Images(imgs));
    }
    Ok(())
}

/// One table and chart per sweep.
fn sweeps(r: &Report, b: &mut Vec<Block>) -> Result<()> {
    let p = &r.plan;
    b.push(Block::H(2, format!("Sweeps (on {})", r.sweep_mesh)));
    b.push(Block::P(format!(
        "Base case: TF rainbow, {}×{}, {} texels, τ scale 1. Image size: sides {:?}. TF sharpness: builtin:peaks-style bumps of half-width {:?} (sharpness = 1/half-width). TF table size: peaks (half-width 0.02) through {:?} texels. Opacity scale: τ × {:?}.",
        p.size, p.size, p.tf_texels, p.sweep_sizes, p.sweep_half_widths, p.sweep_tf_texels, p.sweep_tau_scales
    )));
    for s in sweep_names(r) {
        b.push(Block::H(3, s.clone()));
        b.push(Block::T(sweep_table(r, &s)));
        let series = sweep_series(r, &s, |x| x.m.rmse);
        let title = format!("RMSE vs {}", sweep_param_name(&s));
        let svg = charts::line_chart(&title, sweep_param_name(&s), "RMSE vs exact", &series, true)?;
        b.push(Block::Chart(
            title,
            format!("sweep-{}", crate::report::plan::slug(&s)),
            svg,
        ));
    }
    Ok(())
}

/// The visibility-order section (L3 per data set and order).
fn orders(r: &Report, b: &mut Vec<Block>) {
    let p = &r.plan;
    b.push(Block::H(2, "Visibility orders (L3 per data set)".into()));
    b.push(Block::P(format!(
        "Each global order of `--order` (docs/orders.md): the oracle compositing in that order against its exact per-ray order, \
both with the exact integral of the {}-texel {} table, {}×{}; wrong pixel: max-abs channel error > {:.0e}. \
Sort time: one CPU `visibility_order` call (of the run that measured it). MPVONC cycles: tets forced out of order.",
        p.tf_texels,
        r.orders.tf,
        r.orders.size,
        r.orders.size,
        crate::check::l3::WRONG_PIXEL
    )));
    b.push(Block::T(orders_table(r)));
}

/// CPU table builds and oracle time per method.
fn costs(r: &Report, b: &mut Vec<Block>) {
    b.push(Block::H(2, "Costs".into()));
    let mut t = vec![vec!["table".to_string(), "build time (CPU)".into()]];
    for tb in &r.costs.table_builds {
        t.push(vec![tb.what.clone(), secs(tb.seconds)]);
    }
    b.push(Block::T(Table { rows: t }));
    // Oracle time per method, rainbow TF.
    let mut t = vec![vec!["oracle time per image (rainbow)".to_string()]];
    t[0].extend(
        r.main_cases
            .iter()
            .filter(|c| c.tf == "rainbow")
            .map(|c| c.mesh.clone()),
    );
    for v in &r.plan.main_variants() {
        let mut line = vec![v.label()];
        for c in r.main_cases.iter().filter(|c| c.tf == "rainbow") {
            line.push(
                main_rows(r, &c.mesh, &c.tf)
                    .iter()
                    .find(|x| x.m.variant == *v)
                    .map(|x| secs(x.m.oracle_s))
                    .unwrap_or_else(|| "—".into()),
            );
        }
        t.push(line);
    }
    b.push(Block::T(Table { rows: t }));
}

/// GPU time per image and per TF change, or why there is none.
fn gpu_costs(r: &Report, b: &mut Vec<Block>) {
    let p = &r.plan;
    match &r.costs.gpu {
        Ok(g) => {
            b.push(Block::P(format!(
                "GPU: {} (median of {} renders; rainbow, {}×{}; Ψ table {}², pre-integration {}²×{}). \
A TF change = the CPU tables the new TF needs (1-D TF table; for pre-integration the 3-D table) + GPU table upload + pass 2 + read-back; \
the mesh upload, sort and pass 1 do not change.",
                r.costs.adapter.as_deref().unwrap_or("?"),
                p.gpu_repeats,
                p.size,
                p.size,
                p.psi_sides[0],
                p.preint_default.0,
                p.preint_default.1
            )));
            let mut t = vec![vec![
                "mesh".to_string(),
                "method".into(),
                "time per image".into(),
                "pass 2".into(),
                "pass 2 / partial-pre's".into(),
                "CPU tables on a TF change".into(),
                "TF change".into(),
            ]];
            for c in g {
                // The fragment cost relative to the one-piece method, same mesh, same run.
                let ratio = g
                    .iter()
                    .find(|o| o.mesh == c.mesh && o.method == crate::Method::PartialPre)
                    .map(|o| format!("{:.2}", c.pass2_s / o.pass2_s))
                    .unwrap_or_else(|| "—".into());
                t.push(vec![
                    c.mesh.clone(),
                    c.method.name().into(),
                    secs(c.total_s),
                    secs(c.pass2_s),
                    ratio,
                    secs(c.tf_tables_s),
                    secs(c.tf_change_s),
                ]);
            }
            b.push(Block::T(Table { rows: t }));
        }
        Err(e) => b.push(Block::P(format!("GPU timings: none ({e})."))),
    }
}

fn orders_table(r: &Report) -> Table {
    let mut t = vec![[
        "data set",
        "tets",
        "order",
        "max-abs",
        "RMSE",
        "wrong pixels",
        "cycles",
        "sort time",
    ]
    .map(String::from)
    .to_vec()];
    for o in &r.orders.rows {
        t.push(vec![
            o.mesh.clone(),
            o.tets.to_string(),
            o.order.name().into(),
            fmt_e(o.max_abs),
            fmt_e(o.rmse),
            format!("{:.2}%", 100.0 * o.wrong_fraction),
            o.cycles.to_string(),
            // Small meshes sort in microseconds.
            if o.sort_s < 1e-3 {
                format!("{:.0} µs", o.sort_s * 1e6)
            } else {
                secs(o.sort_s)
            },
        ]);
    }
    Table { rows: t }
}

fn dedup(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for s in it {
        if !v.contains(&s) {
            v.push(s);
        }
    }
    v
}
