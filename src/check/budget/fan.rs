//! A tet's fan as the budget sees it: the input errors of its fragments (`TetTerms`)
//! and the pixels where its coverage may differ from the oracle's (docs/tolerances.md
//! "Coverage"; the orthographic case in `ortho_cover`).

use super::ortho_cover::ortho_covers;
use super::pixels::{pixel_centre, pixels_inside, pixels_near, segment_distance};
use super::projected_fan::{barycentric, Fan};
use super::projection::projection_error;
use super::snapped::{snapped_fan, Snapped};
use super::straddle::Straddle;
use super::terms::{interp_rounding, ulps, Context, Cover, FanGradient, TetTerms, U};
use super::thick_vertex::thick_vertex_errors;
use crate::raster_rule::{handoff_error, inside_viewport};
use crate::reference::record::tet_record;
use glam::{DVec2, DVec3};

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
                let apex = barycentric(tv, a, b, c).map_or(1.0, |w| w[0]);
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
        // A straddler has no fan: a rectangle of fragments that each clip their own ray.
        // One that f32 may classify either way gets both.
        let straddle = self.straddle(t);
        if straddle == Straddle::Surely {
            return (terms, self.straddler_covers(t));
        }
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
        let o = DVec3::from(self.frame.origin);
        let e_vtx = projection_error(cam, &pw, &q, o, self.frame_err);
        let (e_tv, e_l_tv, e_s_tv) = thick_vertex_errors(cam, &q, &pw, &s, class_id, e_vtx, l_tv);
        // Pass 1 interpolates and measures in frame coordinates, whose magnitude in
        // world units is |p − origin|; the thickness moves with the two ends' frame
        // rounding (each ≤ U·|p − origin| through a unit direction). The eye's own
        // rounding does not enter: the thick ray's ends are mixes of the vertices.
        // (A coordinate below f32's smallest normal may flush: `frame_rounding`.)
        let r_frame = pw.iter().map(|v| (*v - o).length()).fold(0.0, f64::max);
        let e_l_tv = e_l_tv
            + ulps::RECORD * U * (l_tv + r_frame)
            + 2.0 * (U * r_frame + self.frame.scale * f64::from(f32::MIN_POSITIVE));
        let s_mag = s.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let e_s_tv = e_s_tv + ulps::RECORD * U * s_mag;

        // Where the rasterizer sets its attribute planes up from snapped vertices, every
        // fan vertex moves by its snapping too, as the planes see it
        // (`RasterProperties::vertex_move`); a fan the viewport clips gets new vertices
        // on its edge, snapped anywhere.
        let handoff = |v: DVec2| handoff_error(v, cam.width, cam.height);
        let inside = |v: DVec2| inside_viewport(v, 0.0, cam.width, cam.height);
        let (move_tv, move_corner) = if inside(tv) && hull.iter().all(|&k| inside(q[k])) {
            let corners = hull
                .iter()
                .map(|&k| self.raster.vertex_move(q[k], e_vtx + handoff(q[k])));
            (
                self.raster.vertex_move(tv, e_tv + handoff(tv)),
                corners.fold(0.0, f64::max),
            )
        } else {
            (self.raster.plane_move(), self.raster.plane_move())
        };
        let fan = Fan::new(
            q,
            hull,
            tv,
            l_tv,
            rec.s_front,
            rec.s_back,
            s,
            e_tv.max(e_vtx) + move_tv.max(move_corner),
        );
        if cam.is_orthographic() {
            // Pass 1 orders the thick ray's ends by their projected depths
            // p·forward − e_f (`projection_error`), each within
            // U·(4·|p − o| + |e_f| + |p − eye|); when the ends are closer than twice
            // that and the thickness error, f32 may order them the other way: s_front
            // and s_back swap at the thick vertex.
            let eye = DVec3::from(cam.eye);
            let r_eye = pw.iter().map(|v| (*v - eye).length()).fold(0.0, f64::max);
            let e_f = (eye - o).dot(DVec3::from(cam.forward)).abs();
            let e_depth = U * (4.0 * r_frame + e_f + r_eye);
            let swap = if l_tv <= 2.0 * e_l_tv + 2.0 * e_depth {
                (rec.s_front - rec.s_back).abs()
            } else {
                0.0
            };
            terms.e_l = e_l_tv;
            terms.e_s = e_s_tv + swap;
            terms.fan[0] = tv;
            for (i, &k) in fan.hull.iter().take(4).enumerate() {
                terms.fan[i + 1] = q[k];
                terms.grads[i] = fan.grads[i].unwrap_or_default();
            }
            terms.fan_len = fan.hull.len().min(4);
            // A point inside a fan triangle moves by the barycentric mean of its
            // corners' moves (outside, the coverage term takes over).
            terms.e_tv = e_tv + move_tv;
            terms.e_corner = e_vtx + move_corner;
            terms.plane_px = fan.plane_px;
            terms.l_tv = l_tv;
            terms.s_mag = s_mag;
        }

        // Coverage: pixel centres within the snapping distance (plus the edge's own
        // position error) of a fan edge.
        let delta = self.raster.snap_distance() + e_tv + e_vtx;
        let snapped = snapped_fan(self.raster.coverage, cam, &fan, class_id, e_vtx, e_tv);
        let mut covers = self.fan_covers(t, &fan, delta, e_l_tv, s_hi - s_lo, snapped.as_ref());
        if straddle == Straddle::Maybe {
            covers.extend(self.straddler_covers(t));
        }
        (terms, covers)
    }

    /// The pixels where the rasterizer's coverage of tet `t`'s fan may differ from the
    /// oracle's, with what may happen there (docs/tolerances.md "Coverage"). `delta`:
    /// the snapping distance plus the fan's own position error; `e_l_tv`: pass 1's
    /// thickness error; `s_range`: the tet's scalar range.
    #[allow(clippy::too_many_arguments)]
    fn fan_covers(
        &self,
        t: usize,
        fan: &Fan,
        delta: f64,
        e_l_tv: f64,
        s_range: f64,
        snapped: Option<&Snapped>,
    ) -> Vec<(u32, Cover)> {
        let (mesh, cam) = (self.mesh, self.cam);
        let (q, hull) = (&fan.q, &fan.hull);
        let (tv, g_max, l_tv, m_px) = (fan.tv, fan.g_max, fan.l_tv, fan.m_px);
        let n = hull.len();
        if mesh.signed_volume(t) == 0.0 {
            // A flat tet the GPU still classifies: the oracle's clip gives it no segment
            // anywhere, the GPU fragments of thickness up to pass 1's rounding.
            let l_gpu = e_l_tv + interp_rounding(l_tv, 0.0, 0.0);
            let mut covers = Vec::new();
            pixels_inside(
                &hull.iter().map(|&k| q[k]).collect::<Vec<_>>(),
                delta,
                cam,
                |pix| covers.push((pix, Cover::either_way(l_gpu))),
            );
            return covers;
        }
        if cam.is_orthographic() {
            return ortho_covers(cam, fan, delta, e_l_tv, s_range, snapped);
        }
        // Perspective: fragments clip their own segment, so the interior edges change
        // nothing; near the outline the GPU may drop the fragment or add one, whose
        // own clip of a ray that misses the tet is at most `missed_chord`.
        let mut near = Vec::new();
        for i in 0..n {
            let (a, b) = (hull[i], hull[(i + 1) % n]);
            // Outline edge a–b: the thickness along it is 0 but where the thick vertex
            // lies on it (classes 3 and 4), where it rises to l_tv.
            let on_edge = segment_distance(tv, q[a], q[b]) <= 1e-9 * (1.0 + m_px);
            let l_edge = if on_edge { l_tv } else { 0.0 };
            let l_add = (l_edge + 2.0 * g_max.l.min(l_tv / delta.max(1e-300)) * delta).min(l_tv);
            pixels_near(q[a], q[b], delta, cam, |pix| near.push((pix, l_add)));
        }
        near.sort_unstable_by(|x, y| x.0.cmp(&y.0).then(y.1.total_cmp(&x.1)));
        near.dedup_by_key(|x| x.0);
        let pw = mesh.tet_positions(t).map(DVec3::from);
        near.into_iter()
            .map(|(pix, l_add)| {
                // The rule may say the GPU surely covers the centre (no drop) or
                // surely not (no add).
                let covered = snapped.and_then(|sn| sn.triangle_at(cam, pix));
                if covered == Some(None) {
                    return (
                        pix,
                        Cover {
                            drop: true,
                            ..Default::default()
                        },
                    );
                }
                let l = self
                    .missed_chord_at(&pw, pixel_centre(cam, pix))
                    .map_or(l_add, |c| c.min(l_add));
                (
                    pix,
                    Cover {
                        add: Some(l),
                        drop: covered.is_none(),
                        ..Default::default()
                    },
                )
            })
            .collect()
    }
}
