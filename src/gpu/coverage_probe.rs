//! The rasterizer probe: the properties of this adapter's rasterizer that the L2 budget
//! depends on ([`RasterProperties`], docs/tolerances.md "Coverage"), measured at
//! start-up instead of assumed.
//!
//! It draws a few thousand small triangles, each alone in a 4×4-pixel cell, through
//! the hand-off pass 2 uses (`shaders/coverage_probe.wgsl`), and compares every pixel
//! of every cell with [`CoverageRule::Nearest`]'s prediction at a given sub-pixel
//! precision. Each triangle has an edge laid within 0.75 of a grid step of a pixel
//! centre, and a quarter are slivers 0.2 to 3 steps thin that the snapping may turn
//! over (and the back-face cull then drops), so the snapping, not the exact triangle,
//! decides most of those centres. A rule is taken when no decided prediction is wrong
//! and enough of them differ from the unsnapped triangle's answer. The precisions
//! tried are 8 bits first (D3D's and most desktop GPUs'), then the rest from Vulkan's
//! minimum of 4 up to 12; the first that holds gives the sub-pixel bits, and where
//! none does the budget takes the minimum with no coverage rule.
//!
//! The same draws carry an attribute with a steep gradient (up to ~10 per pixel) on
//! the non-sliver triangles: where every covered centre's value is the exact plane's
//! within f32 rounding, the planes are set up from unsnapped vertices; else from
//! snapped ones (and the worst deviation, as the vertex move it amounts to, is
//! reported against the snapped-plane bound). One probe is one draw of 2,048
//! triangles on a 64×64 target per round: milliseconds.

use super::api;
use super::bind::{buffer, params_entry, storage_entry};
use super::context::{GpuDevice, TargetFormat};
use super::readback::read_target;
use super::scratch::TargetBuffers;
use super::Result;
use crate::raster_rule::{
    handoff_error, CoverageRule, PlaneSetup, RasterProperties, SnapTriangle, Source,
    MIN_SUBPIXEL_BITS,
};
use glam::DVec2;
use rand::{Rng, SeedableRng};

const SIZE: u32 = 64;
const CELL: u32 = 4;
const ROUNDS: u32 = 8;
/// The sub-pixel precisions tried, in this order.
const BITS_TRIED: [i32; 9] = [8, 4, 5, 6, 7, 9, 10, 11, 12];
/// Decided predictions that differ from the unsnapped triangle's answer, at least.
const MIN_SENSITIVE: usize = 100;
/// Covered centres of non-sliver triangles whose attribute is compared, at least.
const MIN_PLANE_PIXELS: usize = 500;
/// f32 ulps allowed an exact plane's value at a centre: the set-up and evaluation of
/// `raster_rule`'s plane term (`ulps::INTERP_PLANE` + `INTERP_DIVIDE` = 9) with room.
const PLANE_ULPS: f64 = 32.0;

/// What one probe of one coverage rule found.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CoverageProbe {
    /// The rule the budget may use: `Nearest` if every decided prediction held.
    #[serde(serialize_with = "crate::raster_rule::serialize_label")]
    pub rule: CoverageRule,
    /// Pixels (of cells) whose coverage the rule decided.
    pub decided: usize,
    /// Of those, where the snapped answer differs from the exact triangle's.
    pub sensitive: usize,
    /// Decided predictions the rasterizer contradicted.
    pub mismatches: usize,
    /// Covered centres of non-sliver triangles whose attribute was compared.
    pub plane_pixels: usize,
    /// Of those, the ones off the exact plane by more than f32 rounding.
    pub plane_off: usize,
    /// The largest deviation from the exact plane over |∇a|: the vertex move (pixels)
    /// it amounts to.
    pub plane_worst_move: f64,
}

impl CoverageProbe {
    /// Nothing decided yet: the rule `Unknown`, every count 0.
    fn nothing() -> CoverageProbe {
        CoverageProbe {
            rule: CoverageRule::Unknown,
            decided: 0,
            sensitive: 0,
            mismatches: 0,
            plane_pixels: 0,
            plane_off: 0,
            plane_worst_move: 0.0,
        }
    }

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

/// The probe's findings: the properties the budget uses, and the probe of each
/// precision tried (the last one the one that held, if any).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RasterProbe {
    pub properties: RasterProperties,
    pub tried: Vec<CoverageProbe>,
    /// The attribute planes' worst vertex-equivalent move beyond what the snapped-plane
    /// bound allows (`RasterProperties::plane_move`): a deviation from every model
    /// the budget has, which the check reports.
    pub plane_deviation: Option<f64>,
}

impl RasterProbe {
    /// The lines `ptkit check` prints: each property with its source, then the probe.
    pub fn describe(&self) -> Vec<String> {
        // wgpu 30 reaches Vulkan's `subPixelPrecisionBits` only through `unsafe` HAL
        // access, which the workspace forbids: the limit is not read.
        let mut lines =
            vec!["rasterizer limits: not readable through wgpu; measured by the probe".to_string()];
        lines.extend(self.properties.describe());
        if let Some(last) = self.tried.last() {
            lines.push(format!(
                "probe: {}; attributes at {} centres, {} off the exact plane (worst as a vertex move of {:.2e} px)",
                last.summary(),
                last.plane_pixels,
                last.plane_off,
                last.plane_worst_move
            ));
        }
        if let Some(m) = self.plane_deviation {
            lines.push(format!(
                "DEVIATION: attribute planes off by a vertex move of {m:.3e} px, beyond the {:.3e} px that snapping to the 2^-{} grid allows",
                self.properties.plane_move(),
                self.properties.subpixel_bits
            ));
        }
        lines
    }
}

/// Measures this adapter's [`RasterProperties`].
pub fn probe_rasterizer(ctx: &GpuDevice) -> Result<RasterProbe> {
    let mut tried = Vec::new();
    let mut held = None;
    for bits in BITS_TRIED {
        let found = probe_rule(ctx, CoverageRule::Nearest { bits })?;
        tried.push(found);
        if found.rule != CoverageRule::Unknown {
            held = Some(bits);
            break;
        }
    }
    let planes_seen = tried[0];
    let (subpixel_bits, from) = match held {
        Some(bits) => (bits, Source::Probe),
        None => (MIN_SUBPIXEL_BITS, Source::Minimum),
    };
    // Half floats cannot tell an exact plane from a snapped one at 8 bits.
    let planes_measured = ctx.target_format == TargetFormat::Rgba32Float
        && planes_seen.plane_pixels >= MIN_PLANE_PIXELS;
    let (planes, planes_from) = if !planes_measured {
        (PlaneSetup::Snapped, Source::Minimum)
    } else if planes_seen.plane_off == 0 {
        (PlaneSetup::Unsnapped, Source::Probe)
    } else {
        (PlaneSetup::Snapped, Source::Probe)
    };
    let properties = RasterProperties {
        subpixel_bits,
        subpixel_bits_from: from,
        coverage: held.map_or(CoverageRule::Unknown, |bits| CoverageRule::Nearest { bits }),
        coverage_from: from,
        planes,
        planes_from,
    };
    let worst = tried
        .iter()
        .map(|p| p.plane_worst_move)
        .fold(0.0f64, f64::max);
    let plane_deviation = (planes_measured
        && worst > properties.plane_move() * (1.0 + 1e-3)
        && planes == PlaneSetup::Snapped)
        .then_some(worst);
    Ok(RasterProbe {
        properties,
        tried,
        plane_deviation,
    })
}

/// The probe of `rule` (the tests show that neighbouring bit counts fail it).
pub fn probe_rule(ctx: &GpuDevice, rule: CoverageRule) -> Result<CoverageProbe> {
    let CoverageRule::Nearest { bits } = rule else {
        return Ok(CoverageProbe::nothing());
    };
    let step = f64::powi(2.0, -bits);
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
    let layout = dev.create_pipeline_layout(&api::PipelineLayoutDescriptor {
        label: Some("coverage_probe"),
        bind_group_layouts: &[&bgl],
    });
    let format = ctx.target_format;
    let pipeline = dev.create_render_pipeline(&api::RenderPipelineDescriptor {
        label: Some("coverage_probe"),
        layout: &layout,
        module: &module,
        vertex_entry: "probe_vs",
        fragment_entry: "probe_fs",
        constants: &[],
        // Pass 2's own: positive in pixel coordinates is the front face.
        primitive: super::raster_state::fan_primitive(),
        target: wgpu::ColorTargetState {
            format: format.wgpu(),
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        },
    });
    let half = (0.5 * SIZE as f64) as f32;
    let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("coverage_probe params"),
        contents: bytemuck::cast_slice(&[half, half, 0.0, 0.0]),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let target = TargetBuffers::new(ctx, format, SIZE, SIZE);
    let view = target.texture.create_view(&Default::default());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    let mut found = CoverageProbe::nothing();
    let cells = SIZE / CELL;
    for _ in 0..ROUNDS {
        let tris: Vec<ProbeTriangle> = (0..cells * cells)
            .map(|c| probe_triangle(&mut rng, c % cells, c / cells, step))
            .collect();
        let corners: Vec<f32> = tris
            .iter()
            .flat_map(|t| {
                (0..3).flat_map(|k| [t.v[k].x as f32, t.v[k].y as f32, t.a[k] as f32, 0.0])
            })
            .collect();
        let corners = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("coverage_probe corners"),
            contents: bytemuck::cast_slice(&corners),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let bind = dev.create_bind_group(&api::BindGroupDescriptor {
            label: Some("coverage_probe"),
            layout: &bgl,
            entries: &[buffer(0, &params), buffer(1, &corners)],
        });
        let mut enc = dev.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&api::RenderPassDescriptor {
                view: &view,
                clear: Some(wgpu::Color::TRANSPARENT),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind);
            pass.draw(0..3 * tris.len() as u32, 0..1);
        }
        ctx.queue.submit([enc.finish()]);
        let image = read_target(ctx, &target.texture, &target.staging, format, SIZE, SIZE)?;
        for (c, t) in tris.iter().enumerate() {
            let (cx, cy) = (c as u32 % cells * CELL, c as u32 / cells * CELL);
            // The f32 corners as the GPU got them, with the hand-off's own rounding.
            let v =
                t.v.map(|p| DVec2::new(p.x as f32 as f64, p.y as f32 as f64));
            let a = t.a.map(|x| x as f32 as f64);
            let tri = SnapTriangle {
                v,
                err: v.map(|p| handoff_error(p, SIZE, SIZE)),
            };
            let plane = (!t.sliver).then(|| Plane::through(&v, &a)).flatten();
            for py in cy..cy + CELL {
                for px in cx..cx + CELL {
                    let pixel = image.get(px, py);
                    let got = pixel[0] > 0.5;
                    let centre = DVec2::new(px as f64 + 0.5, py as f64 + 0.5);
                    if let (true, Some(plane)) = (got, &plane) {
                        let off = (f64::from(pixel[1]) - plane.at(centre)).abs();
                        let exact = PLANE_ULPS * f64::from(f32::EPSILON) * 0.5 * plane.magnitude;
                        found.plane_pixels += 1;
                        found.plane_off += usize::from(off > exact);
                        if off > exact {
                            found.plane_worst_move = found.plane_worst_move.max(off / plane.slope);
                        }
                    }
                    let Some(want) = rule.covers(&tri, 1.0, px as i64, py as i64, SIZE, SIZE)
                    else {
                        continue;
                    };
                    found.decided += 1;
                    found.mismatches += usize::from(got != want);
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

/// An attribute's exact plane over a probe triangle (pixels).
struct Plane {
    origin: DVec2,
    value: f64,
    gradient: DVec2,
    /// |∇a|, per pixel.
    slope: f64,
    /// The magnitude f32 rounds the plane's evaluation of: the largest value plus the
    /// slope times the largest coordinate and the extent.
    magnitude: f64,
}

impl Plane {
    fn through(v: &[DVec2; 3], a: &[f64; 3]) -> Option<Plane> {
        let (d1, d2) = (v[1] - v[0], v[2] - v[0]);
        let det = d1.perp_dot(d2);
        if det == 0.0 {
            return None;
        }
        let (e1, e2) = (a[1] - a[0], a[2] - a[0]);
        let gradient = DVec2::new(e1 * d2.y - e2 * d1.y, d1.x * e2 - d2.x * e1) / det;
        let slope = gradient.length();
        let largest = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let coordinate = v.iter().fold(0.0f64, |m, p| m.max(p.abs().max_element()));
        Some(Plane {
            origin: v[0],
            value: a[0],
            gradient,
            slope,
            magnitude: largest + slope * (coordinate + CELL as f64),
        })
    }

    fn at(&self, c: DVec2) -> f64 {
        self.value + self.gradient.dot(c - self.origin)
    }
}

/// Whether `c` lies strictly inside the positively wound triangle `v`.
fn strictly_inside(v: &[DVec2; 3], c: DVec2) -> bool {
    (0..3).all(|k| (v[(k + 1) % 3] - v[k]).perp_dot(c - v[k]) > 0.0)
}

/// One probe triangle: its corners (pixels), their attribute, and whether it is one
/// of the slivers (whose steep planes the attribute comparison leaves out).
struct ProbeTriangle {
    v: [DVec2; 3],
    a: [f64; 3],
    sliver: bool,
}

/// A triangle inside cell (`cx`, `cy`) (in cells) with an edge within 0.75 `step` of
/// one of the cell's pixel centres, wound positively in pixel coordinates.
fn probe_triangle(rng: &mut impl Rng, cx: u32, cy: u32, step: f64) -> ProbeTriangle {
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
    let foot = s + normal * rng.random_range(-0.75..0.75) * step;
    let a = foot + dir * rng.random_range(-1.4..-0.3);
    let b = foot + dir * rng.random_range(0.3..1.4);
    let sliver = rng.random_range(0..4) == 0;
    let height = if sliver {
        rng.random_range(0.2..3.0) * step
    } else {
        rng.random_range(0.4..1.3)
    };
    let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let c = 0.5 * (a + b) + dir * rng.random_range(-0.5..0.5) + normal * side * height;
    let clamp = |p: DVec2| p.clamp(origin + 0.05, origin + (CELL as f64 - 0.05));
    let (a, b, c) = (clamp(a), clamp(b), clamp(c));
    let values: [f64; 3] = std::array::from_fn(|_| rng.random_range(0.0..4.0));
    let v = if (b - a).perp_dot(c - a) >= 0.0 {
        [a, b, c]
    } else {
        [a, c, b]
    };
    ProbeTriangle {
        v,
        a: values,
        sliver,
    }
}
