//! `ptkit-reference`: the CPU oracle of ptkit.
//!
//! Obviously-correct code in f64 with direct geometry, independent of the GPU path's
//! table and f32 math (DESIGN.md "Layout"). It also owns the vocabulary types both
//! paths share: [`TetMesh`], [`TransferFunction`], [`Camera`], [`Image`], [`Method`].

pub mod camera;
pub mod clip;
pub mod image;
pub mod mesh;
pub mod method;
pub mod tf;

// The oracle proper.
pub mod cache;
pub mod classify;
pub mod digest_memo;
pub mod integrate;
pub mod integrator;
pub mod preint;
pub mod psi;
pub mod raycast;
pub mod record;

pub use camera::{Camera, Projection, Ray};
pub use image::Image;
pub use mesh::{MeshError, TetMesh, ValidationReport};
pub use method::Method;
pub use tf::{TfError, TfPoint, TransferFunction};
