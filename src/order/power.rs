//! The power-distance sort (Edelsbrunner 1989; Cignoni & De Floriani 1998): tets by
//! the power of the eye with respect to their circumspheres, |e − c|² − r², largest
//! first. For a Delaunay mesh two tets sharing a face have that face's plane as their
//! radical plane, so the power order agrees with every face's visibility relation: an
//! exact order (and acyclic) for any viewpoint.

use super::centroid_depths;
use glam::DVec3;
use ptkit_reference::{Camera, TetMesh};
use rayon::prelude::*;

/// Circumcentre and squared radius of a tet, or `None` when it is flat.
pub fn circumsphere(p: &[[f64; 3]; 4]) -> Option<([f64; 3], f64)> {
    let p0 = DVec3::from_array(p[0]);
    let [b, c, d] = [p[1], p[2], p[3]].map(|q| DVec3::from_array(q) - p0);
    let det = 2.0 * b.dot(c.cross(d));
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let o = (b.dot(b) * c.cross(d) + c.dot(c) * d.cross(b) + d.dot(d) * b.cross(c)) / det;
    Some(((p0 + o).to_array(), o.dot(o)))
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
                let d = DVec3::from_array(c) - DVec3::from_array(cam.eye);
                if cam.is_orthographic() {
                    d.dot(DVec3::from_array(cam.forward))
                } else {
                    d.dot(d) - r2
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
