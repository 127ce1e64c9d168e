//! Bad input: an error naming the file and the line / byte / element, never a panic,
//! never partial output.

use ptkit::io::{read_mesh, write_mesh, ReadOptions};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ptkit-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Writes `bytes` as `name`, reads it, and returns the error text (failing if it read).
fn err_of(name: &str, bytes: &[u8]) -> String {
    let p = tmp(name);
    std::fs::write(&p, bytes).unwrap();
    match read_mesh(p.to_str().unwrap(), &ReadOptions::default()) {
        Ok(_) => panic!("{name}: bad input was accepted"),
        Err(e) => {
            let s = format!("{e:#}");
            assert!(
                s.contains(p.to_str().unwrap()),
                "{name}: error does not name the file: {s}"
            );
            s
        }
    }
}

const TET_OFF: &str = "4 1\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n0 1 2 3\n";

#[test]
fn off_errors_name_line_and_element() {
    let e = err_of("trunc.off", &TET_OFF.as_bytes()[..TET_OFF.len() - 3]);
    assert!(
        e.contains(":6:") && e.contains("unexpected end of file"),
        "{e}"
    );
    let e = err_of(
        "nan.off",
        TET_OFF.replace("1 0 0 1", "1 NaN 0 1").as_bytes(),
    );
    assert!(e.contains(":3:") && e.contains("vertex 1"), "{e}");
    let e = err_of(
        "inf.off",
        TET_OFF.replace("0 0 1 3", "0 0 1 inf").as_bytes(),
    );
    assert!(e.contains(":5:") && e.contains("vertex 3"), "{e}");
    let e = err_of(
        "range.off",
        TET_OFF.replace("0 1 2 3\n", "0 1 2 4\n").as_bytes(),
    );
    assert!(
        e.contains(":6:") && e.contains("tet 0") && e.contains("out of range"),
        "{e}"
    );
    let e = err_of("neg.off", b"-4 1\n");
    assert!(e.contains(":1:") && e.contains("negative"), "{e}");
    let e = err_of("huge.off", b"99999999999999999999 1\n");
    assert!(e.contains(":1:"), "{e}");
    let e = err_of("big.off", b"4000000000 1\n");
    assert!(e.contains("too large"), "{e}");
    let e = err_of("word.off", TET_OFF.replace("4 1", "4 one").as_bytes());
    assert!(e.contains("`one`"), "{e}");
    let e = err_of("extra.off", format!("{TET_OFF}7\n").as_bytes());
    assert!(e.contains("unexpected data"), "{e}");
}

fn good_vtk() -> String {
    "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\nPOINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n0 1 2 3\n".into()
}

#[test]
fn legacy_vtk_errors() {
    assert!(read_mesh(
        {
            let p = tmp("ok.vtk");
            std::fs::write(&p, good_vtk()).unwrap();
            p
        }
        .to_str()
        .unwrap(),
        &ReadOptions::default()
    )
    .is_ok());
    let e = err_of("magic.vtk", b"# not vtk\n");
    assert!(e.contains("byte 0"), "{e}");
    let e = err_of("trunc.vtk", &good_vtk().as_bytes()[..good_vtk().len() - 6]);
    assert!(
        e.contains("unexpected end of file") && e.contains(":14:"),
        "{e}"
    );
    let e = err_of(
        "nan.vtk",
        good_vtk()
            .replace("0 0 0 1 0 0", "0 0 0 nan 0 0")
            .as_bytes(),
    );
    assert!(e.contains("point 1") && e.contains("non-finite"), "{e}");
    let e = err_of(
        "range.vtk",
        good_vtk().replace("4 0 1 2 3", "4 0 1 2 9").as_bytes(),
    );
    assert!(e.contains("cell 0") && e.contains("out of range"), "{e}");
    let e = err_of(
        "neg.vtk",
        good_vtk().replace("POINTS 4", "POINTS -4").as_bytes(),
    );
    assert!(e.contains(":5:") && e.contains("negative"), "{e}");
    let e = err_of(
        "over.vtk",
        good_vtk()
            .replace("POINTS 4", "POINTS 18446744073709551615")
            .as_bytes(),
    );
    assert!(e.contains(":5:"), "{e}");
    let e = err_of(
        "size.vtk",
        good_vtk().replace("CELLS 1 5", "CELLS 1 6").as_bytes(),
    );
    assert!(e.contains(":7:") || e.contains(":9:"), "{e}");
    let e = err_of(
        "type.vtk",
        good_vtk()
            .replace("CELL_TYPES 1\n10", "CELL_TYPES 1\n99")
            .as_bytes(),
    );
    assert!(e.contains("cell 0") && e.contains("99"), "{e}");
    let e = err_of(
        "nanscalar.vtk",
        good_vtk()
            .replace("default\n0 1 2 3", "default\n0 1 inf 3")
            .as_bytes(),
    );
    assert!(e.contains("vertex 2") && e.contains("not finite"), "{e}");
    // Binary section cut short: the byte offset is named.
    let mut b =
        b"# vtk DataFile Version 4.2\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
            .to_vec();
    b.extend([0u8; 20]);
    let e = err_of("trunc-bin.vtk", &b);
    assert!(e.contains("byte 77") && e.contains("truncated"), "{e}");
}

fn good_vtu() -> String {
    r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">
<UnstructuredGrid><Piece NumberOfPoints="4" NumberOfCells="1">
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points>
<Cells><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">4</DataArray>
<DataArray type="UInt8" Name="types" format="ascii">10</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>
"#
    .into()
}

#[test]
fn vtu_errors() {
    let p = tmp("ok.vtu");
    std::fs::write(&p, good_vtu()).unwrap();
    assert!(read_mesh(p.to_str().unwrap(), &ReadOptions::default()).is_ok());
    let e = err_of("magic.vtu", b"<html></html>");
    assert!(e.contains("VTKFile"), "{e}");
    let e = err_of("trunc.vtu", &good_vtu().as_bytes()[..300]);
    assert!(e.contains(":"), "{e}");
    let e = err_of(
        "nan.vtu",
        good_vtu()
            .replace("0 0 0 1 0 0", "0 0 0 NaN 0 0")
            .as_bytes(),
    );
    assert!(e.contains("point 1"), "{e}");
    let e = err_of(
        "range.vtu",
        good_vtu().replace(">0 1 2 3<", ">0 1 2 7<").as_bytes(),
    );
    assert!(e.contains("cell 0") && e.contains("out of range"), "{e}");
    let e = err_of(
        "neg.vtu",
        good_vtu()
            .replace("NumberOfPoints=\"4\"", "NumberOfPoints=\"-4\"")
            .as_bytes(),
    );
    assert!(e.contains(":2:") && e.contains("negative"), "{e}");
    let e = err_of(
        "over.vtu",
        good_vtu()
            .replace(
                "NumberOfPoints=\"4\"",
                "NumberOfPoints=\"6148914691236517206\"",
            )
            .as_bytes(),
    );
    assert!(e.contains("overflows") || e.contains("larger than"), "{e}");
    let e = err_of(
        "count.vtu",
        good_vtu()
            .replace(">4</DataArray>", ">5</DataArray>")
            .as_bytes(),
    );
    assert!(e.contains("connectivity") && e.contains(":4:"), "{e}");
    // A binary header claiming more bytes than there are.
    let bad = good_vtu().replace(
        r#"format="ascii">0 0 0 1 0 0 0 1 0 0 0 1<"#,
        r#"format="binary">/////w==AAAAAA==<"#,
    );
    let e = err_of("hdr.vtu", bad.as_bytes());
    assert!(e.contains(":3:") && e.contains("truncated"), "{e}");
    // Appended offset past the end.
    let bad = good_vtu()
        .replace(
            r#"format="ascii">0 0 0 1 0 0 0 1 0 0 0 1</DataArray>"#,
            r#"format="appended" offset="999"/>"#,
        )
        .replace(
            "</VTKFile>",
            "<AppendedData encoding=\"raw\">_AAAA</AppendedData></VTKFile>",
        );
    let e = err_of("off.vtu", bad.as_bytes());
    assert!(e.contains("offset 999"), "{e}");
}

#[test]
fn plot3d_errors() {
    let dims = |n: [i32; 3]| n.iter().flat_map(|x| x.to_be_bytes()).collect::<Vec<u8>>();
    let e = err_of("shortxyz.bin", &[0, 0, 0]);
    assert!(e.contains("byte 3") && e.contains("truncated"), "{e}");
    let e = err_of("negxyz.bin", &dims([-2, 2, 2]));
    assert!(e.contains("byte 0"), "{e}");
    let e = err_of("sizexyz.bin", &dims([2, 2, 2]));
    assert!(e.contains("needs 108"), "{e}");
    let e = err_of("overxyz.bin", &dims([i32::MAX, i32::MAX, i32::MAX]));
    assert!(e.contains("overflow"), "{e}");
    // A correct grid with a missing Q file.
    let mut g = dims([2, 2, 2]);
    for c in 0..3 {
        for p in 0..8 {
            g.extend((((p >> c) & 1) as f32).to_be_bytes());
        }
    }
    let e = err_of("lonexyz.bin", &g);
    assert!(e.contains("lonexyz.bin") && e.contains("loneq.bin"), "{e}");
    // NaN coordinate: byte offset of point 5's x.
    let mut nan = g.clone();
    nan[12 + 20..12 + 24].copy_from_slice(&f32::NAN.to_be_bytes());
    let e = err_of("nanxyz.bin", &nan);
    assert!(e.contains("byte 32") && e.contains("point 5"), "{e}");
}

#[test]
fn failed_write_leaves_no_file() {
    let m = read_mesh("builtin:tet", &ReadOptions::default())
        .unwrap()
        .mesh;
    let p = tmp("out.ply");
    assert!(write_mesh(&p, &m, "s").is_err());
    assert!(!p.exists());
    let q = tmp("no-such-dir/out.vtu");
    assert!(write_mesh(&q, &m, "s").is_err());
    assert!(!q.exists());
}

#[test]
fn unknown_specs_are_explained() {
    for s in [
        "builtin:nope",
        "builtin:marschner-lobb:1",
        "builtin:marschner-lobb:x",
        "nasa:fuel",
        "mesh.ply",
    ] {
        let e = format!("{:#}", read_mesh(s, &ReadOptions::default()).unwrap_err());
        assert!(
            e.contains(s.split(':').next_back().unwrap()) || e.contains(s),
            "{s}: {e}"
        );
    }
}

/// Every prefix and many single-byte corruptions of small valid files give an error
/// or a mesh, never a panic.
#[test]
fn truncations_and_corruptions_never_panic() {
    let m = read_mesh("builtin:jittered:3", &ReadOptions::default())
        .unwrap()
        .mesh;
    for ext in ["off", "vtk", "vtu"] {
        let p = tmp(&format!("src.{ext}"));
        write_mesh(&p, &m, "s").unwrap();
        let good = std::fs::read(&p).unwrap();
        let q = tmp(&format!("cut.{ext}"));
        let step = (good.len() / 300).max(1);
        for cut in (0..good.len()).step_by(step) {
            std::fs::write(&q, &good[..cut]).unwrap();
            let r = read_mesh(q.to_str().unwrap(), &ReadOptions::default());
            if let Err(e) = r {
                assert!(format!("{e:#}").contains("cut."), "{ext} cut {cut}: {e:#}");
            }
        }
        for at in (0..good.len()).step_by(step) {
            for byte in [b'<', b'9', 0xff, b'-', b'\n'] {
                let mut bad = good.clone();
                bad[at] = byte;
                std::fs::write(&q, &bad).unwrap();
                let _ = read_mesh(q.to_str().unwrap(), &ReadOptions::default());
            }
        }
    }
}
