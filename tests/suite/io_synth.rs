//! Built-in meshes: closed-form counts, volumes and values; conforming splits.

use ptkit::io::face_counts;
use ptkit::io::synth::marschner_lobb;
use ptkit::io::{read_mesh, HexSplit, ReadOptions};

fn six() -> ReadOptions {
    ReadOptions {
        split: HexSplit::Six,
        ..Default::default()
    }
}

#[test]
fn marschner_lobb_grid_counts_volume_and_faces() {
    for (opts, per) in [(ReadOptions::default(), 5), (six(), 6)] {
        let m = read_mesh("builtin:marschner-lobb", &opts).unwrap();
        assert_eq!(m.mesh.num_vertices(), 41 * 41 * 41);
        assert_eq!(m.mesh.num_tets(), 40 * 40 * 40 * per);
        assert_eq!(m.report, Default::default());
        let vol: f64 = (0..m.mesh.num_tets())
            .map(|t| m.mesh.signed_volume(t))
            .sum();
        approx::assert_abs_diff_eq!(vol, 8.0, epsilon = 1e-9);
        // Conforming: the only unshared faces are the cube's 6·40²·2 boundary triangles.
        let (b, _, n) = face_counts(&m.mesh.tets);
        assert_eq!((b, n), (6 * 40 * 40 * 2, 0));
        assert_eq!(m.mesh.bounds(), ([-1.0; 3], [1.0; 3]));
    }
    let m = read_mesh("builtin:marschner-lobb:9", &ReadOptions::default()).unwrap();
    assert_eq!(m.mesh.num_vertices(), 729);
    // Vertex (i,j,k) holds ρ at its lattice point.
    let h = 2.0 / 8.0;
    let v = 3 + 9 * (5 + 9 * 7);
    let expect = marschner_lobb(-1.0 + 3.0 * h, -1.0 + 5.0 * h, -1.0 + 7.0 * h) as f32;
    assert_eq!(m.mesh.scalars[v], expect);
}

#[test]
fn marschner_lobb_closed_form_values() {
    // Axis r = 0: ρ_r = cos(2π·6·1) = 1, so ρ = (1 − sin(πz/2) + 0.5) / 2.5.
    approx::assert_abs_diff_eq!(marschner_lobb(0.0, 0.0, 0.0), 0.6, epsilon = 1e-15);
    approx::assert_abs_diff_eq!(marschner_lobb(0.0, 0.0, 1.0), 0.2, epsilon = 1e-15);
    approx::assert_abs_diff_eq!(marschner_lobb(0.0, 0.0, -1.0), 1.0, epsilon = 1e-15);
    // r = 1: ρ_r = cos(0) = 1 as well.
    approx::assert_abs_diff_eq!(marschner_lobb(1.0, 0.0, 0.0), 0.6, epsilon = 1e-15);
}

#[test]
fn jittered_mesh_is_irregular_positive_and_conforming() {
    for opts in [ReadOptions::default(), six()] {
        let m = read_mesh("builtin:jittered:9", &opts).unwrap();
        assert_eq!(m.report, Default::default());
        assert!((0..m.mesh.num_tets()).all(|t| m.mesh.signed_volume(t) > 0.0));
        let vol: f64 = (0..m.mesh.num_tets())
            .map(|t| m.mesh.signed_volume(t))
            .sum();
        approx::assert_abs_diff_eq!(vol, 8.0, epsilon = 1e-5);
        let (b, _, n) = face_counts(&m.mesh.tets);
        assert_eq!((b, n), (6 * 8 * 8 * 2, 0));
        // Interior vertices moved, boundary ones not.
        let regular = read_mesh("builtin:marschner-lobb:9", &opts).unwrap();
        let centre = 4 + 9 * (4 + 9 * 4);
        assert_ne!(m.mesh.positions[centre], regular.mesh.positions[centre]);
        assert_eq!(m.mesh.positions[0], regular.mesh.positions[0]);
        // Deterministic.
        assert_eq!(read_mesh("builtin:jittered:9", &opts).unwrap().mesh, m.mesh);
    }
    assert!(read_mesh("builtin:jittered", &ReadOptions::default()).is_ok());
}

#[test]
fn single_tet() {
    let m = read_mesh("builtin:tet", &ReadOptions::default()).unwrap();
    assert_eq!((m.mesh.num_vertices(), m.mesh.num_tets()), (4, 1));
    assert_eq!(m.mesh.signed_volume(0), 1.0 / 6.0);
    assert_eq!(face_counts(&m.mesh.tets), (4, 0, 0));
}

/// A 3×3×3-cell hex grid written as VTK hexahedra with shuffled point numbering:
/// the minimum-index rule must still give conforming faces (only the 6·9·2 boundary
/// triangles unshared) and fill the cube.
#[test]
fn shuffled_hex_grid_splits_conformingly() {
    let n = 4usize;
    let mut perm: Vec<usize> = (0..n * n * n).collect();
    // A fixed scramble (multiplicative step coprime to 64).
    perm.sort_by_key(|&i| (i * 37 + 11) % 64);
    let id =
        |i: usize, j: usize, k: usize| perm.iter().position(|&p| p == i + n * (j + n * k)).unwrap();
    let mut pts = vec![String::new(); n * n * n];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                pts[id(i, j, k)] = format!("{i} {j} {k}");
            }
        }
    }
    let mut conn = Vec::new();
    for k in 0..n - 1 {
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let c = [
                    (0, 0, 0),
                    (1, 0, 0),
                    (1, 1, 0),
                    (0, 1, 0),
                    (0, 0, 1),
                    (1, 0, 1),
                    (1, 1, 1),
                    (0, 1, 1),
                ];
                conn.push(
                    c.map(|(a, b, d)| id(i + a, j + b, k + d).to_string())
                        .join(" "),
                );
            }
        }
    }
    let nc = conn.len();
    let vtk = format!(
        "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS {} float\n{}\nCELLS {nc} {}\n{}\nCELL_TYPES {nc}\n{}\n",
        pts.len(),
        pts.join("\n"),
        nc * 9,
        conn.iter().map(|c| format!("8 {c}")).collect::<Vec<_>>().join("\n"),
        vec!["12"; nc].join("\n")
    );
    let p = std::env::temp_dir().join(format!("ptkit-shuffled-{}.vtk", std::process::id()));
    std::fs::write(&p, vtk).unwrap();
    let m = read_mesh(p.to_str().unwrap(), &ReadOptions::default()).unwrap();
    assert_eq!(m.mesh.num_tets(), 27 * 6);
    assert!((0..m.mesh.num_tets()).all(|t| m.mesh.signed_volume(t) > 0.0));
    let vol: f64 = (0..m.mesh.num_tets())
        .map(|t| m.mesh.signed_volume(t))
        .sum();
    approx::assert_abs_diff_eq!(vol, 27.0, epsilon = 1e-12);
    let (b, _, nm) = face_counts(&m.mesh.tets);
    assert_eq!((b, nm), (6 * 9 * 2, 0));
}
