//! ptkit: GPU Projected Tetrahedra (Marroquim et al., SIBGRAPI 2006) checked pixel by
//! pixel against the CPU oracle of [`ptkit_reference`]. See `../shared/DESIGN.md` and
//! `docs/` for the conventions every number here follows.

pub use ptkit_reference as reference;
pub use ptkit_reference::{
    Camera, Image, Method, Projection, Ray, TetMesh, TfPoint, TransferFunction,
};

/// The measuring behind `ptkit bench`: per-stage timings of the GPU pipeline.
pub mod bench;
/// The GPU-vs-oracle gate of `ptkit check`.
pub mod check;
/// Command-line interface.
pub mod cli;
/// Image metrics, difference images, FLIP.
pub mod compare;
/// CPU twins of the shaders, one per shader file (the table path of pass 1).
pub mod cpu;
/// The mesh frame: where the GPU's f32 coordinates live.
pub mod file_error;
pub mod frame;
/// `ptkit fuzz`: degenerate-tet families checked through the table path and the oracle.
pub mod fuzz;
/// The wgpu pipeline.
pub mod gpu;
/// EXR and PNG image files.
pub mod image_io;
/// Mesh readers and writers (.off, VTK legacy, VTK XML, PLOT3D) and cell splitting.
pub mod io;
/// `ptkit mutants`: mutation testing of the WGSL against the gate.
pub mod mutants;
/// Visibility orders.
pub mod order;
/// The rasterizer's coverage rule (sub-pixel snapping), as the probe and the budget use it.
pub mod raster_rule;
/// One image as `ptkit render` makes it (GPU pipeline or oracle), with its summary.
pub mod render;
/// `ptkit report`: method (L4) and sort (L3) error over meshes, TFs and sweeps, with costs.
pub mod report;
/// The 81-row classification table (the fast path's data).
pub mod table;
/// Transfer-function files, ParaView presets and built-in presets.
pub mod tf_io;
/// `ptkit view`: the interactive viewer.
pub mod view;
/// VTK cameras in ptkit's conventions.
pub mod vtk_camera;
