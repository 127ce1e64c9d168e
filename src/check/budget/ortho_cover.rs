//! Orthographic coverage: the pixels near a fan's edges where the rasterizer's
//! fragments may differ from the oracle's clip, and by how much (docs/tolerances.md
//! "Coverage").

use super::pixels::{pixel_centre, pixels_near, segment_distance};
use super::projected_fan::{barycentric, Fan};
use super::snapped::Snapped;
use super::terms::{interp_rounding, Cover};
use crate::reference::Camera;
use glam::DVec2;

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
pub(super) fn ortho_covers(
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
    use super::super::snapped::snapped_fan;
    use super::*;
    use crate::raster_rule::CoverageRule;
    use crate::reference::clip::clip_ray_tet;
    use crate::reference::record::tet_record;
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
