//! The f32 errors of a segment's inputs that pass 1 and the rasterizer make: the
//! projected vertices' positions, the thick vertex (docs/tolerances.md "Arithmetic").

use super::terms::{ulps, U};
use crate::reference::clip::Segment;
use crate::reference::Camera;
use glam::{DVec2, DVec3};

/// The f32 rounding of `project` (common.wgsl) at the tet's vertices, in pixels, on
/// exact frame positions: d = p − eye (one rounding per component, ≤ U·|d| through a
/// unit vector), the dot products with right, up and forward (≤ 3U·|d| each, as
/// γ₃·Σ|d_k·r_k| ≤ 3U·|d|), then
/// * orthographic, x = c + s·(d·r): the product rounds by U·|s·(d·r)| ≤ U·R and the
///   sum by U·|x|, so e ≤ 5U·R + U·m, with R = s·|d| the eye distance in pixels and m
///   the largest screen coordinate;
/// * perspective, x = c + s·(d·r)/(d·f): the quotient's relative error is
///   4U·|d|/|d·r| + 4U·|d|/|d·f| + U, so s·q moves by 4U·R·(1 + t) + 2U·w, with
///   R = s·|d|/(d·f), w = |x − c| and t = w/s, then the sum U·|x|.
///
/// The terms used to be lumped as 6U·(m + R), which on a fitted orthographic view
/// (R ≈ 2m) is 1.6 times the derived bound, and in perspective is not a bound for a
/// tet far off the axis (t > 1/2).
pub(super) fn projection_error(cam: &Camera, pw: &[DVec3; 4], q: &[DVec2; 4]) -> f64 {
    let eye = DVec3::from(cam.eye);
    let s = cam.pixel_scale();
    let m = q.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()));
    if cam.is_orthographic() {
        let r = pw.iter().map(|v| (*v - eye).length()).fold(0.0, f64::max) * s;
        return U * (5.0 * r + m);
    }
    let centre = DVec2::new(0.5 * cam.width as f64, 0.5 * cam.height as f64);
    let w = q
        .iter()
        .fold(0.0f64, |a, v| a.max((*v - centre).abs().max_element()));
    let r = pw
        .iter()
        .map(|v| s * (*v - eye).length() / cam.view_depth(v.to_array()))
        .fold(0.0, f64::max);
    U * (4.0 * r * (1.0 + w / s) + 2.0 * w + m)
}

/// Errors of the thick vertex: its screen position (pixels), and the thickness (world
/// units) and scalars pass 1 computes there. `e_vtx`: the projected vertices' position
/// error in pixels.
pub(super) fn thick_vertex_errors(
    cam: &Camera,
    q: &[DVec2; 4],
    p: &[DVec3; 4],
    s: &[f64; 4],
    class_id: u32,
    e_vtx: f64,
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

#[cfg(test)]
mod tests {
    use super::*;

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
