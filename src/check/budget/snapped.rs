//! The fan as the rasterizer gets it, for the coverage rule (`raster_rule`): where
//! pass 1's orientation tests are clear of their f32 error, the GPU draws the oracle's
//! fan, and the rule can name the triangle it gives a pixel centre.

use super::projected_fan::Fan;
use super::terms::U;
use crate::raster_rule::{handoff_error, CoverageRule, SnapTriangle};
use crate::reference::Camera;
use glam::DVec2;

/// The fan as the rasterizer gets it, where the coverage rule (`raster_rule`) can
/// name the triangle the GPU gives a pixel centre: triangle k = (thick vertex,
/// hull[k], hull[k + 1]) at its exact position with its f32 error radius.
pub(super) struct Snapped {
    rule: CoverageRule,
    /// The hull's winding, which pass 2 makes its front face.
    sign: f64,
    tris: Vec<SnapTriangle>,
}

impl Snapped {
    /// The fan triangle covering pixel `pix` on the GPU: `Some(None)` none,
    /// `Some(Some(k))` triangle k, `None` when the rule leaves it open or names two (a
    /// fragment the pipeline would draw twice, which the budget does not model).
    pub(super) fn triangle_at(&self, cam: &Camera, pix: u32) -> Option<Option<usize>> {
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

/// The fan for the coverage rule, where the GPU draws the oracle's fan: classes 1
/// and 2 with pass 1's four orientation tests clear of their f32 error (so the
/// GPU's row, hull and winding are the oracle's), vertices `e_vtx` and the thick
/// vertex `e_tv` off, each plus the hand-off's `viewport_error`. A test
/// c = d₁×d₂ on vertices e off moves by 2e(|d₁| + |d₂|) + 4e², and f32 adds the
/// differences' and products' rounding, under 8U·|d₁||d₂|.
pub(super) fn snapped_fan(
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
    let handoff = |v: DVec2| handoff_error(v, cam.width, cam.height);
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
