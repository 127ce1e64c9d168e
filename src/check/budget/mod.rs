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

use crate::frame::MeshFrame;
use crate::raster_rule::RasterProperties;
use crate::reference::camera::Ray;
use crate::reference::clip::{Segment, TetPlanes};
use crate::reference::integrate::{back_to_front, Integrator, Rgba};
use crate::reference::raycast::{clip_to_eye, per_pixel_at};
use crate::reference::{Camera, Image, TetMesh, TransferFunction};
use glam::{DVec2, DVec3};
use rayon::prelude::*;

mod face_clip;
mod fan;
mod formula;
mod ortho_cover;
mod pixels;
mod projected_fan;
mod projection;
mod snapped;
mod straddle;
mod terms;
mod thick_vertex;

pub use terms::U;
use terms::{interp_rounding, ulps, Context, Cover, FrameRounding, TetTerms, TfBounds};

/// The per-pixel L2 budget of one method: channel 0 the tolerance (max-abs over RGBA),
/// 1 the number of oracle segments on the ray, 2 the coverage share of the tolerance,
/// 3 the number of tets whose fan edges pass within the snapping distance. `raster`:
/// the adapter's rasterizer (`gpu::coverage_probe`; `RasterProperties::CONFORMANT`
/// assumes only what every conformant device meets).
pub fn budget_image(
    mesh: &TetMesh,
    cam: &Camera,
    seen_tf: &TransferFunction,
    integrator: &Integrator,
    order: &[u32],
    raster: RasterProperties,
) -> Image {
    budget_images(mesh, cam, &[(seen_tf, integrator)], order, raster)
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
    raster: RasterProperties,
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
            frame,
            s_domain: {
                let (s0, s1) = tf.domain();
                s0.abs() + s1.abs()
            },
            bounds: (0..mesh.num_tets())
                .into_par_iter()
                .map(|t| TfBounds::of(tf, mesh, t))
                .collect(),
            raster,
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
    // Every method's budget of a pixel, from one walk of its segments.
    let per_pixel: Vec<Vec<[f32; 4]>> = per_pixel_at(mesh, cam, |x, y, segs| {
        let pixel = y * width + x;
        let lo = covers.partition_point(|c| c.0 < pixel);
        let hi = covers.partition_point(|c| c.0 <= pixel);
        let geometry = ctx.pixel_geometry(x, y, segs, &covers[lo..hi], &terms, &rank);
        ctxs.iter().map(|ctx| ctx.pixel_budget(&geometry)).collect()
    });
    (0..ctxs.len())
        .map(|m| Image {
            width: cam.width,
            height: cam.height,
            pixels: per_pixel.iter().map(|b| b[m]).collect(),
        })
        .collect()
}

/// The host's f32 rounding of the resident positions (`FrameRounding`). Each
/// coordinate of (p − origin)/scale rounds by at most U of itself, so the move is at
/// most U·|p − origin| as a vector; a coordinate below f32's smallest normal may flush
/// to zero, by up to `scale`·MIN_POSITIVE (√3 of it as a vector).
fn frame_rounding(mesh: &TetMesh, cam: &Camera, frame: &MeshFrame) -> FrameRounding {
    let o = DVec3::from(frame.origin);
    let (lo, hi) = mesh.bounds();
    // The bounding box's corner farthest from the origin on every axis bounds every
    // vertex's |p − origin|.
    let far = (DVec3::from(lo) - o)
        .abs()
        .max((DVec3::from(hi) - o).abs())
        .length();
    let eye = (DVec3::from(cam.eye) - o).length();
    let flush = 3f64.sqrt() * frame.scale * f64::from(f32::MIN_POSITIVE);
    FrameRounding {
        vertex: U * far + flush,
        eye: U * eye + flush,
        flush,
    }
}

/// One item of a pixel, in the GPU's order: an oracle segment of a drawn tet, or a
/// drawn tet near its outline that may add a fragment the oracle does not have.
struct Item {
    t: u32,
    seg: Option<Segment>,
    cover: Cover,
    /// The f32 errors of the segment's (l, s_f, s_b) (zero without a segment).
    inputs: (f64, f64, f64),
}

/// What a pixel's budget needs that no method changes, found once for every method
/// (`budget_images`): its items back to front, their input errors, and (perspective)
/// each item's segment on every shifted ray of `ray_shift`.
struct PixelGeometry {
    n_segs: usize,
    n_covers: usize,
    items: Vec<Item>,
    /// Per axis of `ray_shift`, per sign (−, +): each item's segment on that ray.
    shifted: Vec<[Vec<Option<Segment>>; 2]>,
}

impl Context<'_> {
    /// The pixel's [`PixelGeometry`]: the oracle's segments and the tets that may add a
    /// fragment, in the GPU's order, with the geometry's part of their errors.
    fn pixel_geometry(
        &self,
        x: u32,
        y: u32,
        segs: &mut [(u32, Segment)],
        covers: &[(u32, u32, Cover)],
        terms: &[TetTerms],
        rank: &[u32],
    ) -> PixelGeometry {
        let mut ranked: Vec<(u32, u32, Option<Segment>, Cover)> = Vec::with_capacity(segs.len());
        for &(t, seg) in segs.iter() {
            if rank[t as usize] == u32::MAX {
                continue;
            }
            let cover = covers
                .binary_search_by_key(&t, |c| c.1)
                .map(|i| covers[i].2)
                .unwrap_or_default();
            ranked.push((rank[t as usize], t, Some(seg), cover));
        }
        for &(_, t, cover) in covers {
            if cover.add.is_some()
                && rank[t as usize] != u32::MAX
                && !segs.iter().any(|(s, _)| *s == t)
            {
                ranked.push((rank[t as usize], t, None, cover));
            }
        }
        ranked.sort_unstable_by_key(|i| i.0);
        let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
        let ray = self.cam.pixel_ray(cx, cy);
        let items: Vec<Item> = ranked
            .into_iter()
            .map(|(_, t, seg, cover)| Item {
                t,
                seg,
                cover,
                inputs: seg.map_or((0.0, 0.0, 0.0), |seg| {
                    self.input_errors(t, &seg, &terms[t as usize], &ray, (cx, cy))
                }),
            })
            .collect();
        let shifted = if self.cam.is_orthographic() {
            Vec::new()
        } else {
            let rays = self.shifted_rays(x, y, &items);
            // Each tet's planes once, for all its shifted rays.
            let planes: Vec<Option<TetPlanes>> = items
                .iter()
                .map(|item| {
                    item.seg?;
                    let t = item.t as usize;
                    TetPlanes::new(&self.mesh.tet_positions(t), &self.mesh.tet_scalars(t))
                })
                .collect();
            rays.iter()
                .map(|pair| {
                    pair.each_ref().map(|shifted| {
                        planes
                            .iter()
                            .map(|p| p.as_ref()?.clip(shifted).and_then(clip_to_eye))
                            .collect()
                    })
                })
                .collect()
        };
        PixelGeometry {
            n_segs: segs.len(),
            n_covers: covers.len(),
            items,
            shifted,
        }
    }

    fn pixel_budget(&self, geometry: &PixelGeometry) -> [f32; 4] {
        // (oracle value, error bound per channel, coverage share) per item.
        let evaluated: Vec<(Rgba, Rgba, f64)> = geometry
            .items
            .iter()
            .map(|item| self.item_error(item))
            .collect();
        let mut behind = [0.0; 4];
        let mut behind_of = Vec::with_capacity(evaluated.len());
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
        let shift = self.ray_shift(&geometry.shifted, behind);
        for c in 0..4 {
            budget[c] += shift[c];
        }
        let tol = budget.iter().fold(0.0f64, |a, &b| a.max(b));
        [
            tol as f32,
            geometry.n_segs as f32,
            coverage as f32,
            geometry.n_covers as f32,
        ]
    }

    /// The f32 errors of a segment's (l, s_f, s_b), from the geometry alone.
    fn input_errors(
        &self,
        t: u32,
        seg: &Segment,
        terms: &TetTerms,
        ray: &crate::reference::camera::Ray,
        pixel: (f64, f64),
    ) -> (f64, f64, f64) {
        if self.cam.is_orthographic() {
            // Interpolated at the pixel on its fan triangle, with the thick vertex's
            // barycentric weight `apex`: the thick vertex's own value error (the hull
            // corners' values, l = 0 and the vertex scalars, are exact) and the fan
            // vertices' position errors, each in its barycentric share, then the plane's
            // evaluation.
            let (g, apex) = terms.triangle_at(DVec2::new(pixel.0, pixel.1));
            let moved = apex * terms.e_tv + (1.0 - apex) * terms.e_corner;
            let e_l =
                apex * terms.e_l + g.l * moved + interp_rounding(terms.l_tv, g.l, terms.plane_px);
            let e_s =
                apex * terms.e_s + g.s * moved + interp_rounding(terms.s_mag, g.s, terms.plane_px);
            (e_l, e_s, e_s)
        } else {
            self.perspective_errors(t as usize, seg, ray)
        }
    }

    /// One item's oracle value, its error bound per channel (C, α) and the coverage part
    /// of that bound (max over channels).
    fn item_error(&self, item: &Item) -> (Rgba, Rgba, f64) {
        let (t, cover) = (item.t, item.cover);
        let Some(seg) = item.seg else {
            // A fragment the oracle does not have: bounded by its thickness.
            let l_add = cover.add.unwrap_or(0.0);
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
        let (e_l, e_sf, e_sb) = item.inputs;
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
        if cover.drop {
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

    /// Perspective: every fragment of the pixel clips the same f32 ray, whose direction
    /// is off by up to DIR·U (`ulps::DIR`), an angle that moves the ray's screen point
    /// by Δ = DIR·U·|v|²/s pixels (v the ray's direction in pixels, s the focal length),
    /// and whose origin, the eye, is off by its rounding ε_eye (`FrameRounding`).
    /// The pixel then changes as the oracle's composite along a ray that far off, which
    /// `ray_shift` evaluates on the pixel's own segments and in the GPU's order. These
    /// are the rays, per axis a pair (−, +): ±Δ along each screen axis, ±ε_eye along
    /// two axes across the ray, and along it where the eye is inside a tet of the pixel.
    /// The eye's rounding is the ray's, not each segment's: on a tet 100 units away it
    /// is 100 times the tet's vertices', and each segment's budget leaves it out
    /// (`FaceClip::e_dir`), since summed over a deep ray it would count every face's
    /// move once per segment on both sides of it, where along one ray they cancel. A
    /// tet the shifted ray meets and the centre's does not is a coverage event,
    /// budgeted near the outline with the whole error.
    fn shifted_rays(&self, x: u32, y: u32, items: &[Item]) -> Vec<[Ray; 2]> {
        let cam = self.cam;
        let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
        let s = cam.pixel_scale();
        let (dx, dy) = (cx - 0.5 * cam.width as f64, cy - 0.5 * cam.height as f64);
        let delta = ulps::DIR * U * (s * s + dx * dx + dy * dy) / s;
        // The eye's rounding translates the ray by up to ε_eye: across it, two more
        // axes; along it, a third where the eye lies inside a tet of the pixel, whose
        // segment starts at the eye (elsewhere a move along the ray changes no
        // segment).
        let ray = cam.pixel_ray(cx, cy);
        let dir = DVec3::from(ray.dir);
        let across = dir.any_orthonormal_pair();
        let eye_inside = items
            .iter()
            .any(|item| item.seg.is_some_and(|s| s.t_front <= 0.0));
        let translated = |axis: DVec3, sign: f64| Ray {
            origin: (DVec3::from(ray.origin) + sign * self.frame_err.eye * axis).to_array(),
            dir: ray.dir,
        };
        (0..if eye_inside { 5 } else { 4 })
            .map(|axis| {
                [-1.0, 1.0].map(|sign| match axis {
                    0 => cam.pixel_ray(cx + sign * delta, cy),
                    1 => cam.pixel_ray(cx, cy + sign * delta),
                    2 => translated(across.0, sign),
                    3 => translated(across.1, sign),
                    _ => translated(dir, sign),
                })
            })
            .collect()
    }

    /// The pixel's change along `shifted_rays` (their segments, `PixelGeometry::shifted`)
    /// from its composite `centre`: per axis the larger of its two rays' changes, and
    /// the axes' changes add. Nothing for an orthographic camera, which has no rays here.
    fn ray_shift(&self, shifted: &[[Vec<Option<Segment>>; 2]], centre: Rgba) -> Rgba {
        let mut out = [0.0; 4];
        for pair in shifted {
            let mut most = [0.0f64; 4];
            for segs in pair {
                let at = segs.iter().flatten().fold([0.0; 4], |acc, sg| {
                    back_to_front(acc, self.eval(sg.length(), sg.s_front, sg.s_back))
                });
                for c in 0..4 {
                    most[c] = most[c].max((at[c] - centre[c]).abs());
                }
            }
            for c in 0..4 {
                out[c] += most[c];
            }
        }
        out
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
}
