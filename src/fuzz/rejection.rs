//! NaN and Inf must be rejected at input: by [`TetMesh::new`] and by every reader.
//!
//! A `NonFinite` case's tet is written as a one-tet file of each format (OFF, legacy
//! VTK ASCII, VTU ASCII, PLOT3D XYZ+Q on a 2×2×2 grid) with the bad value spelled as
//! Rust prints it (`NaN`, `inf`, `-inf`) and, for ±Inf, also as a decimal that
//! overflows f32 (`1e39`). Each must be an error; the same file with the bad value
//! replaced by 0 must read, so a rejection is never vacuous.

use super::families::Case;
use crate::io::{read_mesh_bytes, read_plot3d_bytes, MeshFormat, ReadOptions};
use ptkit_reference::TetMesh;

fn spellings(x: f32) -> Vec<String> {
    if x.is_nan() {
        vec!["NaN".into(), "nan".into()]
    } else if x.is_finite() {
        vec![format!("{x:?}")]
    } else if x > 0.0 {
        vec!["inf".into(), "1e39".into()]
    } else {
        vec!["-inf".into(), "-1e39".into()]
    }
}

fn off_text(p: &[[String; 3]; 4], s: &[String; 4]) -> String {
    let mut t = String::from("4 1\n");
    for i in 0..4 {
        t += &format!("{} {} {} {}\n", p[i][0], p[i][1], p[i][2], s[i]);
    }
    t + "0 1 2 3\n"
}

fn vtk_text(p: &[[String; 3]; 4], s: &[String; 4]) -> String {
    let mut t = String::from(
        "# vtk DataFile Version 3.0\nfuzz\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n",
    );
    for v in p {
        t += &format!("{} {} {}\n", v[0], v[1], v[2]);
    }
    t += "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\nPOINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n";
    t + &format!("{} {} {} {}\n", s[0], s[1], s[2], s[3])
}

fn vtu_text(p: &[[String; 3]; 4], s: &[String; 4]) -> String {
    let pts: Vec<String> = p.iter().map(|v| v.join(" ")).collect();
    format!(
        r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
<UnstructuredGrid><Piece NumberOfPoints="4" NumberOfCells="1">
<PointData Scalars="s"><DataArray type="Float32" Name="s" format="ascii">{}</DataArray></PointData>
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">{}</DataArray></Points>
<Cells><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">4</DataArray>
<DataArray type="UInt8" Name="types" format="ascii">10</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>
"#,
        s.join(" "),
        pts.join(" ")
    )
}

/// PLOT3D XYZ and Q files of the unit 2×2×2 grid, point `v` carrying `bad` in
/// coordinate `coord` (0..3) or, for `coord == 3`, in the density.
pub fn plot3d_files(v: usize, coord: usize, bad: f32) -> (Vec<u8>, Vec<u8>) {
    let n = 8;
    let mut xyz: Vec<u8> = [2i32, 2, 2].iter().flat_map(|d| d.to_be_bytes()).collect();
    for c in 0..3 {
        for p in 0..n {
            let mut x = ((p >> c) & 1) as f32;
            if p == v && c == coord {
                x = bad;
            }
            xyz.extend_from_slice(&x.to_be_bytes());
        }
    }
    let mut q: Vec<u8> = [2i32, 2, 2].iter().flat_map(|d| d.to_be_bytes()).collect();
    // mach, alpha, reynolds, time.
    for x in [0.5f32, 0.0, 1.0, 0.0] {
        q.extend_from_slice(&x.to_be_bytes());
    }
    for c in 0..5 {
        for p in 0..n {
            let mut x = 1.0 + p as f32 + c as f32;
            if c == 0 && p == v && coord == 3 {
                x = bad;
            }
            q.extend_from_slice(&x.to_be_bytes());
        }
    }
    (xyz, q)
}

/// Where the case's non-finite value sits: (vertex, component 0..3 = x, y, z, scalar).
fn bad_slot(case: &Case) -> Option<(usize, usize, f32)> {
    for v in 0..4 {
        for c in 0..3 {
            if !case.positions[v][c].is_finite() {
                return Some((v, c, case.positions[v][c]));
            }
        }
        if !case.scalars[v].is_finite() {
            return Some((v, 3, case.scalars[v]));
        }
    }
    None
}

/// `None` when every input path rejects the case's NaN/Inf (and accepts its repaired
/// twin); otherwise the first failure.
pub fn check_rejected(case: &Case) -> Option<String> {
    let Some((v, comp, bad)) = bad_slot(case) else {
        return Some("rejection: NonFinite case without a non-finite value".into());
    };
    if TetMesh::new(
        case.positions.to_vec(),
        case.scalars.to_vec(),
        vec![[0, 1, 2, 3]],
    )
    .is_ok()
    {
        return Some(format!(
            "rejection: TetMesh::new accepted {bad} at vertex {v}"
        ));
    }
    let opts = ReadOptions::default();
    for spelling in spellings(bad).into_iter().chain(["0".to_string()]) {
        let repaired = spelling == "0";
        let p: [[String; 3]; 4] = std::array::from_fn(|i| {
            std::array::from_fn(|c| {
                if i == v && c == comp {
                    spelling.clone()
                } else {
                    format!(
                        "{:?}",
                        if case.positions[i][c].is_finite() {
                            case.positions[i][c]
                        } else {
                            0.0
                        }
                    )
                }
            })
        });
        let s: [String; 4] = std::array::from_fn(|i| {
            if i == v && comp == 3 {
                spelling.clone()
            } else {
                format!(
                    "{:?}",
                    if case.scalars[i].is_finite() {
                        case.scalars[i]
                    } else {
                        0.0
                    }
                )
            }
        });
        let files = [
            ("fuzz.off", off_text(&p, &s), MeshFormat::Off),
            ("fuzz.vtk", vtk_text(&p, &s), MeshFormat::VtkLegacy),
            ("fuzz.vtu", vtu_text(&p, &s), MeshFormat::Vtu),
        ];
        for (name, text, format) in files {
            let r =
                super::outcome::guarded(|| read_mesh_bytes(name, text.as_bytes(), format, &opts));
            match (r, repaired) {
                (Err(m), _) => return Some(format!("panic: {name} reader on `{spelling}`: {m}")),
                (Ok(Ok(_)), false) => {
                    return Some(format!(
                    "rejection: {name} reader accepted `{spelling}` at vertex {v} component {comp}"
                ))
                }
                (Ok(Err(e)), true) => {
                    return Some(format!(
                        "rejection: {name} reader rejected the repaired file: {e:#}"
                    ))
                }
                _ => {}
            }
        }
    }
    let bad_value = if bad.is_nan() { f32::NAN } else { bad };
    for (value, repaired) in [(bad_value, false), (0.5, true)] {
        let (xyz, q) = plot3d_files(v.min(7), comp, value);
        let r = super::outcome::guarded(|| read_plot3d_bytes("fuzzxyz.bin", &xyz, &q, &opts));
        match (r, repaired) {
            (Err(m), _) => return Some(format!("panic: PLOT3D reader: {m}")),
            (Ok(Ok(_)), false) => {
                return Some(format!("rejection: PLOT3D reader accepted {value}"))
            }
            (Ok(Err(e)), true) => {
                return Some(format!(
                    "rejection: PLOT3D reader rejected the repaired grid: {e:#}"
                ))
            }
            _ => {}
        }
    }
    None
}
