//! Single tets at the limits of the pipeline's arithmetic: vertices far off the
//! screen, fans across the viewport's edge, the pre-integration table's last cell, the
//! viewport cull's margin, projections wider than 2⁶¹ px, and a TF domain below 0.

use super::tet::{
    tet_camera, tet_camera_perspective, tet_camera_sized, tet_case, tet_scalars, tet_tf, AXIS_TET,
};
use super::Case;
use crate::reference::{Camera, TetMesh, TfPoint, TransferFunction};

/// Tets with one corner far off the screen, whose fans the rasterizer must clip
/// (docs/tolerances.md "Vertices far off the screen"):
/// * perspective: [`eye_plane_cases`](super::eye_plane_cases)' front tet with the
///   plane's vertex moved to view depth 2⁻⁶ in front of the eye: that corner projects
///   3·10³ px off the viewport's centre. Closer to the plane (2⁻²⁰, 2⁻²⁸: 5·10⁷ and 1.3·10¹⁰ px) lavapipe still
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
///   apart (the tet's longest edge), projecting ⅛ px below a pixel centre inside the
///   triangle, with the pre-integration table sized by the tet itself
///   (`preint_l_max: None`, as for a mesh): that pixel looks up l = 0.994·l_max, the
///   table's last cell. The single-tet cases size their table by
///   [`TET_L_MAX`](super::TET_L_MAX), so no other case looks up l within 0.8 % of
///   l_max, and a clamp of l/l_max to 1 − 2⁻⁷ passed. Every projected vertex lies on
///   the 2⁻⁴ grid and the centre beyond 2⁻⁴ px of every edge, so a rasterizer at
///   Vulkan's minimum sub-pixel precision surely covers it, as one at 8 bits does (a
///   vertex a hair from the centre would snap onto it, and the tie rule would decide).
/// * `cull-margin-512px`: orthographic on a 512×64 image, a tet whose projection starts
///   1.5 px inside the right edge and runs 20 px beyond it. Pass 1's viewport cull keeps
///   a 1-px margin; on an image this wide a viewport 2⁻⁷ too small (4 px) culls the tet,
///   while on the 64-px single-tet image that is half a pixel, inside the margin.
pub fn limit_cases() -> Vec<Case> {
    let (s, tf) = tet_scalars(0, 0);
    let mut cases = Vec::new();
    // Vertices 0 and 1 project to (32.5, 32.625), ⅛ px below the centre (32.5, 32.5),
    // 20.9 px from the opposite edge: l = 0.994·l_max there. The triangle's corner
    // there is 69.6° wide, symmetric about the centre's direction, so the centre lies
    // 0.071 px from both its edges: beyond 2⁻⁴ px, the coverage band of a rasterizer at
    // Vulkan's minimum precision (class 4 gets no coverage rule). Vertices 2 and 3 lie
    // 29 to 29.5 units from the others (the longest edge stays 0–1).
    let longest = vec![
        [0.5, -0.625, 0.0],
        [0.5, -0.625, -30.0],
        [-14.0, 20.25, -15.0],
        [15.0, 20.25, -15.0],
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
