//! Perspective: the f32 errors of pass 2's own clip of each fragment's ray against the
//! tet's face planes (`perspective_segment`): each face's clip depth, the segment's
//! (l, s_f, s_b), and the longest chord clipped for a ray that misses the tet
//! (docs/tolerances.md "Arithmetic").

use super::terms::{ulps, U};
use crate::reference::clip::Segment;
use glam::DVec3;

impl super::terms::Context<'_> {
    /// Perspective: pass 2 clips each fragment's ray against the tet's face planes in
    /// f32 (`perspective_segment`). The errors of the segment's (l, s_f, s_b).
    pub(super) fn perspective_errors(
        &self,
        t: usize,
        seg: &Segment,
        ray: &crate::reference::camera::Ray,
    ) -> (f64, f64, f64) {
        let p = self.mesh.tet_positions(t).map(DVec3::from);
        let s = self.mesh.tet_scalars(t);
        let (eye, dir) = (DVec3::from(ray.origin), DVec3::from(ray.dir));
        clip_errors(&p, s, eye, dir, self.frame_err.vertex, seg)
    }
}

/// The f32 errors of (l, s_f, s_b) of `seg`, the ray eye + t·dir clipped by
/// `perspective_segment` against the tet (p, s), with every vertex off by up to
/// `vertex_err` (the host's rounding; the ray's own, its eye's and its direction's, is
/// the pixel's `ray_shift`).
pub(super) fn clip_errors(
    p: &[DVec3; 4],
    s: [f64; 4],
    eye: DVec3,
    dir: DVec3,
    vertex_err: f64,
    seg: &Segment,
) -> (f64, f64, f64) {
    let clips = face_clips(p, eye, dir, vertex_err, 0.0);
    // The GPU's t_in is the largest entering face's t, each within its e, so it is off
    // by at most max over those faces of e − (t_front − t): the binding face's own e,
    // or more where another plane meets the ray within its error of the end (a ray
    // leaving near an edge or a vertex, where a grazing face's larger error may bind:
    // `face_clips_bound_an_f32_clip`'s seeded tets hold one the nearest face's error
    // misses by 1.01×). Likewise t_out. A face whose side f32 may change counts on
    // both sides.
    let end_err = |end: f64, entering: bool| -> f64 {
        clips
            .iter()
            .flatten()
            .filter(|c| c.denom.abs() <= c.e_denom || (c.denom < 0.0) == entering)
            .map(|c| c.e - (c.t - end).abs())
            .fold(0.0, f64::max)
    };
    let e_front = end_err(seg.t_front, true);
    let e_back = end_err(seg.t_back, false);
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
    // The f32 gradient's error: its arithmetic on the resident edges, and the edges'
    // own move by the vertices' rounding (2ε each), both through the condition.
    let e_g_arith = g.length() * kappa * ulps::CLIP * U;
    let e_g = e_g_arith + g.length() * kappa * 2.0 * vertex_err / l_min;
    let s_mag = s.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let s_err = |t: f64, e_t: f64, sv: f64| {
        let x = eye + t * dir - p[0];
        // The moved vertices, though, are a tet of their own, and the GPU's gradient
        // is that tet's: its interpolant differs from the exact one by an affine
        // function that is −g·δp_k at its vertex k, so by at most |g|·ε anywhere inside
        // it, whatever the condition (the gradient's κ-fold error times |x| is up to
        // 20 times this on a tet 100 units from the frame's origin). Only
        // the arithmetic's part reaches x through κ.
        e_g_arith * x.length()
            + g.length() * vertex_err
            // A clip error e_t moves the end along the ray, so the scalar moves by the
            // f32 gradient's component along it, |g·dir| + e_g (|g|·e_t would be
            // several times more on a ray nearly across the gradient): the
            // end may also lie that far outside the moved tet.
            + (g.dot(dir).abs() + e_g) * e_t
            // The end's position eye + t·dir − p0 rounds in every direction: |g| of it.
            + g.length() * 3.0 * U * ((eye - p[0]).length() + t.abs())
            // The scalars' rounding to f32 (U·|s_k| each, so U·max|s_k| inside the tet)
            // and the evaluation's product and sum.
            + U * s_mag
            + 4.0 * U * (s[0].abs() + sv.abs())
    };
    (
        // The difference t_out − t_in rounds once, and the direction's length
        // (≤ 4U off 1) scales both ends (the frame scale is a power of two).
        e_front + e_back + 5.0 * U * seg.length(),
        s_err(seg.t_front, e_front, seg.s_front),
        s_err(seg.t_back, e_back, seg.s_back),
    )
}

/// Where a ray meets one face plane of a tet, as pass 2's `perspective_segment`
/// computes it in f32: the depth t, the sign of n·dir with n outward (< 0 enters), and
/// the f32 error of t.
#[derive(Clone, Copy, Debug)]
pub(super) struct FaceClip {
    pub(super) t: f64,
    pub(super) denom: f64,
    /// The clip's own arithmetic and the face's vertices' rounding: what differs
    /// between the tets of one pixel.
    pub(super) e: f64,
    /// The ray direction's rounding through this face (DIR·U·|n|·|t|/|n·dir|): common
    /// to every fragment of the pixel, which all clip the same f32 ray, so a segment's
    /// budget leaves it to the pixel's `ray_shift` term.
    pub(super) e_dir: f64,
    /// The eye's rounding through this face (ε_eye·|n|/|n·dir|): common to every
    /// fragment of the image, a segment's budget leaves it to `ray_shift` too.
    pub(super) e_eye: f64,
    /// n·dir's own f32 error: a smaller |denom| may have either sign on the GPU.
    pub(super) e_denom: f64,
}

/// The four face planes' clips of the ray eye + t·dir (None: the ray parallel to it),
/// with each vertex moved by up to `vertex_err` and the eye by up to `eye_err`.
///
/// t = n·(a − eye) / n·dir. The normal's rounding δn (relative to |b − a||c − a|, not
/// |n|: a sliver face loses digits) is common to both dot products, so it enters
/// num − t·denom as δn·(a − eye − t·dir) = δn·(a − hit): the face's own size, not the
/// eye's distance (δn·(|a − eye| + t) would be ~2D/|a − hit| times more on a tet D
/// away). The distance enters through a − eye and its dot product
/// (4U·|n||a − eye|), and through the denominator's dot product and the ray direction's
/// rounding (t·|n|·(3U + DIR)); then the quotient.
///
/// The vertices' rounding moves the plane at the hit by Σ λ_k·(n̂·δp_k), λ the hit's
/// barycentric weights in the face (first order): ε·Σ|λ_k|, which is ε for a hit
/// inside the face and grows only for a plane the ray meets beside it (the eye's
/// rounding is the separate `e_eye`).
pub(super) fn face_clips(
    p: &[DVec3; 4],
    eye: DVec3,
    dir: DVec3,
    vertex_err: f64,
    eye_err: f64,
) -> [Option<FaceClip>; 4] {
    std::array::from_fn(|f| {
        let (a, b, c) = (p[(f + 1) % 4], p[(f + 2) % 4], p[(f + 3) % 4]);
        let mut n = (b - a).cross(c - a);
        if n.dot(p[f] - a) > 0.0 {
            n = -n;
        }
        let denom = n.dot(dir);
        if denom == 0.0 {
            return None;
        }
        let t = n.dot(a - eye) / denom;
        let span = (b - a).length() * (c - a).length();
        let hit = eye + t * dir;
        let weights = barycentric_spread(a, b, c, hit);
        let e = (ulps::CLIP_NORMAL * U * span * (a - hit).length()
            + U * n.length() * (ulps::CLIP_NUM * (a - eye).length() + ulps::CLIP_DENOM * t.abs())
            + weights * vertex_err * n.length())
            / denom.abs()
            + U * t.abs();
        let e_dir = ulps::DIR * U * n.length() * t.abs() / denom.abs();
        let e_eye = eye_err * n.length() / denom.abs();
        // n·dir: δn (its rounding, and the vertices' frame rounding ε moving the
        // edges by 2ε each), the direction's and the dot product's rounding.
        let e_denom = ulps::CLIP_NORMAL * U * span
            + 2.0 * vertex_err * ((b - a).length() + (c - a).length())
            + (ulps::CLIP_DENOM + ulps::DIR) * U * n.length();
        Some(FaceClip {
            t,
            denom,
            e,
            e_dir,
            e_eye,
            e_denom,
        })
    })
}

/// Σ|λ_k| of x's barycentric weights in the triangle (a, b, c), x in its plane: 1
/// inside it, more beside it (∞ for a degenerate triangle).
fn barycentric_spread(a: DVec3, b: DVec3, c: DVec3, x: DVec3) -> f64 {
    let n = (b - a).cross(c - a);
    let area2 = n.length_squared();
    if area2 == 0.0 {
        return f64::INFINITY;
    }
    let wa = (b - x).cross(c - x).dot(n) / area2;
    let wb = (c - x).cross(a - x).dot(n) / area2;
    let wc = 1.0 - wa - wb;
    wa.abs() + wb.abs() + wc.abs()
}

/// The longest chord pass 2 may clip for a ray that misses the tet in exact
/// arithmetic: t_out − t_in over the faces whose side (entering or leaving) f32 cannot
/// change, each moved by its error (a face left out only lengthens the chord). None
/// when the ray meets the tet, or no leaving face bounds the chord.
pub(super) fn missed_chord(clips: &[Option<FaceClip>; 4]) -> Option<f64> {
    let mut exact = (0.0f64, f64::INFINITY);
    for c in clips.iter().flatten() {
        if c.denom < 0.0 {
            exact.0 = exact.0.max(c.t);
        } else {
            exact.1 = exact.1.min(c.t);
        }
    }
    if exact.1 > exact.0 {
        return None;
    }
    let mut t_in = 0.0f64;
    let mut t_out = f64::INFINITY;
    for c in clips.iter().flatten() {
        if c.denom.abs() <= c.e_denom {
            continue;
        }
        // An added fragment is the GPU's own ray's clip: its direction's and its
        // eye's rounding too.
        let e = c.e + c.e_dir + c.e_eye;
        if c.denom < 0.0 {
            t_in = t_in.max(c.t - e);
        } else {
            t_out = t_out.min(c.t + e);
        }
    }
    t_out.is_finite().then(|| (t_out - t_in).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::camera::Ray;
    use crate::reference::clip::clip_ray_tet;
    use crate::reference::Camera;
    use glam::DVec2;
    use rand::{Rng, SeedableRng};

    /// `face_clips` and `missed_chord` against pass 2's `perspective_segment` done in
    /// f32 on the CPU (each operation rounded once, as the bound assumes): random tets
    /// 5 to 40 units before a perspective eye, rays through pixel centres over and
    /// around them. Each entry and exit depth stays within its face's error, and a ray
    /// that misses gets no longer a chord than `missed_chord`.
    #[test]
    fn face_clips_bound_an_f32_clip() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let cam = Camera::look_at(
            [0.3, -0.1, 2.1],
            [0.0, 0.0, -10.0],
            [0.0, 1.0, 0.0],
            64,
            64,
            crate::reference::Projection::Perspective { fov_y_deg: 30.0 },
        );
        let f = |v: [f64; 3]| glam::Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
        let (eye32, fw, rt, up) = (f(cam.eye), f(cam.forward), f(cam.right), f(cam.up));
        let focal = cam.pixel_scale() as f32;
        let eye = DVec3::from(cam.eye);
        // Worst share of: a face's error, a missed chord, the direction's angle, a
        // face's error on the f32 ray itself, then the thickness and the two scalars
        // on f32 tets and on rounded ones.
        let mut worst = [0.0f64; 10];
        let mut counts = [0usize; 3];
        for _ in 0..400 {
            let depth = rng.random_range(5.0..40.0);
            let size = rng.random_range(0.2..2.0);
            let c0 = [
                rng.random_range(-0.4..0.4) * depth,
                rng.random_range(-0.4..0.4) * depth,
                2.0 - depth,
            ];
            // A quarter are plates, 1/50 as thick along one axis: an ill-conditioned
            // scalar gradient.
            let mut extent = [size; 3];
            if rng.random_bool(0.25) {
                extent[rng.random_range(0..3)] *= 0.02;
            }
            // The exact positions and scalars (f64), which the GPU holds rounded to f32,
            // in a frame whose origin is the world's (the tet 5 to 40 units from it,
            // each vertex moved by up to U·|p|: 1/25 of the plates' thickness at most).
            // Half the tets are f32 already, where only the clip's arithmetic acts.
            let rounded = rng.random_bool(0.5);
            let exact = |x: f64| if rounded { x } else { x as f32 as f64 };
            let p: [DVec3; 4] = std::array::from_fn(|_| {
                DVec3::from_array(std::array::from_fn(|k| {
                    exact(c0[k] + extent[k] * rng.random_range(-1.0..1.0))
                }))
            });
            let s: [f64; 4] = std::array::from_fn(|_| exact(rng.random_range(-2.0..2.0)));
            let vertex_err = if rounded {
                U * p.iter().map(|v| v.length()).fold(0.0, f64::max)
            } else {
                0.0
            };
            let p32 = p.map(|v| v.as_vec3());
            let q = p.map(|v| {
                let r = cam.project(v.to_array());
                DVec2::new(r[0], r[1])
            });
            let (lo, hi) = q
                .iter()
                .fold((q[0], q[0]), |(a, b), v| (a.min(*v), b.max(*v)));
            for j in 0..32 {
                let (x, y) = if j % 2 == 0 {
                    let x = rng.random_range(lo.x - 1.0..hi.x + 1.0).floor() + 0.5;
                    let y = rng.random_range(lo.y - 1.0..hi.y + 1.0).floor() + 0.5;
                    (x.clamp(0.5, 63.5), y.clamp(0.5, 63.5))
                } else {
                    // A hair from a projected edge: grazing rays that f32 may clip.
                    let (a, b) = (q[rng.random_range(0..4)], q[rng.random_range(0..4)]);
                    let e = a + rng.random_range(0.0..1.0) * (b - a);
                    let d = rng.random_range(-1e-5..1e-5);
                    (e.x + d, e.y - d)
                };
                let ray = cam.pixel_ray(x, y);
                // The exact ray: the f32 one is off by its eye's and its direction's
                // rounding too.
                let eye_err = U * eye.length();
                let clips = face_clips(&p, eye, DVec3::from(ray.dir), vertex_err, eye_err);
                // perspective_segment in f32.
                let dir =
                    (fw * focal + rt * (x as f32 - 32.0) + up * (32.0 - y as f32)).normalize();
                let (mut t_in, mut t_out) = (0.0f32, 3.0e38f32);
                let mut t32 = [0.0f32; 4];
                for k in 0..4 {
                    let (a, b, c, o) =
                        (p32[(k + 1) % 4], p32[(k + 2) % 4], p32[(k + 3) % 4], p32[k]);
                    let mut n = (b - a).cross(c - a);
                    if n.dot(o - a) > 0.0 {
                        n = -n;
                    }
                    let (denom, num) = (n.dot(dir), n.dot(a - eye32));
                    t32[k] = num / denom;
                    if denom < 0.0 {
                        t_in = t_in.max(num / denom);
                    } else if denom > 0.0 {
                        t_out = t_out.min(num / denom);
                    }
                }
                // The pixel's f32 ray direction is within DIR·U of the exact one (the
                // angle `ray_shift` budgets once per pixel)...
                let dir64 = dir.as_dvec3();
                let angle = dir64.normalize().cross(DVec3::from(ray.dir)).length();
                assert!(angle <= ulps::DIR * U, "direction off by {angle}");
                worst[2] = worst[2].max(angle / (ulps::DIR * U));
                // ...and each face's f32 clip of that ray (from the f32 eye: the
                // translation `ray_shift` budgets once per pixel) within `e` of its
                // exact clip.
                let eye64 = eye32.as_dvec3();
                let own = face_clips(&p, eye64, dir64, vertex_err, 0.0);
                match missed_chord(&clips) {
                    None => {
                        // A hit: every face whose side f32 keeps is within its error.
                        for k in 0..4 {
                            let (Some(c), Some(o)) = (clips[k], own[k]) else {
                                continue;
                            };
                            if c.denom.abs() <= c.e_denom {
                                continue;
                            }
                            let e = c.e + c.e_dir + c.e_eye;
                            let r = (t32[k] as f64 - c.t).abs() / e;
                            assert!(r <= 1.0, "face {k}: t {} vs {} (e {e})", t32[k], c.t);
                            let r_own = (t32[k] as f64 - o.t).abs() / o.e;
                            assert!(
                                r_own <= 1.0,
                                "face {k}: t {} vs {} (e {})",
                                t32[k],
                                o.t,
                                o.e
                            );
                            worst[0] = worst[0].max(r);
                            worst[3] = worst[3].max(r_own);
                            counts[0] += 1;
                        }
                        // ...and the segment's thickness and end scalars within
                        // `clip_errors` of the exact clip of that ray, where f32 keeps
                        // every face's side.
                        if own.iter().flatten().all(|c| c.denom.abs() > c.e_denom) {
                            let ray64 = Ray {
                                origin: eye64.to_array(),
                                dir: dir64.normalize().to_array(),
                            };
                            let Some(seg) = clip_ray_tet(&ray64, &p.map(|v| v.to_array()), &s)
                            else {
                                continue;
                            };
                            let (e_l, e_sf, e_sb) =
                                clip_errors(&p, s, eye64, dir64, vertex_err, &seg);
                            let got = segment_f32(&p32, &s, eye32, dir, t_in, t_out);
                            let want = [seg.length(), seg.s_front, seg.s_back];
                            for (k, e) in [e_l, e_sf, e_sb].into_iter().enumerate() {
                                let r = (got[k] as f64 - want[k]).abs() / e;
                                assert!(r <= 1.0, "input {k}: {} vs {} (e {e})", got[k], want[k]);
                                let at = if rounded { 7 } else { 4 };
                                worst[at + k] = worst[at + k].max(r);
                            }
                            counts[2] += 1;
                        }
                    }
                    Some(bound) => {
                        let chord = (t_out - t_in).max(0.0) as f64;
                        assert!(chord <= bound, "missed ray clipped {chord} > {bound}");
                        if chord > 0.0 {
                            worst[1] = worst[1].max(chord / bound);
                            counts[1] += 1;
                        }
                    }
                }
            }
        }
        assert!(
            counts[0] > 5000 && counts[1] > 20 && counts[2] > 1000,
            "{counts:?}"
        );
        // The f32 depths, the direction and the segment use a fair share of their
        // bounds.
        eprintln!("worst shares {worst:?}, counts {counts:?}");
        assert!(worst.iter().all(|&w| w > 0.02), "{worst:?} {counts:?}");
    }

    /// `perspective_segment`'s thickness and end scalars in f32, from the ray's clip
    /// depths: the scalar gradient from the three edges, evaluated at each end.
    fn segment_f32(
        p: &[glam::Vec3; 4],
        s: &[f64; 4],
        eye: glam::Vec3,
        dir: glam::Vec3,
        t_in: f32,
        t_out: f32,
    ) -> [f32; 3] {
        let s = s.map(|v| v as f32);
        let (e1, e2, e3) = (p[1] - p[0], p[2] - p[0], p[3] - p[0]);
        let det = e1.dot(e2.cross(e3));
        let g = ((s[1] - s[0]) * e2.cross(e3)
            + (s[2] - s[0]) * e3.cross(e1)
            + (s[3] - s[0]) * e1.cross(e2))
            / det;
        let at = |t: f32| s[0] + g.dot(eye + t * dir - p[0]);
        [t_out - t_in, at(t_in), at(t_out)]
    }
}
