//! Straddlers: perspective tets across the eye plane (pass 1's `CLASS_STRADDLE`). They
//! have no fan: pass 2 draws each as a screen rectangle (`straddle_rect`) whose every
//! fragment clips its own ray against the tet's face planes, so a pixel whose exact ray
//! just misses the tet may still get a short segment from the f32 clip
//! (docs/tolerances.md "The eye inside the mesh"). The budget gives such pixels the
//! chord of that segment (`straddler_covers`); the corpus's ray grazing a face plane
//! through the eye (`corpus::face_plane_case`) is over a budget of 0 without it.

use super::face_clip::{face_clips, missed_chord};
use super::terms::{Context, Cover};
use crate::reference::Camera;
use glam::{DVec2, DVec3};

/// A vertex this close to the eye plane, relative to its distance from the eye, may
/// lie on either side of it in f32 (the view depth rounds by a few ulps of |p − eye|).
const PLANE_MARGIN: f64 = 1e-5;

/// Whether pass 1 classifies a tet as a straddler, as far as f64 can tell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Straddle {
    /// Orthographic, or every vertex on one side of the eye plane beyond f32's reach.
    No,
    /// Vertices on both sides, none within f32's reach of the plane.
    Surely,
    /// A vertex within f32's reach of the plane: a straddler, a fan, or (the others
    /// behind) nothing.
    Maybe,
}

impl Context<'_> {
    /// Tet `t`'s [`Straddle`].
    pub(super) fn straddle(&self, t: usize) -> Straddle {
        if self.cam.is_orthographic() {
            return Straddle::No;
        }
        let eye = DVec3::from(self.cam.eye);
        let side = self.mesh.tet_positions(t).map(|p| {
            let z = self.cam.view_depth(p);
            let reach = PLANE_MARGIN * (DVec3::from(p) - eye).length();
            if z > reach {
                1
            } else if z < -reach {
                -1
            } else {
                0
            }
        });
        if side.contains(&0) {
            Straddle::Maybe
        } else if side.contains(&1) && side.contains(&-1) {
            Straddle::Surely
        } else {
            Straddle::No
        }
    }

    /// The pixels where straddler `t`'s f32 clip may give a fragment the exact ray does
    /// not have, with the longest such chord (`missed_chord`), over a rectangle that
    /// holds pass 2's.
    pub(super) fn straddler_covers(&self, t: usize) -> Vec<(u32, Cover)> {
        let cam = self.cam;
        let pw = self.mesh.tet_positions(t).map(DVec3::from);
        let (lo, hi) = straddle_rect(cam, &pw);
        let mut covers = Vec::new();
        for y in lo[1]..hi[1] {
            for x in lo[0]..hi[0] {
                let centre = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                if let Some(l) = self.missed_chord_at(&pw, centre).filter(|&l| l > 0.0) {
                    covers.push((
                        y * cam.width + x,
                        Cover {
                            add: Some(l),
                            ..Default::default()
                        },
                    ));
                }
            }
        }
        covers
    }

    /// The longest chord pass 2's f32 clip may give the ray through pixel point
    /// `centre` where the exact ray misses the tet `pw` (`missed_chord`): its face
    /// clips with the vertices' and the eye's rounding.
    pub(super) fn missed_chord_at(&self, pw: &[DVec3; 4], centre: DVec2) -> Option<f64> {
        let ray = self.cam.pixel_ray(centre.x, centre.y);
        let clips = face_clips(
            pw,
            DVec3::from(ray.origin),
            DVec3::from(ray.dir),
            self.frame_err.vertex,
            self.frame_err.eye,
        );
        missed_chord(&clips)
    }
}

/// Pixel ranges [lo, hi) of a rectangle that holds `straddle_rect`'s: the same
/// construction in f64 with twice its slack on the crossings' signs and a pixel
/// more of padding, and the whole image where a vertex may lie on either side of
/// the eye plane.
fn straddle_rect(cam: &Camera, pw: &[DVec3; 4]) -> ([u32; 2], [u32; 2]) {
    let size = DVec2::new(cam.width as f64, cam.height as f64);
    let whole = ([0, 0], [cam.width, cam.height]);
    let eye = DVec3::from(cam.eye);
    let (r, u, f) = (
        DVec3::from(cam.right),
        DVec3::from(cam.up),
        DVec3::from(cam.forward),
    );
    let v = pw.map(|p| {
        let d = p - eye;
        (DVec3::new(d.dot(r), d.dot(u), d.dot(f)), d.length())
    });
    if v.iter().any(|(w, len)| w.z.abs() <= PLANE_MARGIN * len) {
        return whole;
    }
    let (s, c) = (cam.pixel_scale(), 0.5 * size);
    let mut lo = size;
    let mut hi = DVec2::ZERO;
    for i in 0..4 {
        let (a, front) = (v[i].0, v[i].0.z > 0.0);
        if front {
            let p = c + s * DVec2::new(a.x, -a.y) / a.z;
            lo = lo.min(p);
            hi = hi.max(p);
        }
        for (b, _) in &v[i + 1..] {
            if front == (b.z > 0.0) {
                continue;
            }
            let q = a.truncate().lerp(b.truncate(), a.z / (a.z - b.z));
            let slack = 2.0 * (a.truncate().abs() + b.truncate().abs()) / 4096.0;
            if q.x >= -slack.x {
                hi.x = size.x;
            }
            if q.x <= slack.x {
                lo.x = 0.0;
            }
            if q.y >= -slack.y {
                lo.y = 0.0;
            }
            if q.y <= slack.y {
                hi.y = size.y;
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return whole;
    }
    let lo = (lo - 2.0).max(DVec2::ZERO).floor();
    let hi = (hi + 2.0).min(size).ceil().max(lo);
    ([lo.x as u32, lo.y as u32], [hi.x as u32, hi.y as u32])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Projection;
    use glam::{Vec2, Vec3};
    use rand::{Rng, SeedableRng};

    /// pass2_raster.wgsl's `straddle_rect` in f32, on the f32 positions and eye: the
    /// rectangle's corners in pixels.
    fn gpu_rect(cam: &Camera, p: &[Vec3; 4]) -> (Vec2, Vec2) {
        let size = Vec2::new(cam.width as f32, cam.height as f32);
        let half = 0.5 * size;
        let focal = cam.pixel_scale() as f32;
        let eye = Vec3::from(cam.eye.map(|x| x as f32));
        let basis = [cam.right, cam.up, cam.forward].map(|b| Vec3::from(b.map(|x| x as f32)));
        let v = p.map(|q| {
            let d = q - eye;
            Vec3::new(d.dot(basis[0]), d.dot(basis[1]), d.dot(basis[2]))
        });
        let (mut lo, mut hi) = (size, Vec2::ZERO);
        for i in 0..4 {
            let front = v[i].z > 0.0;
            if front {
                let q = half + focal * Vec2::new(v[i].x, -v[i].y) / v[i].z;
                lo = lo.min(q);
                hi = hi.max(q);
            }
            for j in i + 1..4 {
                if front != (v[j].z > 0.0) {
                    let t = v[i].z / (v[i].z - v[j].z);
                    let q = v[i].truncate() + t * (v[j].truncate() - v[i].truncate());
                    let slack = (v[i].truncate().abs() + v[j].truncate().abs()) / 4096.0;
                    if q.x >= -slack.x {
                        hi.x = size.x;
                    }
                    if q.x <= slack.x {
                        lo.x = 0.0;
                    }
                    if q.y >= -slack.y {
                        lo.y = 0.0;
                    }
                    if q.y <= slack.y {
                        hi.y = size.y;
                    }
                }
            }
        }
        let lo = (lo - 1.0).max(Vec2::ZERO);
        (lo, (hi + 1.0).min(size).max(lo))
    }

    /// The budget's rectangle holds every pixel centre of pass 2's, on straddlers drawn
    /// like the corpus's (`corpus::straddler_case`: corners within ±3 laterally, view
    /// depths in (−2, 4)) but not dyadic, some with a crossing within the slack of the
    /// view axis, under random perspective cameras.
    #[test]
    fn straddle_rect_holds_pass_2s() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let (mut tested, mut partial) = (0, 0);
        while tested < 4000 {
            let cam = Camera::look_at(
                [
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    0.0,
                ],
                [
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.5..0.5),
                    -1.0,
                ],
                [0.0, 1.0, 0.0],
                rng.random_range(16..96),
                rng.random_range(16..96),
                Projection::Perspective {
                    fov_y_deg: rng.random_range(20.0..100.0),
                },
            );
            let mut p: [Vec3; 4] = std::array::from_fn(|_| {
                Vec3::new(
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-4.0..2.0),
                )
            });
            if rng.random_bool(0.3) {
                // Vertex 1 on the line from the eye through vertex 0, nudged: their
                // edge's crossing lies within a hair of the view axis.
                let eye = Vec3::from(cam.eye.map(|x| x as f32));
                let k = rng.random_range(-3.0f32..-0.2);
                p[1] = eye + k * (p[0] - eye) + Vec3::splat(rng.random_range(-1e-4..1e-4));
            }
            let eye = DVec3::from(cam.eye);
            let depth = p.map(|q| (q.as_dvec3() - eye).dot(DVec3::from(cam.forward)));
            if !(depth.iter().any(|&z| z < 0.0) && depth.iter().any(|&z| z > 0.0)) {
                continue;
            }
            let pw = p.map(|q| q.as_dvec3());
            let (lo, hi) = straddle_rect(&cam, &pw);
            let (glo, ghi) = gpu_rect(&cam, &p);
            // Pixel centres c + 0.5 strictly inside the GPU's rectangle.
            let first = |x: f32| (x - 0.5).floor().max(0.0) as u32;
            let last = |x: f32| (x - 0.5).ceil() as u32;
            for k in 0..2 {
                if ghi[k] > glo[k] {
                    assert!(
                        lo[k] <= first(glo[k])
                            && hi[k]
                                >= last(ghi[k]).min(if k == 0 { cam.width } else { cam.height }),
                        "axis {k}: budget [{}, {}) does not hold pass 2's ({}, {}) for {p:?}",
                        lo[k],
                        hi[k],
                        glo[k],
                        ghi[k]
                    );
                }
            }
            if hi[0] - lo[0] < cam.width || hi[1] - lo[1] < cam.height {
                partial += 1;
            }
            tested += 1;
        }
        // Most rectangles are a part of the image: the test is not only of whole ones.
        assert!(partial > 1000, "{partial} partial rectangles of {tested}");
    }
}
