//! Single tets built to land in rows of the classification table: every valid row in
//! four poses, class-2 tets whose thick ray is shorter than f32 can order, and tets on
//! either side of pass 1's class 1 / class 2 decision.

use super::tet::{single_tet, tet_camera, tet_case, tet_scalars, witness_screen, world};
use super::Case;
use crate::reference::TetMesh;
use crate::table::table_rows;
use glam::DVec2;
use rand::{Rng, SeedableRng};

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
