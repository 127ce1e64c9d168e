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

/// Cuts a segment to the part at depth ≥ 0 (in front of the eye / image plane).
pub fn clip_to_eye(seg: Segment) -> Option<Segment> {
    if seg.t_back <= 0.0 {
        return None;
    }
    if seg.t_front >= 0.0 {
        return Some(seg);
    }
    let w = -seg.t_front / (seg.t_back - seg.t_front);
    Some(Segment {
        t_front: 0.0,
        t_back: seg.t_back,
        s_front: seg.s_front + (seg.s_back - seg.s_front) * w,
        s_back: seg.s_back,
    })
}

/// Clips `ray` against the tet `p` (any orientation) with vertex scalars `s`.
///
/// Returns `None` when the ray misses, touches only a boundary point, or the tet has
/// zero volume. A ray lying exactly in a face plane is given to exactly one of the two
/// tets sharing that face (the one whose inward normal is lexicographically positive),
/// so shared faces never double-count.
pub fn clip_ray_tet(ray: &Ray, p: &[[f64; 3]; 4], s: &[f64; 4]) -> Option<Segment> {
    TetPlanes::new(p, s)?.clip(ray)
}

/// A tet prepared for clipping: the four inward face normals and heights. One set-up
/// for [`clip_ray_tet`] and the ray caster, which builds it once per tet and tile and
/// clips many rays with it.
#[derive(Clone, Copy, Debug)]
pub struct TetPlanes {
    n: [[f64; 3]; 4],
    h: [f64; 4],
    base: [[f64; 3]; 4],
    s: [f64; 4],
    lex_pos: [bool; 4],
}

impl TetPlanes {
    /// `None` for a zero-volume tet (some vertex lies in the opposite face's plane).
    pub fn new(p: &[[f64; 3]; 4], s: &[f64; 4]) -> Option<TetPlanes> {
        let mut t = TetPlanes {
            n: [[0.0; 3]; 4],
            h: [0.0; 4],
            base: [[0.0; 3]; 4],
            s: *s,
            lex_pos: [false; 4],
        };
        for i in 0..4 {
            // Face i is the one opposite vertex i; its plane passes through p[j].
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
            t.n[i] = n;
            t.h[i] = hi;
            t.base[i] = p[j];
            t.lex_pos[i] = lexicographically_positive(n);
        }
        Some(t)
    }

    /// The exact segment of `ray` inside the tet.
    #[inline(always)]
    pub fn clip(&self, ray: &Ray) -> Option<Segment> {
        self.clip_by(ray, |i| dot(self.n[i], ray.dir))
    }

    /// `n_i · dir` of the four face normals: constant over an orthographic image.
    pub fn dir_dots(&self, dir: [f64; 3]) -> [f64; 4] {
        [0, 1, 2, 3].map(|i| dot(self.n[i], dir))
    }

    /// [`TetPlanes::clip`] for a ray whose `dir_dots` are `b` (the same values the
    /// clip would compute, so the same segment bit for bit). Inlined: returning the
    /// segment through memory stalled the tile loop that reads it.
    #[inline(always)]
    pub fn clip_with_dots(&self, ray: &Ray, b: &[f64; 4]) -> Option<Segment> {
        self.clip_by(ray, |i| b[i])
    }

    /// Barycentric coordinate i of origin + t·dir is (a_i + b_i·t) / h_i; the ray is
    /// inside where all four are positive. `!(t_lo < t_hi)` also rejects NaN; once it
    /// holds it holds to the end (t_lo only grows, t_hi only shrinks), so the early
    /// exits change no result.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    #[inline(always)]
    fn clip_by(&self, ray: &Ray, dir_dot: impl Fn(usize) -> f64) -> Option<Segment> {
        let mut t_lo = f64::NEG_INFINITY;
        let mut t_hi = f64::INFINITY;
        let mut a = [0.0; 4];
        let mut b = [0.0; 4];
        for i in 0..4 {
            let ai = dot(self.n[i], sub(ray.origin, self.base[i]));
            let bi = dir_dot(i);
            a[i] = ai;
            b[i] = bi;
            if bi == 0.0 {
                // In the face's plane or parallel to it: the tie-break of shared faces.
                if !(ai > 0.0 || (ai == 0.0 && self.lex_pos[i])) {
                    return None;
                }
            } else {
                let t = -ai / bi;
                if bi > 0.0 {
                    t_lo = t_lo.max(t);
                } else {
                    t_hi = t_hi.min(t);
                }
                if !(t_lo < t_hi) {
                    return None;
                }
            }
        }
        if !(t_lo < t_hi) || !t_lo.is_finite() || !t_hi.is_finite() {
            return None;
        }
        let scalar = |t: f64| -> f64 {
            (0..4)
                .map(|i| ((a[i] + b[i] * t) / self.h[i]).clamp(0.0, 1.0) * self.s[i])
                .sum()
        };
        Some(Segment {
            t_front: t_lo,
            t_back: t_hi,
            s_front: scalar(t_lo),
            s_back: scalar(t_hi),
        })
    }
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
