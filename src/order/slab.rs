//! The seed's layer sort (used while the view moves): O(n) bucketing of centroid depth
//! into slabs perpendicular to the view, slabs back to front, tets inside a slab in
//! tet-id order (unsorted).

use super::centroid_depths;
use ptkit_reference::{Camera, TetMesh};

/// Tet ids back to front by slab; `slabs` ≥ 1 equal-width slabs over the centroid
/// depth range. A counting sort, so the order is deterministic.
pub fn slab_order(mesh: &TetMesh, cam: &Camera, slabs: usize) -> Vec<u32> {
    let slabs = slabs.max(1);
    let depth = centroid_depths(mesh, cam);
    let (lo, hi) = depth
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let width = (hi - lo) / slabs as f64;
    // Slab 0 is the farthest, so the counting sort's output is back to front.
    let slab_of = |d: f64| -> usize {
        if width > 0.0 {
            (((hi - d) / width) as usize).min(slabs - 1)
        } else {
            0
        }
    };
    let mut start = vec![0usize; slabs + 1];
    for &d in &depth {
        start[slab_of(d) + 1] += 1;
    }
    for s in 0..slabs {
        start[s + 1] += start[s];
    }
    let mut order = vec![0u32; depth.len()];
    for (t, &d) in depth.iter().enumerate() {
        let s = slab_of(d);
        order[start[s]] = t as u32;
        start[s] += 1;
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::order::centroid_order;
    use ptkit_reference::Projection;

    fn stack(zs: &[f32]) -> TetMesh {
        let mut positions = Vec::new();
        let mut tets = Vec::new();
        for (i, &z) in zs.iter().enumerate() {
            positions.extend([
                [0.0, 0.0, z],
                [1.0, 0.0, z],
                [0.0, 1.0, z],
                [0.0, 0.0, z + 0.5],
            ]);
            let b = 4 * i as u32;
            tets.push([b, b + 1, b + 2, b + 3]);
        }
        let scalars = vec![0.0; positions.len()];
        TetMesh::new(positions, scalars, tets).unwrap().0
    }

    fn cam() -> Camera {
        Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0; 3],
            [0.0, 1.0, 0.0],
            8,
            8,
            Projection::Orthographic { half_height: 1.0 },
        )
    }

    #[test]
    fn one_slab_is_tet_id_order_and_many_slabs_is_the_centroid_order() {
        let m = stack(&[-1.0, 3.0, -7.0, 0.5, 2.0]);
        assert_eq!(slab_order(&m, &cam(), 1), vec![0, 1, 2, 3, 4]);
        // Centroid depths 10.125 - z: far apart compared with 1000 slabs over [7, 17].
        assert_eq!(slab_order(&m, &cam(), 1000), centroid_order(&m, &cam()));
    }

    #[test]
    fn inside_a_slab_tets_keep_id_order() {
        // Centroid z spans [-6.875, 3.125]: two slabs of 5 split at z = -1.875, so the
        // far slab holds only z = -7 (tet 3) and the near one the rest, in id order.
        let m = stack(&[3.0, -1.0, 2.0, -7.0, 0.5]);
        assert_eq!(slab_order(&m, &cam(), 2), vec![3, 0, 1, 2, 4]);
    }
}
