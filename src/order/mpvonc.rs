//! Williams' MPVO (1992): a topological sort of the face-adjacency graph, each interior
//! face oriented by the side of its plane the eye lies on. Exact for convex meshes whose
//! behind-relation is acyclic. For cycles and non-convex meshes it falls back on
//! centroid depth (our MPVONC variant; what it does exactly is in docs/orders.md).

use super::centroid_order;
use glam::DVec3;
use ptkit_reference::{Camera, TetMesh};
use rayon::prelude::*;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// No neighbour across this face (a boundary face).
pub const NONE: u32 = u32::MAX;

/// Which tet lies across each face: `neighbours[t][i]` across the face opposite local
/// vertex i of tet t, or [`NONE`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Adjacency {
    pub neighbours: Vec<[u32; 4]>,
    /// Faces with one tet.
    pub boundary_faces: usize,
    /// Faces that three or more tets share (a non-conforming mesh); the first two are
    /// paired, the others treated as boundary.
    pub non_manifold_faces: usize,
}

/// Vertex triple of the face opposite local vertex `i`.
fn face(t: &[u32; 4], i: usize) -> [u32; 3] {
    let mut f = [t[(i + 1) % 4], t[(i + 2) % 4], t[(i + 3) % 4]];
    f.sort_unstable();
    f
}

/// The face-adjacency graph, from shared sorted vertex triples. A sort instead of a
/// hash map: deterministic, parallel, and no per-entry allocation.
pub fn face_adjacency(mesh: &TetMesh) -> Adjacency {
    let n = mesh.num_tets();
    let mut keys: Vec<([u32; 3], u32)> = (0..n)
        .into_par_iter()
        .flat_map_iter(|t| {
            let tet = mesh.tets[t];
            (0..4).map(move |i| (face(&tet, i), (t as u32) << 2 | i as u32))
        })
        .collect();
    keys.par_sort_unstable();
    let mut adj = Adjacency {
        neighbours: vec![[NONE; 4]; n],
        ..Default::default()
    };
    let mut i = 0;
    while i < keys.len() {
        let mut j = i + 1;
        while j < keys.len() && keys[j].0 == keys[i].0 {
            j += 1;
        }
        match j - i {
            1 => adj.boundary_faces += 1,
            k => {
                let (a, b) = (keys[i].1, keys[i + 1].1);
                adj.neighbours[(a >> 2) as usize][(a & 3) as usize] = b >> 2;
                adj.neighbours[(b >> 2) as usize][(b & 3) as usize] = a >> 2;
                if k > 2 {
                    adj.non_manifold_faces += 1;
                    adj.boundary_faces += k - 2;
                }
            }
        }
        i = j;
    }
    adj
}

/// Whether the eye sees tet `t`'s face opposite local vertex `i` from outside `t`:
/// positive when the eye is on the far side of the face plane from `t` (the neighbour
/// across it is in front of `t`), negative on `t`'s side, zero when the plane contains
/// the view ray.
fn eye_side(mesh: &TetMesh, cam: &Camera, t: usize, i: usize) -> f64 {
    let p = mesh.tet_positions(t).map(DVec3::from_array);
    let (a, b, c) = (p[(i + 1) % 4], p[(i + 2) % 4], p[(i + 3) % 4]);
    let mut n = (b - a).cross(c - a);
    if n.dot(p[i] - a) > 0.0 {
        n = -n;
    }
    if cam.is_orthographic() {
        // The eye at infinity behind the image plane: its side is that of −forward.
        -n.dot(DVec3::from_array(cam.forward))
    } else {
        n.dot(DVec3::from_array(cam.eye) - a)
    }
}

/// MPVO with the centroid fallback. Returns the order and the number of times no tet
/// was ready (each forced tet counts once: a cycle, or an occlusion across a gap of a
/// non-convex mesh that the adjacency graph cannot see).
///
/// Kahn's algorithm: a tet is ready once every neighbour behind it is drawn; among
/// ready tets the farthest centroid goes first (so disconnected parts and the
/// non-convex case fall back to the centroid order); when none is ready the remaining
/// tet with the farthest centroid is drawn anyway. Never loops: each step draws a tet.
pub fn mpvonc_order(mesh: &TetMesh, cam: &Camera, adj: &Adjacency) -> (Vec<u32>, usize) {
    let n = mesh.num_tets();
    let by_centroid = centroid_order(mesh, cam);
    let mut rank = vec![0u32; n];
    for (r, &t) in by_centroid.iter().enumerate() {
        rank[t as usize] = r as u32;
    }
    // Per tet: for each face, +1 if the neighbour across it must come after this tet,
    // −1 if before, 0 if unconstrained or boundary. Each shared face is decided once
    // (from its lower-id tet) so both sides agree even on near-zero signs.
    let sides: Vec<[i8; 4]> = (0..n)
        .into_par_iter()
        .map(|t| {
            let mut s = [0i8; 4];
            for i in 0..4 {
                let u = adj.neighbours[t][i];
                if u == NONE || (u as usize) < t {
                    continue;
                }
                let e = eye_side(mesh, cam, t, i);
                // Eye beyond the face: the neighbour is in front, so after t.
                s[i] = if e > 0.0 {
                    1
                } else if e < 0.0 {
                    -1
                } else {
                    0
                };
            }
            s
        })
        .collect();
    let mut succ: Vec<[u32; 4]> = vec![[NONE; 4]; n];
    let mut behind = vec![0u8; n];
    for t in 0..n {
        for i in 0..4 {
            let u = adj.neighbours[t][i];
            let (first, second) = match sides[t][i] {
                1 => (t as u32, u),
                -1 => (u, t as u32),
                _ => continue,
            };
            let slot = succ[first as usize]
                .iter_mut()
                .find(|s| **s == NONE)
                .expect("a tet has at most four neighbours");
            *slot = second;
            behind[second as usize] += 1;
        }
    }
    kahn(&by_centroid, &rank, &succ, behind)
}

/// Kahn's algorithm over `succ` (up to four "must come after" edges per tet) with the
/// ready set ordered by `rank` (position in `by_centroid`, farthest first), forcing the
/// farthest remaining tet whenever none is ready.
fn kahn(
    by_centroid: &[u32],
    rank: &[u32],
    succ: &[[u32; 4]],
    mut behind: Vec<u8>,
) -> (Vec<u32>, usize) {
    let n = by_centroid.len();
    let mut drawn = vec![false; n];
    let mut ready: BinaryHeap<Reverse<u32>> = (0..n)
        .filter(|&t| behind[t] == 0)
        .map(|t| Reverse(rank[t]))
        .collect();
    let mut order = Vec::with_capacity(n);
    let mut cycles = 0;
    let mut next_forced = 0usize;
    while order.len() < n {
        let t = match ready.pop() {
            Some(Reverse(r)) => by_centroid[r as usize] as usize,
            None => {
                while drawn[by_centroid[next_forced] as usize] {
                    next_forced += 1;
                }
                cycles += 1;
                by_centroid[next_forced] as usize
            }
        };
        if drawn[t] {
            continue;
        }
        drawn[t] = true;
        order.push(t as u32);
        for &u in succ[t].iter().filter(|&&u| u != NONE) {
            let u = u as usize;
            behind[u] -= 1;
            if behind[u] == 0 && !drawn[u] {
                ready.push(Reverse(rank[u]));
            }
        }
    }
    (order, cycles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ptkit_reference::Projection;

    /// Two tets sharing the face (1, 2, 3) of the plane x + y + z = 1.
    fn pair() -> TetMesh {
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
        ];
        let tets = vec![[0, 1, 2, 3], [4, 1, 2, 3]];
        TetMesh::new(positions, vec![0.0; 5], tets).unwrap().0
    }

    fn cam(eye: [f64; 3], persp: bool) -> Camera {
        let projection = if persp {
            Projection::Perspective { fov_y_deg: 40.0 }
        } else {
            Projection::Orthographic { half_height: 2.0 }
        };
        Camera::look_at(eye, [0.3; 3], [0.0, 1.0, 0.0], 8, 8, projection)
    }

    #[test]
    fn adjacency_pairs_the_shared_face() {
        let adj = face_adjacency(&pair());
        assert_eq!(adj.neighbours[0], [1, NONE, NONE, NONE]);
        assert_eq!(adj.neighbours[1], [0, NONE, NONE, NONE]);
        assert_eq!((adj.boundary_faces, adj.non_manifold_faces), (6, 0));
    }

    #[test]
    fn the_tet_on_the_eyes_side_is_drawn_last() {
        let m = pair();
        let adj = face_adjacency(&m);
        for persp in [false, true] {
            // Eye on the origin's side of the plane: tet 0 is in front, drawn last.
            assert_eq!(
                mpvonc_order(&m, &cam([-5.0, -4.0, -6.0], persp), &adj),
                (vec![1, 0], 0)
            );
            assert_eq!(
                mpvonc_order(&m, &cam([5.0, 4.0, 6.0], persp), &adj),
                (vec![0, 1], 0)
            );
        }
    }

    #[test]
    fn a_cycle_is_counted_and_broken_by_centroid_depth() {
        // 0 before 1 before 2 before 0; centroid order 2, 0, 1. Nothing is ready, so 2
        // is forced (one cycle); that frees 0, then 1.
        let succ = vec![
            [1, NONE, NONE, NONE],
            [2, NONE, NONE, NONE],
            [0, NONE, NONE, NONE],
        ];
        let by_centroid = vec![2, 0, 1];
        let rank = vec![1, 2, 0];
        assert_eq!(
            kahn(&by_centroid, &rank, &succ, vec![1, 1, 1]),
            (vec![2, 0, 1], 1)
        );
        // The same chain without the closing edge needs no forcing: 0, 1, 2.
        let succ = vec![[1, NONE, NONE, NONE], [2, NONE, NONE, NONE], [NONE; 4]];
        assert_eq!(
            kahn(&by_centroid, &rank, &succ, vec![0, 1, 1]),
            (vec![0, 1, 2], 0)
        );
    }
}
