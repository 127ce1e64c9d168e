//! `ptkit classify`: print the 81-row table, or classify one projected tet by both the
//! table (the GPU's method) and direct geometry (the oracle's).

use crate::cpu::pass1_classify;
use crate::table::{classification_table, format_table, table_rows};
use anyhow::{bail, Context};
use ptkit_reference::classify::classify_projection;
use ptkit_reference::{Camera, Projection};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Print the table: row, t1..t4, class, basis-graph order, triangles.
    #[arg(long, conflicts_with = "coords")]
    pub table: bool,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// Eight screen coordinates x0 y0 x1 y1 x2 y2 x3 y3 (pixels, y down).
    #[arg(value_name = "COORD", num_args = 0..)]
    pub coords: Vec<f64>,
}

/// The document `ptkit classify --json` prints (the table's rows, or one tet's
/// classification by both paths), for library callers.
pub fn run_doc(args: Args) -> anyhow::Result<serde_json::Value> {
    Ok(match classify_args(&args)? {
        Outcome::Table => table_json(),
        Outcome::One { json, .. } => json,
    })
}

enum Outcome {
    Table,
    One {
        json: serde_json::Value,
        text: String,
        agree: bool,
    },
}

fn table_json() -> serde_json::Value {
    let rows: Vec<_> = table_rows()
        .iter()
        .map(|r| {
            serde_json::json!({
                "row": r.row,
                "t": r.signs.map(|s| s + 1),
                "class": r.gpu.class_id,
                "order": r.gpu.order,
                "n_tri": r.gpu.n_tri,
                "witness": r.witness,
            })
        })
        .collect();
    serde_json::Value::Array(rows)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match classify_args(&args)? {
        Outcome::Table => {
            if args.json {
                println!("{}", serde_json::to_string_pretty(&table_json())?);
            } else {
                print!("{}", format_table());
            }
            Ok(ExitCode::SUCCESS)
        }
        Outcome::One { json, text, agree } => {
            if args.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&json).context("writing JSON")?
                );
            } else {
                print!("{text}");
            }
            Ok(if agree {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
    }
}

fn classify_args(args: &Args) -> anyhow::Result<Outcome> {
    if args.table || args.coords.is_empty() {
        return Ok(Outcome::Table);
    }
    if args.coords.len() != 8 {
        bail!(
            "expected 8 coordinates (x0 y0 x1 y1 x2 y2 x3 y3), got {}",
            args.coords.len()
        );
    }
    if let Some(i) = args.coords.iter().position(|x| !x.is_finite()) {
        bail!(
            "coordinate {} is {}, expected a finite number",
            i,
            args.coords[i]
        );
    }
    let q: [[f64; 2]; 4] = std::array::from_fn(|i| [args.coords[2 * i], args.coords[2 * i + 1]]);
    let oracle = classify_projection(&q);
    // The table path takes world points: a top-down orthographic camera of one pixel per
    // world unit maps (x − 32, 32 − y, 0) back onto the given screen points.
    let cam = Camera::look_at(
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        64,
        64,
        Projection::Orthographic { half_height: 32.0 },
    );
    let world = q.map(|v| [v[0] - 32.0, 32.0 - v[1], 0.0]);
    let rec = pass1_classify::classify(&cam, &world, &[0.0; 4], classification_table());
    let entry = classification_table()[rec.row as usize];
    let c = pass1_classify::orientation_tests(&q);
    let agree = rec.class_id == oracle.class.id();
    let json = serde_json::json!({
        "tests": c,
        "table": {
            "row": rec.row,
            "class": rec.class_id,
            "order": entry.order,
            "n_tri": entry.n_tri,
            "fan": rec.fan,
            "thick_vertex": rec.thick_vertex,
        },
        "geometry": oracle,
        "agree": agree,
    });
    let text = format!(
        "tests c1..c4: {:?}\ntable:    row {} class {} order {:?} n_tri {} fan {:?} thick vertex {:?}\ngeometry: class {} ({:?}) hull {:?} thick vertex {:?}\n{}\n",
        c,
        rec.row,
        rec.class_id,
        entry.order,
        entry.n_tri,
        rec.fan,
        rec.thick_vertex,
        oracle.class.id(),
        oracle.class,
        oracle.hull,
        oracle.thick_vertex,
        if agree { "agree" } else { "DISAGREE" }
    );
    Ok(Outcome::One { json, text, agree })
}
