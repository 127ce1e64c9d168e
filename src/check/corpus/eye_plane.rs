//! Single tets on or across the eye plane of the perspective single-tet camera: a
//! vertex on the plane, random straddlers, the eye inside a tet beside its edge, and a
//! face in a plane through the eye.

use super::tet::{tet_camera_perspective, tet_case, tet_scalars, AXIS_TET, TET_IMAGE};
use super::Case;
use crate::reference::{Camera, Projection, TetMesh};
use rand::{Rng, SeedableRng};

/// Tets with a vertex exactly on the eye plane (view depth 0, where its projection is
/// at infinity), seen by [`tet_camera_perspective`]: the other three in front (a
/// straddler: pass 1's `f <= 0` must count the vertex as behind) or behind (the tet
/// lies wholly behind the eye and draws nothing). A user's eye placed on a grid
/// layer of a structured mesh, looking along an axis, makes such tets. Plus a tet
/// whose centroid lies on the view axis.
pub fn eye_plane_cases() -> Vec<Case> {
    let cam = tet_camera_perspective();
    let (s, tf) = tet_scalars(0, 0);
    let mut cases = Vec::new();
    // The vertex on the plane first, or last: pass 2's `straddle_rect` meets its edges
    // from either end.
    for (label, side, last) in [
        ("front", 1.0f32, false),
        ("behind", -1.0, false),
        ("front-last", 1.0, true),
    ] {
        // View depth is −z; the first vertex is on the plane z = 0, off the axis.
        let mut positions = vec![
            [1.5, -0.75, 0.0],
            [-2.0, -1.5, -2.5 * side],
            [1.0, 2.25, -3.5 * side],
            [2.75, 0.5, -5.0 * side],
        ];
        let mut scalars = s.to_vec();
        if last {
            // An even permutation, so that the mesh keeps the order (an inverted tet
            // would get its last two indices swapped).
            positions.swap(0, 3);
            positions.swap(1, 2);
            scalars.swap(0, 3);
            scalars.swap(1, 2);
        }
        let Ok((mesh, _)) = TetMesh::new(positions, scalars, vec![[0, 1, 2, 3]]) else {
            continue;
        };
        cases.push(tet_case(
            format!("eye-plane-vertex-{label}"),
            mesh,
            cam,
            &tf,
            None,
        ));
    }
    // A tet whose centroid lies on the view axis: its offset from the eye has two zero
    // components (exactly, in f32: the vertices and the frame are dyadic), so the depth
    // key's `scaled_length` must take its scale from the one that is not zero. The
    // VTK-default front view has such offsets only at vertices, whose depth pass 2
    // ignores in perspective.
    if let Ok((mesh, _)) = TetMesh::new(AXIS_TET.to_vec(), s.to_vec(), vec![[0, 1, 2, 3]]) {
        cases.push(tet_case("eye-axis-centroid".into(), mesh, cam, &tf, None));
    }
    cases
}

/// A straddler with the eye inside it, 0.07 units beside one of its edges, seen by
/// [`tet_camera_perspective`] (pass 2's `straddle_rect`; it kills mutant #410). The
/// edge from vertex 0 (behind the eye) to vertex 1 crosses the eye plane at
/// q = (1.1·2⁻⁴, 0), just right of the view axis, and the tet's other two crossings lie
/// far to the left; every front vertex projects left of the image's centre. So only q
/// opens the straddler's rectangle to the viewport's right side, and the rays to the
/// right of vertex 1's projection meet the tet only in the thin wedge at that edge
/// (chords of 0.07 to 2 units, optical depths 0.01 to 0.3). q lies well inside
/// `straddle_rect`'s slack, (|v₀.x| + |v₁.x|)/4096 = 0.27; a slack of
/// (|v₀.x| − |v₁.x|)/4096 is negative there and opens neither side. The view
/// coordinates are 1.1 times dyadic ones, so that the frame's rounding is real (f32
/// moves q by ~10⁻⁴, far inside both slacks): the dyadic tet's exact arithmetic
/// passed at tightness 8·10⁻⁵ against a budget for rounded positions.
pub fn straddle_slack_case() -> Option<Case> {
    let (s, tf) = tet_scalars(0, 0);
    // View coordinates (x, y, depth) under the camera that looks along −z.
    let view = [
        [256.0, 0.0, -1024.0],
        [-767.75, 0.0, 3072.0],
        [-4864.0, -4096.0, 3072.0],
        [-4864.0, 4096.0, 3072.0],
    ];
    let positions: Vec<[f32; 3]> = view
        .iter()
        .map(|v| [v[0], v[1], -v[2]].map(|x: f64| (1.1 * x) as f32))
        .collect();
    let (mesh, report) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]).ok()?;
    // Re-orientation would move vertex 0 off index 0, where the slack's pair starts.
    (report.reoriented == 0).then(|| Case {
        name: "straddle-slack-axis".into(),
        mesh,
        camera: tet_camera_perspective(),
        tf,
        row: None,
        // The chords run to thousands of units: the table spans the tet's longest edge.
        preint_l_max: None,
    })
}

/// A straddler with a face in the horizontal plane through the eye, seen by the
/// perspective single-tet camera on an image of odd height (64×63), so that the middle
/// row's pixel centres lie on the view axis's row exactly: their f32 rays have
/// dir.y = 0 and meet that face's normal (0, n_y, 0) in n·dir = 0 and n·(a − eye) = 0,
/// exactly (the frame maps the face and the eye to the same f32 y). Pass 2 must skip the
/// face for those rays (its `denom > 0` and `num < 0` tests; mutant #661,
/// `denom >= 0`, takes min(t_out, 0/0) instead, which a device whose `min` returns its
/// NaN operand turns into NaN pixels: emulated, 56 of 661 pixels). The rest of the rays
/// meet a straddler whose exact ray may just miss it where the f32 clip does not: the
/// case that showed the budget's missing `straddler_covers` (2 pixels over a budget of
/// 0).
pub fn face_plane_case() -> Option<Case> {
    let (s, tf) = tet_scalars(0, 0);
    let positions = vec![
        [-1.0, 0.0, 1.0],
        [1.5, 0.0, -2.0],
        [-0.5, 0.0, -4.0],
        [0.0, 1.0, -3.0],
    ];
    let (mesh, _) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]).ok()?;
    let camera = Camera::look_at(
        [0.0, 0.0, 0.0],
        [0.0, 0.0, -1.0],
        [0.0, 1.0, 0.0],
        TET_IMAGE,
        TET_IMAGE - 1,
        Projection::Perspective { fov_y_deg: 90.0 },
    );
    Some(tet_case(
        "face-plane-through-eye".into(),
        mesh,
        camera,
        &tf,
        None,
    ))
}

/// Tets across the eye plane around the eye, drawn at random (dyadic corners within
/// ±3 laterally, view depths in (−2, 4), each tet with corners on both sides), seen by
/// [`tet_camera_perspective`]: every one is a straddler, and their crossings of the eye
/// plane lie on both sides of the view axis, so `straddle_rect` must open each side of
/// a rectangle exactly when a crossing lies there. The eye-inside views' straddlers are
/// lattice tets off to the side, whose crossings all share their signs.
pub fn straddler_case(seed: u64) -> Option<Case> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5752_4144);
    let (corner_s, tf) = tet_scalars(0, 0);
    let dyadic = |x: f64| ((x * 64.0).round() / 64.0) as f32;
    let (mut positions, mut scalars, mut tets) = (Vec::new(), Vec::new(), Vec::new());
    while tets.len() < 24 {
        let v: [[f32; 3]; 4] = std::array::from_fn(|_| {
            [
                dyadic(rng.random_range(-3.0..3.0)),
                dyadic(rng.random_range(-3.0..3.0)),
                dyadic(rng.random_range(-4.0..2.0)),
            ]
        });
        let behind = v.iter().filter(|p| p[2] > 0.0).count();
        let front = v.iter().filter(|p| p[2] < 0.0).count();
        let e = [1, 2, 3].map(|k| glam::Vec3::from(v[k]) - glam::Vec3::from(v[0]));
        if behind == 0 || front == 0 || e[0].dot(e[1].cross(e[2])).abs() < 0.5 {
            continue;
        }
        let base = positions.len() as u32;
        positions.extend(v);
        scalars.extend(corner_s.map(|_| rng.random_range(corner_s[0]..=corner_s[3])));
        tets.push([base, base + 1, base + 2, base + 3]);
    }
    let (mesh, _) = TetMesh::new(positions, scalars, tets).ok()?;
    Some(tet_case(
        "straddlers".into(),
        mesh,
        tet_camera_perspective(),
        &tf,
        None,
    ))
}
