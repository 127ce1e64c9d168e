//! The report's visibility-order section (src/report/orders.rs): a small report on
//! builtin:jittered holds the L3 table with one row per order and real numbers, the
//! JSON carries the same rows, and a rerun takes them from the cache.

use ptkit::order::Order;
use ptkit::report::plan::Plan;
use ptkit::report::{run, ReportOptions};

#[test]
fn small_report_has_the_order_table_with_numbers() {
    let out = std::env::temp_dir().join(format!("ptkit-report-orders-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let plan = Plan {
        meshes: vec!["builtin:jittered:6".into()],
        tfs: vec!["builtin:rainbow".into()],
        size: 48,
        sweep_sizes: vec![16],
        sweep_half_widths: vec![0.12],
        sweep_tf_texels: vec![16],
        sweep_tau_scales: vec![1.0],
        flip: false,
        ..Plan::quick()
    };
    let opts = ReportOptions {
        out: out.clone(),
        plan,
        sweep_mesh: None,
        gpu: false,
        progress: indicatif::ProgressBar::hidden(),
    };
    let r = run(&opts).unwrap();
    let rows = &r.orders.rows;
    assert_eq!(rows.len(), Order::ALL.len());
    for (row, order) in rows.iter().zip(Order::ALL) {
        assert_eq!(row.order, order);
        assert_eq!(row.mesh, "builtin:jittered:6");
        assert_eq!(row.tets, r.main_cases[0].tets);
        assert!(row.max_abs.is_finite() && row.max_abs >= 0.0, "{row:?}");
        assert!(row.rmse <= row.max_abs, "{row:?}");
        assert!((0.0..=1.0).contains(&row.wrong_fraction), "{row:?}");
        assert!(row.sort_s > 0.0, "{row:?}");
    }
    // The centroid row is the main table's "exact, centroid order" L3 measurement:
    // the same two oracle images (the report's L3 variant uses the same order).
    let l3 = r
        .rows
        .iter()
        .find(|x| x.sweep == "main" && x.m.level == "L3")
        .expect("main L3 row");
    assert_eq!(rows[0].max_abs, l3.m.max_abs);
    // The jittered grid is convex and MPVO orders it without cycles: L3 at f32 noise.
    let mpvonc = &rows[2];
    assert_eq!(mpvonc.cycles, 0);
    assert!(mpvonc.max_abs < 1e-5, "{mpvonc:?}");
    assert!(
        rows[0].max_abs > mpvonc.max_abs,
        "centroid should not be exact here: {rows:?}"
    );

    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Visibility orders (L3 per data set)"));
    assert!(md.contains(
        "| data set | tets | order | max-abs | RMSE | wrong pixels | cycles | sort time |"
    ));
    for row in rows {
        let line = format!(
            "| builtin:jittered:6 | {} | {} |",
            row.tets,
            row.order.name()
        );
        assert!(md.contains(&line), "report.md lacks `{line}`");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("Visibility orders (L3 per data set)") && html.contains("<td>mpvonc</td>")
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let jrows = json["orders"]["rows"].as_array().unwrap();
    assert_eq!(jrows.len(), rows.len());
    assert_eq!(jrows[3]["order"], "power");
    assert_eq!(jrows[0]["max_abs"].as_f64(), Some(rows[0].max_abs));

    // Resumable: a second run reads every row back from cache/, timings included.
    let again = run(&opts).unwrap();
    for (a, b) in again.orders.rows.iter().zip(rows) {
        assert_eq!((a.max_abs, a.sort_s), (b.max_abs, b.sort_s));
    }
    let _ = std::fs::remove_dir_all(&out);
}
