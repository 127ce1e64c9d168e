//! A tet's projected fan as the budget sees it: its gradients, the input errors of its
//! fragments (`TetTerms`) and the pixels where its coverage may differ from the
//! oracle's (docs/tolerances.md "Coverage").

use super::inputs::{gradient, projection_error, thick_vertex_errors};
use super::pixels::{pixels_inside, pixels_near, segment_distance};
use super::terms::{snap_distance, ulps, Context, Cover, FanGradient, TetTerms, U};
use crate::check::f32_bounds::px_per_unit;
use crate::reference::record::tet_record;
use glam::{DVec2, DVec3};

/// A tet's projected fan as the budget sees it: the projected vertices, the hull's
/// vertex indices, the thick vertex, each fan triangle's gradients (None: degenerate)
/// and their maximum, the thick vertex's thickness, the largest screen coordinate.
struct Fan {
    q: [DVec2; 4],
    hull: Vec<usize>,
    tv: DVec2,
    grads: Vec<Option<FanGradient>>,
    g_max: FanGradient,
    l_tv: f64,
    m_px: f64,
}

impl TetTerms {
    /// The gradients of the fan triangle containing screen point `c`, and the thick
    /// vertex's barycentric weight there; the largest gradients and weight 1 when `c`
    /// is in none (a centre within rounding of the outline).
    pub(super) fn triangle_at(&self, c: DVec2) -> (FanGradient, f64) {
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
                let area = (b - a).perp_dot(tv - a);
                let apex = if area != 0.0 { d[1] / area } else { 1.0 };
                return (self.grads[i], apex.clamp(0.0, 1.0));
            }
        }
        let g = self.grads[..n]
            .iter()
            .fold(FanGradient::default(), |a, g| FanGradient {
                l: a.l.max(g.l),
                s: a.s.max(g.s),
            });
        (g, 1.0)
    }
}

impl Context<'_> {
    pub(super) fn tet_terms(&self, t: usize) -> (TetTerms, Vec<(u32, Cover)>) {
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
        let m_px = q.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()));
        let e_vtx = projection_error(cam, &pw, &q)
            // The frame rounding of the position itself, in pixels.
            + self.frame_err * px_per_unit(cam, &p);
        let (e_tv, e_l_tv, e_s_tv) = thick_vertex_errors(cam, &q, &pw, &s, class_id, e_vtx, l_tv);
        // Pass 1 interpolates and measures in frame coordinates, whose magnitude in
        // world units is |p − origin|; the thickness moves with the two ends' frame
        // rounding (each ≤ U·|p − origin| through a unit direction). The eye's own
        // rounding does not enter: the thick ray's ends are mixes of the vertices.
        // (A coordinate below f32's smallest normal may flush: `frame_rounding`.)
        let o = DVec3::from(self.frame.origin);
        let r_frame = pw.iter().map(|v| (*v - o).length()).fold(0.0, f64::max);
        let e_l_tv = e_l_tv
            + ulps::RECORD * U * (l_tv + r_frame)
            + 2.0 * (U * r_frame + self.frame.scale * f64::from(f32::MIN_POSITIVE));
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
            // Pass 1 orders the thick ray's ends by their projected depths
            // (p − eye)·forward, each within 4U·|p − eye|; when the ends are closer than
            // that and the thickness error, f32 may order them the other way: s_front
            // and s_back swap at the thick vertex.
            let eye = DVec3::from(cam.eye);
            let r_eye = pw.iter().map(|v| (*v - eye).length()).fold(0.0, f64::max);
            let swap = if l_tv <= 2.0 * e_l_tv + 8.0 * U * r_eye {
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
            // A point inside a fan triangle moves by the barycentric mean of its
            // corners' moves (outside, the coverage term takes over).
            terms.e_tv = e_tv;
            terms.e_corner = e_vtx;
            terms.plane_px = extent + m_px;
            terms.l_tv = l_tv;
            terms.s_mag = s_mag;
        }

        // Coverage: pixel centres within the snapping distance (plus the edge's own
        // position error) of a fan edge.
        let delta = snap_distance() + e_tv + e_vtx;
        let fan = Fan {
            q,
            hull,
            tv,
            grads,
            g_max,
            l_tv,
            m_px,
        };
        let covers = self.fan_covers(t, &fan, delta, e_l_tv, s_hi - s_lo);
        (terms, covers)
    }

    /// The pixels where the rasterizer's coverage of tet `t`'s fan may differ from the
    /// oracle's, with what may happen there (docs/tolerances.md "Coverage"). `delta`:
    /// the snapping distance plus the fan's own position error; `e_l_tv`: pass 1's
    /// thickness error; `s_range`: the tet's scalar range.
    fn fan_covers(
        &self,
        t: usize,
        fan: &Fan,
        delta: f64,
        e_l_tv: f64,
        s_range: f64,
    ) -> Vec<(u32, Cover)> {
        let (mesh, cam) = (self.mesh, self.cam);
        let (q, hull, grads) = (&fan.q, &fan.hull, &fan.grads);
        let (tv, g_max, l_tv, m_px) = (fan.tv, fan.g_max, fan.l_tv, fan.m_px);
        let n = hull.len();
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
            return covers;
        }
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
        covers
    }
}
