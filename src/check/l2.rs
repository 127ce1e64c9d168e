//! Level L2: the GPU image against the oracle image with the same method, the GPU's
//! own visibility order, the same TF table and the same Ψ / pre-integration tables.
//!
//! The gate is a per-pixel error budget derived from the scene (docs/tolerances.md),
//! not a tuned number: every segment on a pixel's ray may be off by what f32 rounding
//! and the rasterizer's sub-pixel vertex snapping do to its thickness and scalars,
//! propagated through the integration's Lipschitz constants; blending adds rounding
//! per segment; and a pixel whose centre lies on a projected edge may see one tet more
//! or less on the GPU (the coverage rule), which the neighbourhood allowance covers.

use crate::reference::raycast::per_pixel;
use crate::reference::record::tet_record;
use crate::reference::{Camera, Image, TetMesh, TransferFunction};
use rayon::prelude::*;
use serde::Serialize;

/// f32 unit roundoff.
const U: f64 = 1.0 / 16_777_216.0;
/// Rasterizer sub-pixel precision: Vulkan guarantees ≥ 4 bits, lavapipe and desktop
/// GPUs have 8. A snapped vertex moves at most half a step; we take a whole step (the
/// barycentric evaluation at the pixel centre adds its own rounding).
pub const SUBPIXEL_BITS: i32 = 8;
/// Rounding ulps granted per f32 evaluation chain: the thickness at the thick vertex is
/// a difference of two depths, each a projection and an interpolation of a few
/// operations (≤ 8 ulps of the depth magnitude each); interpolation, table lookups and
/// exp add a few ulps of the result.
const CHAIN_ULPS: f64 = 16.0;

/// The TF's constants that bound how an input error becomes an output error.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct TfBounds {
    pub tau_max: f64,
    pub k_max: f64,
    /// Largest |dτ/ds| and |dk/ds| over the TF's pieces.
    pub dtau_ds: f64,
    pub dk_ds: f64,
    pub s_abs: f64,
}

impl TfBounds {
    pub fn of(tf: &TransferFunction) -> TfBounds {
        let p = tf.points();
        let mut b = TfBounds {
            tau_max: 0.0,
            k_max: 0.0,
            dtau_ds: 0.0,
            dk_ds: 0.0,
            s_abs: 0.0,
        };
        for (i, q) in p.iter().enumerate() {
            b.tau_max = b.tau_max.max(q.tau);
            b.k_max = b.k_max.max(q.k.iter().fold(0.0, |a: f64, &x| a.max(x)));
            b.s_abs = b.s_abs.max(q.s.abs());
            if i > 0 {
                let ds = q.s - p[i - 1].s;
                b.dtau_ds = b.dtau_ds.max((q.tau - p[i - 1].tau).abs() / ds);
                for c in 0..3 {
                    b.dk_ds = b.dk_ds.max((q.k[c] - p[i - 1].k[c]).abs() / ds);
                }
            }
        }
        b
    }
}

/// Per-tet bounds on |ΔC| + |Δα| of one segment through the tet: `.0` from f32
/// rounding of the segment's thickness and scalars, `.1` from coverage (the
/// rasterizer snaps fan corners to 2^-SUBPIXEL_BITS px, so a pixel centre that close
/// to the tet's projected outline may be covered or not; the thickness vanishes on the
/// outline, so what is gained or lost there is at most the outline value plus
/// |∇l|·δ).
///
/// A thickness error e_l moves α by ≤ τ_max e_l and C by ≤ 3 k_max τ_max e_l
/// (|∂Ψ/∂D_f| ≤ 1/2, |∂Ψ/∂D_b| ≤ 1/6, |∂ζ/∂D| ≤ 1/2, each D = τ l); a scalar error e_s
/// moves τ by L_τ e_s and k by L_k e_s.
pub fn segment_budget(mesh: &TetMesh, cam: &Camera, t: usize, tf: &TfBounds) -> (f64, f64) {
    let p = mesh.tet_positions(t);
    let s = mesh.tet_scalars(t);
    let rec = tet_record(&p, &s, cam);
    if rec.class_id == 0 {
        return (0.0, 0.0);
    }
    let q = p.map(|v| cam.project(v));
    let hull = &rec.projection.hull;
    let tv = rec.thick_vertex;
    // Largest thickness gradient over the fan triangles (thick vertex, a, b): the
    // thickness is rec.thickness at the thick vertex and 0 at the hull corners, so
    // its gradient is rec.thickness / (twice the area / |b − a|).
    let mut g_l: f64 = 0.0;
    for i in 0..hull.len() {
        let a = q[hull[i]];
        let b = q[hull[(i + 1) % hull.len()]];
        let area2 = ((a[0] - tv[0]) * (b[1] - tv[1]) - (a[1] - tv[1]) * (b[0] - tv[0])).abs();
        if area2 == 0.0 {
            // Classes 3 and 4: the hull edges through the thick vertex are no fan
            // triangles.
            continue;
        }
        g_l = g_l.max(rec.thickness * (b[0] - a[0]).hypot(b[1] - a[1]) / area2);
    }
    let delta = f64::powi(2.0, -SUBPIXEL_BITS);
    let extent = p.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    let depth_scale = q.iter().fold(0.0f64, |a, v| a.max(v[2].abs())) + extent;
    let s_scale = s.iter().fold(tf.s_abs, |a, x| a.max(x.abs()));
    let e_l = CHAIN_ULPS * U * depth_scale;
    let e_s = CHAIN_ULPS * U * s_scale;
    let a = tf.tau_max * (1.0 + 3.0 * tf.k_max);
    let b = rec.thickness * tf.dtau_ds * (1.0 + 3.0 * tf.k_max) + 2.0 * tf.dk_ds;
    (a * e_l + b * e_s + CHAIN_ULPS * U, a * g_l * delta)
}

/// The per-pixel tolerance image (channel 0) and the number of segments per pixel
/// (channel 1).
pub fn budget_image(mesh: &TetMesh, cam: &Camera, tf: &TransferFunction) -> Image {
    let bounds = TfBounds::of(tf);
    let per_tet: Vec<(f64, f64)> = (0..mesh.num_tets())
        .into_par_iter()
        .map(|t| segment_budget(mesh, cam, t, &bounds))
        .collect();
    let sums = per_pixel(mesh, cam, |segs| {
        let sum: f64 = segs.iter().map(|(t, _)| per_tet[*t as usize].0).sum();
        let max = segs
            .iter()
            .map(|(t, _)| per_tet[*t as usize].1)
            .fold(0.0, f64::max);
        [sum as f32, segs.len() as f32, max as f32, 0.0]
    });
    let (w, h) = (cam.width as i64, cam.height as i64);
    let mut out = Image::new(cam.width, cam.height);
    for y in 0..h {
        for x in 0..w {
            let here = sums.get(x as u32, y as u32);
            // Coverage allowance: a tet of this or a neighbouring pixel whose outline
            // passes within δ of this centre may be seen or missed here.
            let mut allowance = 0.0f32;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx >= 0 && ny >= 0 && nx < w && ny < h {
                        allowance = allowance.max(sums.get(nx as u32, ny as u32)[2]);
                    }
                }
            }
            // Blending: each of the n segments rounds once per channel in f32.
            let blend = (here[1] as f64 + 1.0) * 4.0 * U;
            let tol = here[0] as f64 + 2.0 * allowance as f64 + blend;
            out.set(x as u32, y as u32, [tol as f32, here[1], 0.0, 0.0]);
        }
    }
    out
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct L2Outcome {
    /// Worst per-pixel max-abs error over channels.
    pub worst_error: f64,
    /// Tolerance at that pixel.
    pub tolerance_there: f64,
    pub worst_pixel: [u32; 2],
    /// Worst error / tolerance over all pixels (≤ 1 passes).
    pub worst_ratio: f64,
    pub ratio_pixel: [u32; 2],
    pub failing_pixels: usize,
    pub covered_pixels: usize,
    pub max_segments: u32,
    pub non_finite: usize,
}

impl L2Outcome {
    pub fn pass(&self) -> bool {
        self.failing_pixels == 0 && self.non_finite == 0
    }
}

/// Compares `gpu` with `oracle` pixel by pixel against `budget`.
pub fn compare_images(gpu: &Image, oracle: &Image, budget: &Image) -> L2Outcome {
    let mut out = L2Outcome::default();
    for y in 0..gpu.height {
        for x in 0..gpu.width {
            let (g, o, b) = (gpu.get(x, y), oracle.get(x, y), budget.get(x, y));
            if g.iter().any(|v| !v.is_finite()) {
                out.non_finite += 1;
                continue;
            }
            if b[1] > 0.0 {
                out.covered_pixels += 1;
            }
            out.max_segments = out.max_segments.max(b[1] as u32);
            let err = (0..4)
                .map(|c| (g[c] as f64 - o[c] as f64).abs())
                .fold(0.0, f64::max);
            let tol = b[0] as f64;
            if err > out.worst_error {
                out.worst_error = err;
                out.tolerance_there = tol;
                out.worst_pixel = [x, y];
            }
            let ratio = if tol > 0.0 {
                err / tol
            } else if err > 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
            if ratio > out.worst_ratio {
                out.worst_ratio = ratio;
                out.ratio_pixel = [x, y];
            }
            if err > tol {
                out.failing_pixels += 1;
            }
        }
    }
    out
}
