//! `ptkit info MESH`: what a mesh is made of and what it will cost on the GPU.

use super::common::MeshArgs;
use crate::io::face_counts;
use crate::io::LoadedMesh;
use rayon::prelude::*;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub mesh: MeshArgs,
    /// Print one JSON document on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// GPU bytes that persist for the whole render: xyz + scalar as f32 per vertex, four
/// u32 indices per tet.
pub const BYTES_PER_VERTEX: u64 = 16;
pub const BYTES_PER_TET: u64 = 16;

/// Everything `info` reports.
#[derive(Debug, serde::Serialize)]
pub struct MeshInfo {
    pub source: String,
    pub vertices: usize,
    pub tets: usize,
    pub source_cells: usize,
    pub skipped_cells: usize,
    pub bounds_min: [f64; 3],
    pub bounds_max: [f64; 3],
    pub scalar_name: String,
    pub scalar_range: [f64; 2],
    pub volume_min: f64,
    pub volume_max: f64,
    pub volume_total: f64,
    pub reoriented_tets: usize,
    pub zero_volume_tets: usize,
    pub boundary_faces: usize,
    pub interior_faces: usize,
    pub non_manifold_faces: usize,
    pub gpu_bytes: u64,
    pub gpu_bytes_per_tet: f64,
    pub notes: Vec<String>,
}

pub fn describe(m: &LoadedMesh) -> MeshInfo {
    let mesh = &m.mesh;
    let vols: Vec<f64> = (0..mesh.num_tets())
        .into_par_iter()
        .map(|t| mesh.signed_volume(t))
        .collect();
    let (vmin, vmax) = vols
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = mesh.bounds();
    let (s0, s1) = mesh.scalar_range();
    let (b, i, n) = face_counts(&mesh.tets);
    let bytes =
        BYTES_PER_VERTEX * mesh.num_vertices() as u64 + BYTES_PER_TET * mesh.num_tets() as u64;
    MeshInfo {
        source: m.source.clone(),
        vertices: mesh.num_vertices(),
        tets: mesh.num_tets(),
        source_cells: m.source_cells,
        skipped_cells: m.skipped_cells,
        bounds_min: lo,
        bounds_max: hi,
        scalar_name: m.scalar_name.clone(),
        scalar_range: [s0, s1],
        volume_min: vmin,
        volume_max: vmax,
        volume_total: vols.iter().sum(),
        reoriented_tets: m.report.reoriented,
        zero_volume_tets: m.report.zero_volume,
        boundary_faces: b,
        interior_faces: i,
        non_manifold_faces: n,
        gpu_bytes: bytes,
        gpu_bytes_per_tet: bytes as f64 / mesh.num_tets().max(1) as f64,
        notes: m.notes.clone(),
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let m = args.mesh.load()?;
    let i = describe(&m);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&i)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!("mesh              {}", i.source);
    println!("vertices          {}", i.vertices);
    println!("tets              {}", i.tets);
    println!(
        "source cells      {} ({} skipped: not volume cells or blanked)",
        i.source_cells, i.skipped_cells
    );
    println!(
        "bounds            [{}, {}, {}] – [{}, {}, {}]",
        i.bounds_min[0],
        i.bounds_min[1],
        i.bounds_min[2],
        i.bounds_max[0],
        i.bounds_max[1],
        i.bounds_max[2]
    );
    println!(
        "scalar            `{}` in [{}, {}]",
        i.scalar_name, i.scalar_range[0], i.scalar_range[1]
    );
    println!(
        "tet volume        min {:.6e}  max {:.6e}  total {:.6e}",
        i.volume_min, i.volume_max, i.volume_total
    );
    println!("inverted tets     {} (re-oriented)", i.reoriented_tets);
    println!("zero-volume tets  {}", i.zero_volume_tets);
    println!(
        "faces             {} boundary, {} interior, {} non-manifold (shared by > 2 tets)",
        i.boundary_faces, i.interior_faces, i.non_manifold_faces
    );
    println!(
        "GPU memory        {} bytes ({:.2} bytes per tet: 16 per vertex + 16 per tet)",
        i.gpu_bytes, i.gpu_bytes_per_tet
    );
    for n in &i.notes {
        println!("note              {n}");
    }
    Ok(ExitCode::SUCCESS)
}
