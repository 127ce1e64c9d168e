//! `ptkit bench`: per-stage timings of the GPU pipeline on a user's mesh and adapter.
//!
//! Frames are rendered by one [`Scene`] (mesh resident, every per-frame buffer kept:
//! sort, cull, pass 1, tables, pass 2, read-back; upload is timed once, when the scene
//! is made); `--fresh` makes every frame a one-shot `render_gpu` (upload and new
//! buffers each time). Each stage ends with a queue wait, so the times are wall-clock
//! per stage. Where the device has timestamp queries, pass 1, the compaction and
//! pass 2's render pass are also timed on the GPU's clock (`*_gpu`; NaN/null
//! otherwise). The first frame builds the pipelines and is reported apart as warm-up.
//! `--compare` renders every variant (one-shot full draw, scene full draw, compacted,
//! compacted + frustum cull) in turn in each frame round, so all see the same load, and
//! checks that their images are bit-identical. The measuring is `crate::bench`; this
//! module parses the arguments and prints.

use super::common::SceneArgs;
use crate::bench::{frame_seconds, spread, time_frames, Timed, Variant, COMPARED, STAGES};
use crate::gpu::{DrawOptions, GpuContext, GpuRender, GpuRenderOptions, Scene, StageTimings};
use crate::Method;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub scene: SceneArgs,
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
    /// Pass 2's full draw (12 vertices per tet) instead of the compacted one.
    #[arg(long)]
    pub no_compact: bool,
    /// No view-frustum cull in the compacted draw.
    #[arg(long)]
    pub no_frustum: bool,
    /// Every frame a one-shot `render_gpu` (upload + new buffers), not a kept scene.
    #[arg(long)]
    pub fresh: bool,
    /// Time every variant in turn per frame round and check their images agree.
    #[arg(long, conflicts_with_all = ["no_compact", "no_frustum", "fresh"])]
    pub compare: bool,
    /// Pass 2's floor: the same frames with pass 2's shading taken away stage by stage
    /// (pass 2's vertex stage and a constant fragment; the fan positions alone and a
    /// constant fragment; that without the blend), each pass 2 time also as a
    /// multiple of the bare rasterizer's (`floor-raster`). Compacted draw only.
    #[arg(long, conflicts_with_all = ["compare", "no_compact", "fresh"])]
    pub floor: bool,
    /// Print one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// Time the WGSL in this directory (any of the six files `ptkit check --shaders`
    /// reads; missing ones are built in) instead of the built-in shaders.
    #[arg(long, value_name = "DIR")]
    pub shaders: Option<std::path::PathBuf>,
    /// Blend into Rgba16Float even where the adapter can blend Rgba32Float (the
    /// fallback target, docs/gpu.md), to measure what the target format costs.
    #[arg(long)]
    pub half_float: bool,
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
    // `--size` defaults to 512x512.
    let super::common::Scene {
        loaded,
        camera: cam,
        tf,
    } = args.scene.load()?;
    let mesh = &loaded.mesh;
    let ctx = GpuContext::with_options(args.shaders.as_deref(), args.half_float)?;
    let shaders = args
        .shaders
        .as_ref()
        .map_or("built-in".to_string(), |d| d.display().to_string());
    let variants: Vec<Variant> = if args.compare {
        COMPARED.to_vec()
    } else if args.floor {
        crate::bench::floor_variants()
    } else {
        vec![Variant {
            name: "run",
            fresh: args.fresh,
            draw: DrawOptions {
                compact: !args.no_compact,
                frustum: !args.no_compact && !args.no_frustum,
            },
            floor: None,
        }]
    };
    let opts = |v: &Variant| GpuRenderOptions {
        tf_texels: args.scene.tf.tf_table_size,
        cull_empty: !args.no_cull,
        draw: v.draw,
        floor: v.floor,
        sort: args.sort,
        // A bench frame keeps a GPU-sorted order on the device, as a viewer would.
        keep_order: false,
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let mut scene = Scene::new(&ctx, mesh)?;
    let scene_upload = t.elapsed().as_secs_f64();
    let frame = |v: &Variant, scene: &mut Scene| -> anyhow::Result<GpuRender> {
        if v.fresh {
            Ok(crate::gpu::render_gpu(
                &ctx,
                mesh,
                &cam,
                &tf,
                args.method,
                &opts(v),
            )?)
        } else {
            let mut r = scene.render(&cam, &tf, args.method, &opts(v))?;
            r.timings.upload = 0.0;
            Ok(r)
        }
    };
    let timed = time_frames(&variants, args.frames, &mut scene, frame)?;
    let b = Bench {
        args: &args,
        source: &loaded.source,
        tets: mesh.num_tets(),
        cam: &cam,
        ctx: &ctx,
        shaders: &shaders,
        variants: &variants,
        timed: &timed,
        scene_upload,
        scene_transient_bytes: scene.transient_bytes(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&b.json())?);
    } else {
        b.print();
    }
    Ok(ExitCode::SUCCESS)
}

/// What a bench run reports, as JSON or as text.
struct Bench<'a> {
    args: &'a Args,
    source: &'a str,
    tets: usize,
    cam: &'a crate::Camera,
    ctx: &'a GpuContext,
    shaders: &'a str,
    variants: &'a [Variant],
    timed: &'a Timed,
    scene_upload: f64,
    scene_transient_bytes: u64,
}

impl Bench<'_> {
    fn json(&self) -> serde_json::Value {
        let (args, ctx, cam, timed, variants) =
            (self.args, self.ctx, self.cam, self.timed, self.variants);
        let (n, frames, cpu, warm) = (self.tets, &timed.frames, &timed.cpu, &timed.warm);
        let summaries: Vec<serde_json::Value> = variants
            .iter()
            .zip(frames)
            .zip(warm)
            .zip(cpu)
            .map(|(((v, f), w), c)| variant_summary(v, f, &w.timings, c, n))
            .collect();
        let t = &frames[0][0];
        let frame_s = spread(frames[0].iter().map(frame_seconds).collect());
        let pass1 = spread(frames[0].iter().map(|t| t.pass1).collect());
        serde_json::json!({
            "mesh": self.source,
            "tets": n,
            "drawn": t.drawn,
            "culled_fraction": 1.0 - t.drawn as f64 / n.max(1) as f64,
            "method": args.method.name(),
            "width": cam.width,
            "height": cam.height,
            "frames": args.frames,
            "adapter": ctx.adapter,
            "target_format": ctx.target_format,
            "shaders": self.shaders,
            "timer": if ctx.adapter_has_timestamps {
                "wall-clock with a queue wait per stage; pass1_gpu, compact_gpu, pass2_gpu from timestamp queries"
            } else {
                "wall-clock with a queue wait per stage (no timestamp queries)"
            },
            "adapter_has_timestamp_query": ctx.adapter_has_timestamps,
            "resident_bytes_per_tet": t.resident_bytes_per_tet,
            "scene_upload_s": self.scene_upload,
            "scene_transient_bytes": self.scene_transient_bytes,
            "chunks": t.chunks,
            "sort": if t.gpu_sort { "gpu" } else { "cpu" },
            "images_bit_identical": timed.identical,
            "rss_growth_per_frame_bytes": match (timed.rss_start, timed.rss_end) {
                (Some(a), Some(b)) => serde_json::json!((b as f64 - a as f64) / (args.frames * variants.len()) as f64),
                _ => serde_json::Value::Null,
            },
            // The first variant's figures (the only one without --compare).
            "warmup_frame_s": summaries[0]["warmup_frame_s"],
            "stages_s": summaries[0]["stages_s"],
            "tets_per_s": n as f64 / frame_s.median,
            "pass1_tets_per_s": t.drawn as f64 / pass1.median,
            "variants": summaries,
            "floor": args.floor.then(|| floor_rows(variants, frames)),
        })
    }

    fn print(&self) {
        let (args, ctx, cam, timed) = (self.args, self.ctx, self.cam, self.timed);
        let (n, frames, cpu) = (self.tets, &timed.frames, &timed.cpu);
        let t = &frames[0][0];
        let frame_s = spread(frames[0].iter().map(frame_seconds).collect());
        let pass1 = spread(frames[0].iter().map(|t| t.pass1).collect());
        let shaders = self.shaders;
        println!("adapter: {}", ctx.adapter);
        println!("target: {:?}; shaders: {shaders}", ctx.target_format);
        println!(
            "sort: {} (--sort {})",
            if t.gpu_sort { "gpu" } else { "cpu" },
            args.sort.name()
        );
        println!(
            "timer: wall-clock with a queue wait per stage; {}",
            if ctx.adapter_has_timestamps {
                "*_gpu from GPU timestamp queries"
            } else {
                "adapter has no timestamp queries"
            }
        );
        println!(
            "mesh: {} ({n} tets, {} drawn after the empty-space cull, {:.1}% culled), {}x{}, {}, {} frames",
            self.source,
            t.drawn,
            100.0 * (1.0 - t.drawn as f64 / n.max(1) as f64),
            cam.width,
            cam.height,
            args.method.name(),
            args.frames
        );
        for ((v, f), c) in self.variants.iter().zip(frames).zip(cpu) {
            println!(
                "variant {}: {} triangles, {} allocations per frame",
                v.name, f[0].triangles, f[0].allocations
            );
            if !c.is_empty() {
                let s = spread(c.clone());
                println!(
                    "process CPU s/frame (all threads): median {:.3}, min {:.3}, max {:.3}",
                    s.median, s.min, s.max
                );
            }
            println!(
                "{:<11} {:>10} {:>10} {:>10}",
                "stage", "median s", "min s", "max s"
            );
            for (name, st) in STAGES {
                let s = spread(f.iter().map(st).collect());
                println!(
                    "{name:<11} {:>10.4} {:>10.4} {:>10.4}",
                    s.median, s.min, s.max
                );
            }
        }
        if args.compare {
            println!("images bit-identical across variants: {}", timed.identical);
        }
        if args.floor {
            println!(
                "pass 2 against its floor (medians; wall: submission to queue idle, the compaction included; gpu: the render pass on the device's clock)"
            );
            println!(
                "{:<20} {:>10} {:>8} {:>10} {:>8}",
                "variant", "pass2 s", "× raster", "gpu s", "× raster"
            );
            for row in floor_rows(self.variants, frames) {
                println!(
                    "{:<20} {:>10.4} {:>8.2} {:>10.4} {:>8.2}",
                    row.name, row.wall, row.wall_ratio, row.gpu, row.gpu_ratio
                );
            }
        }
        println!(
            "throughput: {:.3} M tets/s full frame, pass 1 {:.2} M tets/s (drawn tets); resident {:.1} bytes/tet; scene upload {:.3} s",
            n as f64 / frame_s.median / 1e6,
            t.drawn as f64 / pass1.median / 1e6,
            t.resident_bytes_per_tet,
            self.scene_upload
        );
    }
}

fn variant_summary(
    v: &Variant,
    frames: &[StageTimings],
    warm: &StageTimings,
    cpu: &[f64],
    n: usize,
) -> serde_json::Value {
    let stages: serde_json::Map<String, serde_json::Value> = STAGES
        .iter()
        .map(|(k, f)| {
            (
                k.to_string(),
                serde_json::to_value(spread(frames.iter().map(f).collect())).unwrap_or_default(),
            )
        })
        .collect();
    let frame = spread(frames.iter().map(frame_seconds).collect());
    let pass1 = spread(frames.iter().map(|t| t.pass1).collect());
    let t = &frames[0];
    serde_json::json!({
        "name": v.name,
        "fresh": v.fresh,
        "compact": v.draw.compact,
        "frustum": v.draw.frustum,
        "triangles": t.triangles,
        "allocations_per_frame": t.allocations,
        "warmup_allocations": warm.allocations,
        "warmup_frame_s": frame_seconds(warm),
        "stages_s": stages,
        "tets_per_s": n as f64 / frame.median,
        "pass1_tets_per_s": t.drawn as f64 / pass1.median,
        "cpu_s_per_frame": (!cpu.is_empty()).then(|| spread(cpu.to_vec())),
    })
}

/// One variant's pass 2 against the bare rasterizer's (`--floor`).
#[derive(serde::Serialize)]
struct FloorRow {
    name: &'static str,
    /// Median pass 2 wall seconds, and as a multiple of `floor-raster`'s.
    wall: f64,
    wall_ratio: f64,
    /// Median render-pass seconds on the device's clock (NaN without timestamps).
    gpu: f64,
    gpu_ratio: f64,
}

fn floor_rows(variants: &[Variant], frames: &[Vec<StageTimings>]) -> Vec<FloorRow> {
    let median = |f: &[StageTimings], st: fn(&StageTimings) -> f64| {
        spread(f.iter().map(st).collect()).median
    };
    let wall = |t: &StageTimings| t.pass2;
    let gpu = |t: &StageTimings| t.pass2_gpu.unwrap_or(f64::NAN);
    let raster = variants
        .iter()
        .position(|v| v.floor == Some(crate::gpu::floor::Floor::Raster))
        .map(|i| (median(&frames[i], wall), median(&frames[i], gpu)));
    let (w0, g0) = raster.unwrap_or((f64::NAN, f64::NAN));
    variants
        .iter()
        .zip(frames)
        .map(|(v, f)| {
            let (w, g) = (median(f, wall), median(f, gpu));
            FloorRow {
                name: v.name,
                wall: w,
                wall_ratio: w / w0,
                gpu: g,
                gpu_ratio: g / g0,
            }
        })
        .collect()
}
