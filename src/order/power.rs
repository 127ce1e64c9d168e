//! The power-distance sort (Edelsbrunner 1989; Cignoni & De Floriani 1998): tets by
//! the power of the eye with respect to their circumspheres, |e − c|² − r², largest
//! first. For a Delaunay mesh two tets sharing a face have that face's plane as their
//! radical plane, so the power order agrees with every face's visibility relation: an
//! exact order (and acyclic) for any viewpoint.

use super::centroid_depths;
use super::vec3::{cross, dot, sub};
use ptkit_reference::{Camera, TetMesh};
use rayon::prelude::*;

/// Circumcentre and squared radius of a tet, or `None` when it is flat.
pub fn circumsphere(p: &[[f64; 3]; 4]) -> Option<([f64; 3], f64)> {
    let (b, c, d) = (sub(p[1], p[0]), sub(p[2], p[0]), sub(p[3], p[0]));
    let det = 2.0 * dot(b, cross(c, d));
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let (cd, db, bc) = (cross(c, d), cross(d, b), cross(b, c));
    let (bb, cc, dd) = (dot(b, b), dot(c, c), dot(d, d));
    let o = [
        (bb * cd[0] + cc * db[0] + dd * bc[0]) / det,
        (bb * cd[1] + cc * db[1] + dd * bc[1]) / det,
        (bb * cd[2] + cc * db[2] + dd * bc[2]) / det,
    ];
    let centre = [p[0][0] + o[0], p[0][1] + o[1], p[0][2] + o[2]];
    Some((centre, dot(o, o)))
}

/// Per tet, a key whose descending order is the back-to-front power order.
///
/// Perspective: the power |e − c|² − r² itself. Orthographic: the eye sits at
/// e₀ − t·f with t → ∞ (f = `forward`), and |e₀ − t f − c|² − r² = t² + 2t·f·(c − e₀)
/// + |e₀ − c|² − r², so the order is that of f·(c − e₀), the circumcentre's depth
///   (the t² term is common; the constant only breaks exact ties). Flat tets have no
///   circumsphere; they contribute nothing, so they take their centroid depth.
pub fn power_keys(mesh: &TetMesh, cam: &Camera) -> Vec<f64> {
    let fallback = centroid_depths(mesh, cam);
    (0..mesh.num_tets())
        .into_par_iter()
        .map(|t| match circumsphere(&mesh.tet_positions(t)) {
            Some((c, r2)) => {
                let d = sub(c, cam.eye);
                if cam.is_orthographic() {
                    dot(d, cam.forward)
                } else {
                    dot(d, d) - r2
                }
            }
            None => fallback[t],
        })
        .collect()
}

/// Tet ids by descending power key, ties by ascending tet id.
pub fn power_order(mesh: &TetMesh, cam: &Camera) -> Vec<u32> {
    let key = power_keys(mesh, cam);
    let mut order: Vec<u32> = (0..mesh.num_tets() as u32).collect();
    order
        .par_sort_unstable_by(|&a, &b| key[b as usize].total_cmp(&key[a as usize]).then(a.cmp(&b)));
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumsphere_of_the_corner_tet() {
        // Corner tet: the circumcentre is (½, ½, ½), r² = ¾.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let (c, r2) = circumsphere(&p).unwrap();
        for a in 0..3 {
            assert!((c[a] - 0.5).abs() < 1e-15, "{c:?}");
        }
        assert!((r2 - 0.75).abs() < 1e-15, "{r2}");
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert_eq!(circumsphere(&flat), None);
    }
}
