//! The rasterizer's coverage rule, as far as the CPU can reproduce it: fan vertices
//! snapped to the nearest point of the 2⁻ᵇ sub-pixel grid, a pixel covered when its
//! centre lies strictly inside a front-facing snapped triangle.
//!
//! A leaf beside `gpu/` and `check/`: `gpu::coverage_probe` measures whether the
//! adapter follows this rule (`ptkit check` runs it once), and the L2 budget
//! (`check::budget`) uses it to tell, at a pixel centre near a fan edge, which fan
//! triangle the GPU gave the centre to, instead of allowing every triangle within the
//! snapping distance. Vulkan leaves the snapping to the implementation (it fixes only
//! `subPixelPrecisionBits`); D3D11 and llvmpipe round to nearest at 8 bits. Where the
//! probe finds otherwise the budget keeps the rule-free bound.
//!
//! What the rule does not decide is left open, never guessed: a vertex whose exact
//! position, widened by its f32 error, straddles a rounding boundary gives two candidate
//! grid points; a centre on a snapped edge depends on the tie rule (top-left in Vulkan,
//! not reproduced); a triangle with a vertex outside the viewport may be clipped into a
//! polygon with other vertices. Each makes the answer `None`.

use glam::DVec2;

/// How the adapter's rasterizer decides coverage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CoverageRule {
    /// Not known: a centre within the snapping distance of an edge may go either way.
    Unknown,
    /// Vertices snapped to the nearest point of the 2^-bits grid (either neighbour at a
    /// tie), centres covered strictly inside front-facing snapped triangles.
    Nearest { bits: i32 },
}

impl CoverageRule {
    /// Short name for reports and cache keys.
    pub fn label(&self) -> String {
        match self {
            CoverageRule::Unknown => "unknown".to_string(),
            CoverageRule::Nearest { bits } => format!("nearest-{bits}bit"),
        }
    }
}

/// Vulkan's guaranteed minimum of `subPixelPrecisionBits` (its required limits);
/// D3D12 and Metal guarantee 8, and WebGPU inherits Vulkan's floor.
pub const MIN_SUBPIXEL_BITS: i32 = 4;

/// Where a rasterizer property's value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Source {
    /// Measured on this adapter by the start-up probe (`gpu::coverage_probe`).
    Probe,
    /// The specification's guaranteed minimum: what every conformant device meets.
    Minimum,
    /// Set by the user (`--no-coverage-rule`).
    Flag,
}

impl Source {
    pub fn label(&self) -> &'static str {
        match self {
            Source::Probe => "probe",
            Source::Minimum => "guaranteed minimum",
            Source::Flag => "flag",
        }
    }
}

/// From which vertex positions the rasterizer sets up its attribute planes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlaneSetup {
    /// The unsnapped positions (lavapipe): an attribute at a covered centre is the
    /// exact triangle's plane, within f32 rounding.
    Unsnapped,
    /// The snapped positions, or not known: the plane is the one through the snapped
    /// vertices, off by up to |∇a| times the largest vertex move (see
    /// [`RasterProperties::plane_move`]). Vulkan allows either.
    Snapped,
}

/// What the L2 budget needs to know of the adapter's rasterizer, each with where it
/// came from. Nothing here is fitted to one implementation: a property not measured on
/// this adapter takes the value every conformant device meets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub struct RasterProperties {
    /// Sub-pixel precision: vertices snap to the 2^-bits grid.
    pub subpixel_bits: i32,
    pub subpixel_bits_from: Source,
    /// Which triangle covers a centre near an edge (`Unknown`: either).
    #[serde(serialize_with = "serialize_label")]
    pub coverage: CoverageRule,
    pub coverage_from: Source,
    pub planes: PlaneSetup,
    pub planes_from: Source,
}

/// A rule as its label in reports (`nearest-8bit`, `unknown`).
pub(crate) fn serialize_label<S: serde::Serializer>(
    rule: &CoverageRule,
    s: S,
) -> Result<S::Ok, S::Error> {
    s.serialize_str(&rule.label())
}

impl RasterProperties {
    /// What every conformant rasterizer meets: 4 sub-pixel bits, no known coverage
    /// rule, attribute planes from snapped vertices.
    pub const CONFORMANT: RasterProperties = RasterProperties {
        subpixel_bits: MIN_SUBPIXEL_BITS,
        subpixel_bits_from: Source::Minimum,
        coverage: CoverageRule::Unknown,
        coverage_from: Source::Minimum,
        planes: PlaneSetup::Snapped,
        planes_from: Source::Minimum,
    };

    /// One snapping step in pixels, 2^-bits: the farthest a snapped vertex moves along
    /// an axis whatever the rounding (truncation included), and so the distance from a
    /// fan edge within which coverage may differ from the exact triangle's (a whole
    /// step, where round-to-nearest moves √2/2 of one at most).
    pub fn snap_distance(&self) -> f64 {
        f64::powi(2.0, -self.subpixel_bits)
    }

    /// How far snapping moves a fan vertex as the attribute planes see it (pixels, as
    /// a length): 0 where they are set up from the unsnapped positions; else half a
    /// step per axis under the nearest rule, a whole step under any other, times √2.
    /// An affine attribute a at a centre c inside the snapped triangle is then off by
    /// Σᵢ λᵢ'·∇a·(vᵢ' − vᵢ) with λ' ≥ 0 summing to 1: at most |∇a| times this. It holds
    /// for any vertex, also one that clipping against the viewport makes.
    pub fn plane_move(&self) -> f64 {
        match (self.planes, self.coverage) {
            (PlaneSetup::Unsnapped, _) => 0.0,
            (PlaneSetup::Snapped, CoverageRule::Nearest { .. }) => {
                std::f64::consts::FRAC_1_SQRT_2 * self.snap_distance()
            }
            (PlaneSetup::Snapped, CoverageRule::Unknown) => {
                std::f64::consts::SQRT_2 * self.snap_distance()
            }
        }
    }

    /// [`plane_move`](Self::plane_move) of one vertex at exact screen position `v`
    /// (pixels) that reaches the rasterizer within `err` of it: under the nearest rule
    /// the farthest grid point that rounding any position within `err` can give (a
    /// vertex on the grid does not move), else the whole bound.
    pub fn vertex_move(&self, v: DVec2, err: f64) -> f64 {
        let (PlaneSetup::Snapped, CoverageRule::Nearest { bits }) = (self.planes, self.coverage)
        else {
            return self.plane_move();
        };
        let one = f64::powi(2.0, bits);
        let axis = |x: f64| {
            let lo = ((x - err) * one - 0.5).ceil() / one;
            let hi = ((x + err) * one + 0.5).floor() / one;
            (lo - x).abs().max((hi - x).abs())
        };
        let m = DVec2::new(axis(v.x), axis(v.y)).length();
        if m.is_finite() {
            m.min(self.plane_move() + err)
        } else {
            self.plane_move() + err
        }
    }

    /// A short name for cache keys and summaries.
    pub fn label(&self) -> String {
        let planes = match self.planes {
            PlaneSetup::Unsnapped => "unsnapped",
            PlaneSetup::Snapped => "snapped",
        };
        format!(
            "{}-bit, coverage {}, planes {planes}",
            self.subpixel_bits,
            self.coverage.label()
        )
    }

    /// One line per property for `ptkit check`'s header: its value and its source.
    pub fn describe(&self) -> Vec<String> {
        let planes = match self.planes {
            PlaneSetup::Unsnapped => "from unsnapped vertices",
            PlaneSetup::Snapped => "from snapped vertices",
        };
        vec![
            format!(
                "sub-pixel precision: {} bits ({})",
                self.subpixel_bits,
                self.subpixel_bits_from.label()
            ),
            format!(
                "coverage rule: {} ({})",
                self.coverage.label(),
                self.coverage_from.label()
            ),
            format!("attribute planes: {planes} ({})", self.planes_from.label()),
        ]
    }
}

/// The f32 error (pixels) that pass 2's hand-off to the rasterizer adds to a vertex at
/// screen coordinate `x` of an axis `2·half` pixels long: the vertex shader writes
/// x/half − 1, the viewport transform maps it back by ·half + half; four roundings,
/// each ≤ U of a value ≤ |x| + half.
pub fn viewport_error(x: f64, half: f64) -> f64 {
    4.0 * f64::from(f32::EPSILON) * 0.5 * (x.abs() + half)
}

/// [`viewport_error`] of a screen point `v` (pixels) on a `width` × `height` viewport:
/// the larger of its two axes'.
pub fn handoff_error(v: DVec2, width: u32, height: u32) -> f64 {
    viewport_error(v.x, 0.5 * f64::from(width)).max(viewport_error(v.y, 0.5 * f64::from(height)))
}

/// Whether every point within `e` of `v` lies inside the `width` × `height` viewport
/// (edges included), so that no clipping touches a vertex there.
pub fn inside_viewport(v: DVec2, e: f64, width: u32, height: u32) -> bool {
    v.x - e >= 0.0 && v.y - e >= 0.0 && v.x + e <= f64::from(width) && v.y + e <= f64::from(height)
}

/// A fan triangle as the GPU hands it to the rasterizer: exact screen positions
/// (pixels) and the radius each may be off by in f32 (including `viewport_error`).
#[derive(Clone, Copy, Debug)]
pub struct SnapTriangle {
    pub v: [DVec2; 3],
    pub err: [f64; 3],
}

impl CoverageRule {
    /// Whether the rasterizer covers the centre of pixel (`px`, `py`) with `tri` under
    /// this rule, for a viewport `width` × `height`: `Some(true | false)` when every
    /// snapping the vertices' errors allow gives the same answer, `None` when it is
    /// open. `orientation`: the sign (±1) the GPU gives the triangle's front face in
    /// pixel coordinates (x right, y down; pass 2 winds the hull positively); a snapped
    /// triangle of the other sign, or of zero area, is culled.
    pub fn covers(
        &self,
        tri: &SnapTriangle,
        orientation: f64,
        px: i64,
        py: i64,
        width: u32,
        height: u32,
    ) -> Option<bool> {
        let CoverageRule::Nearest { bits } = *self else {
            return None;
        };
        // Inside the viewport even at its f32 error, so no clipping.
        if !(0..3).all(|k| inside_viewport(tri.v[k], tri.err[k], width, height)) {
            return None;
        }
        let one = f64::powi(2.0, bits);
        // Candidate grid points per coordinate: every round-to-nearest of a value in
        // [x − e, x + e], at most two.
        let candidates = |x: f64, e: f64| -> Option<(i64, i64)> {
            let lo = ((x - e) * one - 0.5).ceil();
            let hi = ((x + e) * one + 0.5).floor();
            (hi - lo <= 1.0 && lo.is_finite()).then_some((lo as i64, hi as i64))
        };
        let mut axes = [(0i64, 0i64); 6];
        for k in 0..3 {
            axes[2 * k] = candidates(tri.v[k].x, tri.err[k])?;
            axes[2 * k + 1] = candidates(tri.v[k].y, tri.err[k])?;
        }
        let sample = [px as i128, py as i128].map(|c| c * one as i128 + (one as i128) / 2);
        let sign = orientation.signum() as i128;
        let mut answer = None;
        // Every combination of candidates (64 at most, one in nearly every case).
        for combo in 0..64u32 {
            if (0..6).any(|k| combo >> k & 1 == 1 && axes[k].0 == axes[k].1) {
                continue;
            }
            let c = |k: usize| {
                i128::from(if combo >> k & 1 == 1 {
                    axes[k].1
                } else {
                    axes[k].0
                })
            };
            let p = [[c(0), c(1)], [c(2), c(3)], [c(4), c(5)]];
            let cross = |a: [i128; 2], b: [i128; 2], s: [i128; 2]| {
                (b[0] - a[0]) * (s[1] - a[1]) - (b[1] - a[1]) * (s[0] - a[0])
            };
            let area = sign * cross(p[0], p[1], p[2]);
            let this = if area <= 0 {
                false
            } else {
                let e = [
                    sign * cross(p[0], p[1], sample),
                    sign * cross(p[1], p[2], sample),
                    sign * cross(p[2], p[0], sample),
                ];
                if e.iter().any(|&x| x < 0) {
                    false
                } else if e.iter().all(|&x| x > 0) {
                    true
                } else {
                    // On a snapped edge: the tie rule decides.
                    return None;
                }
            };
            match answer {
                None => answer = Some(this),
                Some(a) if a != this => return None,
                _ => {}
            }
        }
        answer
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(v: [[f64; 2]; 3], e: f64) -> SnapTriangle {
        SnapTriangle {
            v: v.map(|p| DVec2::new(p[0], p[1])),
            err: [e; 3],
        }
    }

    const RULE: CoverageRule = CoverageRule::Nearest { bits: 8 };

    #[test]
    fn a_centre_well_inside_or_outside_is_decided() {
        // Positively wound in pixel coordinates (y down): perp_dot(b − a, c − a) > 0.
        let t = tri([[0.2, 0.2], [3.8, 0.3], [0.3, 3.7]], 1e-6);
        assert_eq!(RULE.covers(&t, 1.0, 0, 0, 8, 8), Some(true));
        assert_eq!(RULE.covers(&t, 1.0, 3, 3, 8, 8), Some(false));
        // The back face is culled.
        assert_eq!(RULE.covers(&t, -1.0, 0, 0, 8, 8), Some(false));
        assert_eq!(CoverageRule::Unknown.covers(&t, 1.0, 0, 0, 8, 8), None);
    }

    #[test]
    fn snapping_moves_an_edge_across_a_centre() {
        // The edge x = 0.5 + 0.3/256 snaps to the centre's column (0.3 rounds to 0):
        // the centre (0.5, 0.5) lies on the snapped edge, so the tie rule decides.
        let x = 0.5 + 0.3 / 256.0;
        let t = tri([[x, 0.1], [x, 4.0], [4.0, 2.0]], 1e-7);
        assert_eq!(RULE.covers(&t, -1.0, 0, 1, 8, 8), None);
        // 0.7/256 rounds to 1/256, right of the centre: not covered...
        let x = 0.5 + 0.7 / 256.0;
        let t = tri([[x, 0.1], [x, 4.0], [4.0, 2.0]], 1e-7);
        assert_eq!(RULE.covers(&t, -1.0, 0, 1, 8, 8), Some(false));
        // ...and −0.7/256 rounds to −1/256, left of it: covered.
        let x = 0.5 - 0.7 / 256.0;
        let t = tri([[x, 0.1], [x, 4.0], [4.0, 2.0]], 1e-7);
        assert_eq!(RULE.covers(&t, -1.0, 0, 1, 8, 8), Some(true));
        // An error reaching the rounding boundary leaves it open.
        let x = 0.5 + 0.501 / 256.0;
        let t = tri([[x, 0.1], [x, 4.0], [4.0, 2.0]], 0.01 / 256.0);
        assert_eq!(RULE.covers(&t, -1.0, 0, 1, 8, 8), None);
    }

    #[test]
    fn a_vertex_off_the_viewport_leaves_coverage_open() {
        let t = tri([[-0.5, 0.2], [3.8, 0.3], [0.3, 3.7]], 1e-6);
        assert_eq!(RULE.covers(&t, 1.0, 1, 1, 8, 8), None);
    }
}
