//! The mesh cases: which built-in meshes the corpus holds for a purpose of their own,
//! and the views (`View`) it sees them in.

use crate::reference::{Camera, Projection};

/// The mesh whose scalars the corpus sets to one value (`… (constant scalar, …)`): a
/// user's constant field, under the default TF that collapses to a single node. Pass 2's
/// table lookups then see a domain of zero width, which no other case has.
pub const CONSTANT_FIELD_MESH: &str = "builtin:jittered:6";

/// The constant field's views: perspective (every fragment's scalar is exactly the
/// node's) and orthographic (interpolated, within rounding of it).
pub fn constant_field_views() -> [View; 2] {
    let fit = |perspective| View::Fit {
        zoom: 1.0,
        width: 64,
        height: 64,
        perspective,
    };
    [fit(true), fit(false)]
}

/// The compaction's block scan (`scan_blocks_main` in pass2_compact.wgsl) gives each of
/// its 256 invocations ⌈blocks/256⌉ blocks of 256 records, and the draw's triangle count
/// is the last invocation's inclusive sum. That invocation holds blocks only when a
/// chunk's block count lies just below a multiple of 256 × that: 65,281–65,536 records,
/// or 130,561–131,072, … No other case has such a chunk (Marschner–Lobb's 320,000
/// records leave invocations 250–255 empty), so a draw count that leaves the last
/// invocation out (`partial[lid.x − 1]`, mutant #824) passes every other case. This
/// mesh's first [`COMPACTION_EDGE_TETS`] tets fill 256 blocks, the last one by 224
/// records; its TF (the default, opacity ≥ 0.1) culls none of them.
pub const COMPACTION_EDGE_MESH: &str = "builtin:jittered:25";
pub const COMPACTION_EDGE_TETS: usize =
    (crate::gpu::layout::SCAN_GROUP * crate::gpu::layout::SCAN_GROUP - 32) as usize;

/// A view of a mesh case: how the camera is placed relative to the mesh's bounds.
#[derive(Clone, Copy, Debug)]
pub enum View {
    /// `Camera::fit` (azimuth 30°, elevation 20°) at a zoom, size and projection.
    Fit {
        zoom: f64,
        width: u32,
        height: u32,
        perspective: bool,
    },
    /// VTK's and ParaView's default camera: perspective (30°), the eye on the +z axis
    /// through the bounds' centre, looking along −z. On a lattice with a vertex plane
    /// through the centre, those vertices share the eye's x or y exactly (offsets from
    /// the eye with a zero component: `scaled_length`'s scale must not come from it).
    Front { width: u32, height: u32 },
    /// Perspective with the eye inside the bounding box, at `at` (fractions of the box,
    /// 0.5 = centre), looking towards the box's centre from there (or along −z at the
    /// centre), 60° field of view.
    Inside {
        at: [f64; 3],
        width: u32,
        height: u32,
    },
    /// Orthographic along −z (azimuth and elevation 0), fitted: the centroid keys'
    /// products with the view direction's zero components and its one of ±2³⁰ are
    /// exact integers whose low words are zero on a dyadic lattice ([`KEYS_MESH`]).
    Axis { width: u32, height: u32 },
}

/// The mesh of the centroid keys' case (`ptkit check`'s corpus): a dyadic
/// lattice, whose tets share centroid depths by the layer (equal keys, so that a key
/// off by one reorders them), seen along −z ([`View::Axis`]). Its centre vertex is
/// moved 1.5·2⁻³⁶ along z (`KEYS_NUDGE`): 1.5·2⁻³⁷ in the mesh frame, whose quantised
/// value floor(z·2^k) is zero through the `quantise` branch for a shift of −32 and
/// below (k = 28 for a frame coordinate of at most 0.5).
pub const KEYS_MESH: &str = "builtin:marschner-lobb:5";
pub const KEYS_NUDGE: f32 = 1.5 / (1u64 << 36) as f32;

/// The mesh the default corpus sees from inside: every tet across the eye plane
/// (`CLASS_STRADDLE`) draws the whole viewport, so the straddlers' fragments grow with
/// the plane's cross-section of the mesh. On the 17³ lattice (~2,000 straddlers) that
/// view took 49 s of a 90 s warm check on lavapipe; the 9³ lattice has a quarter of them.
pub const EYE_INSIDE_MESH: &str = "builtin:jittered:9";

/// The eye inside the mesh, off its centre (the view that found pass 1 dropping every
/// tet across the eye plane). 192×128: the straddlers' viewport quad scaled by
/// 1 − 2⁻⁷ loses pixel centres only above 128 px.
pub fn eye_inside() -> View {
    eye_inside_sized(192, 128)
}

/// [`eye_inside`] at another image size (the sample and quick corpora's small mesh).
pub fn eye_inside_sized(width: u32, height: u32) -> View {
    View::Inside {
        at: [0.42, 0.55, 0.61],
        width,
        height,
    }
}

impl View {
    pub fn label(&self) -> String {
        match *self {
            View::Fit {
                zoom,
                width,
                height,
                perspective,
            } => format!(
                "{} zoom {zoom} {width}x{height}",
                if perspective { "persp" } else { "ortho" }
            ),
            View::Front { width, height } => format!("persp front {width}x{height}"),
            View::Inside { width, height, .. } => format!("persp eye-inside {width}x{height}"),
            View::Axis { width, height } => format!("ortho along -z {width}x{height}"),
        }
    }

    pub fn camera(&self, bounds: ([f64; 3], [f64; 3])) -> Camera {
        match *self {
            View::Fit {
                zoom,
                width,
                height,
                perspective,
            } => Camera::fit(bounds, 30.0, 20.0, zoom, width, height, perspective),
            View::Front { width, height } => {
                Camera::fit(bounds, 0.0, 0.0, 1.0, width, height, true)
            }
            View::Axis { width, height } => {
                Camera::fit(bounds, 0.0, 0.0, 1.0, width, height, false)
            }
            View::Inside { at, width, height } => {
                let (lo, hi) = bounds;
                let eye: [f64; 3] = std::array::from_fn(|k| lo[k] + at[k] * (hi[k] - lo[k]));
                let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
                let mut target = centre;
                if (0..3).all(|k| (eye[k] - centre[k]).abs() < 1e-9 * (hi[k] - lo[k]).max(1e-300)) {
                    target[2] -= 1.0;
                }
                Camera::look_at(
                    eye,
                    target,
                    [0.0, 1.0, 0.0],
                    width,
                    height,
                    Projection::Perspective { fov_y_deg: 60.0 },
                )
            }
        }
    }
}

/// The views the default corpus adds for its smaller mesh: perspective from outside and
/// close; zoomed in (tets many pixels wide); non-square. The eye inside the mesh
/// ([`eye_inside`]) goes with a coarser lattice ([`EYE_INSIDE_MESH`]).
pub fn mesh_views() -> Vec<View> {
    let fit = |zoom, width, height, perspective| View::Fit {
        zoom,
        width,
        height,
        perspective,
    };
    vec![
        fit(1.0, 256, 256, true),
        // Zoom 4 puts the eye just outside the bounding sphere (`Camera::fit` clamps it).
        fit(4.0, 256, 256, true),
        fit(6.0, 256, 256, false),
        fit(1.0, 320, 180, false),
        fit(1.0, 180, 320, true),
        // Zoomed in far enough that the fans along the image's edges are clipped with
        // their thick vertices outside it (`viewport_edge_cases`).
        fit(16.0, 128, 128, false),
    ]
}
