//! A tet's projected fan: its projected vertices, hull, thick vertex and each fan
//! triangle's gradients, the shape the budget's input and coverage terms read (leaf).

use super::terms::FanGradient;
use super::thick_vertex::gradient;
use glam::DVec2;

/// A tet's projected fan as the budget sees it: the projected vertices, the hull's
/// vertex indices, the thick vertex, each fan triangle's gradients (None: degenerate)
/// and their maximum, the thick vertex's thickness, the largest screen coordinate.
pub(super) struct Fan {
    pub(super) q: [DVec2; 4],
    pub(super) hull: Vec<usize>,
    pub(super) tv: DVec2,
    pub(super) grads: Vec<Option<FanGradient>>,
    pub(super) g_max: FanGradient,
    pub(super) l_tv: f64,
    pub(super) m_px: f64,
    /// The rasterizer's plane magnitude: the fan's extent plus its largest screen
    /// coordinate (pixels).
    pub(super) plane_px: f64,
    /// The thick vertex's scalars and the vertices' own.
    pub(super) s_front: f64,
    pub(super) s_back: f64,
    pub(super) s: [f64; 4],
    /// How far a fan vertex may move (pixels): the larger of the thick vertex's and a
    /// corner's position error.
    pub(super) e_move: f64,
}

impl Fan {
    /// The fan of triangles (thick vertex, hull[i], hull[i + 1]) with thickness `l_tv`
    /// at the thick vertex and 0 at the corners, scalars s_front / s_back there and the
    /// corner's own scalar at the corners.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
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

/// Barycentric weights of point `c` in triangle (tv, a, b), the thick vertex's first;
/// None when the triangle is degenerate.
pub(super) fn barycentric(tv: DVec2, a: DVec2, b: DVec2, c: DVec2) -> Option<[f64; 3]> {
    let area = (b - a).perp_dot(tv - a);
    if area == 0.0 || !area.is_finite() {
        return None;
    }
    let w_tv = (b - a).perp_dot(c - a) / area;
    let w_a = (tv - b).perp_dot(c - b) / area;
    Some([w_tv, w_a, 1.0 - w_tv - w_a])
}
