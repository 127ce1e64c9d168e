//! The coverage probe: does this adapter's rasterizer follow
//! [`CoverageRule::Nearest`] at 8 sub-pixel bits? (docs/tolerances.md "Coverage").
//!
//! It draws a few thousand small triangles, each alone in a 4×4-pixel cell, through
//! the hand-off pass 2 uses (`shaders/coverage_probe.wgsl`), and compares every pixel
//! of every cell with the rule's prediction. Each triangle has an edge laid within
//! 0.75/256 px of a pixel centre, and a quarter are slivers 0.2/256 to 3/256 px thin that
//! the snapping may turn over (and the back-face cull then drops), so the snapping, not
//! the exact triangle, decides most of those centres. The rule is taken when no decided
//! prediction is wrong and enough of them differ from the unsnapped triangle's answer;
//! otherwise the budget keeps its rule-free coverage bound. One draw of 2,048
//! triangles on a 64×64 target: milliseconds.

use super::bind::{buffer, params_entry, storage_entry};
use super::context::GpuDevice;
use super::readback::read_target;
use super::scratch::TargetBuffers;
use super::Result;
use crate::raster_rule::{viewport_error, CoverageRule, SnapTriangle};
use glam::DVec2;
use rand::{Rng, SeedableRng};
use wgpu::util::DeviceExt;

const SIZE: u32 = 64;
const CELL: u32 = 4;
const ROUNDS: u32 = 8;
/// The rule's bits; the probe tests this one.
const BITS: i32 = 8;
/// Decided predictions that differ from the unsnapped triangle's answer, at least.
const MIN_SENSITIVE: usize = 100;

/// What the probe found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct CoverageProbe {
    /// The rule the budget may use: `Nearest` if every decided prediction held.
    #[serde(skip)]
    pub rule: CoverageRule,
    /// Pixels (of cells) whose coverage the rule decided.
    pub decided: usize,
    /// Of those, where the snapped answer differs from the exact triangle's.
    pub sensitive: usize,
    /// Decided predictions the rasterizer contradicted.
    pub mismatches: usize,
}

impl CoverageProbe {
    pub fn summary(&self) -> String {
        format!(
            "coverage rule {}: {} probe pixels decided, {} by the snapping, {} contradicted",
            self.rule.label(),
            self.decided,
            self.sensitive,
            self.mismatches
        )
    }
}

/// Runs the probe on `ctx` for the rule the budget knows (8 bits).
pub fn probe_coverage(ctx: &GpuDevice) -> Result<CoverageProbe> {
    probe_rule(ctx, CoverageRule::Nearest { bits: BITS })
}

/// The probe of `rule` (the tests show that neighbouring bit counts fail it).
pub fn probe_rule(ctx: &GpuDevice, rule: CoverageRule) -> Result<CoverageProbe> {
    let dev = &ctx.device;
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("coverage_probe"),
        source: wgpu::ShaderSource::Wgsl(super::shaders::coverage_probe_source().into()),
    });
    let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("coverage_probe"),
        entries: &[
            params_entry(0, wgpu::ShaderStages::VERTEX),
            storage_entry(1, true, wgpu::ShaderStages::VERTEX),
        ],
    });
    let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("coverage_probe"),
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
    });
    let format = ctx.target_format;
    let pipeline = dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("coverage_probe"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("probe_vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        // Pass 2's own: positive in pixel coordinates is the front face.
        primitive: super::pass2::fan_primitive(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("probe_fs"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: format.wgpu(),
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    let half = (0.5 * SIZE as f64) as f32;
    let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("coverage_probe params"),
        contents: bytemuck::cast_slice(&[half, half, 0.0, 0.0]),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let target = TargetBuffers::new(dev, format, SIZE, SIZE);
    let view = target.texture.create_view(&Default::default());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    let mut found = CoverageProbe {
        rule: CoverageRule::Unknown,
        decided: 0,
        sensitive: 0,
        mismatches: 0,
    };
    let cells = SIZE / CELL;
    for _ in 0..ROUNDS {
        let tris: Vec<[DVec2; 3]> = (0..cells * cells)
            .map(|c| probe_triangle(&mut rng, c % cells, c / cells))
            .collect();
        let corners: Vec<f32> = tris
            .iter()
            .flat_map(|t| t.iter().flat_map(|v| [v.x as f32, v.y as f32]))
            .collect();
        let corners = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("coverage_probe corners"),
            contents: bytemuck::cast_slice(&corners),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("coverage_probe"),
            layout: &bgl,
            entries: &[buffer(0, &params), buffer(1, &corners)],
        });
        let mut enc = dev.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("coverage_probe"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.draw(0..3 * tris.len() as u32, 0..1);
        }
        ctx.queue.submit([enc.finish()]);
        let image = read_target(ctx, &target.texture, &target.staging, format, SIZE, SIZE)?;
        for (c, t) in tris.iter().enumerate() {
            let (cx, cy) = (c as u32 % cells * CELL, c as u32 / cells * CELL);
            // The f32 corners as the GPU got them, with the hand-off's own rounding.
            let v = t.map(|p| DVec2::new(p.x as f32 as f64, p.y as f32 as f64));
            let tri = SnapTriangle {
                v,
                err: v.map(|p| {
                    viewport_error(p.x, half as f64).max(viewport_error(p.y, half as f64))
                }),
            };
            for py in cy..cy + CELL {
                for px in cx..cx + CELL {
                    let Some(want) = rule.covers(&tri, 1.0, px as i64, py as i64, SIZE, SIZE)
                    else {
                        continue;
                    };
                    let got = image.get(px, py)[0] > 0.5;
                    found.decided += 1;
                    found.mismatches += usize::from(got != want);
                    let centre = DVec2::new(px as f64 + 0.5, py as f64 + 0.5);
                    found.sensitive += usize::from(strictly_inside(&v, centre) != want);
                }
            }
        }
    }
    if found.mismatches == 0 && found.sensitive >= MIN_SENSITIVE {
        found.rule = rule;
    }
    Ok(found)
}

/// Whether `c` lies strictly inside the positively wound triangle `v`.
fn strictly_inside(v: &[DVec2; 3], c: DVec2) -> bool {
    (0..3).all(|k| (v[(k + 1) % 3] - v[k]).perp_dot(c - v[k]) > 0.0)
}

/// A triangle inside cell (`cx`, `cy`) (in cells) with an edge within 0.75/256 px of
/// one of the cell's pixel centres, wound positively in pixel coordinates.
fn probe_triangle(rng: &mut impl Rng, cx: u32, cy: u32) -> [DVec2; 3] {
    let origin = DVec2::new((cx * CELL) as f64, (cy * CELL) as f64);
    // One of the cell's four inner centres: 1.4 px of room on every side.
    let s = origin
        + DVec2::new(
            1.5 + rng.random_range(0..2) as f64,
            1.5 + rng.random_range(0..2) as f64,
        );
    let theta = rng.random_range(0.0..std::f64::consts::TAU);
    let dir = DVec2::new(theta.cos(), theta.sin());
    let normal = dir.perp();
    let step = 1.0 / 256.0;
    let foot = s + normal * rng.random_range(-0.75..0.75) * step;
    let a = foot + dir * rng.random_range(-1.4..-0.3);
    let b = foot + dir * rng.random_range(0.3..1.4);
    let height = if rng.random_range(0..4) == 0 {
        rng.random_range(0.2..3.0) * step
    } else {
        rng.random_range(0.4..1.3)
    };
    let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let c = 0.5 * (a + b) + dir * rng.random_range(-0.5..0.5) + normal * side * height;
    let clamp = |p: DVec2| p.clamp(origin + 0.05, origin + (CELL as f64 - 0.05));
    let (a, b, c) = (clamp(a), clamp(b), clamp(c));
    if (b - a).perp_dot(c - a) >= 0.0 {
        [a, b, c]
    } else {
        [a, c, b]
    }
}
