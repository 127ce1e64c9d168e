//! Cameras and the screen mapping of DESIGN.md "Image" and "Camera".
//!
//! Screen space: x grows to the right, y grows *down*, pixel (x, y) has its centre at
//! (x + 0.5, y + 0.5) in pixel units (wgpu's framebuffer convention). Depth is the
//! distance along the ray from the eye in world units, growing away from the eye.

use crate::mesh::{cross, dot, sub};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Projection {
    /// Parallel rays along `forward`; `half_height` world units from the image centre
    /// to its top edge. Pixels are square.
    Orthographic { half_height: f64 },
    /// Rays from the eye; `fov_y_deg` is the full vertical field of view.
    Perspective { fov_y_deg: f64 },
}

/// A camera: an orthonormal frame (right = forward × up) at `eye`, an image size and
/// a projection.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    pub eye: [f64; 3],
    pub forward: [f64; 3],
    pub up: [f64; 3],
    pub right: [f64; 3],
    pub width: u32,
    pub height: u32,
    pub projection: Projection,
}

/// A ray `origin + t·dir`, `dir` of unit length so `t` is depth in world units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: [f64; 3],
    pub dir: [f64; 3],
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let n = dot(v, v).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

fn add_scaled(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s]
}

impl Camera {
    /// A camera at `eye` looking at `target`; `up_hint` need not be orthogonal to the
    /// view direction (it is Gram–Schmidt'ed), only not parallel to it.
    pub fn look_at(
        eye: [f64; 3],
        target: [f64; 3],
        up_hint: [f64; 3],
        width: u32,
        height: u32,
        projection: Projection,
    ) -> Camera {
        let forward = normalize(sub(target, eye));
        let mut up = add_scaled(up_hint, forward, -dot(up_hint, forward));
        if dot(up, up) < 1e-24 {
            // View along the up hint: any perpendicular will do.
            let alt = if forward[0].abs() < 0.9 {
                [1.0, 0.0, 0.0]
            } else {
                [0.0, 1.0, 0.0]
            };
            up = add_scaled(alt, forward, -dot(alt, forward));
        }
        let up = normalize(up);
        let right = cross(forward, up);
        Camera {
            eye,
            forward,
            up,
            right,
            width,
            height,
            projection,
        }
    }

    /// Fits a bounding box: the view direction comes from `azimuth_deg` (about +y,
    /// 0 looks along −z) and `elevation_deg` (positive looks down on the mesh), and the
    /// box's bounding sphere fills the shorter image side at `zoom` = 1.
    #[allow(clippy::too_many_arguments)]
    pub fn fit(
        bounds: ([f64; 3], [f64; 3]),
        azimuth_deg: f64,
        elevation_deg: f64,
        zoom: f64,
        width: u32,
        height: u32,
        perspective: bool,
    ) -> Camera {
        let (lo, hi) = bounds;
        let centre = [
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        ];
        let d = sub(hi, lo);
        let radius = (0.5 * dot(d, d).sqrt()).max(f64::MIN_POSITIVE);
        let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
        // Direction from the centre towards the eye.
        let back = [el.cos() * az.sin(), el.sin(), el.cos() * az.cos()];
        let aspect = width as f64 / height as f64;
        // Radius that must fit vertically so the sphere also fits horizontally.
        let fit_half_height = radius * (1.0f64).max(1.0 / aspect) / zoom;
        if perspective {
            let fov_y_deg: f64 = 30.0;
            let dist = fit_half_height / (0.5 * fov_y_deg.to_radians()).sin();
            let eye = add_scaled(centre, back, dist.max(radius * 1.01));
            Camera::look_at(
                eye,
                centre,
                [0.0, 1.0, 0.0],
                width,
                height,
                Projection::Perspective { fov_y_deg },
            )
        } else {
            // The eye sits outside the bounding sphere so every depth is positive.
            let eye = add_scaled(centre, back, 2.0 * radius);
            Camera::look_at(
                eye,
                centre,
                [0.0, 1.0, 0.0],
                width,
                height,
                Projection::Orthographic {
                    half_height: fit_half_height,
                },
            )
        }
    }

    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }

    /// Pixels per world unit on the image plane (orthographic), or the focal length in
    /// pixels (perspective).
    pub fn pixel_scale(&self) -> f64 {
        let h2 = 0.5 * self.height as f64;
        match self.projection {
            Projection::Orthographic { half_height } => h2 / half_height,
            Projection::Perspective { fov_y_deg } => h2 / (0.5 * fov_y_deg.to_radians()).tan(),
        }
    }

    /// World point → (x_px, y_px, depth). For perspective, points behind the eye give a
    /// non-positive `dot(p − eye, forward)`; callers must handle them (see
    /// [`Camera::view_depth`]).
    pub fn project(&self, p: [f64; 3]) -> [f64; 3] {
        self.project_scaled(p, self.pixel_scale())
    }

    /// [`Camera::project`] given `s = self.pixel_scale()`, for callers that project
    /// many points (the scale costs a division, or a tangent under perspective).
    #[inline]
    pub fn project_scaled(&self, p: [f64; 3], s: f64) -> [f64; 3] {
        let d = sub(p, self.eye);
        let (x, y, f) = (dot(d, self.right), dot(d, self.up), dot(d, self.forward));
        let (w2, h2) = (0.5 * self.width as f64, 0.5 * self.height as f64);
        match self.projection {
            Projection::Orthographic { .. } => [w2 + x * s, h2 - y * s, f],
            Projection::Perspective { .. } => [w2 + s * x / f, h2 - s * y / f, dot(d, d).sqrt()],
        }
    }

    /// Signed distance of `p` in front of the eye along `forward`.
    pub fn view_depth(&self, p: [f64; 3]) -> f64 {
        dot(sub(p, self.eye), self.forward)
    }

    /// The ray through screen point (x, y) in pixel units; pixel (i, j)'s centre ray is
    /// `pixel_ray(i + 0.5, j + 0.5)`.
    pub fn pixel_ray(&self, x: f64, y: f64) -> Ray {
        self.pixel_ray_scaled(x, y, self.pixel_scale())
    }

    /// [`Camera::pixel_ray`] given `s = self.pixel_scale()`, for callers that make many
    /// rays (the ray caster, a tile at a time): the scale is a tangent under
    /// perspective.
    #[inline]
    pub fn pixel_ray_scaled(&self, x: f64, y: f64, s: f64) -> Ray {
        let (w2, h2) = (0.5 * self.width as f64, 0.5 * self.height as f64);
        let (dx, dy) = (x - w2, h2 - y);
        match self.projection {
            Projection::Orthographic { .. } => Ray {
                origin: add_scaled(add_scaled(self.eye, self.right, dx / s), self.up, dy / s),
                dir: self.forward,
            },
            Projection::Perspective { .. } => Ray {
                origin: self.eye,
                dir: normalize(add_scaled(
                    add_scaled(add_scaled([0.0; 3], self.forward, s), self.right, dx),
                    self.up,
                    dy,
                )),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-9)
    }

    #[test]
    fn orthographic_mapping_is_y_down_with_pixel_centres() {
        let cam = Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            100,
            50,
            Projection::Orthographic { half_height: 1.0 },
        );
        assert!(close(cam.right, [1.0, 0.0, 0.0]));
        // Image centre, 10 units in front of the eye.
        assert!(close(cam.project([0.0, 0.0, 0.0]), [50.0, 25.0, 10.0]));
        // +y in world is up on screen, i.e. smaller y_px; 25 px per world unit.
        assert!(close(cam.project([0.0, 1.0, 0.0]), [50.0, 0.0, 10.0]));
        assert!(close(cam.project([1.0, 0.0, 2.0]), [75.0, 25.0, 8.0]));
    }

    #[test]
    fn pixel_ray_inverts_project() {
        for persp in [false, true] {
            let cam = Camera::fit(
                ([-1.0, -2.0, -1.0], [1.0, 2.0, 3.0]),
                37.0,
                21.0,
                1.3,
                64,
                48,
                persp,
            );
            let p = [0.3, -0.7, 1.1];
            let q = cam.project(p);
            let r = cam.pixel_ray(q[0], q[1]);
            let hit = add_scaled(r.origin, r.dir, q[2]);
            assert!(close(hit, p), "{persp}: {hit:?} vs {p:?}");
        }
    }
}
