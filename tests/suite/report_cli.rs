//! `ptkit report --quick`: the four files, their sections, finite numbers, and a rerun
//! that reuses the cache.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ptkit-report-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_quick(out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(["report", "--quick", "--out"])
        .arg(out)
        .status()
        .expect("run ptkit");
    assert!(status.success(), "ptkit report --quick failed: {status}");
}

fn cache_entries(out: &Path) -> Vec<(String, std::time::SystemTime)> {
    let mut v: Vec<_> = std::fs::read_dir(out.join("cache"))
        .expect("cache dir")
        .map(|e| {
            let e = e.expect("entry");
            (
                e.file_name().to_string_lossy().into_owned(),
                e.metadata().and_then(|m| m.modified()).expect("mtime"),
            )
        })
        .collect();
    v.sort();
    v
}

/// Every section of report.md.
fn check_md(out: &Path) {
    let md = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    for section in [
        "## Headline: each method vs exact, per data set",
        "## Per data set and TF",
        "## Sweeps",
        "### image size",
        "### TF sharpness",
        "### TF table size",
        "### opacity scale",
        "## Costs",
        "average-scalar",
        "partial-pre (exact Ψ)",
        "pre-integrated",
        "exact, centroid order",
    ] {
        assert!(md.contains(section), "report.md lacks `{section}`");
    }
}

/// report.html is whole and self-contained: one inline PNG per image, every chart.
fn check_html(out: &Path) {
    let html = std::fs::read_to_string(out.join("report.html")).expect("report.html");
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    // Self-contained: every image is inline, no file is referenced.
    let images = html.matches("<img ").count();
    assert_eq!(images, html.matches("src=\"data:image/png;base64,").count());
    let pngs = std::fs::read_dir(out.join("img")).expect("img").count();
    let thumbs = std::fs::read_dir(out.join("thumbs"))
        .expect("thumbs")
        .count();
    assert_eq!(images, pngs, "every PNG of img/ is shown once");
    assert_eq!(images, thumbs, "every PNG of img/ has its thumbnail");
    // Two per-method charts, the table-resolution chart, one per sweep.
    assert_eq!(html.matches("<svg").count(), 3 + 4);
}

/// Every row's numbers are finite and ordered (RMSE ≤ max-abs).
fn check_rows(rows: &[serde_json::Value]) {
    for r in rows {
        for k in ["max_abs", "rmse", "oracle_s"] {
            let v = r[k].as_f64().unwrap_or(f64::NAN);
            assert!(v.is_finite() && v >= 0.0, "{k} = {} in {r}", r[k]);
        }
        assert!(
            r["max_abs"].as_f64() >= r["rmse"].as_f64(),
            "RMSE above max in {r}"
        );
        if let Some(p) = r["psnr_db"].as_f64() {
            assert!(p.is_finite());
        }
    }
}

/// L4 is not zero for the seed's methods; split-partial-pre is exact where it must be.
fn check_l4(rows: &[serde_json::Value]) {
    // The seed's L4 methods are not exact on these TFs. Split-partial-pre is exact
    // where each piece between control points has one colour, as every piece of the
    // peaks TF does: there C = k(1 − ζ) whatever Ψ is, so Ψ's table error cancels and
    // its image equals the exact one to f32 (the rainbow TF's colours vary per piece).
    let split = |r: &serde_json::Value| {
        r["label"]
            .as_str()
            .is_some_and(|l| l.starts_with("split-partial-pre"))
    };
    let l4: Vec<&serde_json::Value> = rows.iter().filter(|r| r["level"] == "L4").collect();
    assert!(l4
        .iter()
        .filter(|r| !split(r))
        .all(|r| r["rmse"].as_f64().unwrap_or(0.0) > 0.0));
    let peaks = |r: &serde_json::Value| r["case"]["tf"].to_string().contains("peaks");
    let (on_peaks, on_rainbow): (Vec<&serde_json::Value>, Vec<&serde_json::Value>) =
        l4.iter().filter(|r| split(r)).partition(|r| peaks(r));
    assert!(!on_peaks.is_empty() && !on_rainbow.is_empty());
    for r in on_peaks {
        // f32 output of an f64 integral: a few ulps of values ≤ 1.
        assert!(
            r["max_abs"].as_f64().unwrap() < 1e-6,
            "split not exact: {r}"
        );
    }
    for r in on_rainbow {
        assert!(
            r["rmse"].as_f64().unwrap() > 0.0,
            "Ψ's table error vanished: {r}"
        );
    }
}

/// report.csv: one line per row, a number in every RMSE field.
fn check_csv(out: &Path, rows: &[serde_json::Value]) {
    let csv = std::fs::read_to_string(out.join("report.csv")).expect("report.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header[0], "sweep");
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), rows.len());
    let rmse_col = header
        .iter()
        .position(|h| *h == "rmse")
        .expect("rmse column");
    for l in &body {
        // No quoted field here contains a comma.
        let v: f64 = l
            .split(',')
            .nth(rmse_col)
            .expect("field")
            .parse()
            .expect("number");
        assert!(v.is_finite());
    }
}

/// orders.csv: the JSON's orders rows, one line each.
fn check_orders_csv(out: &Path, json: &serde_json::Value) {
    // One line per (data set, order), the same rows as the JSON's orders section.
    let orders_csv = std::fs::read_to_string(out.join("orders.csv")).expect("orders.csv");
    let orders_json = json["orders"]["rows"].as_array().expect("orders rows");
    let mut lines = orders_csv.lines();
    assert_eq!(
        lines.next(),
        Some("mesh,tets,order,tf,size,max_abs,rmse,wrong_fraction,cycles,sort_s")
    );
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), orders_json.len());
    assert!(!body.is_empty());
    for (l, row) in body.iter().zip(orders_json) {
        let fields: Vec<&str> = l.split(',').collect();
        assert_eq!(fields.len(), 10, "{l}");
        let order = row["order"].as_str().expect("order name");
        assert_eq!(fields[2], format!("\"{order}\""));
        let rmse: f64 = fields[6].parse().expect("rmse");
        assert_eq!(Some(rmse), row["rmse"].as_f64());
    }
}

#[test]
fn quick_report_writes_four_files_with_finite_numbers_and_reuses_its_cache() {
    let out = tmp("quick");
    run_quick(&out);
    check_md(&out);
    check_html(&out);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).expect("json"))
            .expect("report.json parses");
    let rows = json["rows"].as_array().expect("rows");
    // Main: 1 mesh × 2 TFs × 12 variants; sweeps: (2 + 2 + 2 + 2) points × 6 variants.
    assert_eq!(rows.len(), 2 * 12 + 8 * 6);
    check_rows(rows);
    check_l4(rows);
    assert!(json["costs"]["table_builds"]
        .as_array()
        .is_some_and(|t| t.len() == 5));
    check_csv(&out, rows);
    check_orders_csv(&out, &json);

    // A rerun measures nothing again: the cache keeps its files and their times, and
    // the numbers are the same.
    let before = cache_entries(&out);
    run_quick(&out);
    assert_eq!(before, cache_entries(&out));
    let json2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).expect("json"))
            .expect("report.json parses");
    assert_eq!(json["rows"], json2["rows"]);
    let _ = std::fs::remove_dir_all(&out);
}
