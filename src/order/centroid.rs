//! The seed's centroid sort: tets by centroid depth, back to front.

use ptkit_reference::{Camera, TetMesh};
use rayon::prelude::*;

/// Centroid depth of every tet, f64: distance from the eye along `forward`
/// (orthographic) or from the eye (perspective), as `Camera::project` defines depth.
pub fn centroid_depths(mesh: &TetMesh, cam: &Camera) -> Vec<f64> {
    mesh.tets
        .par_iter()
        .map(|t| {
            let mut c = [0.0f64; 3];
            for &v in t {
                let p = mesh.positions[v as usize];
                for a in 0..3 {
                    c[a] += 0.25 * p[a] as f64;
                }
            }
            cam.project(c)[2]
        })
        .collect()
}

/// The seed's centroid sort: tet ids back to front (farthest centroid first), ties
/// broken by ascending tet id so the order, and hence the image, is deterministic.
pub fn centroid_order(mesh: &TetMesh, cam: &Camera) -> Vec<u32> {
    let depth = centroid_depths(mesh, cam);
    let mut order: Vec<u32> = (0..mesh.tets.len() as u32).collect();
    order.par_sort_unstable_by(|&a, &b| {
        depth[b as usize]
            .total_cmp(&depth[a as usize])
            .then(a.cmp(&b))
    });
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use ptkit_reference::Projection;

    #[test]
    fn farthest_first_and_ties_by_index() {
        // Four tets: two at z = -5 (tie), one at z = 0, one at z = -10; eye at z = 10
        // looking down -z, so z = -10 is farthest.
        let tet_at = |z: f32| {
            [
                [0.0, 0.0, z],
                [1.0, 0.0, z],
                [0.0, 1.0, z],
                [0.0, 0.0, z + 1.0],
            ]
        };
        let mut positions = Vec::new();
        let mut tets = Vec::new();
        for (i, z) in [-5.0, 0.0, -10.0, -5.0].into_iter().enumerate() {
            positions.extend(tet_at(z));
            let b = 4 * i as u32;
            tets.push([b, b + 1, b + 2, b + 3]);
        }
        let scalars = vec![0.0; positions.len()];
        let (mesh, _) = TetMesh::new(positions, scalars, tets).unwrap();
        let cam = Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0; 3],
            [0.0, 1.0, 0.0],
            8,
            8,
            Projection::Orthographic { half_height: 1.0 },
        );
        assert_eq!(centroid_order(&mesh, &cam), vec![2, 0, 3, 1]);
    }
}
