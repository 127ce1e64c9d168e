//! A VTK camera (`vtkCamera`) as a ptkit [`Camera`], for callers that hold VTK's
//! numbers (the Python package's `Camera.from_vtk`). The mapping, and the test that
//! proves it against VTK's own pictures, are in `docs/python.md`.
//!
//! VTK builds its view transform from position, focal point and view up as
//! `vtkMatrix4x4` look-at: the direction of projection d = normalize(focal − position),
//! sideways = normalize(d × up), and the orthogonalised up = sideways × d. That is
//! ptkit's frame with forward = d, right = sideways, up = the orthogonalised up. Its
//! projection maps the viewport onto NDC [−1, 1]² and NDC onto the pixel edges [0, W] ×
//! [0, H] (OpenGL's rasterisation rule: pixel i's centre at i + 0.5), which is ptkit's
//! pixel convention with rows counted from the bottom instead of the top: VTK row j is
//! ptkit row H − 1 − j. `ViewAngle` is the full vertical field of view (unless
//! `UseHorizontalViewAngle`), ptkit's `fov_y_deg`; `ParallelScale` is half the viewport
//! height in world units, ptkit's `half_height`.

use crate::{Camera, Projection};

/// How the VTK camera projects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VtkProjection {
    /// `ParallelProjection` off: `ViewAngle` in degrees, vertical unless `horizontal`
    /// (`UseHorizontalViewAngle`).
    Perspective {
        view_angle_deg: f64,
        horizontal: bool,
    },
    /// `ParallelProjection` on: `ParallelScale`.
    Parallel { parallel_scale: f64 },
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VtkCameraError {
    #[error("VTK camera: non-finite {what} {value:?}")]
    NonFinite { what: &'static str, value: [f64; 3] },
    #[error("VTK camera: position and focal point coincide at {0:?}")]
    NoDirection([f64; 3]),
    #[error("VTK camera: view up {up:?} is parallel to the direction of projection {dir:?}")]
    UpParallel { up: [f64; 3], dir: [f64; 3] },
    #[error("VTK camera: view angle must be in (0, 180) degrees, got {0}")]
    ViewAngle(f64),
    #[error("VTK camera: parallel scale must be positive and finite, got {0}")]
    ParallelScale(f64),
    #[error("VTK camera: image size {0}x{1} is empty")]
    EmptyImage(u32, u32),
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The ptkit camera that sees what a `vtkCamera` with these settings shows in a
/// `width`×`height` viewport (window centre at the origin, no shear, no off-axis
/// projection: the VTK defaults).
pub fn camera_from_vtk(
    position: [f64; 3],
    focal_point: [f64; 3],
    view_up: [f64; 3],
    projection: VtkProjection,
    width: u32,
    height: u32,
) -> Result<Camera, VtkCameraError> {
    for (what, value) in [
        ("position", position),
        ("focal point", focal_point),
        ("view up", view_up),
    ] {
        if !value.iter().all(|c| c.is_finite()) {
            return Err(VtkCameraError::NonFinite { what, value });
        }
    }
    if width == 0 || height == 0 {
        return Err(VtkCameraError::EmptyImage(width, height));
    }
    let d = sub(focal_point, position);
    let dn = norm(d);
    if dn == 0.0 {
        return Err(VtkCameraError::NoDirection(position));
    }
    let forward = scale(d, 1.0 / dn);
    let side = cross(forward, view_up);
    let sn = norm(side);
    // VTK normalises d × up; a relative length below 1e-12 leaves no usable direction.
    if sn.is_nan() || sn <= 1e-12 * norm(view_up) {
        return Err(VtkCameraError::UpParallel {
            up: view_up,
            dir: forward,
        });
    }
    let right = scale(side, 1.0 / sn);
    let up = cross(right, forward);
    let projection = match projection {
        VtkProjection::Parallel { parallel_scale } => {
            if !(parallel_scale.is_finite() && parallel_scale > 0.0) {
                return Err(VtkCameraError::ParallelScale(parallel_scale));
            }
            Projection::Orthographic {
                half_height: parallel_scale,
            }
        }
        VtkProjection::Perspective {
            view_angle_deg,
            horizontal,
        } => {
            if !(view_angle_deg > 0.0 && view_angle_deg < 180.0) {
                return Err(VtkCameraError::ViewAngle(view_angle_deg));
            }
            // A horizontal angle spans the width: tan(fov_y/2) = tan(fov_x/2)·H/W.
            let fov_y_deg = if horizontal {
                let t = (0.5 * view_angle_deg.to_radians()).tan() * height as f64 / width as f64;
                2.0 * t.atan().to_degrees()
            } else {
                view_angle_deg
            };
            Projection::Perspective { fov_y_deg }
        }
    };
    Ok(Camera {
        eye: position,
        forward,
        up,
        right,
        width,
        height,
        projection,
    })
}
