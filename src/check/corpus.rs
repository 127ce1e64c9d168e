//! The built-in corpus of `ptkit check`: single tets landing in each of the 50 valid
//! rows of the classification table in several orientations, degenerate tets, and
//! meshes.

use crate::reference::{Camera, Projection, TetMesh, TfPoint, TransferFunction};
use crate::table::table_rows;
use glam::DVec2;
use rand::{Rng, SeedableRng};

/// One thing to check: a mesh seen by a camera through a TF.
pub struct Case {
    pub name: String,
    pub mesh: TetMesh,
    pub camera: Camera,
    pub tf: TransferFunction,
    /// The table row the case was built to land in (single-tet cases).
    pub row: Option<usize>,
    /// Thickness range of the pre-integration table; cases sharing a TF and this value
    /// share the table. `None`: the mesh's longest edge.
    pub preint_l_max: Option<f64>,
}

/// Longer than any edge of the single-tet cases: witnesses span 24 px (= world units)
/// on screen and depths span 16, so no edge exceeds √(2·24² + 16²) < 37.
pub const TET_L_MAX: f64 = 40.0;

/// Image size of the single-tet cases.
pub const TET_IMAGE: u32 = 64;
/// Pixels per witness unit: the table's integer witnesses span [−2, 2].
const WITNESS_SCALE: f64 = 6.0;
/// Offset of the tet from the pixel grid, so vertices sit off pixel centres and
/// corners; dyadic, so every screen coordinate and orientation test stays exact in f32.
const GRID_OFFSET: f64 = 0.25;

/// The camera of the single-tet cases: orthographic along −z, one pixel per world
/// unit, so world (x, y) maps to screen (32 + x, 32 − y) exactly in f32.
pub fn tet_camera() -> Camera {
    tet_camera_sized(TET_IMAGE, TET_IMAGE)
}

/// [`tet_camera`] on a `width`×`height` image: one pixel per world unit, world (x, y)
/// at screen (width/2 + x, height/2 − y).
fn tet_camera_sized(width: u32, height: u32) -> Camera {
    Camera::look_at(
        [0.0, 0.0, 100.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        width,
        height,
        Projection::Orthographic {
            half_height: height as f64 / 2.0,
        },
    )
}

/// A TF with colour and τ varying over [0.5, 2.5], τ per world unit sized so a
/// 12-pixel tet has optical depth about 1. The domain is neither [0, 1] nor of width 1,
/// so a shader that multiplies by the width instead of dividing, or forgets the offset,
/// draws a different picture.
pub fn tet_tf() -> TransferFunction {
    tet_tf_scaled(1.0)
}

/// [`tet_tf`] with τ × `tau_scale`: at 128, a 12-pixel tet has optical depth above 200,
/// so Ψ and α are looked up near γ = D/(D + 1) → 1 and e^{−x} → 0 (opaque fragments).
pub fn tet_tf_scaled(tau_scale: f64) -> TransferFunction {
    let p = |s: f64, k: [f64; 3], tau: f64| TfPoint {
        s: TET_S0 + TET_S_WIDTH * s,
        k,
        tau: tau * tau_scale,
    };
    TransferFunction::new(vec![
        p(0.0, [0.1, 0.2, 0.9], 0.02),
        p(0.3, [0.2, 0.9, 0.3], 0.12),
        p(0.6, [0.9, 0.8, 0.1], 0.05),
        p(1.0, [0.9, 0.1, 0.1], 0.15),
    ])
    .expect("the built-in check TF is valid")
}

/// The single-tet TF's domain: [TET_S0, TET_S0 + TET_S_WIDTH].
const TET_S0: f64 = 0.5;
const TET_S_WIDTH: f64 = 2.0;

/// A scalar at `u` of the single-tet TF's domain (0 its start, 1 its end).
fn tet_s(u: f64) -> f32 {
    (TET_S0 + TET_S_WIDTH * u) as f32
}

/// The vertex scalars and the TF of a single-tet case. Variant 0 spans the TF's domain
/// exactly; variant 1 reaches a quarter of it beyond both ends, as when a user narrows
/// the colour map's range (every TF lookup near the two outer vertices clamps to an end
/// node), and is opaque ([`tet_tf_scaled`] 128). Variant 2 has variant 0's scalars and
/// is nearly transparent (τ × 2⁻¹²: optical depth below 10⁻³ everywhere, where α comes
/// from `one_minus_exp_neg`'s series and its error is relative). `turn` rotates which
/// vertex gets which scalar, so the smallest and largest are not always vertices 0
/// and 3.
fn tet_scalars(variant: u32, turn: usize) -> ([f32; 4], TransferFunction) {
    let (mut s, tf) = match variant {
        0 => ([0.0, 0.35, 0.7, 1.0].map(tet_s), tet_tf()),
        1 => ([-0.25, 0.35, 0.7, 1.25].map(tet_s), tet_tf_scaled(128.0)),
        _ => (
            [0.0, 0.35, 0.7, 1.0].map(tet_s),
            tet_tf_scaled(f64::powi(2.0, -12)),
        ),
    };
    s.rotate_left(turn % 4);
    (s, tf)
}

/// A row's integer witness on the single-tet image: rotated by `rot` quarter turns
/// (rotations keep every orientation test's sign), scaled and placed off the pixel grid.
fn witness_screen(w: &[[i64; 2]; 4], rot: u32) -> [[f64; 2]; 4] {
    let centre = TET_IMAGE as f64 / 2.0 + GRID_OFFSET;
    w.map(|p| {
        let (mut x, mut y) = (p[0] as f64, p[1] as f64);
        for _ in 0..rot {
            (x, y) = (-y, x);
        }
        [centre + WITNESS_SCALE * x, centre + WITNESS_SCALE * y]
    })
}

/// Screen point → world point at depth `z` under [`tet_camera`].
fn world(screen: [f64; 2], z: f64) -> [f32; 3] {
    let half = TET_IMAGE as f64 / 2.0;
    [
        (screen[0] - half) as f32,
        (half - screen[1]) as f32,
        z as f32,
    ]
}

fn single_tet(screen: [[f64; 2]; 4], z: [f64; 4], s: [f32; 4]) -> Option<TetMesh> {
    let positions: Vec<[f32; 3]> = (0..4).map(|i| world(screen[i], z[i])).collect();
    let (mesh, report) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]).ok()?;
    // Re-orientation would permute the vertices and so change the row.
    (report.reoriented == 0 && report.zero_volume == 0).then_some(mesh)
}

/// A single-tet case of the built-in TF family, its pre-integration table sized by
/// [`TET_L_MAX`] (shared by every single-tet case with that TF).
fn tet_case(
    name: String,
    mesh: TetMesh,
    camera: Camera,
    tf: &TransferFunction,
    row: Option<usize>,
) -> Case {
    Case {
        name,
        mesh,
        camera,
        tf: tf.clone(),
        row,
        preint_l_max: Some(TET_L_MAX),
    }
}

/// Tets in every valid row: each row's integer witness, rotated by 0°, 90°, 180°, 270°
/// (rotations keep every orientation test's sign), in two variants with their own random
/// dyadic depths (negated when the volume comes out negative: that keeps the
/// projection) and scalars ([`tet_scalars`]: within the TF's domain, and beyond it).
pub fn single_tet_cases(seed: u64) -> Vec<Case> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let cam = tet_camera();
    let mut cases = Vec::new();
    for info in table_rows().iter() {
        let Some(w) = info.witness else { continue };
        if info.gpu.class_id == 0 {
            continue;
        }
        for rot in 0..4 {
            for variant in 0..2 {
                let screen = witness_screen(&w, rot);
                let (s, tf) = tet_scalars(variant, info.row + rot as usize);
                let mut found = None;
                for _ in 0..64 {
                    let z: [f64; 4] =
                        std::array::from_fn(|_| rng.random_range(-32..=32) as f64 * 0.25);
                    let flipped = z.map(|v| -v);
                    found = single_tet(screen, z, s).or_else(|| single_tet(screen, flipped, s));
                    if found.is_some() {
                        break;
                    }
                }
                if let Some(mesh) = found {
                    cases.push(tet_case(
                        format!(
                            "row{:02}-c{}-rot{}-{}",
                            info.row,
                            info.gpu.class_id,
                            rot * 90,
                            variant
                        ),
                        mesh,
                        cam,
                        &tf,
                        Some(info.row),
                    ));
                }
            }
        }
    }
    cases
}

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

/// Focal length of the perspective single-tet camera in pixels: a power of two, so the
/// projection `32 + f·x/z` of a point built on a pixel's ray is exact in f32.
const PERSPECTIVE_FOCAL: f64 = TET_IMAGE as f64 / 2.0;

/// The perspective camera of the single-tet cases: the eye at the origin looking along
/// −z, a 90° field of view (focal length 32 px on the 64-px image).
pub fn tet_camera_perspective() -> Camera {
    Camera::look_at(
        [0.0, 0.0, 0.0],
        [0.0, 0.0, -1.0],
        [0.0, 1.0, 0.0],
        TET_IMAGE,
        TET_IMAGE,
        Projection::Perspective { fov_y_deg: 90.0 },
    )
}

/// The point at view depth `z` on the ray of screen point `screen` under
/// [`tet_camera_perspective`]: dyadic in, dyadic out, so its projection is `screen`
/// exactly in f32 and the row's zero tests stay zero.
fn world_perspective(screen: [f64; 2], z: f64) -> [f32; 3] {
    let half = TET_IMAGE as f64 / 2.0;
    [
        ((screen[0] - half) * z / PERSPECTIVE_FOCAL) as f32,
        ((half - screen[1]) * z / PERSPECTIVE_FOCAL) as f32,
        (-z) as f32,
    ]
}

/// Eye distances of the perspective single-tet cases: the range of view depths the
/// four vertices are drawn from (quarter steps). Near: depth varies by 3× over the tet,
/// strongly perspective; mid; far: nearly orthographic.
pub const PERSPECTIVE_DEPTHS: [(&str, f64, f64); 3] = [
    ("near", 2.0, 6.0),
    ("mid", 12.0, 20.0),
    ("far", 100.0, 116.0),
];

/// Every valid row seen in perspective: each row's witness on screen, rotated by 0° and
/// 90° (with the scalars and TFs of [`tet_scalars`] variants 2 and 1), at each of [`PERSPECTIVE_DEPTHS`] (`distances` of them: the quick corpus takes
/// one), its vertices on their pixels' rays at random depths in that range.
pub fn perspective_tet_cases(seed: u64, distances: usize) -> Vec<Case> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x7065_7273);
    let cam = tet_camera_perspective();
    let mut cases = Vec::new();
    for info in table_rows().iter() {
        let Some(w) = info.witness else { continue };
        if info.gpu.class_id == 0 {
            continue;
        }
        for rot in 0..2 {
            for &(label, z_lo, z_hi) in PERSPECTIVE_DEPTHS.iter().take(distances) {
                let screen = witness_screen(&w, rot);
                // Rotation 0 nearly transparent, 90° clamped and opaque.
                let (s, tf) = tet_scalars(2 - rot, info.row + 1);
                let steps = ((z_hi - z_lo) * 4.0) as i64;
                let mut found = None;
                for _ in 0..64 {
                    let z: [f64; 4] =
                        std::array::from_fn(|_| z_lo + rng.random_range(0..=steps) as f64 * 0.25);
                    let positions: Vec<[f32; 3]> =
                        (0..4).map(|i| world_perspective(screen[i], z[i])).collect();
                    if let Ok((mesh, report)) =
                        TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]])
                    {
                        if report.reoriented == 0 && report.zero_volume == 0 {
                            found = Some(mesh);
                            break;
                        }
                    }
                }
                if let Some(mesh) = found {
                    cases.push(tet_case(
                        format!(
                            "persp-row{:02}-c{}-rot{}-{label}",
                            info.row,
                            info.gpu.class_id,
                            rot * 90
                        ),
                        mesh,
                        cam,
                        &tf,
                        Some(info.row),
                    ));
                }
            }
        }
    }
    cases
}

/// Class-2 tets whose thick ray is shorter than f32 can order: the two diagonals cross
/// on screen at nearly the same depth, so pass 1's front/back decision (`project(near).z
/// <= project(far).z`) is made on a difference of 2⁻⁸ … 2⁻²⁰ of the depths.
pub fn near_equal_depth_cases(seed: u64) -> Vec<Case> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6571_7561);
    let cam = tet_camera();
    // Variant 0's scalars, spanning the TF's domain, and its TF.
    let (s, tf) = tet_scalars(0, 0);
    let mut cases = Vec::new();
    let rows: Vec<_> = table_rows()
        .iter()
        .filter(|r| r.gpu.class_id == 2 && r.witness.is_some())
        .collect();
    for (k, info) in rows.iter().enumerate().take(3) {
        let w = info.witness.expect("filtered");
        let screen = witness_screen(&w, 0);
        let o = info.gpu.order.map(|i| i as usize);
        let (u, t) = diagonal_crossing(&screen, o);
        for (j, exp) in [8, 14, 20].into_iter().enumerate() {
            let eps = f64::powi(2.0, -exp) * if (k + j) % 2 == 0 { 1.0 } else { -1.0 };
            let mut z = [0.0; 4];
            z[o[0]] = rng.random_range(-16..=16) as f64 * 0.25;
            z[o[2]] = rng.random_range(-16..=16) as f64 * 0.25;
            z[o[1]] = rng.random_range(-16..=16) as f64 * 0.25;
            let crossing = z[o[0]] + u * (z[o[2]] - z[o[0]]);
            z[o[3]] = z[o[1]] + (crossing + eps - z[o[1]]) / t;
            let positions: Vec<[f32; 3]> = (0..4).map(|i| world(screen[i], z[i])).collect();
            let Ok((mesh, _)) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]) else {
                continue;
            };
            cases.push(tet_case(
                format!("equal-depth-row{:02}-2^-{exp}", info.row),
                mesh,
                cam,
                &tf,
                None,
            ));
        }
    }
    cases
}

/// Where the basis-graph diagonals o0→o2 and o1→o3 of screen points cross: (u along
/// o0→o2, t along o1→o3), as pass 1 computes them.
fn diagonal_crossing(screen: &[[f64; 2]; 4], o: [usize; 4]) -> (f64, f64) {
    let v = o.map(|k| DVec2::from(screen[k]));
    let (d02, d13, w) = (v[2] - v[0], v[3] - v[1], v[1] - v[0]);
    let den = d02.perp_dot(d13);
    (w.perp_dot(d13) / den, w.perp_dot(d02) / den)
}

/// Tets on either side of pass 1's class 1 / class 2 decision (`u > 1`: whether the
/// crossing of the diagonals o0→o2 and o1→o3 lies beyond o2), within 2⁻⁸ and 2⁻¹² of
/// it: in class 2, o2 just past the line o1–o3 (the crossing at u = 1 − ε, the thick
/// vertex next to o2); in class 1, o2 just inside the triangle (u = 1 + ε). Random
/// witnesses land there with probability ~ε, so without these a decision made a few
/// percent off 1 would pass the gate.
pub fn class_boundary_cases(seed: u64) -> Vec<Case> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x636c_6173);
    let cam = tet_camera();
    let (s, tf) = tet_scalars(0, 0);
    let mut cases = Vec::new();
    for class_id in [1u32, 2] {
        // Rows whose four orientation tests are all non-zero, so moving o2 a little
        // along o0→o2 keeps the row.
        let rows: Vec<_> = table_rows()
            .iter()
            .filter(|r| {
                r.gpu.class_id == class_id
                    && r.witness.is_some()
                    && crate::table::signs_of_row(r.row).iter().all(|&g| g != 0)
            })
            .collect();
        for (k, info) in rows.iter().enumerate().take(2) {
            let mut screen = witness_screen(&info.witness.expect("filtered"), k as u32);
            let o = info.gpu.order.map(|i| i as usize);
            let (u, _) = diagonal_crossing(&screen, o);
            let a = screen[o[0]];
            let d02 = [screen[o[2]][0] - a[0], screen[o[2]][1] - a[1]];
            for exp in [8, 12] {
                let eps = f64::powi(2.0, -exp);
                let u_target = if class_id == 1 { 1.0 + eps } else { 1.0 - eps };
                // o2 on the same ray from o0, at u / u_target of its distance.
                let r = u / u_target;
                screen[o[2]] = [a[0] + r * d02[0], a[1] + r * d02[1]];
                let q = screen
                    .map(|p| world(p, 0.0))
                    .map(|w| [w[0] as f64, -(w[1] as f64)]);
                let c = crate::cpu::pass1_classify::orientation_tests(&q);
                if crate::cpu::pass1_classify::table_row(c) as usize != info.row {
                    continue;
                }
                let z: [f64; 4] = std::array::from_fn(|_| rng.random_range(-24..=24) as f64 * 0.25);
                let Some(mesh) =
                    single_tet(screen, z, s).or_else(|| single_tet(screen, z.map(|v| -v), s))
                else {
                    continue;
                };
                cases.push(tet_case(
                    format!(
                        "class-edge-row{:02}-c{class_id}-u1{}2^-{exp}",
                        info.row,
                        if class_id == 1 { "+" } else { "-" }
                    ),
                    mesh,
                    cam,
                    &tf,
                    Some(info.row),
                ));
            }
        }
    }
    cases
}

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

/// Tets with one corner far off the screen, whose fans the rasterizer must clip
/// (docs/tolerances.md "Vertices far off the screen"):
/// * perspective: [`eye_plane_cases`]' front tet with the plane's vertex moved to view
///   depth 2⁻⁶ in front of the eye: that corner projects 3·10³ px off the viewport's
///   centre. Closer to the plane (2⁻²⁰, 2⁻²⁸: 5·10⁷ and 1.3·10¹⁰ px) lavapipe still
///   draws the fan right, but the budget cannot judge it: for a general camera f32
///   knows such a depth only to ~30 %, so the corner's position to ~10⁷ px, and every
///   pixel near its edges may change (tightness 2·10⁻⁷);
/// * orthographic ([`tet_camera`], 1 px per unit): a tet with one corner 2ᵏ units away,
///   k = 14, 20, 26, its coordinates off the dyadic grid, so that the frame's rounding of
///   the near corners (the frame's origin lies halfway to the far one) is real and the
///   budget's frame term is measured: at k = 26 the near corners round by up to 2 px,
///   beyond the half pixel below which `pixels_near` takes two rows per column.
pub fn far_vertex_cases() -> Vec<Case> {
    let (s, tf) = tet_scalars(0, 0);
    let mut cases = Vec::new();
    let positions = vec![
        [1.5, -0.75, -(2.0f32).powi(-6)],
        [-2.0, -1.5, -2.5],
        [1.0, 2.25, -3.5],
        [2.75, 0.5, -5.0],
    ];
    if let Ok((mesh, _)) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]) {
        let name = "far-vertex-persp-depth-2^-6".to_string();
        cases.push(tet_case(name, mesh, tet_camera_perspective(), &tf, None));
    }
    for k in [14, 20, 26] {
        let far = (2.0f64).powi(k);
        let positions: Vec<[f32; 3]> = [
            [-10.3, -6.2, 2.1],
            [9.7, -8.3, -3.1],
            [1.7, 11.9, -6.1],
            [0.75 * far + 0.1, 0.5 * far + 0.3, 1.1],
        ]
        .iter()
        .map(|p: &[f64; 3]| p.map(|x| x as f32))
        .collect();
        if let Ok((mesh, _)) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]) {
            let name = format!("far-vertex-ortho-2^{k}");
            cases.push(tet_case(name, mesh, tet_camera(), &tf, None));
        }
    }
    cases
}

/// A tet of `builtin:jittered` whose fan crosses the image's top edge in the mesh's
/// fitted orthographic view at zoom 16 (128²), its thick vertex 2 px above the edge, and
/// the same view moved 4 px up (6 px). Lavapipe interpolated a `@interpolate(linear)`
/// varying wrongly on such clipped triangles (thickness 17 % too large, alpha errors up
/// to 5.8·10⁻³ at the 6-px shift) while perspective-correct interpolation with w = 1, the
/// same arithmetic in exact terms, was right (docs/tolerances.md "Fans across the
/// viewport's edge"). Which positions trigger it is erratic (2.5, 4 and 8 px did, 1 and
/// 2 px did not), so the corpus keeps this tet and not a construction of its own. It
/// also moves with the fan's last bits: an orthographic projection that forms p − eye
/// triggers it at the 2- and 6-px views, the shipped one (which does not) at shifts of
/// 0.75 to 2 px, so the corpus holds four shifts, 0, 1, 1.5 and 4 px.
pub fn viewport_edge_cases() -> Vec<Case> {
    let positions = vec![
        [0.5169354, 0.49369785, 0.8859458],
        [0.375, 0.5, 1.0],
        [0.5, 0.5, 1.0],
        [0.5, 0.625, 1.0],
    ];
    let (s, tf) = tet_scalars(0, 0);
    let Ok((mesh, _)) = TetMesh::new(positions, s.to_vec(), vec![[0, 1, 2, 3]]) else {
        return Vec::new();
    };
    let fitted = Camera::fit(([-1.0; 3], [1.0; 3]), 30.0, 20.0, 16.0, 128, 128, false);
    let mut cases = Vec::new();
    for (label, shift_px) in [("", 0.0), ("-3px", 1.0), ("-3.5px", 1.5), ("-6px", 4.0)] {
        let mut camera = fitted;
        let step = shift_px / camera.pixel_scale();
        for k in 0..3 {
            camera.eye[k] += camera.up[k] * step;
        }
        let name = format!("fan-across-viewport-edge{label}");
        cases.push(tet_case(name, mesh.clone(), camera, &tf, None));
    }
    cases
}

/// Two tets at the limits of what the other cases reach, each killing a mutant of the
/// whole catalogue that survives the rest of the corpus:
/// * `preint-longest-ray`: class 4, vertices 0 and 1 one behind the other, 30 units
///   apart (the tet's longest edge), a hair from a pixel centre, with the
///   pre-integration table sized by the tet itself (`preint_l_max: None`, as for a
///   mesh): that pixel looks up l = 0.998·l_max, the table's last cell. The single-tet cases size their table by [`TET_L_MAX`], so no other
///   case looks up l within 0.8 % of l_max, and a clamp of l/l_max to 1 − 2⁻⁷ passed.
/// * `cull-margin-512px`: orthographic on a 512×64 image, a tet whose projection starts
///   1.5 px inside the right edge and runs 20 px beyond it. Pass 1's viewport cull keeps
///   a 1-px margin; on an image this wide a viewport 2⁻⁷ too small (4 px) culls the tet,
///   while on the 64-px single-tet image that is half a pixel, inside the margin.
pub fn limit_cases() -> Vec<Case> {
    let (s, tf) = tet_scalars(0, 0);
    let mut cases = Vec::new();
    // Vertices 0 and 1 project to (32.50390625, 32.53125), 0.031 px from the centre
    // (32.5, 32.5) inside the triangle, 14 px from the opposite edge: l = 0.9978·l_max
    // there.
    let longest = vec![
        [0.50390625, -0.53125, 0.0],
        [0.50390625, -0.53125, -30.0],
        [-8.0, 14.0, -15.0],
        [7.0, 13.0, -12.0],
    ];
    if let Ok((mesh, _)) = TetMesh::new(longest, s.to_vec(), vec![[0, 1, 2, 3]]) {
        cases.push(Case {
            name: "preint-longest-ray".into(),
            mesh,
            camera: tet_camera(),
            tf: tf.clone(),
            row: None,
            preint_l_max: None,
        });
    }
    let camera = tet_camera_sized(512, 64);
    // Screen x = 256 + world x: the tet spans 510.5 … 530.5 px.
    let margin = vec![
        [254.5, 6.0, -1.0],
        [274.5, 9.0, -9.0],
        [262.0, -10.0, -4.0],
        [266.0, 14.0, -14.0],
    ];
    if let Ok((mesh, _)) = TetMesh::new(margin, s.to_vec(), vec![[0, 1, 2, 3]]) {
        cases.push(tet_case(
            "cull-margin-512px".into(),
            mesh,
            camera,
            &tf,
            None,
        ));
    }
    if let Some(case) = huge_projection_case() {
        cases.push(case);
    }
    cases
}

/// Tets whose projections are wider than 2⁶¹ px, so that pass 1 holds them at a power
/// of two below that for its orientation tests (`classify`'s scale e > 0), which no
/// other case reaches (mutants #101–#110 and #113). One vertex, F, lies 2⁻⁶³
/// before the eye plane of [`tet_camera_perspective`] and projects 2⁶⁸ px out along the
/// diagonal; the other three lie 2⁻⁵⁵ to 1.5·2⁻⁵⁵ before it and project 2⁵⁷ to 2⁶¹ px
/// out. f32 resolves every difference at that ratio (a vertex near the screen would
/// vanish into F's rounding), and L1 judges the three's own orientation test exactly
/// (2¹²²·⁹, 20 times its f32 bound 32u·M² with M = 2⁶⁸·⁸). Unscaled, a product of one
/// of F's differences with one of theirs overflows f32 (up to 2¹²⁹), and one of two of F's
/// (2¹³⁶) too. The mesh holds the tet four times, with F at each local index (even
/// permutations, so the orientation stays), since each scale mutant forgets one vertex
/// or pair. Every coordinate is dyadic and the eye sits at the frame's origin, so the
/// projection is exact in f32. That origin is the box's centre: the mesh holds the
/// point reflection of the tet through the eye too, behind it and discarded. Without it
/// the eye would be O(1) from the origin, and the frame's rounding would take the
/// depths away. The tets are 2⁻⁵⁴ deep: the image is blank, and the case is L1's.
fn huge_projection_case() -> Option<Case> {
    let (s, tf) = tet_scalars(0, 0);
    let d = (2.0f32).powi(-55);
    let (f, a, b, c) = (
        [1.0, 1.0, -d / 256.0],
        [-1.875, 0.5, -d],
        [0.25, -1.875, -1.5 * d],
        [1.75, 1.75, -1.25 * d],
    );
    let mut positions = vec![f, a, b, c];
    positions.extend([f, a, b, c].map(|p| p.map(|x| -x)));
    let mut scalars = s.to_vec();
    scalars.extend(s);
    let tets = vec![
        [0, 1, 2, 3],
        [1, 0, 3, 2],
        [2, 3, 0, 1],
        [3, 2, 1, 0],
        [4, 5, 6, 7],
    ];
    let (mesh, _) = TetMesh::new(positions, scalars, tets).ok()?;
    Some(tet_case(
        "huge-projection-2^68px".into(),
        mesh,
        tet_camera_perspective(),
        &tf,
        None,
    ))
}

/// A tet in front of [`tet_camera_perspective`] with its centroid on the view axis
/// (the vertices' x and y sum to 0, dyadic so exactly): `eye-axis-centroid`, and the
/// tet `tf-below-zero` shades.
const AXIS_TET: [[f32; 3]; 4] = [
    [1.0, 0.5, -3.0],
    [-1.0, 0.5, -4.0],
    [0.5, -1.0, -5.0],
    [-0.5, 0.0, -6.0],
];

/// A tet whose scalars run from below a TF's first node to above its last, across 0,
/// with every node below 0 (the TF over [−2.5, −0.5]): the fragments' node scans
/// (`tf_node_at`, split-partial-pre's loop) must stop at the ends of the node list,
/// where a read past either end returns 0, a scalar inside this tet's range. The other
/// TFs' domains lie above 0, where such a read changes nothing.
pub fn negative_domain_case() -> Option<Case> {
    let tf = TransferFunction::new(
        tet_tf()
            .points()
            .iter()
            .map(|p| TfPoint { s: p.s - 3.0, ..*p })
            .collect(),
    )
    .ok()?;
    let (mesh, _) = TetMesh::new(
        AXIS_TET.to_vec(),
        vec![-3.0, -1.75, -1.0, 0.5],
        vec![[0, 1, 2, 3]],
    )
    .ok()?;
    Some(tet_case(
        "tf-below-zero".into(),
        mesh,
        tet_camera_perspective(),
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

/// The mesh whose scalars the corpus sets to one value (`… (constant scalar, …)`): a
/// user's constant field, under the default TF that collapses to a single node. Pass 2's
/// table lookups then see a domain of zero width, which no other case has.
pub const CONSTANT_FIELD_MESH: &str = "builtin:jittered:6";

/// The constant field's views: perspective (every fragment's scalar is exactly the
/// node's) and orthographic (interpolated, within rounding of it).
pub fn constant_field_views() -> [View; 2] {
    let fit = |perspective| View::Fit {
        zoom: 1.0,
        width: 64,
        height: 64,
        perspective,
    };
    [fit(true), fit(false)]
}

/// The compaction's block scan (`scan_blocks_main` in pass2_compact.wgsl) gives each of
/// its 256 invocations ⌈blocks/256⌉ blocks of 256 records, and the draw's triangle count
/// is the last invocation's inclusive sum. That invocation holds blocks only when a
/// chunk's block count lies just below a multiple of 256 × that: 65,281–65,536 records,
/// or 130,561–131,072, … No other case has such a chunk (Marschner–Lobb's 320,000
/// records leave invocations 250–255 empty), so a draw count that leaves the last
/// invocation out (`partial[lid.x − 1]`, mutant #824) passes every other case. This
/// mesh's first [`COMPACTION_EDGE_TETS`] tets fill 256 blocks, the last one by 224
/// records; its TF (the default, opacity ≥ 0.1) culls none of them.
pub const COMPACTION_EDGE_MESH: &str = "builtin:jittered:25";
pub const COMPACTION_EDGE_TETS: usize =
    (crate::gpu::layout::SCAN_GROUP * crate::gpu::layout::SCAN_GROUP - 32) as usize;

/// A view of a mesh case: how the camera is placed relative to the mesh's bounds.
#[derive(Clone, Copy, Debug)]
pub enum View {
    /// `Camera::fit` (azimuth 30°, elevation 20°) at a zoom, size and projection.
    Fit {
        zoom: f64,
        width: u32,
        height: u32,
        perspective: bool,
    },
    /// VTK's and ParaView's default camera: perspective (30°), the eye on the +z axis
    /// through the bounds' centre, looking along −z. On a lattice with a vertex plane
    /// through the centre, those vertices share the eye's x or y exactly (offsets from
    /// the eye with a zero component: `scaled_length`'s scale must not come from it).
    Front { width: u32, height: u32 },
    /// Perspective with the eye inside the bounding box, at `at` (fractions of the box,
    /// 0.5 = centre), looking towards the box's centre from there (or along −z at the
    /// centre), 60° field of view.
    Inside {
        at: [f64; 3],
        width: u32,
        height: u32,
    },
    /// Orthographic along −z (azimuth and elevation 0), fitted: the centroid keys'
    /// products with the view direction's zero components and its one of ±2³⁰ are
    /// exact integers whose low words are zero on a dyadic lattice ([`KEYS_MESH`]).
    Axis { width: u32, height: u32 },
}

/// The mesh of the centroid keys' case (`ptkit check`'s corpus): a dyadic
/// lattice, whose tets share centroid depths by the layer (equal keys, so that a key
/// off by one reorders them), seen along −z ([`View::Axis`]). Its centre vertex is
/// moved 1.5·2⁻³⁶ along z (`KEYS_NUDGE`): 1.5·2⁻³⁷ in the mesh frame, whose quantised
/// value floor(z·2^k) is zero through the `quantise` branch for a shift of −32 and
/// below (k = 28 for a frame coordinate of at most 0.5).
pub const KEYS_MESH: &str = "builtin:marschner-lobb:5";
pub const KEYS_NUDGE: f32 = 1.5 / (1u64 << 36) as f32;

/// The mesh the default corpus sees from inside: every tet across the eye plane
/// (`CLASS_STRADDLE`) draws the whole viewport, so the straddlers' fragments grow with
/// the plane's cross-section of the mesh. On the 17³ lattice (~2,000 straddlers) that
/// view took 49 s of a 90 s warm check on lavapipe; the 9³ lattice has a quarter of them.
pub const EYE_INSIDE_MESH: &str = "builtin:jittered:9";

/// The eye inside the mesh, off its centre (the view that found pass 1 dropping every
/// tet across the eye plane). 192×128: the straddlers' viewport quad scaled by
/// 1 − 2⁻⁷ loses pixel centres only above 128 px.
pub fn eye_inside() -> View {
    eye_inside_sized(192, 128)
}

/// [`eye_inside`] at another image size (the sample and quick corpora's small mesh).
pub fn eye_inside_sized(width: u32, height: u32) -> View {
    View::Inside {
        at: [0.42, 0.55, 0.61],
        width,
        height,
    }
}

impl View {
    pub fn label(&self) -> String {
        match *self {
            View::Fit {
                zoom,
                width,
                height,
                perspective,
            } => format!(
                "{} zoom {zoom} {width}x{height}",
                if perspective { "persp" } else { "ortho" }
            ),
            View::Front { width, height } => format!("persp front {width}x{height}"),
            View::Inside { width, height, .. } => format!("persp eye-inside {width}x{height}"),
            View::Axis { width, height } => format!("ortho along -z {width}x{height}"),
        }
    }

    pub fn camera(&self, bounds: ([f64; 3], [f64; 3])) -> Camera {
        match *self {
            View::Fit {
                zoom,
                width,
                height,
                perspective,
            } => Camera::fit(bounds, 30.0, 20.0, zoom, width, height, perspective),
            View::Front { width, height } => {
                Camera::fit(bounds, 0.0, 0.0, 1.0, width, height, true)
            }
            View::Axis { width, height } => {
                Camera::fit(bounds, 0.0, 0.0, 1.0, width, height, false)
            }
            View::Inside { at, width, height } => {
                let (lo, hi) = bounds;
                let eye: [f64; 3] = std::array::from_fn(|k| lo[k] + at[k] * (hi[k] - lo[k]));
                let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
                let mut target = centre;
                if (0..3).all(|k| (eye[k] - centre[k]).abs() < 1e-9 * (hi[k] - lo[k]).max(1e-300)) {
                    target[2] -= 1.0;
                }
                Camera::look_at(
                    eye,
                    target,
                    [0.0, 1.0, 0.0],
                    width,
                    height,
                    Projection::Perspective { fov_y_deg: 60.0 },
                )
            }
        }
    }
}

/// The views the default corpus adds for its smaller mesh: perspective from outside and
/// close; zoomed in (tets many pixels wide); non-square. The eye inside the mesh
/// ([`eye_inside`]) goes with a coarser lattice ([`EYE_INSIDE_MESH`]).
pub fn mesh_views() -> Vec<View> {
    let fit = |zoom, width, height, perspective| View::Fit {
        zoom,
        width,
        height,
        perspective,
    };
    vec![
        fit(1.0, 256, 256, true),
        // Zoom 4 puts the eye just outside the bounding sphere (`Camera::fit` clamps it).
        fit(4.0, 256, 256, true),
        fit(6.0, 256, 256, false),
        fit(1.0, 320, 180, false),
        fit(1.0, 180, 320, true),
        // Zoomed in far enough that the fans along the image's edges are clipped with
        // their thick vertices outside it (`viewport_edge_cases`).
        fit(16.0, 128, 128, false),
    ]
}
