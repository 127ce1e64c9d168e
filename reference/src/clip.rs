//! Exact ray segments: a ray clipped against a tet's four face planes.

use crate::camera::Ray;
use crate::mesh::{cross, dot, sub};

/// The part of a ray inside a tet: depths along the ray and the linear scalar field
/// at entry (front) and exit (back).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub t_front: f64,
    pub t_back: f64,
    pub s_front: f64,
    pub s_back: f64,
}

impl Segment {
    pub fn length(&self) -> f64 {
        self.t_back - self.t_front
    }
}

/// Clips `ray` against the tet `p` (any orientation) with vertex scalars `s`.
///
/// Returns `None` when the ray misses, touches only a boundary point, or the tet has
/// zero volume. A ray lying exactly in a face plane is given to exactly one of the two
/// tets sharing that face (the one whose inward normal is lexicographically positive),
/// so shared faces never double-count.
pub fn clip_ray_tet(ray: &Ray, p: &[[f64; 3]; 4], s: &[f64; 4]) -> Option<Segment> {
    let mut t_lo = f64::NEG_INFINITY;
    let mut t_hi = f64::INFINITY;
    // Barycentric coordinate i of origin + t·dir is (a_i + b_i·t) / h_i.
    let mut a = [0.0; 4];
    let mut b = [0.0; 4];
    let mut h = [0.0; 4];
    for i in 0..4 {
        let (j, k, l) = ((i + 1) % 4, (i + 2) % 4, (i + 3) % 4);
        let mut n = cross(sub(p[k], p[j]), sub(p[l], p[j]));
        let mut hi = dot(n, sub(p[i], p[j]));
        if hi == 0.0 {
            return None;
        }
        if hi < 0.0 {
            n = [-n[0], -n[1], -n[2]];
            hi = -hi;
        }
        let ai = dot(n, sub(ray.origin, p[j]));
        let bi = dot(n, ray.dir);
        a[i] = ai;
        b[i] = bi;
        h[i] = hi;
        if bi == 0.0 {
            let inside = ai > 0.0 || (ai == 0.0 && lexicographically_positive(n));
            if !inside {
                return None;
            }
        } else {
            let t = -ai / bi;
            if bi > 0.0 {
                t_lo = t_lo.max(t);
            } else {
                t_hi = t_hi.min(t);
            }
        }
    }
    // NaN bounds fail the finiteness tests.
    if !t_lo.is_finite() || !t_hi.is_finite() || t_lo >= t_hi {
        return None;
    }
    let scalar = |t: f64| -> f64 {
        (0..4)
            .map(|i| ((a[i] + b[i] * t) / h[i]).clamp(0.0, 1.0) * s[i])
            .sum()
    };
    Some(Segment {
        t_front: t_lo,
        t_back: t_hi,
        s_front: scalar(t_lo),
        s_back: scalar(t_hi),
    })
}

fn lexicographically_positive(n: [f64; 3]) -> bool {
    n[0] > 0.0 || (n[0] == 0.0 && (n[1] > 0.0 || (n[1] == 0.0 && n[2] > 0.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];

    #[test]
    fn axis_ray_through_unit_tet() {
        // Along +z at (0.25, 0.25): enters z = 0, leaves the face x+y+z = 1 at z = 0.5.
        let ray = Ray {
            origin: [0.25, 0.25, -1.0],
            dir: [0.0, 0.0, 1.0],
        };
        let seg = clip_ray_tet(&ray, &UNIT, &[0.0, 0.0, 0.0, 2.0]).unwrap();
        assert!((seg.t_front - 1.0).abs() < 1e-15);
        assert!((seg.t_back - 1.5).abs() < 1e-15);
        assert!(seg.s_front.abs() < 1e-15);
        assert!((seg.s_back - 1.0).abs() < 1e-15);
    }

    #[test]
    fn misses_and_zero_volume() {
        let ray = Ray {
            origin: [0.75, 0.75, -1.0],
            dir: [0.0, 0.0, 1.0],
        };
        assert_eq!(clip_ray_tet(&ray, &UNIT, &[0.0; 4]), None);
        let flat = [UNIT[0], UNIT[1], UNIT[2], [1.0, 1.0, 0.0]];
        let ray = Ray {
            origin: [0.25, 0.25, -1.0],
            dir: [0.0, 0.0, 1.0],
        };
        assert_eq!(clip_ray_tet(&ray, &flat, &[0.0; 4]), None);
    }

    #[test]
    fn ray_in_shared_face_counts_once() {
        // Two tets sharing the face x = 0; a ray in that plane.
        let a = [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
        ];
        let b = [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [-1.0, 0.0, 0.0],
        ];
        let ray = Ray {
            origin: [0.0, 0.25, -1.0],
            dir: [0.0, 0.0, 1.0],
        };
        let hits = [a, b]
            .iter()
            .filter(|p| clip_ray_tet(&ray, p, &[0.0; 4]).is_some())
            .count();
        assert_eq!(hits, 1);
    }
}
