//! `ptkit bench`: per-stage timings of the GPU pipeline on a user's mesh and adapter.
//!
//! Every frame is the whole of `render_gpu` (upload, sort, cull, pass 1, tables,
//! pass 2, read-back); each stage ends with a queue wait, so the times are wall-clock
//! per stage. Where the device has timestamp queries, pass 2 is also timed on the
//! GPU's clock (`pass2_gpu`; NaN/null otherwise). The first frame builds the pipelines
//! and is reported apart as warm-up.

use super::common::{CameraArgs, MeshArgs, TfArgs};
use crate::gpu::{GpuContext, GpuRenderOptions, StageTimings};
use crate::Method;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub tf: TfArgs,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Timed frames after one warm-up frame.
    #[arg(long, default_value_t = 5)]
    pub frames: usize,
    /// Integration method (GPU methods only).
    #[arg(long, default_value = "partial-pre")]
    pub method: Method,
    /// Where the centroid sort runs: cpu (rayon, then uploaded), gpu (WGSL radix sort,
    /// the order stays on the device) or auto (cpu on software adapters, gpu on
    /// hardware ones; docs/orders.md).
    #[arg(long, value_enum, default_value_t = crate::gpu::SortBackend::Auto)]
    pub sort: crate::gpu::SortBackend,
    /// Draw every tet (no exact empty-space culling).
    #[arg(long)]
    pub no_cull: bool,
    /// Print one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Median, minimum and maximum of one stage over the timed frames.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

fn spread(mut v: Vec<f64>) -> Spread {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    Spread {
        median,
        min: v[0],
        max: v[n - 1],
    }
}

/// One stage's seconds in a frame's timings.
type Stage = fn(&StageTimings) -> f64;

const STAGES: [(&str, Stage); 9] = [
    ("upload", |t| t.upload),
    ("sort", |t| t.sort),
    ("cull", |t| t.cull),
    ("pass1", |t| t.pass1),
    ("tables", |t| t.tables),
    ("pass2", |t| t.pass2),
    ("pass2_gpu", |t| t.pass2_gpu.unwrap_or(f64::NAN)),
    ("readback", |t| t.readback),
    ("frame", frame_seconds),
];

fn frame_seconds(t: &StageTimings) -> f64 {
    t.upload + t.sort + t.cull + t.pass1 + t.tables + t.pass2 + t.readback
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.frames == 0 {
        anyhow::bail!("--frames must be at least 1");
    }
    if !Method::GPU.contains(&args.method) {
        anyhow::bail!(
            "--method {} is the oracle's; the GPU implements {:?}",
            args.method.name(),
            Method::GPU.map(|m| m.name())
        );
    }
    let loaded = args.mesh.load()?;
    let mesh = &loaded.mesh;
    let bounds = mesh.bounds();
    // `--size` defaults to 512x512.
    let cam = args.camera.camera(bounds)?;
    let tf = args.tf.load(mesh.scalar_range(), bounds)?;
    let ctx = GpuContext::new()?;
    let opts = GpuRenderOptions {
        tf_texels: args.tf.tf_table_size,
        cull_empty: !args.no_cull,
        sort: args.sort,
        // A bench frame keeps a GPU-sorted order on the device, as a viewer would.
        keep_order: false,
        ..Default::default()
    };
    let warm = crate::gpu::render_gpu(&ctx, mesh, &cam, &tf, args.method, &opts)?;
    let mut frames = Vec::with_capacity(args.frames);
    for _ in 0..args.frames {
        frames.push(crate::gpu::render_gpu(&ctx, mesh, &cam, &tf, args.method, &opts)?.timings);
    }
    let n = mesh.num_tets();
    let stages: Vec<(&str, Spread)> = STAGES
        .iter()
        .map(|(name, f)| (*name, spread(frames.iter().map(f).collect())))
        .collect();
    let frame = stages[stages.len() - 1].1;
    let pass1 = stages[3].1;
    let t = &frames[0];
    let doc = serde_json::json!({
        "mesh": loaded.source,
        "tets": n,
        "drawn": t.drawn,
        "culled_fraction": 1.0 - t.drawn as f64 / n.max(1) as f64,
        "method": args.method.name(),
        "width": cam.width,
        "height": cam.height,
        "frames": args.frames,
        "adapter": ctx.adapter,
        "timer": if ctx.adapter_has_timestamps {
            "wall-clock with a queue wait per stage; pass2_gpu from timestamp queries"
        } else {
            "wall-clock with a queue wait per stage (no timestamp queries)"
        },
        "adapter_has_timestamp_query": ctx.adapter_has_timestamps,
        "resident_bytes_per_tet": t.resident_bytes_per_tet,
        "chunks": t.chunks,
        "sort": if t.gpu_sort { "gpu" } else { "cpu" },
        "warmup_frame_s": frame_seconds(&warm.timings),
        "stages_s": stages.iter().map(|(k, s)| (k.to_string(), serde_json::to_value(s).unwrap_or_default())).collect::<serde_json::Map<_, _>>(),
        "tets_per_s": n as f64 / frame.median,
        "pass1_tets_per_s": t.drawn as f64 / pass1.median,
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!("adapter: {}", ctx.adapter);
    println!(
        "sort: {} (--sort {})",
        if t.gpu_sort { "gpu" } else { "cpu" },
        args.sort.name()
    );
    println!(
        "timer: wall-clock with a queue wait per stage; {}",
        if ctx.adapter_has_timestamps {
            "pass2_gpu from GPU timestamp queries"
        } else {
            "adapter has no timestamp queries"
        }
    );
    println!(
        "mesh: {} ({n} tets, {} drawn after the empty-space cull, {:.1}% culled), {}x{}, {}, {} frames",
        loaded.source,
        t.drawn,
        100.0 * (1.0 - t.drawn as f64 / n.max(1) as f64),
        cam.width,
        cam.height,
        args.method.name(),
        args.frames
    );
    println!(
        "{:<9} {:>10} {:>10} {:>10}",
        "stage", "median s", "min s", "max s"
    );
    for (name, s) in &stages {
        println!(
            "{name:<9} {:>10.4} {:>10.4} {:>10.4}",
            s.median, s.min, s.max
        );
    }
    println!(
        "throughput: {:.3} M tets/s full frame, pass 1 {:.2} M tets/s (drawn tets); resident {:.1} bytes/tet; warm-up frame {:.3} s",
        n as f64 / frame.median / 1e6,
        t.drawn as f64 / pass1.median / 1e6,
        t.resident_bytes_per_tet,
        frame_seconds(&warm.timings)
    );
    Ok(ExitCode::SUCCESS)
}
