//! The per-tet truth of DESIGN.md "Pass 1", in f64 by direct geometry.
//!
//! Project the tet, classify the projection ([`crate::classify`]), cast the ray through
//! the thick vertex's screen point and find where it enters and leaves the tet. Classes
//! 1 and 2 meet it with the opposite face's plane or the two diagonal edges.
//! Classes 3 and 4 do not: there the thick ray lies *in* a face plane (three vertices
//! project onto one line), where the clip's shared-face tie-break gives the ray to only
//! one of the two tets that could share that face, and rounding in `pixel_ray` can put
//! it a hair outside. Their segment is known directly instead: class 4 runs between the
//! two coincident vertices, class 3 from the vertex on the edge to the point of that 3-D
//! edge on the same ray.

use crate::camera::{Camera, Ray};
use crate::classify::{classify_projection, Projection2D, ProjectionClass};
use crate::mesh::{dot, sub};
use serde::Serialize;

/// The oracle's per-tet record.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OracleRecord {
    pub projection: Projection2D,
    /// 0: degenerate (discarded), 1..4: class.
    pub class_id: u32,
    /// Screen position (pixels) of the thick vertex.
    pub thick_vertex: [f64; 2],
    /// Depths (along the thick ray, from the eye) where the thick ray enters and leaves.
    pub t_front: f64,
    pub t_back: f64,
    /// `t_back − t_front`, ≥ 0.
    pub thickness: f64,
    pub s_front: f64,
    pub s_back: f64,
    /// Centroid depth, `Camera::project(centroid)[2]`: the visibility-order key.
    pub depth_key: f64,
}

/// The oracle record of the tet with vertex positions `p` and scalars `s`.
///
/// Degenerate projections (class 0), and under perspective tets with a vertex at or
/// behind the eye plane, get thickness 0 and the scalars of vertex 0.
pub fn tet_record(p: &[[f64; 3]; 4], s: &[f64; 4], cam: &Camera) -> OracleRecord {
    let centroid = [0, 1, 2].map(|k| 0.25 * (p[0][k] + p[1][k] + p[2][k] + p[3][k]));
    let depth_key = cam.project(centroid)[2];
    let behind = !cam.is_orthographic() && p.iter().any(|&q| cam.view_depth(q) <= 0.0);
    let q = p.map(|v| cam.project(v));
    let screen = q.map(|v| [v[0], v[1]]);
    let projection = if behind {
        Projection2D {
            class: ProjectionClass::Degenerate,
            thick_vertex: screen[0],
            hull: Vec::new(),
        }
    } else {
        classify_projection(&screen)
    };
    let thick_vertex = projection.thick_vertex;
    let ray = cam.pixel_ray(thick_vertex[0], thick_vertex[1]);
    // (depth, scalar) at the two ends, in any order.
    let ends: Option<[(f64, f64); 2]> = match projection.class {
        ProjectionClass::Degenerate => None,
        // The thick ray runs from the inner vertex to the opposite face: its far end is
        // where the ray meets that face's plane. Not the clip, for the reason below: near
        // class 3 or 4 the ray passes a hair from an edge of that face.
        ProjectionClass::Class1 { inner } => {
            let [a, b, c] = [0, 1, 2, 3]
                .into_iter()
                .filter(|&k| k != inner)
                .collect::<Vec<_>>()[..]
            else {
                unreachable!("three vertices besides the inner one")
            };
            face_hit(&ray, [p[a], p[b], p[c]], [s[a], s[b], s[c]])
                .map(|(point, scalar)| [(q[inner][2], s[inner]), (cam.project(point)[2], scalar)])
        }
        // The thick ray meets both diagonals at their crossing: its ends are the points of
        // the two 3-D diagonal edges on it. Not the clip: near class 3 the ray grazes a
        // face plane, where the clip's tie-break may reject it (a perspective camera's
        // f64 focal length puts a witness's collinear vertex 10⁻¹⁵ px off its edge).
        ProjectionClass::Class2 { diagonals } => Some(diagonals.map(|[a, b]| {
            let lambda = ray_line_parameter(&ray, p[a], p[b]).clamp(0.0, 1.0);
            let point = lerp3(p[a], p[b], lambda);
            (cam.project(point)[2], s[a] + lambda * (s[b] - s[a]))
        })),
        ProjectionClass::Class3 { on_edge, edge, .. } => {
            let [a, b] = edge;
            let lambda = ray_line_parameter(&ray, p[a], p[b]).clamp(0.0, 1.0);
            let point = lerp3(p[a], p[b], lambda);
            Some([
                (q[on_edge][2], s[on_edge]),
                (cam.project(point)[2], s[a] + lambda * (s[b] - s[a])),
            ])
        }
        ProjectionClass::Class4 { pair: [i, j], .. } => Some([(q[i][2], s[i]), (q[j][2], s[j])]),
    };
    let (class_id, front, back) = match ends {
        Some([x, y]) => {
            let (f, b) = if x.0 <= y.0 { (x, y) } else { (y, x) };
            (projection.class.id(), f, b)
        }
        None => (0, (q[0][2], s[0]), (q[0][2], s[0])),
    };
    OracleRecord {
        class_id,
        thick_vertex,
        t_front: front.0,
        t_back: back.0,
        thickness: back.0 - front.0,
        s_front: front.1,
        s_back: back.1,
        depth_key,
        projection,
    }
}

/// Where `ray` meets the plane of triangle `f`, and the scalar there (barycentric,
/// clamped to the triangle); `None` when the ray is parallel to the plane.
fn face_hit(ray: &Ray, f: [[f64; 3]; 3], s: [f64; 3]) -> Option<([f64; 3], f64)> {
    let n = crate::mesh::cross(sub(f[1], f[0]), sub(f[2], f[0]));
    let nn = dot(n, n);
    let den = dot(n, ray.dir);
    if den == 0.0 || nn == 0.0 {
        return None;
    }
    let t = dot(n, sub(f[0], ray.origin)) / den;
    let x = [0, 1, 2].map(|k| ray.origin[k] + t * ray.dir[k]);
    let lambda = [0, 1, 2].map(|i| {
        let (b, c) = (f[(i + 1) % 3], f[(i + 2) % 3]);
        (dot(n, crate::mesh::cross(sub(b, x), sub(c, x))) / nn).max(0.0)
    });
    let sum: f64 = lambda.iter().sum();
    if sum <= 0.0 {
        return None;
    }
    Some((x, (0..3).map(|i| lambda[i] * s[i]).sum::<f64>() / sum))
}

fn lerp3(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| a[k] + t * (b[k] - a[k]))
}

/// The parameter λ of the point a + λ(b − a) nearest to the ray (the lines meet when
/// the ray lies in a plane through a and b, as in class 3).
fn ray_line_parameter(ray: &Ray, a: [f64; 3], b: [f64; 3]) -> f64 {
    let e = sub(b, a);
    let d = ray.dir;
    let w = sub(a, ray.origin);
    let (ee, ed, dd) = (dot(e, e), dot(e, d), dot(d, d));
    let (we, wd) = (dot(w, e), dot(w, d));
    // Minimise |a + λe − (o + t·d)|²: two linear equations in (λ, t).
    let den = ee * dd - ed * ed;
    (ed * wd - dd * we) / den
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Projection;

    fn top_down() -> Camera {
        // Looking along −z from z = 10, 1 pixel per world unit, image centre at (32, 32).
        Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            64,
            64,
            Projection::Orthographic { half_height: 32.0 },
        )
    }

    #[test]
    fn class1_by_hand() {
        // Base triangle in z = 0, apex above its interior point (1, 1) at z = 3.
        let p = [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [1.0, 1.0, 3.0],
        ];
        let r = tet_record(&p, &[0.0, 0.0, 0.0, 6.0], &top_down());
        assert_eq!(r.class_id, 1);
        assert_eq!(r.projection.class, ProjectionClass::Class1 { inner: 3 });
        assert_eq!(r.thick_vertex, [33.0, 31.0]);
        assert!((r.thickness - 3.0).abs() < 1e-12);
        assert!((r.t_front - 7.0).abs() < 1e-12);
        assert!((r.s_front - 6.0).abs() < 1e-12 && r.s_back.abs() < 1e-12);
        // Centroid (1.25, 1.25, 0.75) is 9.25 in front of the eye.
        assert!((r.depth_key - 9.25).abs() < 1e-12);
    }

    #[test]
    fn class2_by_hand() {
        // Two skew edges crossing over (0, 0): edge 01 at z = 0, edge 23 at z = 2.
        let p = [
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 2.0],
            [0.0, 1.0, 2.0],
        ];
        let r = tet_record(&p, &[1.0, 3.0, 5.0, 7.0], &top_down());
        assert_eq!(r.class_id, 2);
        assert_eq!(r.thick_vertex, [32.0, 32.0]);
        assert!((r.thickness - 2.0).abs() < 1e-12);
        assert!((r.s_front - 6.0).abs() < 1e-12 && (r.s_back - 2.0).abs() < 1e-12);
    }

    #[test]
    fn class3_and_class4_by_hand() {
        // Vertex 3 projects onto the middle of edge 01 and sits 2 above it.
        let p = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [1.0, 0.0, 2.0],
        ];
        let r = tet_record(&p, &[0.0, 4.0, 0.0, 8.0], &top_down());
        assert_eq!(r.class_id, 3);
        assert!((r.thickness - 2.0).abs() < 1e-12);
        assert!((r.s_front - 8.0).abs() < 1e-12 && (r.s_back - 2.0).abs() < 1e-12);
        // Vertex 3 straight above vertex 0.
        let p = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, 0.0, 5.0],
        ];
        let r = tet_record(&p, &[1.0, 0.0, 0.0, 2.0], &top_down());
        assert_eq!(r.class_id, 4);
        assert!((r.thickness - 5.0).abs() < 1e-12);
        assert_eq!((r.s_front, r.s_back), (2.0, 1.0));
    }

    #[test]
    fn flat_tet_is_degenerate() {
        let p = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 0.0, 2.0],
            [1.0, 0.0, 1.0],
        ];
        let r = tet_record(&p, &[0.0; 4], &top_down());
        assert_eq!(r.class_id, 0);
        assert_eq!(r.thickness, 0.0);
    }
}
