//! The orbit camera of `ptkit view`: azimuth, elevation and zoom about the mesh's
//! bounding box (the same parameters as `ptkit render --azimuth --elevation --zoom`),
//! plus a pan in the image plane; mouse drags map to changes of these.

use crate::{Camera, Projection};

/// Degrees of orbit per pixel of mouse drag.
const DEG_PER_PIXEL: f64 = 0.4;
/// Zoom factor per wheel notch.
const ZOOM_PER_NOTCH: f64 = 1.1;
/// Elevation stays short of ±90°, where the view direction meets the up hint.
const MAX_ELEVATION: f64 = 89.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub bounds: ([f64; 3], [f64; 3]),
    pub azimuth: f64,
    pub elevation: f64,
    pub zoom: f64,
    /// Offset of the eye in world units along the camera's right and up axes.
    pub pan: [f64; 2],
    pub perspective: bool,
}

impl OrbitCamera {
    /// `ptkit render`'s default view (azimuth 30°, elevation 20°, zoom 1).
    pub fn new(bounds: ([f64; 3], [f64; 3]), perspective: bool) -> OrbitCamera {
        OrbitCamera {
            bounds,
            azimuth: 30.0,
            elevation: 20.0,
            zoom: 1.0,
            pan: [0.0, 0.0],
            perspective,
        }
    }

    /// The camera for a `width`×`height` image: `Camera::fit` of the orbit parameters,
    /// then the eye moved by the pan (the view direction does not change).
    pub fn camera(&self, width: u32, height: u32) -> Camera {
        let mut c = Camera::fit(
            self.bounds,
            self.azimuth,
            self.elevation,
            self.zoom,
            width.max(1),
            height.max(1),
            self.perspective,
        );
        for i in 0..3 {
            c.eye[i] += c.right[i] * self.pan[0] + c.up[i] * self.pan[1];
        }
        c
    }

    /// Orbit by a drag of (dx, dy) pixels: right drags turn the mesh to the right
    /// (azimuth decreases), down drags look from higher up.
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        self.rotate(-dx * DEG_PER_PIXEL, dy * DEG_PER_PIXEL);
    }

    /// Changes azimuth and elevation by degrees (elevation clamped to ±89°, azimuth
    /// wrapped to [0, 360)).
    pub fn rotate(&mut self, d_azimuth: f64, d_elevation: f64) {
        self.azimuth = (self.azimuth + d_azimuth).rem_euclid(360.0);
        self.elevation = (self.elevation + d_elevation).clamp(-MAX_ELEVATION, MAX_ELEVATION);
    }

    /// Pan by a drag of (dx, dy) pixels so that the mesh follows the mouse (exactly for
    /// orthographic views; at the centre's depth for perspective ones).
    pub fn pan_pixels(&mut self, dx: f64, dy: f64, width: u32, height: u32) {
        let c = self.camera(width, height);
        let world_per_pixel = match c.projection {
            Projection::Orthographic { half_height } => 2.0 * half_height / height.max(1) as f64,
            Projection::Perspective { fov_y_deg } => {
                let centre: [f64; 3] =
                    std::array::from_fn(|i| 0.5 * (self.bounds.0[i] + self.bounds.1[i]));
                let depth = c.view_depth(centre).max(f64::MIN_POSITIVE);
                2.0 * depth * (0.5 * fov_y_deg.to_radians()).tan() / height.max(1) as f64
            }
        };
        self.pan[0] -= dx * world_per_pixel;
        self.pan[1] += dy * world_per_pixel;
    }

    /// Zoom by `notches` wheel notches (positive zooms in).
    pub fn zoom_notches(&mut self, notches: f64) {
        self.zoom_by(ZOOM_PER_NOTCH.powf(notches));
    }

    /// Multiplies the zoom, kept inside [1e-3, 1e4] so the camera stays valid.
    pub fn zoom_by(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            self.zoom = (self.zoom * factor).clamp(1e-3, 1e4);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOX: ([f64; 3], [f64; 3]) = ([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]);

    #[test]
    fn unpanned_camera_is_renders_fit() {
        let o = OrbitCamera::new(BOX, false);
        assert_eq!(
            o.camera(64, 48),
            Camera::fit(BOX, 30.0, 20.0, 1.0, 64, 48, false)
        );
    }

    #[test]
    fn orthographic_pan_moves_the_centre_by_the_drag() {
        let mut o = OrbitCamera::new(BOX, false);
        let before = o.camera(100, 100).project([0.0; 3]);
        o.pan_pixels(10.0, -4.0, 100, 100);
        let after = o.camera(100, 100).project([0.0; 3]);
        assert!(
            (after[0] - before[0] - 10.0).abs() < 1e-9,
            "{before:?} {after:?}"
        );
        assert!(
            (after[1] - before[1] + 4.0).abs() < 1e-9,
            "{before:?} {after:?}"
        );
    }

    #[test]
    fn elevation_is_clamped_and_azimuth_wraps() {
        let mut o = OrbitCamera::new(BOX, false);
        o.rotate(350.0, 500.0);
        assert_eq!(o.elevation, MAX_ELEVATION);
        assert!((o.azimuth - 20.0).abs() < 1e-12);
        crate::cli::common::validate_camera(&o.camera(32, 32)).expect("valid camera");
    }
}
