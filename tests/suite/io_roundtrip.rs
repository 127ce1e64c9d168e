//! Round trips through every writer keep every bit; every VTU encoding reads the same.

use base64::Engine;
use ptkit::io::{read_mesh, write_mesh, CellDataMode, HexSplit, ReadOptions};
use ptkit::TetMesh;
use std::io::Write;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ptkit-io-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn bits(m: &TetMesh) -> (Vec<[u32; 3]>, Vec<u32>, Vec<[u32; 4]>) {
    (
        m.positions.iter().map(|p| p.map(f32::to_bits)).collect(),
        m.scalars.iter().map(|s| s.to_bits()).collect(),
        m.tets.clone(),
    )
}

#[test]
fn off_vtk_vtu_round_trips_are_bit_exact() {
    // Jittered coordinates and awkward scalars (subnormal, negative zero, large).
    let mut src = read_mesh("builtin:jittered:6", &ReadOptions::default())
        .unwrap()
        .mesh;
    src.scalars[0] = 1.0e-40;
    src.scalars[1] = -0.0;
    src.scalars[2] = 3.402_823e38;
    src.scalars[3] = std::f32::consts::PI;
    for ext in ["off", "vtk", "vtu"] {
        let p = tmp(&format!("rt.{ext}"));
        write_mesh(&p, &src, "my scalar").unwrap();
        let back = read_mesh(p.to_str().unwrap(), &ReadOptions::default()).unwrap();
        assert_eq!(bits(&back.mesh), bits(&src), "{ext}");
        if ext != "off" {
            assert_eq!(back.scalar_name, "my scalar", "{ext}");
        }
        // And again from the written file: a fixed point.
        let p2 = tmp(&format!("rt2.{ext}"));
        write_mesh(&p2, &back.mesh, &back.scalar_name).unwrap();
        assert_eq!(
            std::fs::read(&p).unwrap(),
            std::fs::read(&p2).unwrap(),
            "{ext}"
        );
    }
}

/// One unit cube as a VTK hexahedron plus one tet on top (points 8) and a triangle
/// (skipped), point scalar = x + 2y + 4z, cell scalar = 10·cell.
struct Small {
    pts: Vec<f32>,
    conn: Vec<i64>,
    offs: Vec<i64>,
    types: Vec<u8>,
    ps: Vec<f32>,
    cs: Vec<f64>,
}

fn small() -> Small {
    let mut pts = Vec::new();
    for c in [
        [0, 0, 0],
        [1, 0, 0],
        [1, 1, 0],
        [0, 1, 0],
        [0, 0, 1],
        [1, 0, 1],
        [1, 1, 1],
        [0, 1, 1],
        [0, 0, 2],
    ] {
        pts.extend(c.map(|x| x as f32));
    }
    let ps = pts
        .chunks(3)
        .map(|p| p[0] + 2.0 * p[1] + 4.0 * p[2])
        .collect();
    Small {
        pts,
        conn: vec![0, 1, 2, 3, 4, 5, 6, 7, 4, 5, 7, 8, 0, 1, 2],
        offs: vec![8, 12, 15],
        types: vec![12, 10, 5],
        ps,
        cs: vec![0.0, 10.0, 20.0],
    }
}

fn le<T: Copy>(v: &[T], f: impl Fn(T) -> Vec<u8>) -> Vec<u8> {
    v.iter().flat_map(|&x| f(x)).collect()
}

thread_local! {
    /// Write the generated VTU files big-endian.
    static BIG: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn o<const N: usize>(b: [u8; N]) -> Vec<u8> {
    let mut v = b.to_vec();
    if BIG.with(|c| c.get()) {
        v.reverse();
    }
    v
}

/// Header + payload as VTK writes it: uncompressed `[n]`, or zlib `[nb, bs, last, c…]`.
fn pack(raw: &[u8], zlib: bool, u64h: bool) -> (Vec<u8>, Vec<u8>) {
    let h = |x: usize| {
        if u64h {
            o((x as u64).to_le_bytes())
        } else {
            o((x as u32).to_le_bytes())
        }
    };
    if !zlib {
        return (h(raw.len()), raw.to_vec());
    }
    // Two blocks to exercise the block loop: block size = ceil(n/2).
    let bs = raw.len().div_ceil(2).max(1);
    let blocks: Vec<&[u8]> = raw.chunks(bs).collect();
    let mut comp = Vec::new();
    let mut head = h(blocks.len());
    head.extend(h(bs));
    head.extend(h(blocks.last().map_or(0, |b| b.len())));
    for b in &blocks {
        let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        e.write_all(b).unwrap();
        let c = e.finish().unwrap();
        head.extend(h(c.len()));
        comp.extend(c);
    }
    (head, comp)
}

/// One data array of the small mesh: name, VTK type, components, its bytes and its
/// ASCII text.
type Array = (&'static str, &'static str, usize, Vec<u8>, String);

fn words<T>(v: &[T], f: impl Fn(&T) -> String) -> String {
    v.iter().map(f).collect::<Vec<_>>().join(" ")
}

fn small_arrays(s: &Small) -> Vec<Array> {
    vec![
        (
            "Points",
            "Float32",
            3,
            le(&s.pts, |x: f32| o(x.to_le_bytes())),
            words(&s.pts, |x| format!("{x:?}")),
        ),
        (
            "connectivity",
            "Int64",
            1,
            le(&s.conn, |x: i64| o(x.to_le_bytes())),
            words(&s.conn, |x| x.to_string()),
        ),
        (
            "offsets",
            "Int32",
            1,
            le(&s.offs, |x: i64| o((x as i32).to_le_bytes())),
            words(&s.offs, |x| x.to_string()),
        ),
        (
            "types",
            "UInt8",
            1,
            s.types.clone(),
            words(&s.types, |x| x.to_string()),
        ),
        (
            "f",
            "Float32",
            1,
            le(&s.ps, |x: f32| o(x.to_le_bytes())),
            words(&s.ps, |x| format!("{x:?}")),
        ),
        (
            "c",
            "Float64",
            1,
            le(&s.cs, |x: f64| o(x.to_le_bytes())),
            words(&s.cs, |x| format!("{x:?}")),
        ),
    ]
}

/// The `<DataArray>` tag of one array in `format`; appended data goes to `appended`.
fn data_array(a: &Array, format: &str, zlib: bool, u64h: bool, appended: &mut Vec<u8>) -> String {
    let b64 = base64::engine::general_purpose::STANDARD;
    let (name, ty, nc, raw, text) = a;
    let attrs = format!(r#"type="{ty}" Name="{name}" NumberOfComponents="{nc}""#);
    match format {
        "ascii" => format!("<DataArray {attrs} format=\"ascii\">\n{text}\n</DataArray>"),
        "binary" => {
            let (h, d) = pack(raw, zlib, u64h);
            let body = if zlib {
                format!("{}{}", b64.encode(&h), b64.encode(&d))
            } else {
                b64.encode([h, d].concat())
            };
            format!("<DataArray {attrs} format=\"binary\">\n  {body}\n</DataArray>")
        }
        _ => {
            let off = appended.len();
            let (h, d) = pack(raw, zlib, u64h);
            if format == "raw" {
                appended.extend(h);
                appended.extend(d);
            } else if zlib {
                appended.extend(b64.encode(&h).bytes());
                appended.extend(b64.encode(&d).bytes());
            } else {
                appended.extend(b64.encode([h, d].concat()).bytes());
            }
            format!("<DataArray {attrs} format=\"appended\" offset=\"{off}\"/>")
        }
    }
}

fn vtu(s: &Small, format: &str, zlib: bool, u64h: bool) -> Vec<u8> {
    let mut appended: Vec<u8> = Vec::new();
    let tags: Vec<String> = small_arrays(s)
        .iter()
        .map(|a| data_array(a, format, zlib, u64h, &mut appended))
        .collect();
    let comp = if zlib {
        r#" compressor="vtkZLibDataCompressor""#
    } else {
        ""
    };
    let ht = if u64h { "UInt64" } else { "UInt32" };
    let bo = if BIG.with(|c| c.get()) {
        "BigEndian"
    } else {
        "LittleEndian"
    };
    let mut x = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"{bo}\" header_type=\"{ht}\"{comp}>\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"9\" NumberOfCells=\"3\">\n<PointData>{}</PointData>\n<CellData>{}</CellData>\n<Points>{}</Points>\n<Cells>{}{}{}</Cells>\n</Piece>\n</UnstructuredGrid>\n",
        tags[4], tags[5], tags[0], tags[1], tags[2], tags[3]
    )
    .into_bytes();
    if format == "raw" || format == "base64" {
        let enc = if format == "raw" { "raw" } else { "base64" };
        x.extend(format!("<AppendedData encoding=\"{enc}\">\n_").bytes());
        x.extend(appended);
        x.extend(b"\n</AppendedData>\n");
    }
    x.extend(b"</VTKFile>\n");
    x
}

fn check_small(m: &ptkit::io::LoadedMesh, what: &str) {
    // Hex → 6 tets, tet → 1, triangle skipped; point 8 only in the tet.
    assert_eq!(m.mesh.num_tets(), 7, "{what}");
    assert_eq!(m.mesh.num_vertices(), 9, "{what}");
    assert_eq!(m.skipped_cells, 1, "{what}");
    let vol: f64 = (0..7).map(|t| m.mesh.signed_volume(t)).sum();
    // Unit cube + tet (4,5,7,8) of volume 1/6.
    assert!((vol - (1.0 + 1.0 / 6.0)).abs() < 1e-12, "{what}: {vol}");
    assert!((0..7).all(|t| m.mesh.signed_volume(t) > 0.0), "{what}");
    for (p, s) in m.mesh.positions.iter().zip(&m.mesh.scalars) {
        assert_eq!(*s, p[0] + 2.0 * p[1] + 4.0 * p[2], "{what}");
    }
}

#[test]
fn every_vtu_encoding_reads_the_same() {
    let s = small();
    for (format, big) in ["ascii", "binary", "raw", "base64"]
        .into_iter()
        .flat_map(|f| [(f, false), (f, true)])
    {
        BIG.with(|c| c.set(big));
        for zlib in [false, true] {
            for u64h in [false, true] {
                if format == "ascii" && (zlib || u64h || big) {
                    continue;
                }
                let p = tmp(&format!("enc-{format}-{zlib}-{u64h}-{big}.vtu"));
                std::fs::write(&p, vtu(&s, format, zlib, u64h)).unwrap();
                let what = format!("{format} zlib={zlib} u64={u64h} big-endian={big}");
                let m = read_mesh(p.to_str().unwrap(), &ReadOptions::default())
                    .unwrap_or_else(|e| panic!("{what}: {e:#}"));
                assert_eq!(m.scalar_name, "f");
                check_small(&m, &what);
                // Cell data per cell: hex 8 + tet 4 private vertices.
                let o = ReadOptions {
                    scalar: Some("c".into()),
                    cell_data: CellDataMode::PerCell,
                    split: HexSplit::Five,
                };
                let c = read_mesh(p.to_str().unwrap(), &o).unwrap();
                assert_eq!(c.mesh.num_vertices(), 12, "{what}");
                assert_eq!(c.mesh.scalar_range(), (0.0, 10.0), "{what}");
            }
        }
    }
}

#[test]
fn cell_data_average_is_volume_weighted() {
    let s = small();
    let p = tmp("avg.vtu");
    std::fs::write(&p, vtu(&s, "ascii", false, false)).unwrap();
    let o = ReadOptions {
        scalar: Some("c".into()),
        ..Default::default()
    };
    let m = read_mesh(p.to_str().unwrap(), &o).unwrap();
    let at = |q: [f32; 3]| m.mesh.scalars[m.mesh.positions.iter().position(|p| *p == q).unwrap()];
    // Point 0 only touches the hex (value 0); point 8 only the tet (10). Point 4 is in
    // the tet (volume 1/6, value 10) and in the hex tets through it: which of the
    // hex's 6 tets touch point 4 depends on the split, so compare with that sum.
    assert_eq!(at([0.0, 0.0, 0.0]), 0.0);
    assert_eq!(at([0.0, 0.0, 2.0]), 10.0);
    let v4 = at([0.0, 0.0, 1.0]) as f64;
    let hex_vol: f64 = (0..m.mesh.num_tets())
        .filter(|&t| {
            m.mesh.tets[t]
                .iter()
                .any(|&v| m.mesh.positions[v as usize] == [0.0, 0.0, 1.0])
        })
        .filter(|&t| {
            !m.mesh.tets[t]
                .iter()
                .any(|&v| m.mesh.positions[v as usize] == [0.0, 0.0, 2.0])
        })
        .map(|t| m.mesh.signed_volume(t))
        .sum();
    let expect = (10.0 / 6.0) / (hex_vol + 1.0 / 6.0);
    assert!((v4 - expect).abs() < 1e-6, "{v4} vs {expect}");
}

fn legacy(s: &Small, binary: bool, v5: bool) -> Vec<u8> {
    let mut b: Vec<u8> = Vec::new();
    let ver = if v5 { "5.1" } else { "4.2" };
    b.extend(
        format!(
            "# vtk DataFile Version {ver}\nsmall\n{}\nDATASET UNSTRUCTURED_GRID\nPOINTS 9 float\n",
            if binary { "BINARY" } else { "ASCII" }
        )
        .bytes(),
    );
    let floats = |b: &mut Vec<u8>, v: &[f32]| {
        if binary {
            v.iter().for_each(|x| b.extend(x.to_be_bytes()));
            b.push(b'\n');
        } else {
            b.extend(
                v.iter()
                    .map(|x| format!("{x:?}"))
                    .collect::<Vec<_>>()
                    .join(" ")
                    .bytes(),
            );
            b.push(b'\n');
        }
    };
    let ints = |b: &mut Vec<u8>, v: &[i64], eight: bool| {
        if binary {
            v.iter().for_each(|&x| {
                if eight {
                    b.extend(x.to_be_bytes())
                } else {
                    b.extend((x as i32).to_be_bytes())
                }
            });
            b.push(b'\n');
        } else {
            b.extend(
                v.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
                    .bytes(),
            );
            b.push(b'\n');
        }
    };
    floats(&mut b, &s.pts);
    if v5 {
        b.extend(b"CELLS 4 15\nOFFSETS vtktypeint64\n");
        ints(&mut b, &[0, 8, 12, 15], true);
        b.extend(b"CONNECTIVITY vtktypeint64\n");
        ints(&mut b, &s.conn, true);
    } else {
        b.extend(b"CELLS 3 18\n");
        ints(
            &mut b,
            &[8, 0, 1, 2, 3, 4, 5, 6, 7, 4, 4, 5, 7, 8, 3, 0, 1, 2],
            false,
        );
    }
    b.extend(b"CELL_TYPES 3\n");
    ints(
        &mut b,
        &s.types.iter().map(|&t| t as i64).collect::<Vec<_>>(),
        false,
    );
    b.extend(b"CELL_DATA 3\nFIELD FieldData 1\nc 1 3 float\n");
    floats(&mut b, &s.cs.iter().map(|&x| x as f32).collect::<Vec<_>>());
    b.extend(b"POINT_DATA 9\nVECTORS v float\n");
    floats(
        &mut b,
        &s.ps
            .iter()
            .flat_map(|&x| [0.0, -x, 0.0])
            .collect::<Vec<_>>(),
    );
    b.extend(b"SCALARS f%20x float 1\nLOOKUP_TABLE default\n");
    floats(&mut b, &s.ps);
    b
}

#[test]
fn legacy_ascii_binary_v4_v5_read_the_same() {
    let s = small();
    for binary in [false, true] {
        for v5 in [false, true] {
            let p = tmp(&format!("small-{binary}-{v5}.vtk"));
            std::fs::write(&p, legacy(&s, binary, v5)).unwrap();
            let what = format!("binary={binary} v5={v5}");
            let o = ReadOptions {
                scalar: Some("f x".into()),
                ..Default::default()
            };
            let m = read_mesh(p.to_str().unwrap(), &o).unwrap_or_else(|e| panic!("{what}: {e:#}"));
            check_small(&m, &what);
            // VECTORS by magnitude: |(0, −f, 0)| = f.
            let v = read_mesh(p.to_str().unwrap(), &ReadOptions::default()).unwrap();
            assert_eq!(v.scalar_name, "v");
            assert_eq!(v.mesh.scalars, m.mesh.scalars, "{what}");
            let c = ReadOptions {
                scalar: Some("c".into()),
                cell_data: CellDataMode::PerCell,
                ..Default::default()
            };
            let c = read_mesh(p.to_str().unwrap(), &c).unwrap();
            assert_eq!(c.mesh.scalar_range(), (0.0, 10.0), "{what}");
        }
    }
}

#[test]
fn every_vtu_encoding_survives_corruption_without_panic() {
    let s = small();
    for format in ["ascii", "binary", "raw", "base64"] {
        for zlib in [false, true] {
            let good = vtu(&s, format, zlib && format != "ascii", true);
            let p = tmp(&format!("corrupt-{format}-{zlib}.vtu"));
            for at in 0..good.len() {
                for byte in [b'"', b'<', b'A', 0] {
                    let mut bad = good.clone();
                    bad[at] = byte;
                    std::fs::write(&p, &bad).unwrap();
                    let _ = read_mesh(p.to_str().unwrap(), &ReadOptions::default());
                }
                std::fs::write(&p, &good[..at]).unwrap();
                let _ = read_mesh(p.to_str().unwrap(), &ReadOptions::default());
            }
        }
    }
}

/// The committed fixtures are the built-ins written by `ptkit convert`, bit for bit.
#[test]
fn committed_fixtures_match_the_builtins() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/meshes");
    for (file, spec) in [
        ("tet.off", "builtin:tet"),
        ("jittered4.vtu", "builtin:jittered:4"),
        ("ml5.vtk", "builtin:marschner-lobb:5"),
    ] {
        let f = read_mesh(&format!("{dir}/{file}"), &ReadOptions::default()).unwrap();
        let b = read_mesh(spec, &ReadOptions::default()).unwrap();
        assert_eq!(bits(&f.mesh), bits(&b.mesh), "{file}");
    }
}
