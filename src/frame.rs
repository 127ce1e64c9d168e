//! The mesh frame: where the GPU's f32 coordinates live.
//!
//! A leaf beside `gpu/`, not in it: the upload (`gpu::upload`), the camera twin
//! (`gpu::layout::CameraUniform::in_frame`), the exact centroid keys (`order::centroid`,
//! which must agree with the GPU's key pass bit for bit) and the f32 budgets of `check/`
//! all map into this frame, and `gpu` itself depends on `order`.
//!
//! The GPU never sees world coordinates. The host maps each vertex to
//! `(p − origin) / scale` in f64 and rounds once to f32, with `origin` the centre of the
//! mesh's bounding box and `scale` the power of two nearest its largest side, so every
//! resident coordinate is O(1) whatever the data's units. Why: pass 1 and pass 2 form
//! squared lengths (`length`, `distance`), face normals (edge²) and triple products
//! (edge³). In world units these overflow f32 for coordinates beyond ~1.8·10¹⁹ and
//! underflow for tets below ~10⁻¹⁹ (the `scales` fuzz family reaches both); in the
//! frame they are O(1). A mesh far from the origin also keeps f32 precision for its
//! shape, which world coordinates would spend on the offset.
//!
//! The camera is mapped into the same frame on the host (`CameraUniform::in_frame`);
//! the shaders turn frame lengths back into world units by multiplying with
//! `camera.frame.x = scale`, a power of two, so that step rounds nothing. Records,
//! images and everything the host reads back stay in world units.

use ptkit_reference::TetMesh;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshFrame {
    /// World position of the frame's origin.
    pub origin: [f64; 3],
    /// World units per frame unit: a power of two.
    pub scale: f64,
}

impl MeshFrame {
    /// World coordinates as they are (what tests that build their own buffers use).
    pub const IDENTITY: MeshFrame = MeshFrame {
        origin: [0.0; 3],
        scale: 1.0,
    };

    /// Centre of the bounding box, and the power of two nearest its largest side, or
    /// nearest the f32 spacing at the mesh's magnitude when that is larger (1 for an
    /// empty mesh or a single point at the origin).
    pub fn for_mesh(mesh: &TetMesh) -> MeshFrame {
        // ±∞ for an empty mesh.
        let (lo, hi) = mesh.bounds();
        if !(0..3).all(|k| lo[k].is_finite() && hi[k].is_finite()) {
            return MeshFrame::IDENTITY;
        }
        let origin = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        // No side is resolved below the f32 spacing at the mesh's own magnitude, so the
        // scale is at least that: a single-point (or sub-ulp) mesh far from the origin
        // gets a frame of its magnitude instead of 1, which would leave the eye ~|o|
        // frame units away and its squared distance overflowing.
        let magnitude = (0..3)
            .map(|k| lo[k].abs().max(hi[k].abs()))
            .fold(0.0, f64::max);
        let side = (0..3)
            .map(|k| hi[k] - lo[k])
            .fold(magnitude * f64::from(f32::EPSILON), f64::max);
        let scale = if side > 0.0 {
            // f32 can hold it: positions are f32, so 2^-149 ≤ side ≤ 2^128.
            2f64.powi(side.log2().round() as i32)
        } else {
            1.0
        };
        MeshFrame { origin, scale }
    }

    /// A world point in the frame, rounded once to f32.
    pub fn to_frame(&self, p: [f64; 3]) -> [f32; 3] {
        self.to_frame_f64(p).map(|x| x as f32)
    }

    /// [`MeshFrame::to_frame`] before the rounding to f32.
    pub fn to_frame_f64(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| (p[k] - self.origin[k]) / self.scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(points: &[[f32; 3]]) -> TetMesh {
        TetMesh {
            positions: points.to_vec(),
            scalars: vec![0.0; points.len()],
            tets: vec![[0, 1, 2, 3]],
        }
    }

    #[test]
    fn frame_is_the_bbox_centre_and_a_power_of_two() {
        // Beyond ~1.8e19, where world-unit squared lengths overflow f32.
        let a = 2f32.powi(66);
        let m = mesh(&[
            [a, 0.0, 0.0],
            [3.0 * a, 0.0, 0.0],
            [a, a, 0.0],
            [a, 0.0, 0.5 * a],
        ]);
        let f = MeshFrame::for_mesh(&m);
        let a = a as f64;
        assert_eq!(f.origin, [2.0 * a, 0.5 * a, 0.25 * a]);
        // Largest side 2a = 2^67.
        assert_eq!(f.scale, 2.0 * a);
        assert_eq!(f.to_frame([3.0 * a, 0.0, 0.0]), [0.5, -0.25, -0.125]);
        // A side of 1.5 · 2^k rounds to 2^(k+1), 1.4 · 2^k to 2^k.
        let m = mesh(&[[0.0; 3], [1.5, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(MeshFrame::for_mesh(&m).scale, 2.0);
        let m = mesh(&[
            [0.0; 3],
            [1.4e-30, 0.0, 0.0],
            [0.0, 1e-30, 0.0],
            [0.0, 0.0, 1e-30],
        ]);
        assert_eq!(
            MeshFrame::for_mesh(&m).scale,
            2f64.powi((1.4e-30f32 as f64).log2().round() as i32)
        );
    }

    #[test]
    fn degenerate_meshes_get_the_unit_scale() {
        let m = mesh(&[[5.0, 5.0, 5.0]; 4]);
        let f = MeshFrame::for_mesh(&m);
        // 5 · 2^-23 ≈ 2^-20.7.
        assert_eq!((f.origin, f.scale), ([5.0; 3], 2f64.powi(-21)));
        let m = mesh(&[[0.0; 3]; 4]);
        assert_eq!(MeshFrame::for_mesh(&m).scale, 1.0);
        assert_eq!(MeshFrame::for_mesh(&mesh(&[])), MeshFrame::IDENTITY);
    }
}
