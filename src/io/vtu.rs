//! VTK XML `.vtu`: ascii, inline base64 ("binary"), appended raw and appended base64
//! data, optionally zlib-compressed (vtkZLibDataCompressor blocks), UInt32 or UInt64
//! headers, little- or big-endian. Writes appended raw, UInt64 headers, uncompressed.

use super::cells::{assemble, DataArray, Unstructured};
use super::loaded::{LoadedMesh, ReadOptions};
use base64::Engine;
use ptkit_reference::TetMesh;
use std::io::Read;
use std::path::Path;

struct Tag<'a> {
    name: &'a str,
    attrs: Vec<(&'a str, String)>,
    /// Byte offset after `>`.
    end: usize,
    closing: bool,
    self_closing: bool,
}

impl Tag<'_> {
    fn attr(&self, k: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, _)| *n == k)
            .map(|(_, v)| v.as_str())
    }
}

fn line_of(data: &[u8], at: usize) -> usize {
    1 + data[..at.min(data.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Parses the tag starting at `at` (a `<`).
fn parse_tag<'a>(path: &Path, xml: &'a [u8], at: usize) -> anyhow::Result<Tag<'a>> {
    let err = |msg: &str| anyhow::anyhow!("{}:{}: {msg}", path.display(), line_of(xml, at));
    let close = xml[at..]
        .iter()
        .position(|&b| b == b'>')
        .ok_or_else(|| err("unterminated tag"))?
        + at;
    let inner = std::str::from_utf8(&xml[at + 1..close]).map_err(|_| err("tag is not UTF-8"))?;
    let closing = inner.starts_with('/');
    let self_closing = inner.ends_with('/');
    let body = inner.trim_start_matches('/').trim_end_matches('/');
    let name_end = body
        .find(|c: char| c.is_ascii_whitespace())
        .unwrap_or(body.len());
    let name = &body[..name_end];
    let mut attrs = Vec::new();
    let mut rest = &body[name_end..];
    loop {
        rest = rest.trim_start();
        if rest.is_empty() {
            break;
        }
        let eq = rest.find('=').ok_or_else(|| err("malformed attribute"))?;
        let key = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let q = after
            .chars()
            .next()
            .ok_or_else(|| err("malformed attribute"))?;
        if q != '"' && q != '\'' {
            return Err(err("attribute value is not quoted"));
        }
        let endq = after[1..]
            .find(q)
            .ok_or_else(|| err("unterminated attribute value"))?
            + 1;
        attrs.push((key, unescape(&after[1..endq])));
        rest = &after[endq + 1..];
    }
    Ok(Tag {
        name,
        attrs,
        end: close + 1,
        closing,
        self_closing,
    })
}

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

struct Header {
    uint64: bool,
    little: bool,
    zlib: bool,
}

fn read_uint(h: &Header, b: &[u8]) -> u64 {
    match (h.uint64, h.little) {
        (true, true) => u64::from_le_bytes(b[..8].try_into().unwrap_or([0; 8])),
        (true, false) => u64::from_be_bytes(b[..8].try_into().unwrap_or([0; 8])),
        (false, true) => u32::from_le_bytes(b[..4].try_into().unwrap_or([0; 4])) as u64,
        (false, false) => u32::from_be_bytes(b[..4].try_into().unwrap_or([0; 4])) as u64,
    }
}

/// Base64 that may be several independently padded pieces (VTK encodes a compressed
/// array's header and its blocks separately).
fn decode_b64(s: &[u8]) -> Result<Vec<u8>, String> {
    let clean: Vec<u8> = s
        .iter()
        .copied()
        .filter(|b| !b.is_ascii_whitespace())
        .collect();
    let mut out = Vec::with_capacity(clean.len() / 4 * 3);
    let engine = base64::engine::general_purpose::STANDARD;
    let mut start = 0;
    let mut i = 0;
    while i < clean.len() {
        if clean[i] == b'=' {
            let mut j = i;
            while j < clean.len() && clean[j] == b'=' {
                j += 1;
            }
            engine
                .decode_vec(&clean[start..j], &mut out)
                .map_err(|e| format!("bad base64 at character {start}: {e}"))?;
            start = j;
            i = j;
        } else {
            i += 1;
        }
    }
    if start < clean.len() {
        engine
            .decode_vec(&clean[start..], &mut out)
            .map_err(|e| format!("bad base64 at character {start}: {e}"))?;
    }
    Ok(out)
}

/// The raw bytes of one array from its (decoded) header + payload. Returns the bytes
/// and how many input bytes were used.
fn unpack(h: &Header, b: &[u8], what: &dyn Fn(&str) -> anyhow::Error) -> anyhow::Result<Vec<u8>> {
    let hs = if h.uint64 { 8 } else { 4 };
    let need = |n: usize| -> anyhow::Result<()> {
        if b.len() < n {
            Err(what(&format!(
                "truncated data: need {n} bytes, have {}",
                b.len()
            )))
        } else {
            Ok(())
        }
    };
    need(hs)?;
    if !h.zlib {
        let n = read_uint(h, b);
        let n = usize::try_from(n).map_err(|_| what("size overflows"))?;
        let end = hs.checked_add(n).ok_or_else(|| what("size overflows"))?;
        need(end)?;
        return Ok(b[hs..end].to_vec());
    }
    let nblocks = usize::try_from(read_uint(h, b)).map_err(|_| what("block count overflows"))?;
    let head = nblocks
        .checked_add(3)
        .and_then(|x| x.checked_mul(hs))
        .ok_or_else(|| what("block count overflows"))?;
    need(head)?;
    let block = read_uint(h, &b[hs..]) as usize;
    let last = read_uint(h, &b[2 * hs..]) as usize;
    let total = if nblocks == 0 {
        0
    } else {
        let full = (nblocks - 1)
            .checked_mul(block)
            .ok_or_else(|| what("size overflows"))?;
        full.checked_add(if last == 0 { block } else { last })
            .ok_or_else(|| what("size overflows"))?
    };
    if total > 1 << 40 {
        return Err(what("uncompressed size is implausibly large"));
    }
    let mut out = Vec::with_capacity(total.min(b.len().saturating_mul(8)));
    let mut at = head;
    for k in 0..nblocks {
        let cs = usize::try_from(read_uint(h, &b[(3 + k) * hs..]))
            .map_err(|_| what("size overflows"))?;
        let end = at.checked_add(cs).ok_or_else(|| what("size overflows"))?;
        need(end)?;
        let before = out.len();
        flate2::read::ZlibDecoder::new(&b[at..end])
            .read_to_end(&mut out)
            .map_err(|e| what(&format!("zlib block {k}: {e}")))?;
        let expect = if k + 1 == nblocks && last != 0 {
            last
        } else {
            block
        };
        if out.len() - before != expect {
            return Err(what(&format!(
                "zlib block {k} inflates to {} bytes, header says {expect}",
                out.len() - before
            )));
        }
        at = end;
    }
    Ok(out)
}

fn type_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "Int8" | "UInt8" | "Char" => 1,
        "Int16" | "UInt16" => 2,
        "Int32" | "UInt32" | "Float32" => 4,
        "Int64" | "UInt64" | "Float64" => 8,
        _ => return None,
    })
}

fn binary_values(ty: &str, little: bool, b: &[u8]) -> Vec<f64> {
    let size = type_size(ty).unwrap_or(1);
    let mut out = Vec::with_capacity(b.len() / size);
    for ch in b.chunks_exact(size) {
        let mut a = [0u8; 8];
        a[..size].copy_from_slice(ch);
        if !little {
            a[..size].reverse();
        }
        out.push(match ty {
            "Int8" | "Char" => a[0] as i8 as f64,
            "UInt8" => a[0] as f64,
            "Int16" => i16::from_le_bytes([a[0], a[1]]) as f64,
            "UInt16" => u16::from_le_bytes([a[0], a[1]]) as f64,
            "Int32" => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            "UInt32" => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            "Float32" => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            "Int64" => i64::from_le_bytes(a) as f64,
            "UInt64" => u64::from_le_bytes(a) as f64,
            _ => f64::from_le_bytes(a),
        });
    }
    out
}

pub fn read(path: &Path, data: &[u8], opts: &ReadOptions) -> anyhow::Result<LoadedMesh> {
    let file = path.display().to_string();
    // Tags are scanned only up to the appended block: raw data may hold any byte.
    let appended_at = data.windows(13).position(|w| w == b"<AppendedData");
    let xml_end = appended_at.unwrap_or(data.len());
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
                anyhow::bail!(
                    "{file}:{}: `{}` is never closed by `>`",
                    line_of(data, start),
                    String::from_utf8_lossy(&data[start..start + 2])
                );
            };
            at = start + close + 1;
            continue;
        }
        let tag = parse_tag(path, data, start)?;
        if tag.end > xml_end {
            anyhow::bail!(
                "{file}:{}: tag `{}` runs into the appended data",
                line_of(data, start),
                tag.name
            );
        }
        at = tag.end;
        if tag.closing {
            if matches!(tag.name, "Points" | "Cells" | "PointData" | "CellData") {
                section = Section::Other;
            }
            continue;
        }
        match tag.name {
            "VTKFile" => {
                saw_vtkfile = true;
                if tag.attr("type") != Some("UnstructuredGrid") {
                    anyhow::bail!(
                        "{file}:{}: VTKFile type is {:?}, expected UnstructuredGrid",
                        line_of(data, start),
                        tag.attr("type")
                    );
                }
                header.little = tag.attr("byte_order") != Some("BigEndian");
                header.uint64 = tag.attr("header_type") == Some("UInt64");
                match tag.attr("compressor") {
                    None | Some("") => {}
                    Some("vtkZLibDataCompressor") => header.zlib = true,
                    Some(c) => anyhow::bail!(
                        "{file}:{}: unsupported compressor `{c}` (only vtkZLibDataCompressor)",
                        line_of(data, start)
                    ),
                }
            }
            "Piece" => {
                pieces += 1;
                if pieces > 1 {
                    anyhow::bail!(
                        "{file}:{}: more than one Piece (multi-piece files are not supported)",
                        line_of(data, start)
                    );
                }
                let num = |k: &str| -> anyhow::Result<usize> {
                    let v = tag.attr(k).ok_or_else(|| {
                        anyhow::anyhow!("{file}:{}: Piece has no {k}", line_of(data, start))
                    })?;
                    let n: i64 = v.trim().parse().map_err(|_| {
                        anyhow::anyhow!(
                            "{file}:{}: {k}=\"{v}\" is not an integer",
                            line_of(data, start)
                        )
                    })?;
                    if n < 0 {
                        anyhow::bail!("{file}:{}: {k} is negative ({n})", line_of(data, start));
                    }
                    Ok(n as usize)
                };
                npoints = Some(num("NumberOfPoints")?);
                ncells = Some(num("NumberOfCells")?);
            }
            "Points" => section = Section::Points,
            "Cells" => section = Section::Cells,
            "PointData" => section = Section::PointData,
            "CellData" => section = Section::CellData,
            "DataArray" => {
                let line = line_of(data, start);
                let mut inline: &[u8] = &[];
                if !tag.self_closing {
                    let close = data[tag.end..xml_end]
                        .windows(12)
                        .position(|w| w == b"</DataArray>")
                        .ok_or_else(|| anyhow::anyhow!("{file}:{line}: DataArray is not closed"))?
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
                    at = close + 12;
                }
                let ty = tag.attr("type").unwrap_or("").to_string();
                if type_size(&ty).is_none() && tag.attr("format") != Some("ascii") {
                    anyhow::bail!("{file}:{line}: DataArray type `{ty}` is not supported");
                }
                let ncomp: usize = match tag.attr("NumberOfComponents") {
                    Some(v) => v
                        .trim()
                        .parse()
                        .ok()
                        .filter(|n: &usize| (1..1 << 16).contains(n))
                        .ok_or_else(|| {
                            anyhow::anyhow!("{file}:{line}: bad NumberOfComponents=\"{v}\"")
                        })?,
                    None => 1,
                };
                let offset = match tag.attr("offset") {
                    Some(v) => v
                        .trim()
                        .parse()
                        .map_err(|_| anyhow::anyhow!("{file}:{line}: bad offset=\"{v}\""))?,
                    None => 0,
                };
                arrays.push(ArrayRef {
                    section,
                    name: tag.attr("Name").unwrap_or("").to_string(),
                    ty,
                    ncomp,
                    format: tag.attr("format").unwrap_or("ascii").to_string(),
                    inline,
                    offset,
                    line,
                });
            }
            _ => {}
        }
    }
    if !saw_vtkfile {
        anyhow::bail!("{file}: no <VTKFile> element");
    }
    let npoints = npoints.ok_or_else(|| anyhow::anyhow!("{file}: no <Piece> element"))?;
    let ncells = ncells.unwrap_or(0);
    // The appended block: after `_`, to `</AppendedData>` (or the end for raw data).
    let (appended, appended_b64): (&[u8], bool) = match appended_at {
        Some(a) => {
            let tag = parse_tag(path, data, a)?;
            let us = data[tag.end..]
                .iter()
                .position(|&b| b == b'_')
                .ok_or_else(|| {
                    anyhow::anyhow!(
                        "{file}:{}: AppendedData has no `_` marker",
                        line_of(data, a)
                    )
                })?
                + tag.end
                + 1;
            let b64 = tag.attr("encoding") == Some("base64");
            let end = data
                .windows(16)
                .rposition(|w| w == b"</AppendedData>\n" || w.starts_with(b"</AppendedData>"))
                .filter(|&e| e >= us)
                .unwrap_or(data.len());
            (&data[us..end], b64)
        }
        None => (&[], false),
    };
    // Ends of appended base64 pieces: the next larger offset.
    let mut offs: Vec<usize> = arrays
        .iter()
        .filter(|a| a.format == "appended")
        .map(|a| a.offset)
        .collect();
    offs.sort_unstable();
    offs.dedup();

    let fetch = |a: &ArrayRef, count: usize| -> anyhow::Result<Vec<f64>> {
        let what = |m: &str| anyhow::anyhow!("{file}:{}: DataArray `{}`: {m}", a.line, a.name);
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
                binary_values(&a.ty, header.little, &unpack(&header, &raw, &what)?)
            }
            "appended" => {
                if a.offset > appended.len() {
                    return Err(what(&format!(
                        "offset {} is past the appended data ({} bytes)",
                        a.offset,
                        appended.len()
                    )));
                }
                let bytes = if appended_b64 {
                    let end = offs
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
                    unpack(&header, &decode_b64(piece).map_err(|e| what(&e))?, &what)?
                } else {
                    unpack(&header, &appended[a.offset..], &|m: &str| {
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
    };
    let find = |s: Section, n: &str| {
        arrays
            .iter()
            .find(|a| a.section == s && (n.is_empty() || a.name == n))
    };
    let pa = find(Section::Points, "")
        .ok_or_else(|| anyhow::anyhow!("{file}: no <Points> DataArray"))?;
    let total = npoints
        .checked_mul(3)
        .ok_or_else(|| anyhow::anyhow!("{file}: NumberOfPoints overflows"))?;
    if total > data.len().saturating_mul(64) {
        anyhow::bail!("{file}: NumberOfPoints={npoints} is larger than the file could hold");
    }
    let pv = fetch(pa, total)?;
    let points: Vec<[f32; 3]> = pv
        .chunks_exact(3)
        .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
        .collect();
    let off_a = find(Section::Cells, "offsets")
        .ok_or_else(|| anyhow::anyhow!("{file}: no Cells `offsets` array"))?;
    let con_a = find(Section::Cells, "connectivity")
        .ok_or_else(|| anyhow::anyhow!("{file}: no Cells `connectivity` array"))?;
    let typ_a = find(Section::Cells, "types")
        .ok_or_else(|| anyhow::anyhow!("{file}: no Cells `types` array"))?;
    if ncells > data.len().saturating_mul(64) {
        anyhow::bail!("{file}: NumberOfCells={ncells} is larger than the file could hold");
    }
    let off = fetch(off_a, ncells)?;
    let ty = fetch(typ_a, ncells)?;
    let mut offsets = Vec::with_capacity(ncells + 1);
    offsets.push(0usize);
    for (c, &o) in off.iter().enumerate() {
        if !(o >= 0.0 && o.fract() == 0.0) || (o as usize) < offsets[c] {
            anyhow::bail!(
                "{file}:{}: cell {c}: offset {o} is negative or decreasing",
                off_a.line
            );
        }
        offsets.push(o as usize);
    }
    let nconn = *offsets.last().unwrap_or(&0);
    let conn: Vec<i64> = fetch(con_a, nconn)?
        .into_iter()
        .map(|x| if x.fract() == 0.0 { x as i64 } else { -1 })
        .collect();
    let mut types = Vec::with_capacity(ncells);
    for (c, &t) in ty.iter().enumerate() {
        if !(0.0..=255.0).contains(&t) {
            anyhow::bail!(
                "{file}:{}: cell {c}: cell type {t} out of range",
                typ_a.line
            );
        }
        types.push(t as u8);
    }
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
            .ok_or_else(|| anyhow::anyhow!("{file}:{}: array size overflows", a.line))?;
        dst.push(DataArray {
            name: a.name.clone(),
            ncomp: a.ncomp,
            values: fetch(a, count)?,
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
