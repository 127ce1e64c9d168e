//! The budget's units, rounding counts and per-tet state, shared by its parts.

use crate::frame::MeshFrame;
use crate::raster_rule::RasterProperties;
use crate::reference::integrate::Integrator;
use crate::reference::{Camera, TetMesh, TransferFunction};
use glam::DVec2;

/// f32 unit roundoff.
pub const U: f64 = 1.0 / 16_777_216.0;

/// Rounding ulps of one f32 chain, each counted from the operations the shader does
/// (every operation rounds once, by at most one ulp of its result; the magnitude each
/// is taken of is named where it is used).
pub(super) mod ulps {
    /// Thick-vertex crossing: two 2-D cross products of differences and a division.
    pub const CROSSING: f64 = 6.0;
    /// Pass 1's 3-D interpolation of the segment ends (`mix`), the distance (sub, three
    /// squares, two sums, sqrt) and the frame scale.
    pub const RECORD: f64 = 8.0;
    /// The rasterizer's attribute plane a0 + da/dx·x + da/dy·y, with the plane set up
    /// from three vertices (two differences, a 2×2 solve): 6, of the vertex value and
    /// of the gradient times the plane's magnitude (extent + largest coordinate).
    pub const INTERP_PLANE: f64 = 6.0;
    /// Pass 2 interpolates perspective-correctly with w = 1 (`Fragment::segment`): the
    /// plane of a/w over the plane of 1/w, which is 1 within the weights' rounding (2;
    /// exactly 1 for a plane, whose differences of equal w vanish) and whose quotient
    /// rounds once (1). Both scale the interpolated value: relative to it, not to the
    /// plane's magnitude.
    pub const INTERP_DIVIDE: f64 = 3.0;
    /// A table coordinate (s − s0)/(s1 − s0)·(n − 1), or D/(D + 1)·(n − 1): three
    /// operations, then the weight `u − floor(u)`.
    pub const LOOKUP: f64 = 4.0;
    /// The fragment's integration formula beyond its inputs (`integration_rounding`).
    pub const EVAL: f64 = 4.0;
    /// Pre-integration's trilinear lookup of its eight table corners
    /// (`integration_rounding`): each weight factor `mix(1 − w, w, o)`, absolute (of
    /// the other two factors' products and the corner, `corner_pair_sum`), with w
    /// exact (`u − floor(u)`). For o = 0 it is x = fl(1 − w), off by U·(1 − w). For
    /// o = 1, formed as x·0 + y·1 it is y = w exactly; formed as x + (y − x) (or its
    /// fma), w > 1/2 makes every step exact (1 − w and then 2w − 1 are multiples of
    /// 2⁻²⁴ that f32 holds, Sterbenz), and w ≤ 1/2 leaves x's error cancelled to first
    /// order and two roundings, U·(1 − 2w) + U·w. Either way at most U·(1 − w) ≤ U.
    /// Relative to the lookup itself (`TRILINEAR`): the weights' two products (2), the
    /// terms (1) and the running sum (7).
    pub const MIX_FACTOR: f64 = 1.0;
    pub const TRILINEAR: f64 = 10.0;
    /// One blend: 1 − α, the product and the sum.
    pub const BLEND: f64 = 3.0;
    /// Perspective fragment clip: the scalar gradient's rounding relative to its
    /// condition (three cross products of edge differences, their sum, the division).
    pub const CLIP: f64 = 10.0;
    /// One face plane's clip t = n·(a − eye) / n·dir: the normal n = (b − a) × (c − a)
    /// within (2√2 + 2)U·|b − a||c − a| (the differences, then two products and their
    /// difference per component: √2 of the edges' product as a vector); the numerator's
    /// a − eye and three-term dot product (1 + 3, of |n||a − eye|); the denominator's dot
    /// product (3, of |n|).
    pub const CLIP_NORMAL: f64 = 5.0;
    pub const CLIP_NUM: f64 = 4.0;
    pub const CLIP_DENOM: f64 = 3.0;
    /// The fragment's ray direction, normalize(forward·v_z + right·x + up·y): the sum's
    /// components within 3U of Σ|terms| ≤ 3√3U·|v| in angle, the camera basis's own f32
    /// rounding (2U); its length's rounding scales every t alike.
    pub const DIR: f64 = 8.0;
}

/// The rasterizer's rounding of an attribute interpolated at a pixel centre
/// (`ulps::INTERP_PLANE`, `ulps::INTERP_DIVIDE`): `value` bounds the attribute's
/// magnitude there, `gradient` is its triangle's (per pixel) and `plane_px` the
/// plane's magnitude in pixels (extent + largest coordinate).
pub(super) fn interp_rounding(value: f64, gradient: f64, plane_px: f64) -> f64 {
    ulps::INTERP_PLANE * U * (value + gradient * plane_px) + ulps::INTERP_DIVIDE * U * value
}

/// What can happen to a tet's fragment at a pixel centre near one of its projected fan
/// edges (merged over the tet's edges near that centre).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Cover {
    /// The fragment may be interpolated on another fan triangle than the oracle's
    /// (orthographic: any within the snapping distance, or the one the coverage rule
    /// names), off by up to these amounts of thickness and scalar.
    pub(super) dl: f64,
    pub(super) ds: f64,
    /// Where the oracle has no segment: the GPU may add a fragment of thickness up to
    /// this.
    pub(super) add: Option<f64>,
    /// Where the oracle has a segment: the GPU may drop it.
    pub(super) drop: bool,
}

impl Cover {
    /// Near the outline without the coverage rule: the fragment may be dropped, or
    /// added with a thickness up to `l`.
    pub(super) fn either_way(l: f64) -> Cover {
        Cover {
            add: Some(l),
            drop: true,
            ..Default::default()
        }
    }

    pub(super) fn merge(&mut self, o: &Cover) {
        self.dl = self.dl.max(o.dl);
        self.ds = self.ds.max(o.ds);
        self.add = match (self.add, o.add) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        self.drop |= o.drop;
    }
}

/// Per-tet constants of the budget.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct TetTerms {
    /// Orthographic: the f32 error of every fragment's l and scalars from pass 1 (the
    /// thick vertex's values), before the interpolation (perspective: per fragment).
    pub(super) e_l: f64,
    pub(super) e_s: f64,
    /// Orthographic: the fan (thick vertex, then the hull corners) and each triangle's
    /// gradients: a fragment's interpolation error depends on its own triangle's.
    pub(super) fan: [DVec2; 5],
    pub(super) fan_len: usize,
    pub(super) grads: [FanGradient; 4],
    /// Position error (pixels) of the fan's thick vertex and of its hull corners, the
    /// rasterizer's plane magnitude (extent + largest coordinate, pixels), and the
    /// thick vertex's l and |s|.
    pub(super) e_tv: f64,
    pub(super) e_corner: f64,
    pub(super) plane_px: f64,
    pub(super) l_tv: f64,
    pub(super) s_mag: f64,
}

/// Largest τ and k over a tet's scalar range, of the TF one method sees: the only
/// per-tet term that depends on the method.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct TfBounds {
    pub(super) tau_max: f64,
    pub(super) k_max: [f64; 3],
}

impl TfBounds {
    pub(super) fn of(tf: &TransferFunction, mesh: &TetMesh, t: usize) -> TfBounds {
        let s = mesh.tet_scalars(t);
        let (s_lo, s_hi) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let mut b = TfBounds::default();
        for v in [s_lo, s_hi].into_iter().chain(tf.nodes_between(s_lo, s_hi)) {
            let (k, tau) = tf.eval(v);
            b.tau_max = b.tau_max.max(tau);
            for c in 0..3 {
                b.k_max[c] = b.k_max[c].max(k[c]);
            }
        }
        b
    }
}

/// How far the host's one rounding to f32 (`MeshFrame::to_frame`) may move a resident
/// position, in world units, as the length of the move (not per coordinate).
///
/// The vertices and the eye are kept apart because they act differently. A tet's
/// vertices each move by up to `vertex`, and only the tet's own geometry sees that: its
/// face planes, its scalar gradient, its projection. The eye sits outside the mesh, up
/// to many times its radius from the frame's origin, and moves by up to `eye`; that is
/// one translation of the camera, common to every fragment of the image. Orthographic
/// views do not see it at all: the host subtracts the eye's view coordinates in f64
/// (`Camera.eye_view`).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct FrameRounding {
    pub(super) vertex: f64,
    pub(super) eye: f64,
    /// The part of both that a coordinate below f32's smallest normal adds, flushed
    /// to zero (the rest is U·|p − origin|, U·|eye − origin|).
    pub(super) flush: f64,
}

/// A fan triangle's gradients (per pixel) of thickness and of the two scalars.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct FanGradient {
    pub(super) l: f64,
    pub(super) s: f64,
}

/// One method's budget of one case: the scene, the method and what every tet's terms
/// need.
pub(super) struct Context<'a> {
    pub(super) mesh: &'a TetMesh,
    pub(super) cam: &'a Camera,
    pub(super) tf: &'a TransferFunction,
    pub(super) integrator: &'a Integrator<'a>,
    /// World-unit rounding of the resident positions (`frame_rounding`).
    pub(super) frame_err: FrameRounding,
    /// The mesh frame the GPU's coordinates live in.
    pub(super) frame: MeshFrame,
    /// |s0| + |s1| of the TF table's domain: the magnitude of a texel coordinate's
    /// rounding.
    pub(super) s_domain: f64,
    /// Per tet, of this method's TF.
    pub(super) bounds: Vec<TfBounds>,
    /// The adapter's rasterizer (`gpu::coverage_probe`): its snapping step, coverage
    /// rule and attribute plane set-up.
    pub(super) raster: RasterProperties,
}
