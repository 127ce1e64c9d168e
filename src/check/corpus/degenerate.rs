//! Degenerate single tets: those that must contribute nothing.

use super::tet::{tet_camera, tet_case, tet_s, tet_tf, world, GRID_OFFSET, TET_IMAGE};
use super::Case;
use crate::reference::TetMesh;

/// Tets that must contribute nothing: zero volume with a projection onto a line
/// (≥ 3 zero tests), three vertices projecting onto one point, and a flat tet seen
/// face-on (non-degenerate projection, zero thickness everywhere).
pub fn degenerate_cases() -> Vec<Case> {
    let cam = tet_camera();
    let tf = tet_tf();
    let c = TET_IMAGE as f64 / 2.0 + GRID_OFFSET;
    let s = vec![0.0, 0.4, 0.8, 1.0]
        .into_iter()
        .map(tet_s)
        .collect::<Vec<f32>>();
    let mk = |name: &str, screen: [[f64; 2]; 4], z: [f64; 4]| {
        let positions = (0..4).map(|i| world(screen[i], z[i])).collect();
        TetMesh::new(positions, s.clone(), vec![[0, 1, 2, 3]])
            .ok()
            .map(|(mesh, _)| tet_case(name.to_string(), mesh, cam, &tf, None))
    };
    [
        mk(
            "degenerate-line",
            [[c - 10.0, c], [c - 3.0, c], [c + 4.0, c], [c + 9.0, c]],
            [0.0, 5.0, -3.0, 2.0],
        ),
        mk(
            "degenerate-three-coincident",
            [[c, c], [c, c], [c, c], [c + 9.0, c + 5.0]],
            [0.0, 4.0, -4.0, 1.0],
        ),
        mk(
            "degenerate-flat-face-on",
            [
                [c - 10.0, c - 8.0],
                [c + 9.0, c - 6.0],
                [c + 1.0, c + 10.0],
                [c - 1.0, c - 2.0],
            ],
            [3.0, 3.0, 3.0, 3.0],
        ),
    ]
    .into_iter()
    .flatten()
    .collect()
}
