//! The f32 errors of a segment's inputs that pass 1 and the rasterizer make: the
//! projected vertices' positions, the thick vertex (docs/tolerances.md "Arithmetic").

use super::terms::{ulps, FrameRounding, U};
use crate::check::f32_bounds::px_per_unit;
use crate::reference::clip::Segment;
use crate::reference::Camera;
use glam::{DVec2, DVec3};

/// The f32 rounding of `project` (common.wgsl) at the tet's vertices, in pixels, and
/// of the frame positions it projects (origin `o`, the host's rounding `frame`):
/// * orthographic, x = c + s·(p·r − e_r) with e_r the eye's coordinate
///   rounded once from f64: the dot product rounds by γ₃·Σ|p_k·r_k| and the f32 axis
///   by U·Σ|p_k·r_k| (per component), e_r by U·|e_r|, the difference by U·|x − c|/s,
///   then the product and the sum by U·|x − c| and U·|x|; the frame position itself is
///   off by U·|p_k − o_k| per component, so U·Σ|p_k − o_k||r_k| along the axis. So
///   e ≤ U·(s·(5·a + e) + 2w + m) (+ the subnormal flush) with a the largest
///   Σ_k |p_k − o_k|·|r_k| over the vertices and both screen axes r (world), e the
///   larger of |(eye − o)·right| and |(eye − o)·up|, w = |x − c| and m the largest
///   screen coordinate. a is at most |p − o| (Cauchy–Schwarz), and √3 times less for
///   an axis-aligned view of a vertex on a diagonal. The shader does not form p − eye
///   first: that would make the bound 5U·s·|p − eye| + U·m, and on a fitted view the
///   eye is twice the mesh's radius away, so that term would be 3–10 times this one;
/// * perspective, x = c + s·(d·r)/(d·f) with d = p − eye (one rounding per component,
///   ≤ U·|d| through a unit vector; each dot product ≤ 3U·|d|): the quotient's
///   relative error is 4U·|d|/|d·r| + 4U·|d|/|d·f| + U, so s·q moves by
///   4U·R·(1 + t) + 2U·w, with R = s·|d|/(d·f), w = |x − c| and t = w/s, then the
///   sum U·|x|; and the frame positions of p and of the eye, each off by its
///   rounding, through the pixels per unit at the nearest vertex.
pub(super) fn projection_error(
    cam: &Camera,
    pw: &[DVec3; 4],
    q: &[DVec2; 4],
    origin: DVec3,
    frame: FrameRounding,
) -> f64 {
    let eye = DVec3::from(cam.eye);
    let s = cam.pixel_scale();
    let m = q.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()));
    let centre = DVec2::new(0.5 * cam.width as f64, 0.5 * cam.height as f64);
    let w = q
        .iter()
        .fold(0.0f64, |a, v| a.max((*v - centre).abs().max_element()));
    if cam.is_orthographic() {
        let axes = [DVec3::from(cam.right).abs(), DVec3::from(cam.up).abs()];
        let a = pw
            .iter()
            .flat_map(|v| axes.map(|r| (*v - origin).abs().dot(r)))
            .fold(0.0, f64::max);
        let e = eye - origin;
        let e_axis = e
            .dot(DVec3::from(cam.right))
            .abs()
            .max(e.dot(DVec3::from(cam.up)).abs());
        return U * (s * (5.0 * a + e_axis) + 2.0 * w + m) + s * frame.flush;
    }
    let r = pw
        .iter()
        .map(|v| s * (*v - eye).length() / cam.view_depth(v.to_array()))
        .fold(0.0, f64::max);
    let p = pw.map(|v| v.to_array());
    U * (4.0 * r * (1.0 + w / s) + 2.0 * w + m) + (frame.vertex + frame.eye) * px_per_unit(cam, &p)
}

/// Errors of the thick vertex: its screen position (pixels), and the thickness (world
/// units) and scalars pass 1 computes there. `e_vtx`: the projected vertices' position
/// error in pixels; `l_tv`: the exact thickness there.
pub(super) fn thick_vertex_errors(
    cam: &Camera,
    q: &[DVec2; 4],
    p: &[DVec3; 4],
    s: &[f64; 4],
    class_id: u32,
    e_vtx: f64,
    l_tv: f64,
) -> (f64, f64, f64) {
    // The GPU's basis-graph order for this projection's row (L1 checks that the
    // f32 row agrees).
    let o = crate::cpu::pass1_classify::basis_order(&q.map(|v| [v.x, v.y]));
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
    match class_id {
        1 | 2 => {
            let c = Crossing::of(&v, e_vtx, m_px);
            let e_pos = if class_id == 2 { c.e_cross } else { e_vtx };
            if c.crossed && cam.is_orthographic() {
                let z = pw.map(|x| cam.view_depth(x.to_array()));
                let ortho = if class_id == 2 {
                    Some(c.ortho_class2(&v, &z, &sv, cam.pixel_scale(), l_tv))
                } else {
                    c.ortho_class1(&v, &z, &sv, cam.pixel_scale(), l_tv)
                };
                if let Some((e_l, e_s)) = ortho {
                    return (e_pos, e_l, e_s);
                }
            }
            // Each end's whole 3-D move along its edge (perspective warps the screen
            // parameter into the 3-D one).
            let du = warp * c.sigma_a / c.n02.max(f64::MIN_POSITIVE);
            let dt = warp * c.sigma_b / c.n13.max(f64::MIN_POSITIVE);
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
            let d02 = v[2] - v[0];
            let du =
                warp * (4.0 * e_vtx / d02.length().max(f64::MIN_POSITIVE) + ulps::CROSSING * U);
            // The near end A = mix(P0, P2, u) slides along edge 02 by du; the far end is
            // the vertex P1 itself, which A's exact position sees straight along the
            // view. Orthographic: the slide changes the ends' depth difference only by
            // the edge's depth change du·|z2 − z0|, and moves A sideways by du·|d02|/s,
            // which lengthens √(Φ² + L²) by `lateral`. In perspective, the whole 3-D
            // move du·|P2 − P0|.
            let e_l = if cam.is_orthographic() {
                let z = pw.map(|x| cam.view_depth(x.to_array()));
                let dphi = du * (z[2] - z[0]).abs();
                dphi + lateral(du * d02.length() / cam.pixel_scale(), dphi, l_tv)
            } else {
                du * (pw[2] - pw[0]).length()
            };
            (e_vtx, e_l, du * (sv[2] - sv[0]).abs())
        }
        _ => (e_vtx, 0.0, 0.0),
    }
}

/// Classes 1 and 2 cross the projected diagonals v0v2 and v1v3 (basis-graph order):
/// v0 + u·d02 = v1 + t·d13, by Cramer's rule on f32 differences (pass1_classify.wgsl),
/// then take the 3-D ends A = mix(P0, P2, u) and B = mix(P1, P3, t). Two errors act:
/// * the vertices' own error moves each line at the crossing by its ends' mix of e_vtx
///   (e_vtx inside the edge, (2u − 1)·e_vtx at class 1's u > 1), so the crossing
///   *slides* along both lines by up to κ times the two moves, κ = |d02||d13|/|d02 × d13|
///   (1/sin of the crossing angle); Cramer's rounding moves each parameter by
///   κ·2U·(|w| + |u||d02|) + U·|u||d02| along its line (w = v1 − v0);
/// * the two ends then disagree: A and B project to points ρ apart, ρ ≤ the two lines'
///   moves plus the two roundings (a slide moves both ends together).
///
/// All in pixels, first order in the errors.
struct Crossing {
    /// False when the diagonals are parallel: the GPU then discards the tet.
    crossed: bool,
    n02: f64,
    n13: f64,
    /// The exact crossing parameters.
    u: f64,
    /// Each end's move along its own edge (A on 02, B on 13).
    sigma_a: f64,
    sigma_b: f64,
    /// How far apart the two ends' projections may be.
    rho: f64,
    /// The thick vertex v0 + u·d02's position error: the slide, then its own rounding.
    e_cross: f64,
}

impl Crossing {
    fn of(v: &[DVec2; 4], e_vtx: f64, m_px: f64) -> Crossing {
        let (d02, d13, w) = (v[2] - v[0], v[3] - v[1], v[1] - v[0]);
        let den = d02.perp_dot(d13);
        let (n02, n13) = (d02.length(), d13.length());
        let crossed = den != 0.0 && den.is_finite();
        let kappa = if crossed {
            n02 * n13 / den.abs()
        } else {
            1.0 / U
        };
        let (u, t) = if crossed {
            (w.perp_dot(d13) / den, w.perp_dot(d02) / den)
        } else {
            (1.0, 1.0)
        };
        let ext = n02.max(n13).max(w.length());
        // The differences round relative to themselves: a move of the vertices.
        let e = e_vtx + U * ext;
        let cramer =
            |par: f64, n: f64| kappa * 2.0 * U * (w.length() + par.abs() * n) + U * par.abs() * n;
        let (cr_u, cr_t) = (cramer(u, n02), cramer(t, n13));
        let move02 = ((1.0 - u).abs() + u.abs()) * e;
        let move13 = ((1.0 - t).abs() + t.abs()) * e;
        let slide = kappa * (move02 + move13);
        Crossing {
            crossed,
            n02,
            n13,
            u,
            // The end is on the true edge, one line move off the GPU's crossing.
            sigma_a: slide + move02 + cr_u,
            sigma_b: slide + move13 + cr_t,
            rho: move02 + move13 + cr_u + cr_t,
            e_cross: slide + cr_u.max(cr_t) + U * (ext + m_px),
        }
    }

    /// Orthographic class 2: the errors of the thickness and of the
    /// scalars at the thick vertex. l = |(Φ, L)| with Φ = z_B − z_A the ends' depth
    /// difference and L = ρ/s their lateral offset (s pixels per unit). A slide moves
    /// an end in 3-D by at least 1/s per pixel, but changes Φ only by the edges' depth
    /// slopes g (depth per pixel): with the screen moves a = δu·d02, b = δt·d13 and any
    /// 2-vector G, ΔΦ = z13·δt − z02·δu = ±(g13 − G·d̂13)·|b| ∓ (g02 − G·d̂02)·|a| +
    /// G·(b − a), so |ΔΦ| ≤ σ_b·|g13 − G·d̂13| + σ_a·|g02 − G·d̂02| + |G|·ρ for every G.
    /// The bound is the least over G = 0, each edge's own slope, and the G that matches
    /// both (a plane's gradient: a flat tet's Φ moves only by |G|·ρ). Each end's whole
    /// 3-D move, κ·e_vtx·(|E02|/|d02| + |E13|/|d13|), would be the budget's largest term
    /// on thin tets: nasa:bluntfin's and nasa:post's median tightness is ten times what
    /// it would be with that.
    fn ortho_class2(
        &self,
        v: &[DVec2; 4],
        z: &[f64; 4],
        sv: &[f64; 4],
        px: f64,
        l_tv: f64,
    ) -> (f64, f64) {
        let (d02, d13) = (v[2] - v[0], v[3] - v[1]);
        let (h02, h13) = (d02 / self.n02, d13 / self.n13);
        let (g02, g13) = ((z[2] - z[0]) / self.n02, (z[3] - z[1]) / self.n13);
        let bound = |g: DVec2| {
            self.sigma_b * (g13 - g.dot(h13)).abs()
                + self.sigma_a * (g02 - g.dot(h02)).abs()
                + g.length() * self.rho
        };
        let sin = h02.perp_dot(h13);
        let plane = DVec2::new(g02 * h13.y - g13 * h02.y, g13 * h02.x - g02 * h13.x) / sin;
        let dphi = [DVec2::ZERO, g02 * h02, g13 * h13, plane]
            .into_iter()
            .map(bound)
            .fold(f64::INFINITY, f64::min);
        // Each scalar is one end's: s_A moves with δu, s_B with δt.
        let e_s = (self.sigma_a / self.n02 * (sv[2] - sv[0]).abs())
            .max(self.sigma_b / self.n13 * (sv[3] - sv[1]).abs());
        (dphi + lateral(self.rho / px, dphi, l_tv), e_s)
    }

    /// Orthographic class 1: the thick vertex is v2 itself, and the far end
    /// mix(P0, B, 1/u) lies on face (v0, v1, v3), projected at (b − a)/u from v2 (plus
    /// the rounding of 1/u): its depth and scalar move by the face's gradients times
    /// that offset. None when the face is edge-on.
    fn ortho_class1(
        &self,
        v: &[DVec2; 4],
        z: &[f64; 4],
        sv: &[f64; 4],
        px: f64,
        l_tv: f64,
    ) -> Option<(f64, f64)> {
        let off = self.rho / self.u.abs() + U * self.n02;
        let face = [v[0], v[1], v[3]];
        let gz = gradient(face, [z[0], z[1], z[3]])?;
        let gs = gradient(face, [sv[0], sv[1], sv[3]])?;
        let dphi = gz * off;
        Some((dphi + lateral(off / px, dphi, l_tv), gs * off))
    }
}

/// What a lateral offset `l_off` (world units) between the thick ray's ends adds to
/// its length √(Φ² + L²) beyond |Φ|, with |Φ| ≥ l_tv − dphi: at most L, and at most
/// L²/2|Φ|.
fn lateral(l_off: f64, dphi: f64, l_tv: f64) -> f64 {
    let room = l_tv - dphi;
    if room > 0.0 {
        l_off.min(l_off * l_off / (2.0 * room))
    } else {
        l_off
    }
}

pub(super) fn gradient(p: [DVec2; 3], v: [f64; 3]) -> Option<f64> {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let area2 = e1.perp_dot(e2);
    if area2 == 0.0 || !area2.is_finite() {
        return None;
    }
    let (a, b) = (v[1] - v[0], v[2] - v[0]);
    let g = DVec2::new(a * e2.y - b * e1.y, b * e1.x - a * e2.x) / area2;
    Some(g.length())
}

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
    use crate::reference::record::tet_record;
    use crate::reference::TetMesh;
    use rand::{Rng, SeedableRng};

    /// The thick vertex's bounds against the thing they bound: the GPU's construction
    /// (Cramer's crossing, the ends on the 3-D edges) on projected vertices moved by up
    /// to e_vtx, in f64, on random tets (some flattened into thin plates, where the
    /// orthographic thickness bound is far below each end's 3-D move).
    #[test]
    fn thick_vertex_bounds_cover_moved_vertices() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let cam = Camera::look_at(
            [0.3, -0.2, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            64,
            64,
            crate::reference::Projection::Orthographic { half_height: 2.0 },
        );
        let e_vtx = 1e-4;
        // Worst error / bound of the position, the thickness and the scalars.
        let mut worst = [0.0f64; 3];
        let mut cases = [0usize; 2];
        for i in 0..3000 {
            let mut p: [[f64; 3]; 4] =
                std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)));
            if i % 2 == 1 {
                // A thin plate: squash along a random axis.
                let n = DVec3::new(rng.random(), rng.random(), rng.random()).normalize();
                for v in &mut p {
                    let x = DVec3::from(*v);
                    *v = (x - 0.99 * x.dot(n) * n).to_array();
                }
            }
            let s: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let rec = tet_record(&p, &s, &cam);
            let class_id = rec.projection.class.id();
            if class_id != 1 && class_id != 2 {
                continue;
            }
            let pw = p.map(DVec3::from);
            let q = p.map(|v| {
                let r = cam.project(v);
                DVec2::new(r[0], r[1])
            });
            let (e_pos, e_l, e_s) =
                thick_vertex_errors(&cam, &q, &pw, &s, class_id, e_vtx, rec.thickness);
            let o = crate::cpu::pass1_classify::basis_order(&q.map(|v| [v.x, v.y]));
            let build = |v: [DVec2; 4]| {
                let (d02, d13, w) = (v[2] - v[0], v[3] - v[1], v[1] - v[0]);
                let den = d02.perp_dot(d13);
                let (u, t) = (w.perp_dot(d13) / den, w.perp_dot(d02) / den);
                let (p, s) = (o.map(|k| pw[k]), o.map(|k| s[k]));
                let (b, s_b) = (p[1] + t * (p[3] - p[1]), s[1] + t * (s[3] - s[1]));
                if class_id == 2 {
                    let (a, s_a) = (p[0] + u * (p[2] - p[0]), s[0] + u * (s[2] - s[0]));
                    (v[0] + u * d02, (a - b).length(), [s_a, s_b])
                } else {
                    let far = p[0] + (b - p[0]) / u;
                    let s_far = s[0] + (s_b - s[0]) / u;
                    (v[2], (p[2] - far).length(), [s[2], s_far])
                }
            };
            let exact = build(o.map(|k| q[k]));
            assert!((exact.1 - rec.thickness).abs() <= 1e-9 * (1.0 + rec.thickness));
            cases[class_id as usize - 1] += 1;
            for _ in 0..16 {
                let moved = o.map(|k| {
                    let a = rng.random_range(0.0..std::f64::consts::TAU);
                    q[k] + e_vtx * DVec2::new(a.cos(), a.sin())
                });
                let gpu = build(moved);
                let ratios = [
                    (gpu.0 - exact.0).length() / e_pos,
                    (gpu.1 - exact.1).abs() / e_l,
                    (gpu.2[0] - exact.2[0])
                        .abs()
                        .max((gpu.2[1] - exact.2[1]).abs())
                        / e_s,
                ];
                for k in 0..3 {
                    // (1e-9: the test's own f64 rounding of a move of exactly e_vtx.)
                    assert!(
                        ratios[k] <= 1.0 + 1e-9,
                        "tet {i} class {class_id}: bound {k} {ratios:?}"
                    );
                    worst[k] = worst[k].max(ratios[k]);
                }
            }
        }
        assert!(cases[0] > 100 && cases[1] > 100, "{cases:?}");
        // Tight enough to be a claim: random moves reach over half of each bound (0.96
        // of the thickness and scalar bounds, with seed 12).
        assert!(worst.iter().all(|&w| w > 0.5), "{worst:?}");
    }

    /// Class 3's orthographic thickness bound against moved projected vertices: the
    /// vertex v1 (basis order) projects exactly onto edge 02 (dyadic coordinates on an
    /// axis-aligned view), the GPU's u = (w·d02)/|d02|² on vertices moved by e_vtx puts
    /// the near end at mix(P0, P2, u), and the thickness is its distance to P1.
    #[test]
    fn class3_thickness_bound_covers_moved_vertices() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let cam = Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            64,
            64,
            crate::reference::Projection::Orthographic { half_height: 2.0 },
        );
        let e_vtx = 1e-4;
        let dyadic = |rng: &mut rand_chacha::ChaCha8Rng| rng.random_range(-64..64) as f64 / 64.0;
        let (mut worst, mut n) = (0.0f64, 0usize);
        for i in 0..2000 {
            let (p0, p2) = (
                [
                    dyadic(&mut rng),
                    dyadic(&mut rng),
                    rng.random_range(-1.0..1.0),
                ],
                [
                    dyadic(&mut rng),
                    dyadic(&mut rng),
                    rng.random_range(-1.0..1.0),
                ],
            );
            // On edge 02 in x, y; anywhere in depth (a thin tet when near the edge's).
            let z1 = if i % 2 == 0 {
                rng.random_range(-1.0..1.0)
            } else {
                0.5 * (p0[2] + p2[2]) + rng.random_range(-0.01..0.01)
            };
            let p1 = [0.5 * (p0[0] + p2[0]), 0.5 * (p0[1] + p2[1]), z1];
            let p3 = [
                dyadic(&mut rng),
                dyadic(&mut rng),
                rng.random_range(-1.0..1.0),
            ];
            let p = [p0, p1, p2, p3];
            let s: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let rec = tet_record(&p, &s, &cam);
            if rec.projection.class.id() != 3 {
                continue;
            }
            let pw = p.map(DVec3::from);
            let q = p.map(|v| {
                let r = cam.project(v);
                DVec2::new(r[0], r[1])
            });
            let (_, e_l, _) = thick_vertex_errors(&cam, &q, &pw, &s, 3, e_vtx, rec.thickness);
            let o = crate::cpu::pass1_classify::basis_order(&q.map(|v| [v.x, v.y]));
            let po = o.map(|k| pw[k]);
            let build = |v: [DVec2; 4]| {
                let (d02, w) = (v[2] - v[0], v[1] - v[0]);
                let u = w.dot(d02) / d02.length_squared();
                (po[0] + u * (po[2] - po[0]) - po[1]).length()
            };
            let exact = build(o.map(|k| q[k]));
            assert!((exact - rec.thickness).abs() <= 1e-9 * (1.0 + rec.thickness));
            n += 1;
            for _ in 0..16 {
                let moved = o.map(|k| {
                    let a = rng.random_range(0.0..std::f64::consts::TAU);
                    q[k] + e_vtx * DVec2::new(a.cos(), a.sin())
                });
                let r = (build(moved) - exact).abs() / e_l;
                assert!(r <= 1.0 + 1e-9, "tet {i}: {r}");
                worst = worst.max(r);
            }
        }
        assert!(n > 300, "{n}");
        eprintln!("class 3: {n} tets, worst {worst}");
        assert!(worst > 0.3, "{worst}");
    }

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

    /// `projection_error` (orthographic) against `project_orthographic` done in f32 on
    /// the CPU from the host's frame rounding and `CameraUniform::in_frame` (each
    /// operation rounded once, dot products summed left to right): random tets of
    /// meshes 2⁻⁴ to 2²⁰ units across, away from the world's origin, under random
    /// orthographic views and zooms, half of them axis-aligned (where the
    /// component-wise sums are smallest next to |p − o|).
    #[test]
    fn projection_error_bounds_an_f32_orthographic_projection() {
        use crate::frame::MeshFrame;
        use crate::gpu::layout::CameraUniform;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut worst = 0.0f64;
        let mut n = 0;
        for _ in 0..400 {
            let size = 2f64.powf(rng.random_range(-4.0..20.0));
            let centre: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.0..2.0) * size);
            let p: Vec<[f32; 3]> = (0..8)
                .map(|_| {
                    std::array::from_fn(|k| (centre[k] + size * rng.random_range(-0.5..0.5)) as f32)
                })
                .collect();
            let s = vec![0.0f32; 8];
            let Ok((mesh, _)) = TetMesh::new(p, s, vec![[0, 1, 2, 3], [4, 5, 6, 7]]) else {
                continue;
            };
            let dir = if rng.random_bool(0.5) {
                [0.0, 0.0, 1.0]
            } else {
                let (a, e) = (
                    rng.random_range(0.0..std::f64::consts::TAU),
                    rng.random_range(-1.5..1.5f64),
                );
                [a.sin() * e.cos(), e.sin(), a.cos() * e.cos()]
            };
            let target = centre;
            let eye = std::array::from_fn(|k| target[k] + 3.0 * size * dir[k]);
            let zoom = 2f64.powf(rng.random_range(0.0..8.0));
            let cam = Camera::look_at(
                eye,
                target,
                [0.0, 1.0, 0.0],
                64,
                64,
                crate::reference::Projection::Orthographic {
                    half_height: size / zoom,
                },
            );
            let frame = MeshFrame::for_mesh(&mesh);
            let err = super::super::frame_rounding(&mesh, &cam, &frame);
            let u = CameraUniform::in_frame(&cam, &frame);
            let dot = |a: [f32; 3], b: [f32; 4]| (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
            let o = DVec3::from(frame.origin);
            for t in 0..2 {
                let pw = mesh.tet_positions(t).map(DVec3::from);
                let q = pw.map(|v| DVec2::from_slice(&cam.project(v.to_array())[..2]));
                let e = projection_error(&cam, &pw, &q, o, err);
                for (v, exact) in pw.iter().zip(q) {
                    let f = frame.to_frame(v.to_array());
                    let x = u.viewport[0] + (dot(f, u.right) - u.eye_view[0]) * u.viewport[2];
                    let y = u.viewport[1] - (dot(f, u.up) - u.eye_view[1]) * u.viewport[2];
                    let moved = (x as f64 - exact.x).abs().max((y as f64 - exact.y).abs());
                    assert!(moved <= e, "moved {moved} > {e} (size {size}, zoom {zoom})");
                    worst = worst.max(moved / e);
                    n += 1;
                }
            }
        }
        eprintln!("orthographic projection: {n} vertices, worst {worst}");
        assert!(n > 2000 && worst > 0.1, "{n} {worst}");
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
