//! The real data sets of `../shared/datasets`: exact counts, positive volumes.

use ptkit::io::{read_mesh, CellDataMode, HexSplit, ReadOptions};
use std::path::PathBuf;

fn datasets_dir() -> Option<PathBuf> {
    match ptkit::io::datasets_dir() {
        Some(d) => Some(d),
        None if std::env::var("PTKIT_REQUIRE_DATASETS").as_deref() == Ok("1") => {
            panic!("PTKIT_REQUIRE_DATASETS=1 but the data sets are not found (set PTKIT_DATASETS)")
        }
        None => {
            eprintln!("\n*** SKIPPED: data sets not found (set PTKIT_DATASETS) ***\n");
            None
        }
    }
}

fn opts(scalar: Option<&str>, split: HexSplit) -> ReadOptions {
    ReadOptions {
        scalar: scalar.map(String::from),
        split,
        cell_data: CellDataMode::Average,
    }
}

fn all_positive(m: &ptkit::TetMesh) -> bool {
    (0..m.num_tets()).all(|t| m.signed_volume(t) > 0.0)
}

#[test]
fn nasa_sets_have_the_literature_counts() {
    if datasets_dir().is_none() {
        return;
    }
    for (spec, nv, nt, scalar) in [
        ("nasa:bluntfin", 40_960, 187_395, "density"),
        ("nasa:comb", 47_025, 215_040, "density"),
        ("nasa:post", 109_744, 513_375, "energy"),
    ] {
        let m = read_mesh(spec, &ReadOptions::default()).unwrap();
        assert_eq!(m.mesh.num_vertices(), nv, "{spec}");
        assert_eq!(m.mesh.num_tets(), nt, "{spec}");
        assert_eq!(m.scalar_name, scalar, "{spec}");
        assert_eq!(m.report.reoriented, 0, "{spec}");
        // The blunt-fin grid has 39 collapsed edges: points (i,0,0) and (i,1,0)
        // coincide for i = 1..39 (checked in `bluntfin_collapsed_edges`). Every hex
        // edge lies in one tet of the 5-split, so cell i (i = 0..38, j = k = 0) loses
        // one tet per collapsed edge: 1 + 38·2 = 77 zero-volume tets, all others positive.
        let zeros = if spec == "nasa:bluntfin" { 77 } else { 0 };
        assert_eq!(m.report.zero_volume, zeros, "{spec}");
        let positive = (0..nt).filter(|&t| m.mesh.signed_volume(t) > 0.0).count();
        assert_eq!(positive, nt - zeros, "{spec}");
        // Six-tet split: 6 per hex.
        let six = read_mesh(spec, &opts(None, HexSplit::Six)).unwrap();
        assert_eq!(six.mesh.num_tets(), nt / 5 * 6, "{spec}");
        assert_eq!(six.report.reoriented, 0, "{spec}");
        if zeros == 0 {
            assert!(all_positive(&six.mesh), "{spec}");
        }
    }
}

#[test]
fn comb_matches_the_readme_ranges() {
    if datasets_dir().is_none() {
        return;
    }
    let m = read_mesh("nasa:comb", &ReadOptions::default()).unwrap();
    let (lo, hi) = m.mesh.scalar_range();
    assert!(
        (lo - 0.197813).abs() < 1e-6 && (hi - 0.710419).abs() < 1e-6,
        "{lo} {hi}"
    );
    let (b0, b1) = m.mesh.bounds();
    assert_eq!(b0[0], 0.0);
    approx::assert_abs_diff_eq!(b1[0], 16.51, epsilon = 1e-5);
    let vol: f64 = (0..m.mesh.num_tets())
        .map(|t| m.mesh.signed_volume(t))
        .sum();
    approx::assert_abs_diff_eq!(vol, 1061.70, epsilon = 0.01);
    let v = read_mesh(
        "nasa:comb",
        &opts(Some("velocity-magnitude"), HexSplit::Five),
    )
    .unwrap();
    let (lo, hi) = v.mesh.scalar_range();
    assert!(lo.abs() < 1e-6 && (hi - 1528.94).abs() < 0.01, "{lo} {hi}");
    let e = read_mesh(
        "nasa:comb",
        &opts(Some("momentum-magnitude"), HexSplit::Five),
    )
    .unwrap();
    approx::assert_abs_diff_eq!(e.mesh.scalar_range().1, 446.74, epsilon = 0.01);
    assert!(read_mesh("nasa:comb", &opts(Some("pressure"), HexSplit::Five)).is_err());
}

#[test]
fn bluntfin_and_post_ranges() {
    if datasets_dir().is_none() {
        return;
    }
    let b = read_mesh("nasa:bluntfin", &ReadOptions::default()).unwrap();
    let (lo, hi) = b.mesh.scalar_range();
    assert!(
        (lo - 0.1926).abs() < 1e-4 && (hi - 4.9775).abs() < 1e-4,
        "{lo} {hi}"
    );
    assert!(
        b.notes.iter().any(|n| n.contains("484 trailing bytes")),
        "{:?}",
        b.notes
    );
    let e = read_mesh("nasa:bluntfin", &opts(Some("energy"), HexSplit::Five)).unwrap();
    let (lo, hi) = e.mesh.scalar_range();
    assert!(
        (lo - 0.769).abs() < 1e-3 && (hi - 25.16).abs() < 1e-2,
        "{lo} {hi}"
    );
    let p = read_mesh("nasa:post", &ReadOptions::default()).unwrap();
    let (lo, hi) = p.mesh.scalar_range();
    assert!(
        (lo + 0.54).abs() < 0.01 && (hi - 4.40).abs() < 0.01,
        "{lo} {hi}"
    );
    assert!(
        p.notes.iter().any(|n| n.starts_with("IBLANK read")),
        "{:?}",
        p.notes
    );
    let d = read_mesh("nasa:post", &opts(Some("density"), HexSplit::Five)).unwrap();
    assert_eq!(d.mesh.scalar_range(), (1.0, 1.0));
}

/// Counts checked against each file's own NumberOfPoints/NumberOfCells and the
/// README's per-type table: hex → 6 tets, pyramid → 2, quadratic tet → 1 (corners),
/// quadratic hex → 6, quadratic wedge → 3.
#[test]
fn unstructured_files_read_with_exact_counts() {
    let Some(dir) = datasets_dir() else { return };
    let u = dir.join("unstructured");
    let cases = [
        ("can.vtu", 6_724, 4_800 * 6, 4_800, "DISPL"),
        // Quadratic cells keep only their corner nodes; the distinct corner ids
        // (16,468 of 102,578 points; 3,537 of 12,717) were counted with a separate
        // Python zlib/base64 decoder.
        (
            "kiefer.vtu",
            16_468,
            56_786,
            56_786,
            "Equivalent (von-Mises) Stress (psi)",
        ),
        (
            "notch_disp.vtu",
            3_537,
            2_188 * 6 + 4 * 3,
            2_192,
            "Nodal Displacement",
        ),
        ("AngularSector.vtk", 10_141, 7_632 * 6 + 144 * 2, 7_776, ""),
    ];
    for (f, nv, nt, ncells, scalar) in cases {
        let m = read_mesh(u.join(f).to_str().unwrap(), &ReadOptions::default()).unwrap();
        assert_eq!(m.mesh.num_vertices(), nv, "{f}");
        assert_eq!(m.mesh.num_tets(), nt, "{f}");
        assert_eq!(m.source_cells, ncells, "{f}");
        assert_eq!(m.skipped_cells, 0, "{f}");
        if !scalar.is_empty() {
            assert_eq!(m.scalar_name, scalar, "{f}");
        }
        eprintln!(
            "{f}: {} vertices, {} tets, scalar `{}` {:?}, reoriented {}, zero {}",
            m.mesh.num_vertices(),
            nt,
            m.scalar_name,
            m.mesh.scalar_range(),
            m.report.reoriented,
            m.report.zero_volume
        );
    }
}

#[test]
fn bluntfin_collapsed_edges() {
    if datasets_dir().is_none() {
        return;
    }
    let m = read_mesh("nasa:bluntfin", &ReadOptions::default()).unwrap();
    let p = &m.mesh.positions;
    let id = |i: usize, j: usize, k: usize| i + 40 * (j + 32 * k);
    let collapsed: Vec<usize> = (0..40)
        .filter(|&i| p[id(i, 0, 0)] == p[id(i, 1, 0)])
        .collect();
    assert_eq!(collapsed, (1..40).collect::<Vec<_>>());
    let mut sorted = p.clone();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
    sorted.dedup();
    assert_eq!(sorted.len(), 40_960 - 39, "no other coincident points");
}

#[test]
fn kiefer_cell_data_per_cell_and_averaged() {
    let Some(dir) = datasets_dir() else { return };
    let f = dir.join("unstructured/kiefer.vtu");
    let per = ReadOptions {
        cell_data: CellDataMode::PerCell,
        ..Default::default()
    };
    let m = read_mesh(f.to_str().unwrap(), &per).unwrap();
    // One private copy of the 4 corners per cell.
    assert_eq!(m.mesh.num_vertices(), 56_786 * 4);
    assert_eq!(m.mesh.num_tets(), 56_786);
    for t in &m.mesh.tets {
        let s = t.map(|v| m.mesh.scalars[v as usize]);
        assert!(s.iter().all(|&x| x == s[0]));
    }
    // The README's RangeMin/RangeMax of the cell array.
    let (lo, hi) = m.mesh.scalar_range();
    assert_eq!(
        (lo as f32, hi as f32),
        (0.014034999534487724f64 as f32, 23.268999099731445f64 as f32)
    );
    // Averages lie inside the cell range.
    let a = read_mesh(f.to_str().unwrap(), &ReadOptions::default()).unwrap();
    let (alo, ahi) = a.mesh.scalar_range();
    assert!(alo >= lo && ahi <= hi && alo < ahi);
}
