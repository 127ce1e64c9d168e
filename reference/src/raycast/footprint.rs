//! Which pixels' centre rays may meet a tet: its conservative pixel box, and per pixel
//! row the span of columns near its projected footprint, widened by a slack that bounds
//! the rounding of the exact clip (so the search never skips a pixel the clip would hit).

use crate::camera::Camera;
use crate::mesh::{cross, dot, sub};

/// Inclusive pixel range [x0, x1] × [y0, y1] whose centres may see the tet, or `None`
/// when it is off screen. Conservative: padded by a pixel, and the whole screen when
/// a vertex is at or behind the eye (perspective). `scale` is `cam.pixel_scale()`
/// (a tangent under perspective: once per render, not once per vertex).
pub(super) fn pixel_bbox(cam: &Camera, scale: f64, p: &[[f64; 3]; 4]) -> Option<[u32; 4]> {
    let (w, h) = (cam.width as f64, cam.height as f64);
    if !cam.is_orthographic() && p.iter().any(|&v| cam.view_depth(v) <= 0.0) {
        return Some([0, cam.width - 1, 0, cam.height - 1]);
    }
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for &v in p {
        let q = cam.project_scaled(v, scale);
        for a in 0..2 {
            lo[a] = lo[a].min(q[a]);
            hi[a] = hi[a].max(q[a]);
        }
    }
    // Centre x + 0.5 ∈ [lo, hi] ⇔ x ∈ [lo − 0.5, hi − 0.5]; one pixel of slack covers
    // projection rounding (the clip decides exactly).
    let x0 = (lo[0] - 1.5).ceil().max(0.0);
    let y0 = (lo[1] - 1.5).ceil().max(0.0);
    let x1 = (hi[0] + 0.5).floor().min(w - 1.0);
    let y1 = (hi[1] + 0.5).floor().min(h - 1.0);
    if !(x0 <= x1 && y0 <= y1) {
        return None;
    }
    Some([x0 as u32, x1 as u32, y0 as u32, y1 as u32])
}

/// The pixel rows and spans a tet's footprint may cover: its four projected vertices,
/// or every pixel when a vertex is at or behind the eye (perspective).
pub(super) struct Footprint {
    /// The six vertex pairs: (x_a, x_b − x_a, y_a, y_b, 1/(y_b − y_a)), the reciprocal
    /// taken once per tet instead of twice per pair and row.
    pairs: [[f64; 5]; 6],
    /// How far (pixels, per axis) outside the computed projected tet a pixel centre
    /// may lie and still have its ray clipped to a segment ([`clip_slack`]).
    slack: f64,
    everywhere: bool,
}

/// ⌈x⌉ and ⌊x⌋ without libm's call (the baseline x86-64 target has no rounding
/// instruction): exact for |x| < 2⁶³, and for larger or infinite x the saturated
/// cast lies beyond every pixel index, as the true value does. Only ever clamped to a
/// pixel range afterwards.
fn ceil_px(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

fn floor_px(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// The footprint's slack for a well-conditioned tet in an orthographic view.
const TIGHT_SLACK: f64 = 1.0 / 1024.0;

/// A pair whose |Δy| is below this (pixels) counts as level: its whole x-range is taken
/// when its y-range meets the band, because the band border's crossing, (b − y_a)/Δy,
/// is ill-conditioned there.
const LEVEL_DY: f64 = 1.0 / 16.0;

/// |v|₁ ≥ |v|: the bound below needs upper bounds of lengths only, without a root.
fn norm1(v: [f64; 3]) -> f64 {
    v[0].abs() + v[1].abs() + v[2].abs()
}

/// How far (pixels, per axis) outside the computed projected tet `q` a pixel centre may
/// lie and still have [`crate::clip::TetPlanes::clip`] give its ray a segment:
/// [`TIGHT_SLACK`] where the rounding bound below is at most a quarter of it, else one
/// pixel (the slack of [`pixel_bbox`], so the search never leaves the tet's box). Perspective views keep
/// the pixel (their rays' rounding depends on the depth, and they are not the bench).
///
/// The bound, for an orthographic camera (ε = 2⁻⁵², twice the unit roundoff; e = the
/// longest edge, r = 6V/e³ the tet's relative volume, D = |eye| + |p₀| + |eye − p₀| + e +
/// the image's half diagonal in world units, s = pixels per world unit; lengths are
/// bounded above by their 1-norms, which only makes B larger):
/// - a hit needs some t with the computed a_i + b_i·t ≥ −ε|a_i| on every face (the
///   division −a_i/b_i rounds once); a_i, b_i are dot products of f64 differences, so
///   the point o + t·dir lies within ρ₁ = 10εD of each face plane through p_j with the
///   *computed* normal (6ε|o − p_j| + 3ε|t| + rounding of the ray's origin; |o − p_j|
///   and |t| are both ≤ D);
/// - the computed normal n' = (p_k − p_j) × (p_l − p_j) is within 4εe² of the true n,
///   and |n| = 2·area ≥ 6V/e = r·e², so that plane passes within ρ₂ = 4εe/r of the
///   face's other vertices: the point lies within ρ = ρ₁ + ρ₂ outside each true face;
/// - moving each face of a tet out by ρ moves each vertex by at most 3ρ/det(n̂_a, n̂_b,
///   n̂_c) over the three faces meeting there, and that determinant of unit normals is
///   (6V)²/(8·A_a·A_b·A_c) ≥ r² (areas ≤ e²/2): the ray passes within 3ρ/r² (world,
///   an orthographic projection does not stretch it) of the true projected tet;
/// - the projected vertices `q` and the pixel ray's origin are off by ≤ 16ε(s·D + W + H
///   + max|q|) pixels, the span's band crossings (Δy ≥ [`LEVEL_DY`]) by less.
///
/// So B = 3sρ/r² + 32ε(s·D + W + H + max|q|) pixels, with a factor 2 to spare on the
/// last term and 4 on the whole; NaN or infinite terms give the pixel. `s` is
/// `cam.pixel_scale()`.
fn clip_slack(cam: &Camera, s: f64, p: &[[f64; 3]; 4], q: &[[f64; 2]; 4]) -> f64 {
    if !cam.is_orthographic() {
        return 1.0;
    }
    let (w, h) = (cam.width as f64, cam.height as f64);
    let edges = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let e = edges
        .iter()
        .map(|&(i, j)| norm1(sub(p[j], p[i])))
        .fold(0.0f64, f64::max);
    let vol6 = dot(cross(sub(p[1], p[0]), sub(p[2], p[0])), sub(p[3], p[0])).abs();
    // A lower bound of r, as e is an upper bound of the longest edge.
    let r = vol6 / (e * e * e);
    let half_diagonal = 0.5 * (w + h) / s;
    let d = norm1(cam.eye) + norm1(p[0]) + norm1(sub(cam.eye, p[0])) + e + half_diagonal;
    let rho = f64::EPSILON * (10.0 * d + 4.0 * e / r);
    let q_max = q.iter().flatten().fold(0.0f64, |m, c| m.max(c.abs()));
    let bound = 3.0 * s * rho / (r * r) + 32.0 * f64::EPSILON * (s * d + w + h + q_max);
    if bound <= 0.25 * TIGHT_SLACK {
        TIGHT_SLACK
    } else {
        1.0
    }
}

impl Footprint {
    /// `scale` is `cam.pixel_scale()`.
    pub(super) fn new(cam: &Camera, scale: f64, p: &[[f64; 3]; 4]) -> Footprint {
        let q = p.map(|v| {
            let s = cam.project_scaled(v, scale);
            [s[0], s[1]]
        });
        let everywhere = (!cam.is_orthographic() && p.iter().any(|&v| cam.view_depth(v) <= 0.0))
            || !q.iter().flatten().all(|c| c.is_finite());
        let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)].map(|(i, j)| {
            let (a, b) = (q[i], q[j]);
            [a[0], b[0] - a[0], a[1], b[1], 1.0 / (b[1] - a[1])]
        });
        let slack = clip_slack(cam, scale, p, &q);
        Footprint {
            pairs,
            slack,
            everywhere,
        }
    }

    /// Inclusive pixel columns [x0, x1] of row `y` whose centres lie within `slack`
    /// (per axis) of the projected tet, clamped to [lo, hi]; `None` when there are none.
    ///
    /// The projected tet is the convex hull of its four projected vertices (straight
    /// lines stay straight under both projections in front of the eye). Its part in the
    /// band |y' − y_c| ≤ slack around the row's centre y_c is convex, with its extreme x
    /// at a vertex inside the band or where a hull edge crosses the band's border; all
    /// hull edges are among the six vertex pairs, and each pair's segment lies in the
    /// hull, so the pairs' parts in the band span exactly its x-range (a level pair, see
    /// [`LEVEL_DY`], adds its whole x-range, which only widens the span). A centre whose
    /// ray meets the tet lies within the slack of the computed hull ([`clip_slack`]).
    pub(super) fn span(&self, y: u32, lo: u32, hi: u32) -> Option<(u32, u32)> {
        if self.everywhere {
            return Some((lo, hi));
        }
        let sl = self.slack;
        let yc = y as f64 + 0.5;
        let (b0, b1) = (yc - sl, yc + sl);
        let mut x_lo = f64::INFINITY;
        let mut x_hi = f64::NEG_INFINITY;
        for &[xa, dx, ya, yb, inv_dy] in &self.pairs {
            if (ya < b0 && yb < b0) || (ya > b1 && yb > b1) {
                continue;
            }
            // The pair's parameter range [u0, u1] inside the band.
            let (mut u0, mut u1) = (0.0f64, 1.0f64);
            if (yb - ya).abs() >= LEVEL_DY {
                let (ua, ub) = ((b0 - ya) * inv_dy, (b1 - ya) * inv_dy);
                let (ua, ub) = if ua <= ub { (ua, ub) } else { (ub, ua) };
                u0 = u0.max(ua);
                u1 = u1.min(ub);
                if u0 > u1 {
                    continue;
                }
            }
            for u in [u0, u1] {
                let x = xa + dx * u;
                x_lo = x_lo.min(x);
                x_hi = x_hi.max(x);
            }
        }
        // Centre x + 0.5 ∈ [x_lo − slack, x_hi + slack].
        let x0 = ceil_px(x_lo - 0.5 - sl).max(lo as f64);
        let x1 = floor_px(x_hi - 0.5 + sl).min(hi as f64);
        (x0 <= x1).then_some((x0 as u32, x1 as u32))
    }
}
