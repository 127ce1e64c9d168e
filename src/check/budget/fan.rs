//! A tet's projected fan as the budget sees it: its gradients, the input errors of its
//! fragments (`TetTerms`) and the pixels where its coverage may differ from the
//! oracle's (docs/tolerances.md "Coverage").

use super::pixels::{pixel_centre, pixels_inside, pixels_near, segment_distance};
use super::projection::projection_error;
use super::straddle::Straddle;
use super::terms::{interp_rounding, ulps, Context, Cover, FanGradient, TetTerms, U};
use super::thick_vertex::{gradient, thick_vertex_errors};
use crate::raster_rule::{viewport_error, CoverageRule, SnapTriangle};
use crate::reference::record::tet_record;
use crate::reference::Camera;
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
    /// The rasterizer's plane magnitude: the fan's extent plus its largest screen
    /// coordinate (pixels).
    plane_px: f64,
    /// The thick vertex's scalars and the vertices' own.
    s_front: f64,
    s_back: f64,
    s: [f64; 4],
    /// How far a fan vertex may move (pixels): the larger of the thick vertex's and a
    /// corner's position error.
    e_move: f64,
}

impl Fan {
    /// The fan of triangles (thick vertex, hull[i], hull[i + 1]) with thickness `l_tv`
    /// at the thick vertex and 0 at the corners, scalars s_front / s_back there and the
    /// corner's own scalar at the corners.
    #[allow(clippy::too_many_arguments)]
    fn new(
        q: [DVec2; 4],
        hull: Vec<usize>,
        tv: DVec2,
        l_tv: f64,
        s_front: f64,
        s_back: f64,
        s: [f64; 4],
        e_move: f64,
    ) -> Fan {
        let n = hull.len();
        let grads: Vec<Option<FanGradient>> = (0..n)
            .map(|i| {
                let (a, b) = (hull[i], hull[(i + 1) % n]);
                let pts = [tv, q[a], q[b]];
                let l = gradient(pts, [l_tv, 0.0, 0.0])?;
                let sf = gradient(pts, [s_front, s[a], s[b]])?;
                let sb = gradient(pts, [s_back, s[a], s[b]])?;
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
        let m_px = q.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()));
        let (lo, hi) = q
            .iter()
            .fold((q[0], q[0]), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
        Fan {
            q,
            hull,
            tv,
            grads,
            g_max,
            l_tv,
            m_px,
            plane_px: (hi - lo).length() + m_px,
            s_front,
            s_back,
            s,
            e_move,
        }
    }
}

/// The fan as the rasterizer gets it, where the coverage rule (`raster_rule`) can
/// name the triangle the GPU gives a pixel centre: triangle k = (thick vertex,
/// hull[k], hull[k + 1]) at its exact position with its f32 error radius.
struct Snapped {
    rule: CoverageRule,
    /// The hull's winding, which pass 2 makes its front face.
    sign: f64,
    tris: Vec<SnapTriangle>,
}

impl Snapped {
    /// The fan triangle covering pixel `pix` on the GPU: `Some(None)` none,
    /// `Some(Some(k))` triangle k, `None` when the rule leaves it open or names two (a
    /// fragment the pipeline would draw twice, which the budget does not model).
    fn triangle_at(&self, cam: &Camera, pix: u32) -> Option<Option<usize>> {
        let (px, py) = (i64::from(pix % cam.width), i64::from(pix / cam.width));
        let mut hit = None;
        for (k, t) in self.tris.iter().enumerate() {
            if self
                .rule
                .covers(t, self.sign, px, py, cam.width, cam.height)?
            {
                if hit.is_some() {
                    return None;
                }
                hit = Some(k);
            }
        }
        Some(hit)
    }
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
        let (hw, hh) = (0.5 * cam.width as f64, 0.5 * cam.height as f64);
        let handoff = |v: DVec2| viewport_error(v.x, hw).max(viewport_error(v.y, hh));
        let inside = |v: DVec2| {
            v.x >= 0.0 && v.y >= 0.0 && v.x <= cam.width as f64 && v.y <= cam.height as f64
        };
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

/// The fan for the coverage rule, where the GPU draws the oracle's fan: classes 1
/// and 2 with pass 1's four orientation tests clear of their f32 error (so the
/// GPU's row, hull and winding are the oracle's), vertices `e_vtx` and the thick
/// vertex `e_tv` off, each plus the hand-off's `viewport_error`. A test
/// c = d₁×d₂ on vertices e off moves by 2e(|d₁| + |d₂|) + 4e², and f32 adds the
/// differences' and products' rounding, under 8U·|d₁||d₂|.
fn snapped_fan(
    rule: CoverageRule,
    cam: &Camera,
    fan: &Fan,
    class_id: u32,
    e_vtx: f64,
    e_tv: f64,
) -> Option<Snapped> {
    if rule == CoverageRule::Unknown || !(class_id == 1 || class_id == 2) {
        return None;
    }
    let q = &fan.q;
    for (a, b, c) in [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)] {
        let (d1, d2) = (q[b] - q[a], q[c] - q[a]);
        let (l1, l2) = (d1.length(), d2.length());
        let err = 2.0 * e_vtx * (l1 + l2) + 4.0 * e_vtx * e_vtx + 8.0 * U * l1 * l2;
        // (A NaN test is not clear of zero either.)
        if d1.perp_dot(d2).abs().partial_cmp(&(2.0 * err)) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
    }
    let hull = &fan.hull;
    let n = hull.len();
    if n < 3 {
        return None;
    }
    let sign = (q[hull[1]] - q[hull[0]])
        .perp_dot(q[hull[2]] - q[hull[0]])
        .signum();
    let (hw, hh) = (0.5 * cam.width as f64, 0.5 * cam.height as f64);
    let handoff = |v: DVec2| viewport_error(v.x, hw).max(viewport_error(v.y, hh));
    let tris = (0..n)
        .map(|k| {
            let (a, b) = (q[hull[k]], q[hull[(k + 1) % n]]);
            SnapTriangle {
                v: [fan.tv, a, b],
                err: [
                    e_tv + handoff(fan.tv),
                    e_vtx + handoff(a),
                    e_vtx + handoff(b),
                ],
            }
        })
        .collect();
    Some(Snapped { rule, sign, tris })
}

/// Barycentric weights of point `c` in triangle (tv, a, b), the thick vertex's first;
/// None when the triangle is degenerate.
fn barycentric(tv: DVec2, a: DVec2, b: DVec2, c: DVec2) -> Option<[f64; 3]> {
    let area = (b - a).perp_dot(tv - a);
    if area == 0.0 || !area.is_finite() {
        return None;
    }
    let w_tv = (b - a).perp_dot(c - a) / area;
    let w_a = (tv - b).perp_dot(c - b) / area;
    Some([w_tv, w_a, 1.0 - w_tv - w_a])
}

/// Orthographic coverage from the exact fan. A pixel centre c that the rasterizer
/// may give to fan triangle k lies within `delta` of it (snapping moves no vertex
/// further); the fragment then carries k's plane at c, set up from the unsnapped or
/// the snapped vertices (`RasterProperties::planes`: the snapping is then part of
/// `e_move`), its thickness clamped to [0, l_tv] by pass 2. So the thickness may be any of those planes' values where
/// the oracle's is the plane of the triangle containing c (0 outside the outline),
/// and the scalars likewise. Each plane also moves with the fan vertices
/// (|∇l|·e_move times the size Σ|w| of c's barycentric weights, which outside the
/// triangle exceeds 1) and the thick vertex's value (its weight at c times e_l_tv).
/// Each centre takes its own planes' values, not the largest change anywhere near the
/// edge ((|∇l₁| + |∇l₂|)·delta across an interior edge): outside an outline edge the
/// edge's triangle's plane is ≤ 0 and the clamp makes it 0 (but near a corner).
fn ortho_covers(
    cam: &Camera,
    fan: &Fan,
    delta: f64,
    e_l_tv: f64,
    s_range: f64,
    snapped: Option<&Snapped>,
) -> Vec<(u32, Cover)> {
    let (q, hull, tv, l_tv) = (&fan.q, &fan.hull, fan.tv, fan.l_tv);
    let n = hull.len();
    // The rasterizer's plane evaluation (`interp_rounding`), of the largest gradient:
    // within `delta` of the triangle the plane's value exceeds l_tv by at most g·delta.
    let interp = |g: f64| interp_rounding(l_tv + g * delta, g, fan.plane_px);
    let mut pixels = Vec::new();
    for i in 0..n {
        pixels_near(q[hull[i]], q[hull[(i + 1) % n]], delta, cam, |p| {
            pixels.push(p)
        });
        if (tv - q[hull[i]]).length() > 0.0 {
            pixels_near(tv, q[hull[i]], delta, cam, |p| pixels.push(p));
        }
    }
    pixels.sort_unstable();
    pixels.dedup();
    // Per fan triangle k = (thick vertex, hull[k], hull[k + 1]): barycentric weights
    // of c, with the thick vertex's first.
    let weights = |k: usize, c: DVec2| barycentric(tv, q[hull[k]], q[hull[(k + 1) % n]], c);
    let planes = |k: usize, w: [f64; 3]| {
        let (a, b) = (hull[k], hull[(k + 1) % n]);
        let mix = |at_tv: f64| w[0] * at_tv + w[1] * fan.s[a] + w[2] * fan.s[b];
        (w[0] * l_tv, mix(fan.s_front), mix(fan.s_back))
    };
    let mut covers = Vec::with_capacity(pixels.len());
    for pix in pixels {
        let c = pixel_centre(cam, pix);
        let near_outline =
            (0..n).any(|i| segment_distance(c, q[hull[i]], q[hull[(i + 1) % n]]) <= delta);
        // The oracle's values: the triangle containing c, or nothing outside.
        let mut own = None;
        let mut own_k = None;
        let mut reach = Vec::with_capacity(n);
        for k in 0..n {
            let Some(w) = weights(k, c) else { continue };
            let inside = w.iter().all(|&x| x >= 0.0);
            if inside && own.is_none() {
                own = Some(planes(k, w));
                own_k = Some(k);
            }
            let (a, b) = (q[hull[k]], q[hull[(k + 1) % n]]);
            let dist = if inside {
                0.0
            } else {
                segment_distance(c, tv, a)
                    .min(segment_distance(c, a, b))
                    .min(segment_distance(c, b, tv))
            };
            if dist <= delta {
                let g = fan.grads[k].unwrap_or(fan.g_max);
                // Outside the triangle the weights leave [0, 1]: a vertex's move and
                // the thick vertex's value error enter by their weights' size.
                let spread = w.iter().map(|x| x.abs()).sum::<f64>();
                let slack = g.l * spread * fan.e_move + w[0].abs() * e_l_tv + interp(g.l);
                reach.push((k, planes(k, w), slack, g.s * spread * fan.e_move));
            }
        }
        // Where the coverage rule names the GPU's triangle (or none), only it counts.
        let named = snapped.and_then(|sn| sn.triangle_at(cam, pix));
        if named == Some(None) {
            // No fragment of this tet here on the GPU: the oracle's is dropped.
            if own.is_some() {
                covers.push((
                    pix,
                    Cover {
                        drop: true,
                        ..Default::default()
                    },
                ));
            }
            continue;
        }
        // The named triangle lies within `delta` of the centre (snapping moves no
        // vertex further), so it is among `reach`.
        let decided = match named {
            Some(Some(k)) if reach.iter().any(|r| r.0 == k) => {
                if own_k == Some(k) && !near_outline {
                    // The oracle's own triangle: the arithmetic terms cover it.
                    continue;
                }
                reach.retain(|r| r.0 == k);
                true
            }
            _ => false,
        };
        let mut cover = Cover::default();
        match own {
            Some((l0, sf0, sb0)) => {
                for (_, (l, sf, sb), slack, s_slack) in reach {
                    cover.dl = cover.dl.max((l.clamp(0.0, l_tv) - l0).abs() + slack);
                    cover.ds = cover
                        .ds
                        .max((sf - sf0).abs().max((sb - sb0).abs()) + s_slack);
                }
                cover.dl = cover.dl.min(l_tv);
                cover.ds = cover.ds.min(s_range);
                if near_outline {
                    // Where the oracle's own clip has none (a centre on the outline),
                    // the GPU may add one up to this; unless the rule decided, it may
                    // also drop the fragment.
                    cover.add = Some((l0 + cover.dl).min(l_tv));
                    cover.drop = !decided;
                }
            }
            None => {
                // Outside the outline: a fragment the oracle does not have (or, on
                // the outline itself, one it has next to nothing of).
                let l_add = reach
                    .iter()
                    .map(|&(_, (l, _, _), slack, _)| l.max(0.0) + slack)
                    .fold(0.0f64, f64::max)
                    .min(l_tv);
                cover.add = Some(l_add);
                cover.dl = l_add;
            }
        }
        if cover != Cover::default() {
            covers.push((pix, cover));
        }
    }
    covers
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::clip::clip_ray_tet;
    use rand::{Rng, SeedableRng};

    /// The orthographic coverage bounds against a rasterizer that snaps the fan's
    /// vertices to the 2⁻⁸ grid and covers the pixel centres inside the snapped
    /// triangles (a centre on an edge, or in a triangle the snap turned over, may or
    /// may not be covered), each fragment carrying its triangle's unsnapped planes with
    /// pass 2's thickness clamp, against the oracle's own clip of the pixel's ray: on
    /// random tets a twentieth of a pixel to two pixels wide.
    #[test]
    fn ortho_covers_bound_a_snapping_rasterizer() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let cam = Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            8,
            8,
            crate::reference::Projection::Orthographic { half_height: 4.0 },
        );
        let snap = |v: DVec2| (v * 256.0).round() / 256.0;
        let (mut differing, mut covered, mut decided_tets) = (0usize, 0usize, 0usize);
        for i in 0..3000 {
            let size = [0.05, 0.3, 2.0][i % 3];
            let c0 = [
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                0.0,
            ];
            let mut p: [[f64; 3]; 4] = std::array::from_fn(|_| {
                std::array::from_fn(|k| c0[k] + size * rng.random_range(-1.0..1.0))
            });
            // Put vertices a hair from pixel centres (world x, y = pixel − 4 here), so
            // that edges pass within the snapping distance of centres.
            for v in p.iter_mut().take(1 + i % 3) {
                for x in v.iter_mut().take(2) {
                    *x = (*x + 4.0 - 0.5).round() + 0.5 - 4.0 + rng.random_range(-0.006..0.006);
                }
            }
            let s: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let rec = tet_record(&p, &s, &cam);
            if rec.class_id == 0 {
                continue;
            }
            let q = p.map(|v| {
                let r = cam.project(v);
                DVec2::new(r[0], r[1])
            });
            let fan = Fan::new(
                q,
                rec.projection.hull.clone(),
                DVec2::from(rec.thick_vertex),
                rec.thickness,
                rec.s_front,
                rec.s_back,
                s,
                0.0,
            );
            let s_range =
                s.iter().fold(0.0f64, |a, x| a.max(*x)) - s.iter().fold(0.0f64, |a, x| a.min(*x));
            // Without the coverage rule, and with it (the fan exact here, so only the
            // hand-off's rounding is open).
            let snapped = snapped_fan(
                CoverageRule::Nearest { bits: 8 },
                &cam,
                &fan,
                rec.class_id,
                0.0,
                0.0,
            );
            decided_tets += usize::from(snapped.is_some());
            for sn in [None, snapped.as_ref()] {
                let covers = ortho_covers(&cam, &fan, 1.0 / 256.0, 0.0, s_range, sn);
                let n = fan.hull.len();
                let tol = 1e-9 * (1.0 + fan.l_tv);
                for pix in 0..64u32 {
                    let c = DVec2::new((pix % 8) as f64 + 0.5, (pix / 8) as f64 + 0.5);
                    let cover = covers
                        .iter()
                        .find(|(p, _)| *p == pix)
                        .map(|(_, c)| *c)
                        .unwrap_or_default();
                    let oracle = clip_ray_tet(&cam.pixel_ray(c.x, c.y), &p, &s);
                    // A snapped triangle with the other winding (or none) may be culled.
                    let turned: Vec<bool> = (0..n)
                        .map(|k| {
                            let (a, b) = (fan.hull[k], fan.hull[(k + 1) % n]);
                            let area =
                                (snap(q[a]) - snap(fan.tv)).perp_dot(snap(q[b]) - snap(fan.tv));
                            area * (q[a] - fan.tv).perp_dot(q[b] - fan.tv) <= 0.0
                        })
                        .collect();
                    let mut surely_covered = false;
                    for k in 0..n {
                        let (a, b) = (fan.hull[k], fan.hull[(k + 1) % n]);
                        let (t0, t1, t2) = (snap(fan.tv), snap(q[a]), snap(q[b]));
                        let e = [
                            (t1 - t0).perp_dot(c - t0),
                            (t2 - t1).perp_dot(c - t1),
                            (t0 - t2).perp_dot(c - t2),
                        ];
                        let area = (t1 - t0).perp_dot(t2 - t0);
                        let inside = e.iter().all(|&x| x >= 0.0) || e.iter().all(|&x| x <= 0.0);
                        if !inside || area == 0.0 {
                            continue;
                        }
                        // On a shared (interior) edge of two kept triangles exactly one of
                        // them covers the centre; on the outline, either way.
                        let (prev, next) = (turned[(k + n - 1) % n], turned[(k + 1) % n]);
                        surely_covered |= !turned[k]
                            && e[1] != 0.0
                            && (e[0] != 0.0 || !prev)
                            && (e[2] != 0.0 || !next);
                        // The fragment: triangle k's exact planes at c.
                        let (u, v) = (q[a], q[b]);
                        let w_tv = (v - u).perp_dot(c - u) / (v - u).perp_dot(fan.tv - u);
                        let w_a = (fan.tv - v).perp_dot(c - v) / (fan.tv - v).perp_dot(u - v);
                        let w_b = 1.0 - w_tv - w_a;
                        let l = (w_tv * fan.l_tv).clamp(0.0, fan.l_tv);
                        let sf = w_tv * fan.s_front + w_a * s[a] + w_b * s[b];
                        let sb = w_tv * fan.s_back + w_a * s[a] + w_b * s[b];
                        covered += 1;
                        match oracle {
                            Some(seg) if seg.length() > tol => {
                                let (dl, ds) = (
                                    (l - seg.length()).abs(),
                                    (sf - seg.s_front).abs().max((sb - seg.s_back).abs()),
                                );
                                if dl > tol || ds > 1e-9 {
                                    differing += 1;
                                }
                                assert!(
                                    dl <= cover.dl + tol,
                                    "tet {i} pixel {pix}: l {l} vs {} ({cover:?})",
                                    seg.length()
                                );
                                // The budget caps a scalar's change at the tet's own range
                                // (docs/tolerances.md "Coverage": a sliver's extrapolated
                                // scalar can leave it, the one assumption here).
                                assert!(
                                    ds.min(s_range) <= cover.ds + 1e-9,
                                    "tet {i} pixel {pix}: scalars off by {ds} ({cover:?})"
                                );
                            }
                            _ => {
                                if l > tol {
                                    differing += 1;
                                }
                                assert!(
                                    l <= cover.add.unwrap_or(0.0) + tol,
                                    "tet {i} pixel {pix}: added {l} ({cover:?})"
                                );
                            }
                        }
                    }
                    if let Some(seg) = oracle {
                        if seg.length() > tol && !surely_covered {
                            assert!(
                                cover.drop,
                                "tet {i} pixel {pix}: may be dropped; q {q:?} tv {:?} hull {:?} c {c:?} seg {seg:?} class {} l_tv {}", fan.tv, fan.hull, rec.class_id, fan.l_tv
                            );
                        }
                    }
                }
            }
        }
        // The snapping did move fragments: the test saw what it bounds, with and
        // without the rule.
        assert!(covered > 2000 && differing > 1000, "{covered} {differing}");
        assert!(decided_tets > 1000, "{decided_tets}");
    }
}
