//! The measuring behind `ptkit bench`: the rendering variants, the per-stage timings of
//! frames in rounds (wall-clock, and the process's CPU seconds and resident size on
//! Linux), their spreads, and the images' bit identity across variants.

use crate::gpu::floor::Floor;
use crate::gpu::{DrawOptions, GpuRender, Scene, StageTimings};

/// Median, minimum and maximum of one stage over the timed frames.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

pub fn spread(mut v: Vec<f64>) -> Spread {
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
pub type Stage = fn(&StageTimings) -> f64;

pub const STAGES: [(&str, Stage); 11] = [
    ("upload", |t| t.upload),
    ("sort", |t| t.sort),
    ("cull", |t| t.cull),
    ("pass1", |t| t.pass1),
    ("pass1_gpu", |t| t.pass1_gpu.unwrap_or(f64::NAN)),
    ("tables", |t| t.tables),
    ("pass2", |t| t.pass2),
    ("compact_gpu", |t| t.compact_gpu.unwrap_or(f64::NAN)),
    ("pass2_gpu", |t| t.pass2_gpu.unwrap_or(f64::NAN)),
    ("readback", |t| t.readback),
    ("frame", frame_seconds),
];

/// One way of rendering the frames.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    pub name: &'static str,
    pub fresh: bool,
    pub draw: DrawOptions,
    /// Pass 2's floor instead of pass 2 (`--floor`).
    pub floor: Option<Floor>,
}

const FULL: DrawOptions = DrawOptions {
    compact: false,
    frustum: false,
};
const COMPACT: DrawOptions = DrawOptions {
    compact: true,
    frustum: false,
};
const FRUSTUM: DrawOptions = DrawOptions {
    compact: true,
    frustum: true,
};

pub const COMPARED: [Variant; 4] = [
    Variant {
        name: "fresh-full",
        fresh: true,
        draw: FULL,
        floor: None,
    },
    Variant {
        name: "scene-full",
        fresh: false,
        draw: FULL,
        floor: None,
    },
    Variant {
        name: "scene-compact",
        fresh: false,
        draw: COMPACT,
        floor: None,
    },
    Variant {
        name: "scene-compact-frustum",
        fresh: false,
        draw: FRUSTUM,
        floor: None,
    },
];

/// `--floor`: pass 2, then its floors, on the compacted draw with the frustum cull.
pub fn floor_variants() -> Vec<Variant> {
    let pass2 = Variant {
        name: "pass2",
        fresh: false,
        draw: FRUSTUM,
        floor: None,
    };
    std::iter::once(pass2)
        .chain(Floor::ALL.map(|f| Variant {
            name: f.name(),
            floor: Some(f),
            ..pass2
        }))
        .collect()
}

/// CPU seconds (user + system, all threads) this process has used (Linux, 10 ms
/// ticks; `None` elsewhere). On a software rasterizer this is the work done, which
/// other processes on the same cores do not inflate the way they inflate wall time.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14, 15.
    let rest = stat.get(stat.rfind(')')? + 2..)?;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Resident set size of this process in bytes (Linux; `None` elsewhere).
pub fn rss_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

pub fn frame_seconds(t: &StageTimings) -> f64 {
    t.upload + t.sort + t.cull + t.pass1 + t.tables + t.pass2 + t.readback
}

/// The timed frames of every variant, in rounds.
pub struct Timed {
    /// The warm-up frame of each variant (pipelines built in the first).
    pub warm: Vec<GpuRender>,
    /// Per variant, the timings of each frame.
    pub frames: Vec<Vec<StageTimings>>,
    /// Per variant, the process CPU seconds of each frame (empty off Linux).
    pub cpu: Vec<Vec<f64>>,
    /// Every image has the bits of the first variant's warm-up image.
    pub identical: bool,
    pub rss_start: Option<u64>,
    pub rss_end: Option<u64>,
}

/// One warm-up frame per variant, then `rounds` rounds of one frame per variant.
pub fn time_frames<E>(
    variants: &[Variant],
    rounds: usize,
    scene: &mut Scene,
    frame: impl Fn(&Variant, &mut Scene) -> Result<GpuRender, E>,
) -> Result<Timed, E> {
    let mut warm = Vec::new();
    for v in variants {
        warm.push(frame(v, scene)?);
    }
    let reference = warm[0].image.clone();
    let mut identical = true;
    let rss_start = rss_bytes();
    let mut frames: Vec<Vec<StageTimings>> = vec![Vec::with_capacity(rounds); variants.len()];
    let mut cpu: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); variants.len()];
    for _ in 0..rounds {
        for (i, v) in variants.iter().enumerate() {
            let c0 = cpu_seconds();
            let r = frame(v, scene)?;
            if let (Some(a), Some(b)) = (c0, cpu_seconds()) {
                cpu[i].push(b - a);
            }
            identical &= same_bits(&reference, &r.image);
            frames[i].push(r.timings);
        }
    }
    Ok(Timed {
        warm,
        frames,
        cpu,
        identical,
        rss_start,
        rss_end: rss_bytes(),
    })
}

pub fn same_bits(a: &crate::Image, b: &crate::Image) -> bool {
    a.width == b.width
        && a.height == b.height
        && (0..a.height).all(|y| {
            (0..a.width).all(|x| a.get(x, y).map(f32::to_bits) == b.get(x, y).map(f32::to_bits))
        })
}
