//! The L2 error budget: per pixel, how far the GPU's f32 pipeline may legitimately be
//! from the oracle rendering the same method, the GPU's own order and the same tables.
//! The derivation of every term is in docs/tolerances.md; this module is its code.
//!
//! Each error source is budgeted only where it acts:
//! * **arithmetic**, on every segment: the f32 rounding of the segment's inputs
//!   (l, s_f, s_b) — in pass 1 and the rasterizer's interpolation (orthographic), or in
//!   the fragment's own clip (perspective) — and of the fragment's integration formula.
//!   An input error becomes an output error through the method itself: the oracle's
//!   integrator is re-evaluated at the perturbed inputs (a secant, so a TF kink inside
//!   the perturbation is covered), never through worst-case Lipschitz constants;
//! * **coverage**, only for pixel centres within the rasterizer's snapping distance of
//!   one of the tet's projected fan edges (the CPU knows the fan exactly): there the
//!   GPU may drop the tet's fragment, add one the oracle does not have, or give it to
//!   the neighbouring fan triangle, which extrapolates;
//! * **blending**, one rounding per channel and step.
//!
//! A segment's error reaches the pixel attenuated by the transmittance in front of it,
//! and its α error is weighted by what lies behind it (I = C + (1 − α)·I_behind): both
//! from the oracle's own composite. The order contributes nothing: L2 replays the
//! GPU's order.

use crate::gpu::frame::MeshFrame;
use crate::reference::clip::Segment;
use crate::reference::integrate::{back_to_front, Integrator, Rgba};
use crate::reference::raycast::per_pixel_at;
use crate::reference::record::tet_record;
use crate::reference::{Camera, Image, Method, TetMesh, TransferFunction};
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// f32 unit roundoff.
pub const U: f64 = 1.0 / 16_777_216.0;
/// Rasterizer sub-pixel precision: Vulkan guarantees ≥ 4 bits, lavapipe and desktop
/// GPUs have 8. A snapped vertex moves at most half a step per axis (≤ 0.71 step); we
/// take a whole step.
pub const SUBPIXEL_BITS: i32 = 8;

/// Rounding ulps of one f32 chain, each counted from the operations the shader does
/// (every operation rounds once, by at most one ulp of its result; the magnitude each
/// is taken of is named where it is used).
mod ulps {
    /// Vertex projection: the offset from the eye (1), three products and two sums of
    /// the dot product (3), the scale and the add of the viewport centre.
    pub const PROJECT: f64 = 6.0;
    /// Thick-vertex crossing: two 2-D cross products of differences and a division.
    pub const CROSSING: f64 = 6.0;
    /// Pass 1's 3-D interpolation of the segment ends (`mix`), the distance (sub, three
    /// squares, two sums, sqrt) and the frame scale.
    pub const RECORD: f64 = 8.0;
    /// The rasterizer's attribute plane a0 + da/dx·x + da/dy·y, with the plane set up
    /// from three vertices (two differences, a 2×2 solve).
    pub const INTERP: f64 = 6.0;
    /// A table coordinate (s − s0)/(s1 − s0)·(n − 1), or D/(D + 1)·(n − 1): three
    /// operations, then the weight `u − floor(u)`.
    pub const LOOKUP: f64 = 4.0;
    /// The fragment's integration formula beyond its inputs (`integration_rounding`).
    pub const EVAL: f64 = 4.0;
    /// One blend: 1 − α, the product and the sum.
    pub const BLEND: f64 = 3.0;
    /// Perspective fragment clip of one face plane: the edge differences and the cross
    /// product (3), the two dot products (3 each), the division.
    pub const CLIP: f64 = 10.0;
}

/// Snapping distance in pixels.
pub fn snap_distance() -> f64 {
    f64::powi(2.0, -SUBPIXEL_BITS)
}

/// What can happen to a tet's fragment at a pixel centre near one of its projected fan
/// edges (merged over the tet's edges near that centre).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Cover {
    /// Near an interior fan edge: the fragment may be interpolated on the neighbouring
    /// triangle, extrapolated by up to these amounts of thickness and scalar.
    dl: f64,
    ds: f64,
    /// Near the projected outline: the fragment may be dropped, or added with a
    /// thickness up to this (the oracle has no segment there).
    outline: Option<f64>,
}

impl Cover {
    fn merge(&mut self, o: &Cover) {
        self.dl = self.dl.max(o.dl);
        self.ds = self.ds.max(o.ds);
        self.outline = match (self.outline, o.outline) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
    }
}

/// Per-tet constants of the budget.
#[derive(Clone, Copy, Debug, Default)]
struct TetTerms {
    /// Orthographic: the f32 error of every fragment's l and scalars from pass 1 (the
    /// thick vertex's values), before the interpolation (perspective: per fragment).
    e_l: f64,
    e_s: f64,
    /// Orthographic: the fan (thick vertex, then the hull corners) and each triangle's
    /// gradients: a fragment's interpolation error depends on its own triangle's.
    fan: [DVec2; 5],
    fan_len: usize,
    grads: [FanGradient; 4],
    /// Position error of the fan's vertices (pixels), the rasterizer's plane magnitude
    /// (extent + largest coordinate, pixels), and the thick vertex's l and |s|.
    e_pos: f64,
    plane_px: f64,
    l_tv: f64,
    s_mag: f64,
}

/// Largest τ and k over a tet's scalar range, of the TF one method sees: the only
/// per-tet term that depends on the method.
#[derive(Clone, Copy, Debug, Default)]
struct TfBounds {
    tau_max: f64,
    k_max: [f64; 3],
}

impl TfBounds {
    fn of(tf: &TransferFunction, mesh: &TetMesh, t: usize) -> TfBounds {
        let s = mesh.tet_scalars(t);
        let (s_lo, s_hi) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let mut b = TfBounds::default();
        for v in [s_lo, s_hi].into_iter().chain(tf.nodes_between(s_lo, s_hi)) {
            let (k, tau) = tf.eval(v);
            b.tau_max = b.tau_max.max(tau);
            for c in 0..3 {
                b.k_max[c] = b.k_max[c].max(k[c]);
            }
        }
        b
    }
}

/// The per-pixel L2 budget of one method: channel 0 the tolerance (max-abs over RGBA),
/// 1 the number of oracle segments on the ray, 2 the coverage share of the tolerance,
/// 3 the number of tets whose fan edges pass within the snapping distance.
pub fn budget_image(
    mesh: &TetMesh,
    cam: &Camera,
    seen_tf: &TransferFunction,
    integrator: &Integrator,
    order: &[u32],
) -> Image {
    budget_images(mesh, cam, &[(seen_tf, integrator)], order)
        .pop()
        .expect("one method, one image")
}

/// [`budget_image`] of several methods (each with the TF it sees) under one GPU order:
/// the geometry (the fan, its errors and the covers) and the oracle's segments of every
/// pixel are found once for all of them.
pub fn budget_images(
    mesh: &TetMesh,
    cam: &Camera,
    methods: &[(&TransferFunction, &Integrator)],
    order: &[u32],
) -> Vec<Image> {
    let mut rank = vec![u32::MAX; mesh.num_tets()];
    for (position, &t) in order.iter().enumerate() {
        if let Some(r) = rank.get_mut(t as usize) {
            *r = position as u32;
        }
    }
    let frame = MeshFrame::for_mesh(mesh);
    let frame_err = frame_rounding(mesh, cam, &frame);
    let ctxs: Vec<Context> = methods
        .iter()
        .map(|&(tf, integrator)| Context {
            mesh,
            cam,
            tf,
            integrator,
            frame_err,
            s_domain: {
                let (s0, s1) = tf.domain();
                s0.abs() + s1.abs()
            },
            bounds: (0..mesh.num_tets())
                .into_par_iter()
                .map(|t| TfBounds::of(tf, mesh, t))
                .collect(),
        })
        .collect();
    // The geometry is the methods' common part.
    let Some(ctx) = ctxs.first() else {
        return Vec::new();
    };
    let per_tet: Vec<(TetTerms, Vec<(u32, Cover)>)> = (0..mesh.num_tets())
        .into_par_iter()
        .map(|t| ctx.tet_terms(t))
        .collect();
    let mut covers: Vec<(u32, u32, Cover)> = Vec::new();
    for (t, (_, list)) in per_tet.iter().enumerate() {
        covers.extend(list.iter().map(|&(p, c)| (p, t as u32, c)));
    }
    covers.par_sort_unstable_by_key(|&(p, t, _)| (p, t));
    covers.dedup_by(|b, a| {
        if a.0 == b.0 && a.1 == b.1 {
            a.2.merge(&b.2);
            true
        } else {
            false
        }
    });
    let terms: Vec<TetTerms> = per_tet.into_iter().map(|(t, _)| t).collect();
    let width = cam.width;
    let n_px = (cam.width * cam.height) as usize;
    // The other methods' tolerance and coverage share (channels 0 and 2), as f32 bits:
    // the shading closure returns the first method's pixel.
    let others: Vec<AtomicU32> = (0..2 * n_px * (ctxs.len() - 1))
        .map(|_| AtomicU32::new(0))
        .collect();
    let first = per_pixel_at(mesh, cam, |x, y, segs| {
        let pixel = y * width + x;
        let lo = covers.partition_point(|c| c.0 < pixel);
        let hi = covers.partition_point(|c| c.0 <= pixel);
        let mut out = [0.0; 4];
        for (m, ctx) in ctxs.iter().enumerate() {
            let b = ctx.pixel_budget(x, y, segs, &covers[lo..hi], &terms, &rank);
            if m == 0 {
                out = b;
            } else {
                let at = 2 * ((m - 1) * n_px + pixel as usize);
                others[at].store(b[0].to_bits(), Ordering::Relaxed);
                others[at + 1].store(b[2].to_bits(), Ordering::Relaxed);
            }
        }
        out
    });
    let mut images = Vec::with_capacity(ctxs.len());
    for m in 1..ctxs.len() {
        let mut img = first.clone();
        for (pixel, px) in img.pixels.iter_mut().enumerate() {
            let at = 2 * ((m - 1) * n_px + pixel);
            px[0] = f32::from_bits(others[at].load(Ordering::Relaxed));
            px[2] = f32::from_bits(others[at + 1].load(Ordering::Relaxed));
        }
        images.push(img);
    }
    images.insert(0, first);
    images
}

/// f32 rounding of a vertex's position in the mesh frame, in world units: the host
/// rounds (p − origin)/scale once to f32, and the eye likewise.
fn frame_rounding(mesh: &TetMesh, cam: &Camera, frame: &MeshFrame) -> f64 {
    let o = DVec3::from(frame.origin);
    let (lo, hi) = mesh.bounds();
    let far = (DVec3::from(lo) - o)
        .abs()
        .max(DVec3::from(hi) - o)
        .max_element();
    let eye = (DVec3::from(cam.eye) - o).abs().max_element();
    U * (far.max(eye) + frame.scale * f64::from(f32::MIN_POSITIVE))
}

struct Context<'a> {
    mesh: &'a TetMesh,
    cam: &'a Camera,
    tf: &'a TransferFunction,
    integrator: &'a Integrator<'a>,
    /// World-unit rounding of every resident position (`frame_rounding`).
    frame_err: f64,
    /// |s0| + |s1| of the TF table's domain: the magnitude of a texel coordinate's
    /// rounding.
    s_domain: f64,
    /// Per tet, of this method's TF.
    bounds: Vec<TfBounds>,
}

/// A fan triangle's gradients (per pixel) of thickness and of the two scalars.
#[derive(Clone, Copy, Debug, Default)]
struct FanGradient {
    l: f64,
    s: f64,
}

impl TetTerms {
    /// The gradients of the fan triangle containing screen point `c`; the largest when
    /// `c` is in none (a centre within rounding of the outline).
    fn triangle_at(&self, c: DVec2) -> FanGradient {
        let n = self.fan_len;
        let tv = self.fan[0];
        for i in 0..n {
            let (a, b) = (self.fan[1 + i], self.fan[1 + (i + 1) % n]);
            let d = [
                (a - tv).perp_dot(c - tv),
                (b - a).perp_dot(c - a),
                (tv - b).perp_dot(c - b),
            ];
            if d.iter().all(|&x| x >= 0.0) || d.iter().all(|&x| x <= 0.0) {
                return self.grads[i];
            }
        }
        self.grads[..n]
            .iter()
            .fold(FanGradient::default(), |a, g| FanGradient {
                l: a.l.max(g.l),
                s: a.s.max(g.s),
            })
    }
}

fn gradient(p: [DVec2; 3], v: [f64; 3]) -> Option<f64> {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let area2 = e1.perp_dot(e2);
    if area2 == 0.0 || !area2.is_finite() {
        return None;
    }
    let (a, b) = (v[1] - v[0], v[2] - v[0]);
    let g = DVec2::new(a * e2.y - b * e1.y, b * e1.x - a * e2.x) / area2;
    Some(g.length())
}

impl Context<'_> {
    fn tet_terms(&self, t: usize) -> (TetTerms, Vec<(u32, Cover)>) {
        let (mesh, cam) = (self.mesh, self.cam);
        let p = mesh.tet_positions(t);
        let s = mesh.tet_scalars(t);
        let (s_lo, s_hi) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let mut terms = TetTerms::default();
        let rec = tet_record(&p, &s, cam);
        // A flat tet's record is discarded (its thick ray has no segment), but the GPU
        // classifies its projection like any other: budget it by the projection's class.
        let class_id = rec.projection.class.id();
        if class_id == 0 || (rec.class_id == 0 && mesh.signed_volume(t) != 0.0) {
            return (terms, Vec::new());
        }
        let q: [DVec2; 4] = p.map(|v| {
            let r = cam.project(v);
            DVec2::new(r[0], r[1])
        });
        let hull: Vec<usize> = rec.projection.hull.clone();
        let tv = DVec2::from(rec.thick_vertex);
        let l_tv = rec.thickness;
        let pw: [DVec3; 4] = p.map(DVec3::from);
        let eye = DVec3::from(cam.eye);
        let ps = cam.pixel_scale();
        let m_px = q.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()));
        // Vertex position error in pixels: the projection's rounding of the screen
        // coordinate (magnitude m_px) and of the eye offset (magnitude |p − eye| in
        // pixels), and the frame rounding of the position itself.
        let (eye_px, vtx_px_per_world) = if cam.is_orthographic() {
            let r = pw.iter().map(|v| (*v - eye).length()).fold(0.0, f64::max);
            (r * ps, ps)
        } else {
            let f_min = p
                .iter()
                .map(|v| cam.view_depth(*v))
                .fold(f64::INFINITY, f64::min);
            let r = pw.iter().map(|v| (*v - eye).length()).fold(0.0, f64::max);
            (r * ps / f_min, ps / f_min)
        };
        let e_vtx = ulps::PROJECT * U * (m_px + eye_px) + self.frame_err * vtx_px_per_world;
        let (e_tv, e_l_tv, e_s_tv) = thick_vertex_errors(cam, &q, &pw, &s, class_id, e_vtx);
        let e_l_tv = e_l_tv
            + ulps::RECORD
                * U
                * (l_tv + pw.iter().map(|v| v.abs().max_element()).fold(0.0, f64::max))
            + 2.0 * self.frame_err;
        let s_mag = s.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let e_s_tv = e_s_tv + ulps::RECORD * U * s_mag;

        // The fan: triangles (thick vertex, hull[i], hull[i + 1]) with thickness l_tv at
        // the thick vertex and 0 at the corners, scalars s_front / s_back there and the
        // corner's own scalar at the corners.
        let n = hull.len();
        let grads: Vec<Option<FanGradient>> = (0..n)
            .map(|i| {
                let (a, b) = (hull[i], hull[(i + 1) % n]);
                let pts = [tv, q[a], q[b]];
                let l = gradient(pts, [l_tv, 0.0, 0.0])?;
                let sf = gradient(pts, [rec.s_front, s[a], s[b]])?;
                let sb = gradient(pts, [rec.s_back, s[a], s[b]])?;
                Some(FanGradient { l, s: sf.max(sb) })
            })
            .collect();
        let g_max = grads
            .iter()
            .flatten()
            .fold(FanGradient::default(), |a, g| FanGradient {
                l: a.l.max(g.l),
                s: a.s.max(g.s),
            });
        let (lo, hi) = q
            .iter()
            .fold((q[0], q[0]), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
        let extent = (hi - lo).length();
        if cam.is_orthographic() {
            // Pass 1 orders the thick ray's ends by depth; when they are closer than the
            // thickness error, f32 may order them the other way: s_front and s_back
            // swap at the thick vertex.
            let swap = if l_tv <= 2.0 * e_l_tv {
                (rec.s_front - rec.s_back).abs()
            } else {
                0.0
            };
            terms.e_l = e_l_tv;
            terms.e_s = e_s_tv + swap;
            terms.fan[0] = tv;
            for (i, &k) in hull.iter().take(4).enumerate() {
                terms.fan[i + 1] = q[k];
                terms.grads[i] = grads[i].unwrap_or_default();
            }
            terms.fan_len = hull.len().min(4);
            terms.e_pos = e_tv + e_vtx;
            terms.plane_px = extent + m_px;
            terms.l_tv = l_tv;
            terms.s_mag = s_mag;
        }

        // Coverage: pixel centres within the snapping distance (plus the edge's own
        // position error) of a fan edge.
        let delta = snap_distance() + e_tv + e_vtx;
        if mesh.signed_volume(t) == 0.0 {
            // A flat tet the GPU still classifies: the oracle's clip gives it no segment
            // anywhere, the GPU fragments of thickness up to pass 1's rounding.
            let l_gpu = e_l_tv + ulps::INTERP * U * l_tv;
            let mut covers = Vec::new();
            pixels_inside(
                &hull.iter().map(|&k| q[k]).collect::<Vec<_>>(),
                delta,
                cam,
                |pix| {
                    covers.push((
                        pix,
                        Cover {
                            outline: Some(l_gpu),
                            ..Default::default()
                        },
                    ))
                },
            );
            return (terms, covers);
        }
        let s_range = s_hi - s_lo;
        let mut covers = Vec::new();
        for i in 0..n {
            let (a, b) = (hull[i], hull[(i + 1) % n]);
            let here = grads[i].unwrap_or_default();
            let prev = grads[(i + n - 1) % n].unwrap_or_default();
            // Outline edge a–b: the thickness along it is 0 but where the thick vertex
            // lies on it (classes 3 and 4), where it rises to l_tv.
            let on_edge = segment_distance(tv, q[a], q[b]) <= 1e-9 * (1.0 + m_px);
            let l_edge = if on_edge { l_tv } else { 0.0 };
            let l_add = (l_edge + 2.0 * g_max.l.min(l_tv / delta.max(1e-300)) * delta).min(l_tv);
            pixels_near(q[a], q[b], delta, cam, |pix| {
                covers.push((
                    pix,
                    Cover {
                        outline: Some(l_add),
                        ..Default::default()
                    },
                ))
            });
            // Interior edge thick vertex – a: the fragment may be interpolated on either
            // neighbour. Perspective fragments clip their own segment, so there the
            // interior edges change nothing.
            if cam.is_orthographic() && (tv - q[a]).length() > 0.0 {
                let dl = ((here.l + prev.l) * delta).min(l_tv);
                let ds = ((here.s + prev.s) * delta).min(s_range);
                pixels_near(tv, q[a], delta, cam, |pix| {
                    covers.push((
                        pix,
                        Cover {
                            dl,
                            ds,
                            outline: None,
                        },
                    ))
                });
            }
        }
        (terms, covers)
    }

    fn pixel_budget(
        &self,
        x: u32,
        y: u32,
        segs: &mut [(u32, Segment)],
        covers: &[(u32, u32, Cover)],
        terms: &[TetTerms],
        rank: &[u32],
    ) -> [f32; 4] {
        let n_segs = segs.len();
        // The pixel's items in the GPU's order, back to front: the oracle's segments and
        // the tets that may add a fragment the oracle does not have.
        let mut items: Vec<(u32, u32, Option<Segment>, Cover)> = Vec::with_capacity(segs.len());
        for &(t, seg) in segs.iter() {
            if rank[t as usize] == u32::MAX {
                continue;
            }
            let cover = covers
                .binary_search_by_key(&t, |c| c.1)
                .map(|i| covers[i].2)
                .unwrap_or_default();
            items.push((rank[t as usize], t, Some(seg), cover));
        }
        for &(_, t, cover) in covers {
            if cover.outline.is_some()
                && rank[t as usize] != u32::MAX
                && !segs.iter().any(|(s, _)| *s == t)
            {
                items.push((rank[t as usize], t, None, cover));
            }
        }
        items.sort_unstable_by_key(|i| i.0);
        let ray = self.cam.pixel_ray(x as f64 + 0.5, y as f64 + 0.5);
        // (oracle value, error bound per channel, coverage share) per item.
        let evaluated: Vec<(Rgba, Rgba, f64)> = items
            .iter()
            .map(|&(_, t, seg, cover)| {
                let pixel = (x as f64 + 0.5, y as f64 + 0.5);
                self.item_error(t, seg, cover, &terms[t as usize], &ray, pixel)
            })
            .collect();
        let mut behind = [0.0; 4];
        let mut behind_of = Vec::with_capacity(items.len());
        for (f, _, _) in &evaluated {
            behind_of.push(behind);
            behind = back_to_front(behind, *f);
        }
        let mut budget = [0.0f64; 4];
        let mut coverage = 0.0f64;
        let mut transmittance = 1.0f64;
        for i in (0..evaluated.len()).rev() {
            let (f, d, cov) = evaluated[i];
            let ib = behind_of[i];
            for c in 0..3 {
                budget[c] += transmittance
                    * (d[c] + ib[c] * d[3] + ulps::BLEND * U * (f[c].abs() + ib[c].abs()));
            }
            budget[3] +=
                transmittance * ((1.0 - ib[3]).max(0.0) * d[3] + ulps::BLEND * U * (f[3] + ib[3]));
            coverage += transmittance * cov;
            transmittance *= (1.0 - f[3]).max(0.0);
        }
        // The oracle's image is rounded once to f32; the GPU's target holds f32.
        for c in 0..4 {
            budget[c] += 2.0 * U * behind[c].abs();
        }
        let tol = budget.iter().fold(0.0f64, |a, &b| a.max(b));
        [
            tol as f32,
            n_segs as f32,
            coverage as f32,
            covers.len() as f32,
        ]
    }

    /// One item's oracle value, its error bound per channel (C, α) and the coverage part
    /// of that bound (max over channels).
    fn item_error(
        &self,
        t: u32,
        seg: Option<Segment>,
        cover: Cover,
        terms: &TetTerms,
        ray: &crate::reference::camera::Ray,
        pixel: (f64, f64),
    ) -> (Rgba, Rgba, f64) {
        let Some(seg) = seg else {
            // A fragment the oracle does not have: bounded by its thickness.
            let l_add = cover.outline.unwrap_or(0.0);
            let b = &self.bounds[t as usize];
            let alpha = -(-b.tau_max * l_add).exp_m1();
            let d = [
                b.k_max[0] * alpha,
                b.k_max[1] * alpha,
                b.k_max[2] * alpha,
                alpha,
            ];
            return ([0.0; 4], d, d.iter().fold(0.0, |a: f64, &b| a.max(b)));
        };
        let (l, sf, sb) = (seg.length(), seg.s_front, seg.s_back);
        let f = self.eval(l, sf, sb);
        let (e_l, e_sf, e_sb) = if self.cam.is_orthographic() {
            // Interpolated at the pixel on its fan triangle: the thick vertex's own value
            // error, the fan vertices' position error moving the plane, and the plane's
            // evaluation.
            let g = terms.triangle_at(DVec2::new(pixel.0, pixel.1));
            let e_l = terms.e_l
                + g.l * terms.e_pos
                + ulps::INTERP * U * (terms.l_tv + g.l * terms.plane_px);
            let e_s = terms.e_s
                + g.s * terms.e_pos
                + ulps::INTERP * U * (terms.s_mag + g.s * terms.plane_px);
            (e_l, e_s, e_s)
        } else {
            self.perspective_errors(t as usize, &seg, ray)
        };
        let lookup = |s: f64| ulps::LOOKUP * U * (s.abs() + self.s_domain);
        let mut d = [0.0; 4];
        let mut add = |g: Rgba| {
            for c in 0..4 {
                d[c] += g[c];
            }
        };
        add(self.secant(&f, l, sf, sb, e_l + ulps::LOOKUP * U * l, 0.0, 0.0));
        add(self.secant(&f, l, sf, sb, 0.0, e_sf + lookup(sf), 0.0));
        add(self.secant(&f, l, sf, sb, 0.0, 0.0, e_sb + lookup(sb)));
        add(self.integration_rounding(&f, l, sf, sb, &self.bounds[t as usize]));
        let mut cov = [0.0; 4];
        if cover.dl > 0.0 || cover.ds > 0.0 {
            let a = self.secant(&f, l, sf, sb, cover.dl, 0.0, 0.0);
            let b = self.secant(&f, l, sf, sb, 0.0, cover.ds, 0.0);
            let c = self.secant(&f, l, sf, sb, 0.0, 0.0, cover.ds);
            for k in 0..4 {
                cov[k] += a[k] + b[k] + c[k];
            }
        }
        if cover.outline.is_some() {
            // The GPU may drop this fragment.
            for k in 0..4 {
                cov[k] += f[k].abs();
            }
        }
        for k in 0..4 {
            d[k] += cov[k];
        }
        (f, d, cov.iter().fold(0.0, |a: f64, &b| a.max(b)))
    }

    fn eval(&self, l: f64, sf: f64, sb: f64) -> Rgba {
        self.integrator.segment(self.tf, l, sf, sb)
    }

    /// max over ± of |F(inputs ± e) − F(inputs)|, per channel.
    #[allow(clippy::too_many_arguments)]
    fn secant(&self, f: &Rgba, l: f64, sf: f64, sb: f64, dl: f64, dsf: f64, dsb: f64) -> Rgba {
        if dl == 0.0 && dsf == 0.0 && dsb == 0.0 {
            return [0.0; 4];
        }
        let up = self.eval(l + dl, sf + dsf, sb + dsb);
        let down = self.eval((l - dl).max(0.0), sf - dsf, sb - dsb);
        std::array::from_fn(|c| (up[c] - f[c]).abs().max((down[c] - f[c]).abs()))
    }

    /// The f32 rounding of the fragment's integration formula on exact inputs (the
    /// rounding of its table coordinates is an input perturbation, `item_error`).
    fn integration_rounding(&self, f: &Rgba, l: f64, sf: f64, sb: f64, bounds: &TfBounds) -> Rgba {
        let (kf, tf) = self.tf.eval(sf);
        let (kb, tb) = self.tf.eval(sb);
        // α = 1 − e^{−x} (`one_minus_exp_neg`): at x ≥ 10⁻³, WGSL's exp is within
        // 3 + 2|x| ulps of e^{−x} ≤ 1, then the subtraction: an absolute error of the
        // order of U. Below, the three-term series x(1 − x(1/2 − x/6)) has relative
        // error ≤ 4 roundings plus its truncation x³/24 (< U), so the error is relative
        // to α. A band of 1 % around the switch takes the larger, for an x that f32
        // puts on the other side.
        let x = 0.5 * (tf + tb) * l;
        let e_alpha = if x < 0.99e-3 {
            5.0 * U * x
        } else {
            U * (4.0 + 2.0 * x)
        } + ulps::EVAL * U * f[3];
        let method = self.integrator.method();
        // Split-partial-pre's pieces: one per control point strictly inside the segment,
        // plus one.
        let pieces = if method == Method::SplitPartialPre {
            (self.tf.nodes_between(sf, sb).len() + 1) as f64
        } else {
            1.0
        };
        std::array::from_fn(|c| {
            if c == 3 {
                // The summed optical depth: one rounding per piece, through e^{−x}.
                return e_alpha + (pieces - 1.0) * 2.0 * U * x * (1.0 - f[3]).max(0.0);
            }
            match method {
                // C = k·α: the product and the mix of the two texels.
                Method::AverageColour | Method::AverageScalar => {
                    ulps::EVAL * U * f[c].abs() + kf[c].max(kb[c]) * e_alpha
                }
                // C = k_f(1 − Ψ) + k_b(Ψ − ζ): Ψ and ζ near 1 cancel, so their absolute
                // errors (the bilinear mix: 3 ulps of Ψ ≤ 1, its γ coordinates' rounding
                // through |∂Ψ/∂γ| ≤ 1 per axis: 2·LOOKUP; ζ = 1 − α) meet k_f and k_b.
                Method::PartialPre => {
                    let e_psi = U * (3.0 + 2.0 * ulps::LOOKUP);
                    kf[c] * (e_psi + U)
                        + kb[c] * (e_psi + e_alpha + U)
                        + ulps::EVAL * U * f[c].abs()
                }
                // Per piece, the partial-pre formula's rounding above with the piece's
                // own end colours (≤ k_max of the tet) and α error; the piece's length
                // l·|Δs/ds| (three roundings: a relative input error of 3 ulps, worth
                // ≤ 3U·k_max·α); and the compositing C += T·C_piece, T *= ζ_piece: a
                // rounding of C and of T per piece.
                Method::SplitPartialPre => {
                    let e_psi = U * (3.0 + 2.0 * ulps::LOOKUP);
                    let k = bounds.k_max[c];
                    pieces * k * (2.0 * e_psi + e_alpha + 2.0 * U + 3.0 * U * f[3])
                        + (ulps::EVAL + 3.0 * pieces) * U * f[c].abs()
                }
                // Trilinear over eight table corners, each ≤ k_max·α_max of the tet.
                _ => {
                    let corner = bounds.k_max[c].max(1.0);
                    ulps::EVAL * U * (f[c].abs() + corner * f[3].max(U))
                }
            }
        })
    }

    /// Perspective: pass 2 clips each fragment's ray against the tet's face planes in
    /// f32 (`perspective_segment`). The errors of the segment's (l, s_f, s_b).
    fn perspective_errors(
        &self,
        t: usize,
        seg: &Segment,
        ray: &crate::reference::camera::Ray,
    ) -> (f64, f64, f64) {
        let p = self.mesh.tet_positions(t).map(DVec3::from);
        let s = self.mesh.tet_scalars(t);
        let eye = DVec3::from(ray.origin);
        let dir = DVec3::from(ray.dir);
        // Per face: where the ray meets its plane and the f32 error of that depth.
        let t_err_at = |target: f64| -> f64 {
            let mut best = (f64::INFINITY, 0.0);
            for f in 0..4 {
                let (a, b, c) = (p[(f + 1) % 4], p[(f + 2) % 4], p[(f + 3) % 4]);
                let n = (b - a).cross(c - a);
                let denom = n.dot(dir);
                if denom == 0.0 {
                    continue;
                }
                let tf = n.dot(a - eye) / denom;
                let span = (b - a).length() * (c - a).length();
                // The rounding of n (relative to |b − a||c − a|, not |n|: a sliver face
                // loses digits), of the two dot products, and the planes moved by the
                // frame rounding of the positions.
                let e = (ulps::CLIP * U * span * ((a - eye).length() + tf.abs())
                    + 2.0 * self.frame_err * n.length())
                    / denom.abs()
                    + 3.0 * U * tf.abs();
                let miss = (tf - target).abs();
                if miss < best.0 {
                    best = (miss, e);
                }
            }
            best.1
        };
        let e_front = t_err_at(seg.t_front);
        let e_back = t_err_at(seg.t_back);
        // Scalar gradient g from the three edges (its rounding grows with the tet's
        // condition |e1||e2||e3|/|det|) evaluated at eye + t·dir − p0.
        let (e1, e2, e3) = (p[1] - p[0], p[2] - p[0], p[3] - p[0]);
        let det = e1.dot(e2.cross(e3));
        if det == 0.0 {
            return (e_front + e_back, 0.0, 0.0);
        }
        let g = ((s[1] - s[0]) * e2.cross(e3)
            + (s[2] - s[0]) * e3.cross(e1)
            + (s[3] - s[0]) * e1.cross(e2))
            / det;
        let kappa = e1.length() * e2.length() * e3.length() / det.abs();
        let l_min = e1.length().min(e2.length()).min(e3.length());
        let e_g = g.length() * kappa * (ulps::CLIP * U + 2.0 * self.frame_err / l_min);
        let s_err = |t: f64, e_t: f64, sv: f64| {
            let x = eye + t * dir - p[0];
            e_g * x.length()
                + g.length() * (e_t + 3.0 * U * ((eye - p[0]).length() + t.abs()))
                + 4.0 * U * (s[0].abs() + sv.abs())
        };
        (
            e_front + e_back + 3.0 * U * seg.length(),
            s_err(seg.t_front, e_front, seg.s_front),
            s_err(seg.t_back, e_back, seg.s_back),
        )
    }
}

/// Errors of the thick vertex: its screen position (pixels), and the thickness (world
/// units) and scalars pass 1 computes there. `e_vtx`: the projected vertices' position
/// error in pixels.
fn thick_vertex_errors(
    cam: &Camera,
    q: &[DVec2; 4],
    p: &[DVec3; 4],
    s: &[f64; 4],
    class_id: u32,
    e_vtx: f64,
) -> (f64, f64, f64) {
    // The GPU's basis-graph order for this projection's row (L1 checks that the
    // f32 row agrees).
    let qa = q.map(|v| [v.x, v.y]);
    let row = crate::table_path::table_row(crate::table_path::orientation_tests(&qa));
    let o = crate::table::classification_table()[row as usize]
        .order
        .map(|k| k as usize);
    let v = o.map(|k| q[k]);
    let pw = o.map(|k| p[k]);
    let sv = o.map(|k| s[k]);
    let m_px = q.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()));
    // Screen → 3-D parameter: perspective divides by depth ratios up to f_max / f_min.
    let warp = if cam.is_orthographic() {
        1.0
    } else {
        let f = p.map(|x| cam.view_depth(x.to_array()));
        let (lo, hi) = f
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        (hi / lo).max(1.0)
    };
    let (d02, d13) = (v[2] - v[0], v[3] - v[1]);
    match class_id {
        1 | 2 => {
            let den = d02.perp_dot(d13).abs();
            let kappa = if den > 0.0 {
                d02.length() * d13.length() / den
            } else {
                1.0 / U
            };
            // Moving either line by e moves the crossing by ≤ e/sin θ = e·κ.
            let e_cross = 2.0 * kappa * e_vtx + ulps::CROSSING * U * m_px;
            let du = warp * e_cross / d02.length().max(f64::MIN_POSITIVE);
            let dt = warp * e_cross / d13.length().max(f64::MIN_POSITIVE);
            let e_pos = if class_id == 2 { e_cross } else { e_vtx };
            // Class 1's far end is interpolated again at 1/u from v0 (u > 1).
            let far_again = if class_id == 1 {
                du * (pw[3] - pw[0]).length().max((pw[1] - pw[0]).length())
            } else {
                0.0
            };
            let e_l = du * (pw[2] - pw[0]).length() + dt * (pw[3] - pw[1]).length() + far_again;
            let e_s = du * (sv[2] - sv[0]).abs()
                + dt * (sv[3] - sv[1]).abs()
                + if class_id == 1 {
                    du * (sv[3] - sv[0]).abs().max((sv[1] - sv[0]).abs())
                } else {
                    0.0
                };
            (e_pos, e_l, e_s)
        }
        3 => {
            // u = (w·d02)/|d02|²: both dot products move by ≤ 2 e_vtx (|w| + |d02|).
            let du =
                warp * (4.0 * e_vtx / d02.length().max(f64::MIN_POSITIVE) + ulps::CROSSING * U);
            (
                e_vtx,
                du * (pw[2] - pw[0]).length(),
                du * (sv[2] - sv[0]).abs(),
            )
        }
        _ => (e_vtx, 0.0, 0.0),
    }
}

/// Calls `hit(pixel index)` for every pixel whose centre lies inside the convex polygon
/// `poly` or within `delta` of it, inside the image.
fn pixels_inside(poly: &[DVec2], delta: f64, cam: &Camera, mut hit: impl FnMut(u32)) {
    if poly.is_empty() || !poly.iter().all(|p| p.is_finite()) {
        return;
    }
    let (lo, hi) = poly
        .iter()
        .fold((poly[0], poly[0]), |(a, b), p| (a.min(*p), b.max(*p)));
    let x0 = ((lo.x - delta - 0.5).ceil() as i64).max(0);
    let y0 = ((lo.y - delta - 0.5).ceil() as i64).max(0);
    let x1 = ((hi.x + delta - 0.5).floor() as i64).min(cam.width as i64 - 1);
    let y1 = ((hi.y + delta - 0.5).floor() as i64).min(cam.height as i64 - 1);
    let n = poly.len();
    let area: f64 = (0..n).map(|i| poly[i].perp_dot(poly[(i + 1) % n])).sum();
    for y in y0..=y1 {
        for x in x0..=x1 {
            let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let inside = n >= 3
                && (0..n).all(|i| {
                    let (a, b) = (poly[i], poly[(i + 1) % n]);
                    (b - a).perp_dot(c - a) * area.signum() >= 0.0
                });
            let near = (0..n).any(|i| segment_distance(c, poly[i], poly[(i + 1) % n]) <= delta);
            if inside || near {
                hit((y * cam.width as i64 + x) as u32);
            }
        }
    }
}

/// Distance from point `c` to segment ab.
fn segment_distance(c: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((c - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + t * ab - c).length()
}

/// Calls `hit(pixel index)` for every pixel whose centre lies within `delta` (< 0.5)
/// of segment ab, inside the image.
fn pixels_near(a: DVec2, b: DVec2, delta: f64, cam: &Camera, mut hit: impl FnMut(u32)) {
    let (w, h) = (cam.width as i64, cam.height as i64);
    if !(a.is_finite() && b.is_finite()) {
        return;
    }
    let d = b - a;
    // Walk the major axis: each column (row) centre has at most one row (column)
    // centre within delta < 0.5 of the segment.
    let major_x = d.x.abs() >= d.y.abs();
    let (lo, hi) = if major_x {
        (a.x.min(b.x), a.x.max(b.x))
    } else {
        (a.y.min(b.y), a.y.max(b.y))
    };
    let limit = if major_x { w } else { h };
    let first = ((lo - delta - 0.5).ceil() as i64).max(0);
    let last = ((hi + delta - 0.5).floor() as i64).min(limit - 1);
    for i in first..=last {
        let centre = i as f64 + 0.5;
        // Minor coordinate on the segment's line at this centre (clamped to the
        // segment), then the nearest centres on either side of it.
        let t = if major_x {
            if d.x != 0.0 {
                ((centre - a.x) / d.x).clamp(0.0, 1.0)
            } else {
                0.0
            }
        } else if d.y != 0.0 {
            ((centre - a.y) / d.y).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let on = a + t * d;
        let minor = if major_x { on.y } else { on.x };
        let j0 = (minor - 0.5).floor() as i64;
        for j in [j0, j0 + 1] {
            let (px, py) = if major_x { (i, j) } else { (j, i) };
            if px < 0 || py < 0 || px >= w || py >= h {
                continue;
            }
            let c = DVec2::new(px as f64 + 0.5, py as f64 + 0.5);
            if segment_distance(c, a, b) <= delta {
                hit((py * w + px) as u32);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_near_finds_exactly_the_centres_within_delta() {
        let cam = Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            16,
            16,
            crate::reference::Projection::Orthographic { half_height: 8.0 },
        );
        for (a, b) in [
            (DVec2::new(0.3, 2.5), DVec2::new(12.7, 2.5)),
            (DVec2::new(3.5, 0.2), DVec2::new(3.5, 9.0)),
            (DVec2::new(0.5, 0.5), DVec2::new(10.5, 5.5)),
            (DVec2::new(7.1, 1.0), DVec2::new(2.0, 14.2)),
        ] {
            let delta = 0.01;
            let mut found = Vec::new();
            pixels_near(a, b, delta, &cam, |p| found.push(p));
            found.sort();
            let mut brute = Vec::new();
            for y in 0..16u32 {
                for x in 0..16u32 {
                    let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                    if segment_distance(c, a, b) <= delta {
                        brute.push(y * 16 + x);
                    }
                }
            }
            found.dedup();
            assert_eq!(found, brute, "{a:?} {b:?}");
        }
    }

    #[test]
    fn gradient_of_a_plane() {
        let g = gradient(
            [DVec2::ZERO, DVec2::new(2.0, 0.0), DVec2::new(0.0, 4.0)],
            [1.0, 3.0, 1.0],
        )
        .unwrap();
        assert!((g - 1.0).abs() < 1e-15);
    }
}
