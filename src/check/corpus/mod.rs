//! The built-in corpus of `ptkit check`: single tets landing in each of the 50 valid
//! rows of the classification table in several orientations, single tets at the limits
//! of the pipeline's arithmetic, degenerate tets, and meshes with the views they are
//! seen in. Each family of cases has its own module; every item is re-exported here.

mod builtin;
mod degenerate;
mod eye_plane;
mod limits;
mod meshes;
mod perspective;
mod rows;
mod tet;

pub use builtin::{builtin_cases, mesh_case, CorpusError, CorpusKind};
pub use degenerate::degenerate_cases;
pub use eye_plane::{eye_plane_cases, face_plane_case, straddle_slack_case, straddler_case};
pub use limits::{far_vertex_cases, limit_cases, negative_domain_case, viewport_edge_cases};
pub use meshes::{
    constant_field_views, eye_inside, eye_inside_sized, mesh_views, View, COMPACTION_EDGE_MESH,
    COMPACTION_EDGE_TETS, CONSTANT_FIELD_MESH, EYE_INSIDE_MESH, KEYS_MESH, KEYS_NUDGE,
};
pub use perspective::{perspective_tet_cases, PERSPECTIVE_DEPTHS};
pub use rows::{class_boundary_cases, near_equal_depth_cases, single_tet_cases};
pub use tet::{tet_camera, tet_camera_perspective, tet_tf, tet_tf_scaled, TET_IMAGE, TET_L_MAX};

use crate::reference::{Camera, TetMesh, TransferFunction};

/// One thing to check: a mesh seen by a camera through a TF.
pub struct Case {
    pub name: String,
    pub mesh: TetMesh,
    pub camera: Camera,
    pub tf: TransferFunction,
    /// The table row the case was built to land in (single-tet cases).
    pub row: Option<usize>,
    /// Thickness range of the pre-integration table; cases sharing a TF and this value
    /// share the table. `None`: the mesh's longest edge.
    pub preint_l_max: Option<f64>,
}
