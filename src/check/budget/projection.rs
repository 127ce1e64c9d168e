//! The f32 rounding of pass 1's `project` at a tet's vertices, in pixels, with the
//! host's rounding of the frame positions it projects: the error of the positions every
//! other input of a fan is built from (docs/tolerances.md "Arithmetic").

use super::terms::{FrameRounding, U};
use crate::check::f32_bounds::px_per_unit;
use crate::reference::Camera;
use glam::{DVec2, DVec3};

/// The f32 rounding of `project` (common.wgsl) at the tet's vertices, in pixels, and
/// of the frame positions it projects (origin `o`, the host's rounding `frame`):
/// * orthographic, x = c + s·(p·r − e_r) with e_r the eye's coordinate
///   rounded once from f64: the dot product rounds by γ₃·Σ|p_k·r_k| and the f32 axis
///   by U·Σ|p_k·r_k| (per component), e_r by U·|e_r|, the difference by U·|x − c|/s,
///   then the product and the sum by U·|x − c| and U·|x|; the frame position itself is
///   off by U·|p_k − o_k| per component, so U·Σ|p_k − o_k||r_k| along the axis. So
///   e ≤ U·(s·(5·a + e) + 2w + m) (+ the subnormal flush) with a the largest
///   Σ_k |p_k − o_k|·|r_k| over the vertices and both screen axes r (world), e the
///   larger of |(eye − o)·right| and |(eye − o)·up|, w = |x − c| and m the largest
///   screen coordinate. a is at most |p − o| (Cauchy–Schwarz), and √3 times less for
///   an axis-aligned view of a vertex on a diagonal. The shader does not form p − eye
///   first: that would make the bound 5U·s·|p − eye| + U·m, and on a fitted view the
///   eye is twice the mesh's radius away, so that term would be 3–10 times this one;
/// * perspective, x = c + s·(d·r)/(d·f) with d = p − eye (one rounding per component,
///   ≤ U·|d| through a unit vector; each dot product ≤ 3U·|d|): the quotient's
///   relative error is 4U·|d|/|d·r| + 4U·|d|/|d·f| + U, so s·q moves by
///   4U·R·(1 + t) + 2U·w, with R = s·|d|/(d·f), w = |x − c| and t = w/s, then the
///   sum U·|x|; and the frame positions of p and of the eye, each off by its
///   rounding, through the pixels per unit at the nearest vertex.
pub(super) fn projection_error(
    cam: &Camera,
    pw: &[DVec3; 4],
    q: &[DVec2; 4],
    origin: DVec3,
    frame: FrameRounding,
) -> f64 {
    let eye = DVec3::from(cam.eye);
    let s = cam.pixel_scale();
    let m = q.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()));
    let centre = DVec2::new(0.5 * cam.width as f64, 0.5 * cam.height as f64);
    let w = q
        .iter()
        .fold(0.0f64, |a, v| a.max((*v - centre).abs().max_element()));
    if cam.is_orthographic() {
        let axes = [DVec3::from(cam.right).abs(), DVec3::from(cam.up).abs()];
        let a = pw
            .iter()
            .flat_map(|v| axes.map(|r| (*v - origin).abs().dot(r)))
            .fold(0.0, f64::max);
        let e = eye - origin;
        let e_axis = e
            .dot(DVec3::from(cam.right))
            .abs()
            .max(e.dot(DVec3::from(cam.up)).abs());
        return U * (s * (5.0 * a + e_axis) + 2.0 * w + m) + s * frame.flush;
    }
    let r = pw
        .iter()
        .map(|v| s * (*v - eye).length() / cam.view_depth(v.to_array()))
        .fold(0.0, f64::max);
    let p = pw.map(|v| v.to_array());
    U * (4.0 * r * (1.0 + w / s) + 2.0 * w + m) + (frame.vertex + frame.eye) * px_per_unit(cam, &p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::TetMesh;
    use rand::{Rng, SeedableRng};

    /// `projection_error` (orthographic) against `project_orthographic` done in f32 on
    /// the CPU from the host's frame rounding and `CameraUniform::in_frame` (each
    /// operation rounded once, dot products summed left to right): random tets of
    /// meshes 2⁻⁴ to 2²⁰ units across, away from the world's origin, under random
    /// orthographic views and zooms, half of them axis-aligned (where the
    /// component-wise sums are smallest next to |p − o|).
    #[test]
    fn projection_error_bounds_an_f32_orthographic_projection() {
        use crate::frame::MeshFrame;
        use crate::gpu::layout::CameraUniform;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut worst = 0.0f64;
        let mut n = 0;
        for _ in 0..400 {
            let size = 2f64.powf(rng.random_range(-4.0..20.0));
            let centre: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.0..2.0) * size);
            let p: Vec<[f32; 3]> = (0..8)
                .map(|_| {
                    std::array::from_fn(|k| (centre[k] + size * rng.random_range(-0.5..0.5)) as f32)
                })
                .collect();
            let s = vec![0.0f32; 8];
            let Ok((mesh, _)) = TetMesh::new(p, s, vec![[0, 1, 2, 3], [4, 5, 6, 7]]) else {
                continue;
            };
            let dir = if rng.random_bool(0.5) {
                [0.0, 0.0, 1.0]
            } else {
                let (a, e) = (
                    rng.random_range(0.0..std::f64::consts::TAU),
                    rng.random_range(-1.5..1.5f64),
                );
                [a.sin() * e.cos(), e.sin(), a.cos() * e.cos()]
            };
            let target = centre;
            let eye = std::array::from_fn(|k| target[k] + 3.0 * size * dir[k]);
            let zoom = 2f64.powf(rng.random_range(0.0..8.0));
            let cam = Camera::look_at(
                eye,
                target,
                [0.0, 1.0, 0.0],
                64,
                64,
                crate::reference::Projection::Orthographic {
                    half_height: size / zoom,
                },
            );
            let frame = MeshFrame::for_mesh(&mesh);
            let err = super::super::frame_rounding(&mesh, &cam, &frame);
            let u = CameraUniform::in_frame(&cam, &frame);
            let dot = |a: [f32; 3], b: [f32; 4]| (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
            let o = DVec3::from(frame.origin);
            for t in 0..2 {
                let pw = mesh.tet_positions(t).map(DVec3::from);
                let q = pw.map(|v| DVec2::from_slice(&cam.project(v.to_array())[..2]));
                let e = projection_error(&cam, &pw, &q, o, err);
                for (v, exact) in pw.iter().zip(q) {
                    let f = frame.to_frame(v.to_array());
                    let x = u.viewport[0] + (dot(f, u.right) - u.eye_view[0]) * u.viewport[2];
                    let y = u.viewport[1] - (dot(f, u.up) - u.eye_view[1]) * u.viewport[2];
                    let moved = (x as f64 - exact.x).abs().max((y as f64 - exact.y).abs());
                    assert!(moved <= e, "moved {moved} > {e} (size {size}, zoom {zoom})");
                    worst = worst.max(moved / e);
                    n += 1;
                }
            }
        }
        eprintln!("orthographic projection: {n} vertices, worst {worst}");
        assert!(n > 2000 && worst > 0.1, "{n} {worst}");
    }
}
