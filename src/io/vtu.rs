//! VTK XML `.vtu`: ascii, inline base64 ("binary"), appended raw and appended base64
//! data, optionally zlib-compressed (vtkZLibDataCompressor blocks), UInt32 or UInt64
//! headers, little- or big-endian. Writes appended raw, UInt64 headers, uncompressed.

use super::cells::{assemble, DataArray, Unstructured};
use super::error::{MeshIoError, Result};
use super::loaded::{LoadedMesh, ReadOptions};
use super::vtu_data::{binary_values, decode_b64, type_size, unpack, Header};
use super::xml::{line_of, parse_tag, Tag};
use ptkit_reference::TetMesh;
use std::path::Path;

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Other,
    Points,
    Cells,
    PointData,
    CellData,
}

struct ArrayRef<'a> {
    section: Section,
    name: String,
    ty: String,
    ncomp: usize,
    format: String,
    /// Inline content (ascii / base64), or the appended offset.
    inline: &'a [u8],
    offset: usize,
    line: usize,
}

/// What the XML part of a file declares: the encoding, the arrays, the counts.
struct Declared<'a> {
    header: Header,
    arrays: Vec<ArrayRef<'a>>,
    npoints: usize,
    ncells: usize,
}

pub fn read(path: &Path, data: &[u8], opts: &ReadOptions) -> Result<LoadedMesh> {
    let file = path.display().to_string();
    // Tags are scanned only up to the appended block: raw data may hold any byte.
    let appended_at = data.windows(13).position(|w| w == b"<AppendedData");
    let xml_end = appended_at.unwrap_or(data.len());
    let Declared {
        header,
        arrays,
        npoints,
        ncells,
    } = scan(path, data, xml_end)?;
    let (appended, appended_b64) = appended_block(path, data, appended_at)?;
    // Ends of appended base64 pieces: the next larger offset.
    let mut offs: Vec<usize> = arrays
        .iter()
        .filter(|a| a.format == "appended")
        .map(|a| a.offset)
        .collect();
    offs.sort_unstable();
    offs.dedup();
    let payload = Payload {
        file: &file,
        header: &header,
        appended,
        appended_b64,
        offs,
    };
    let find = |s: Section, n: &str| {
        arrays
            .iter()
            .find(|a| a.section == s && (n.is_empty() || a.name == n))
    };
    let pa = find(Section::Points, "")
        .ok_or_else(|| MeshIoError::in_file(&file, "no <Points> DataArray"))?;
    let total = npoints
        .checked_mul(3)
        .ok_or_else(|| MeshIoError::in_file(&file, "NumberOfPoints overflows"))?;
    if total > data.len().saturating_mul(64) {
        return Err(MeshIoError::in_file(
            &file,
            format!("NumberOfPoints={npoints} is larger than the file could hold"),
        ));
    }
    let pv = payload.fetch(pa, total)?;
    let points: Vec<[f32; 3]> = pv
        .chunks_exact(3)
        .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
        .collect();
    let cell_array = |n: &str| {
        find(Section::Cells, n)
            .ok_or_else(|| MeshIoError::in_file(&file, format!("no Cells `{n}` array")))
    };
    let (off_a, con_a, typ_a) = (
        cell_array("offsets")?,
        cell_array("connectivity")?,
        cell_array("types")?,
    );
    if ncells > data.len().saturating_mul(64) {
        return Err(MeshIoError::in_file(
            &file,
            format!("NumberOfCells={ncells} is larger than the file could hold"),
        ));
    }
    let off = payload.fetch(off_a, ncells)?;
    let ty = payload.fetch(typ_a, ncells)?;
    let offsets = cell_offsets(&file, off_a, &off)?;
    let nconn = *offsets.last().unwrap_or(&0);
    let conn: Vec<i64> = payload
        .fetch(con_a, nconn)?
        .into_iter()
        .map(|x| if x.fract() == 0.0 { x as i64 } else { -1 })
        .collect();
    let types = cell_types(&file, typ_a, &ty)?;
    let mut point_data = Vec::new();
    let mut cell_data = Vec::new();
    for a in &arrays {
        let (n, dst) = match a.section {
            Section::PointData => (npoints, &mut point_data),
            Section::CellData => (ncells, &mut cell_data),
            _ => continue,
        };
        let count = n
            .checked_mul(a.ncomp)
            .ok_or_else(|| MeshIoError::at_line(&file, a.line, "array size overflows"))?;
        dst.push(DataArray {
            name: a.name.clone(),
            ncomp: a.ncomp,
            values: payload.fetch(a, count)?,
        });
    }
    let u = Unstructured {
        points,
        offsets,
        connectivity: conn,
        types,
        point_data,
        cell_data,
    };
    assemble(&file, u, opts)
}

/// Walks the tags before the appended block: the file's encoding, the piece's counts
/// and every DataArray with the section it is in.
fn scan<'a>(path: &Path, data: &'a [u8], xml_end: usize) -> Result<Declared<'a>> {
    let file = path.display().to_string();
    let mut header = Header {
        uint64: false,
        little: true,
        zlib: false,
    };
    let mut section = Section::Other;
    let mut arrays: Vec<ArrayRef> = Vec::new();
    let (mut npoints, mut ncells) = (None::<usize>, None::<usize>);
    let mut pieces = 0;
    let mut at = 0;
    let mut saw_vtkfile = false;
    while let Some(p) = data[at..xml_end].iter().position(|&b| b == b'<') {
        let start = at + p;
        if data[start..].starts_with(b"<?") || data[start..].starts_with(b"<!") {
            let Some(close) = data[start..xml_end].iter().position(|&b| b == b'>') else {
                return Err(MeshIoError::at_line(
                    &file,
                    line_of(data, start),
                    format!(
                        "`{}` is never closed by `>`",
                        String::from_utf8_lossy(&data[start..start + 2])
                    ),
                ));
            };
            at = start + close + 1;
            continue;
        }
        let tag = parse_tag(path, data, start)?;
        if tag.end > xml_end {
            return Err(MeshIoError::at_line(
                &file,
                line_of(data, start),
                format!("tag `{}` runs into the appended data", tag.name),
            ));
        }
        at = tag.end;
        if tag.closing {
            if matches!(tag.name, "Points" | "Cells" | "PointData" | "CellData") {
                section = Section::Other;
            }
            continue;
        }
        // Counted only where a message or an array needs it: it scans from the start.
        let line = || line_of(data, start);
        match tag.name {
            "VTKFile" => {
                saw_vtkfile = true;
                header = vtkfile_header(&file, line(), &tag)?;
            }
            "Piece" => {
                let line = line();
                pieces += 1;
                if pieces > 1 {
                    return Err(MeshIoError::at_line(
                        &file,
                        line,
                        "more than one Piece (multi-piece files are not supported)",
                    ));
                }
                npoints = Some(piece_count(&file, line, &tag, "NumberOfPoints")?);
                ncells = Some(piece_count(&file, line, &tag, "NumberOfCells")?);
            }
            "Points" => section = Section::Points,
            "Cells" => section = Section::Cells,
            "PointData" => section = Section::PointData,
            "CellData" => section = Section::CellData,
            "DataArray" => {
                let (array, next) = data_array(&file, line(), data, xml_end, &tag, section)?;
                arrays.push(array);
                at = next;
            }
            _ => {}
        }
    }
    if !saw_vtkfile {
        return Err(MeshIoError::in_file(&file, "no <VTKFile> element"));
    }
    let npoints = npoints.ok_or_else(|| MeshIoError::in_file(&file, "no <Piece> element"))?;
    Ok(Declared {
        header,
        arrays,
        npoints,
        ncells: ncells.unwrap_or(0),
    })
}

/// The encoding `<VTKFile>` declares (at `line`).
fn vtkfile_header(file: &str, line: usize, tag: &Tag) -> Result<Header> {
    if tag.attr("type") != Some("UnstructuredGrid") {
        return Err(MeshIoError::at_line(
            file,
            line,
            format!(
                "VTKFile type is {:?}, expected UnstructuredGrid",
                tag.attr("type")
            ),
        ));
    }
    let zlib = match tag.attr("compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(c) => {
            return Err(MeshIoError::at_line(
                file,
                line,
                format!("unsupported compressor `{c}` (only vtkZLibDataCompressor)"),
            ))
        }
    };
    Ok(Header {
        uint64: tag.attr("header_type") == Some("UInt64"),
        little: tag.attr("byte_order") != Some("BigEndian"),
        zlib,
    })
}

/// A `<Piece>` count attribute `k` (at `line`): a non-negative integer.
fn piece_count(file: &str, line: usize, tag: &Tag, k: &str) -> Result<usize> {
    let v = tag
        .attr(k)
        .ok_or_else(|| MeshIoError::at_line(file, line, format!("Piece has no {k}")))?;
    let n: i64 = v
        .trim()
        .parse()
        .map_err(|_| MeshIoError::at_line(file, line, format!("{k}=\"{v}\" is not an integer")))?;
    if n < 0 {
        return Err(MeshIoError::at_line(
            file,
            line,
            format!("{k} is negative ({n})"),
        ));
    }
    Ok(n as usize)
}

/// A `<DataArray>` tag (at `line`) and its inline text: the array, and where scanning
/// goes on (after `</DataArray>`).
fn data_array<'a>(
    file: &str,
    line: usize,
    data: &'a [u8],
    xml_end: usize,
    tag: &Tag,
    section: Section,
) -> Result<(ArrayRef<'a>, usize)> {
    let mut inline: &[u8] = &[];
    let mut next = tag.end;
    if !tag.self_closing {
        let close = data[tag.end..xml_end]
            .windows(12)
            .position(|w| w == b"</DataArray>")
            .ok_or_else(|| MeshIoError::at_line(file, line, "DataArray is not closed"))?
            + tag.end;
        let body = &data[tag.end..close];
        // Child elements (InformationKey) may come after the data or
        // before it: take the text before the first child, else after the last.
        let first = body.iter().position(|&b| b == b'<').unwrap_or(body.len());
        inline = &body[..first];
        if inline.iter().all(|b| b.is_ascii_whitespace()) {
            if let Some(gt) = body.iter().rposition(|&b| b == b'>') {
                inline = &body[gt + 1..];
            }
        }
        next = close + 12;
    }
    let ty = tag.attr("type").unwrap_or("").to_string();
    if type_size(&ty).is_none() && tag.attr("format") != Some("ascii") {
        return Err(MeshIoError::at_line(
            file,
            line,
            format!("DataArray type `{ty}` is not supported"),
        ));
    }
    let ncomp: usize = match tag.attr("NumberOfComponents") {
        Some(v) => v
            .trim()
            .parse()
            .ok()
            .filter(|n: &usize| (1..1 << 16).contains(n))
            .ok_or_else(|| {
                MeshIoError::at_line(file, line, format!("bad NumberOfComponents=\"{v}\""))
            })?,
        None => 1,
    };
    let offset = match tag.attr("offset") {
        Some(v) => v
            .trim()
            .parse()
            .map_err(|_| MeshIoError::at_line(file, line, format!("bad offset=\"{v}\"")))?,
        None => 0,
    };
    let array = ArrayRef {
        section,
        name: tag.attr("Name").unwrap_or("").to_string(),
        ty,
        ncomp,
        format: tag.attr("format").unwrap_or("ascii").to_string(),
        inline,
        offset,
        line,
    };
    Ok((array, next))
}

/// The appended block: after `_`, to `</AppendedData>` (or the end for raw data), and
/// whether it is base64.
fn appended_block<'a>(
    path: &Path,
    data: &'a [u8],
    appended_at: Option<usize>,
) -> Result<(&'a [u8], bool)> {
    let Some(a) = appended_at else {
        return Ok((&[], false));
    };
    let file = path.display();
    let tag = parse_tag(path, data, a)?;
    let us = data[tag.end..]
        .iter()
        .position(|&b| b == b'_')
        .ok_or_else(|| {
            MeshIoError::at_line(&file, line_of(data, a), "AppendedData has no `_` marker")
        })?
        + tag.end
        + 1;
    let b64 = tag.attr("encoding") == Some("base64");
    let end = data
        .windows(16)
        .rposition(|w| w == b"</AppendedData>\n" || w.starts_with(b"</AppendedData>"))
        .filter(|&e| e >= us)
        .unwrap_or(data.len());
    Ok((&data[us..end], b64))
}

/// Where the arrays' values come from: inline text or the appended block.
struct Payload<'a> {
    file: &'a str,
    header: &'a Header,
    appended: &'a [u8],
    appended_b64: bool,
    /// Offsets of the appended arrays, sorted: a base64 piece ends at the next one.
    offs: Vec<usize>,
}

impl Payload<'_> {
    /// The `count` values of array `a`, as f64.
    fn fetch(&self, a: &ArrayRef, count: usize) -> Result<Vec<f64>> {
        let (file, header, appended) = (self.file, self.header, self.appended);
        let what =
            |m: &str| MeshIoError::at_line(file, a.line, format!("DataArray `{}`: {m}", a.name));
        let vals = match a.format.as_str() {
            "ascii" => {
                let s =
                    std::str::from_utf8(a.inline).map_err(|_| what("ascii data is not UTF-8"))?;
                let mut v = Vec::with_capacity(count.min(a.inline.len() / 2 + 1));
                for (k, t) in s.split_ascii_whitespace().enumerate() {
                    v.push(
                        t.parse::<f64>()
                            .map_err(|_| what(&format!("value {k}: `{t}` is not a number")))?,
                    );
                }
                v
            }
            "binary" => {
                let raw = decode_b64(a.inline).map_err(|e| what(&e))?;
                binary_values(&a.ty, header.little, &unpack(header, &raw, &what)?)
            }
            "appended" => {
                if a.offset > appended.len() {
                    return Err(what(&format!(
                        "offset {} is past the appended data ({} bytes)",
                        a.offset,
                        appended.len()
                    )));
                }
                let bytes = if self.appended_b64 {
                    let end = self
                        .offs
                        .iter()
                        .copied()
                        .find(|&o| o > a.offset)
                        .unwrap_or(appended.len())
                        .min(appended.len());
                    let piece = &appended[a.offset..end];
                    let piece = match piece.iter().position(|&b| b == b'<') {
                        Some(p) => &piece[..p],
                        None => piece,
                    };
                    unpack(header, &decode_b64(piece).map_err(|e| what(&e))?, &what)?
                } else {
                    unpack(header, &appended[a.offset..], &|m: &str| {
                        what(&format!("{m} (appended data at byte {})", a.offset))
                    })?
                };
                binary_values(&a.ty, header.little, &bytes)
            }
            f => return Err(what(&format!("unknown format `{f}`"))),
        };
        if vals.len() != count {
            return Err(what(&format!(
                "has {} values, expected {count}",
                vals.len()
            )));
        }
        Ok(vals)
    }
}

/// VTK's per-cell end offsets (array `a`) with a leading 0: non-negative integers, not
/// decreasing.
fn cell_offsets(file: &str, a: &ArrayRef, off: &[f64]) -> Result<Vec<usize>> {
    let mut offsets = Vec::with_capacity(off.len() + 1);
    offsets.push(0usize);
    for (c, &o) in off.iter().enumerate() {
        if !(o >= 0.0 && o.fract() == 0.0) || (o as usize) < offsets[c] {
            return Err(MeshIoError::at_line(
                file,
                a.line,
                format!("cell {c}: offset {o} is negative or decreasing"),
            ));
        }
        offsets.push(o as usize);
    }
    Ok(offsets)
}

/// VTK cell type codes (array `a`), each in 0..=255.
fn cell_types(file: &str, a: &ArrayRef, ty: &[f64]) -> Result<Vec<u8>> {
    let mut types = Vec::with_capacity(ty.len());
    for (c, &t) in ty.iter().enumerate() {
        if !(0.0..=255.0).contains(&t) {
            return Err(MeshIoError::at_line(
                file,
                a.line,
                format!("cell {c}: cell type {t} out of range"),
            ));
        }
        types.push(t as u8);
    }
    Ok(types)
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Appended raw, UInt64 headers, little-endian, uncompressed: what ParaView writes
/// with compression off, and every bit survives.
pub fn write(mesh: &TetMesh, scalar_name: &str) -> Vec<u8> {
    let (nv, nt) = (mesh.num_vertices(), mesh.num_tets());
    let mut blob: Vec<u8> = Vec::with_capacity(nv * 16 + nt * 41 + 64);
    let mut offsets = Vec::new();
    let mut block = |blob: &mut Vec<u8>, bytes: &mut dyn FnMut(&mut Vec<u8>)| {
        offsets.push(blob.len());
        let at = blob.len();
        blob.extend_from_slice(&0u64.to_le_bytes());
        bytes(blob);
        let n = (blob.len() - at - 8) as u64;
        blob[at..at + 8].copy_from_slice(&n.to_le_bytes());
    };
    block(&mut blob, &mut |b| {
        mesh.positions
            .iter()
            .flatten()
            .for_each(|c| b.extend_from_slice(&c.to_le_bytes()))
    });
    block(&mut blob, &mut |b| {
        mesh.tets
            .iter()
            .flatten()
            .for_each(|&v| b.extend_from_slice(&(v as i64).to_le_bytes()))
    });
    block(&mut blob, &mut |b| {
        (1..=nt as i64).for_each(|k| b.extend_from_slice(&(4 * k).to_le_bytes()))
    });
    block(&mut blob, &mut |b| b.extend(std::iter::repeat_n(10u8, nt)));
    block(&mut blob, &mut |b| {
        mesh.scalars
            .iter()
            .for_each(|s| b.extend_from_slice(&s.to_le_bytes()))
    });
    let name = xml_escape(scalar_name);
    let xml = format!(
        r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <UnstructuredGrid>
    <Piece NumberOfPoints="{nv}" NumberOfCells="{nt}">
      <PointData Scalars="{name}">
        <DataArray type="Float32" Name="{name}" format="appended" offset="{o4}"/>
      </PointData>
      <Points>
        <DataArray type="Float32" Name="Points" NumberOfComponents="3" format="appended" offset="{o0}"/>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="appended" offset="{o1}"/>
        <DataArray type="Int64" Name="offsets" format="appended" offset="{o2}"/>
        <DataArray type="UInt8" Name="types" format="appended" offset="{o3}"/>
      </Cells>
    </Piece>
  </UnstructuredGrid>
  <AppendedData encoding="raw">
   _"#,
        o0 = offsets[0],
        o1 = offsets[1],
        o2 = offsets[2],
        o3 = offsets[3],
        o4 = offsets[4],
    );
    let mut out = xml.into_bytes();
    out.extend_from_slice(&blob);
    out.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    out
}
