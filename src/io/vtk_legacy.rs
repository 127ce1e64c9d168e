//! VTK legacy `.vtk` UNSTRUCTURED_GRID: ASCII and BINARY (big-endian), 4.x
//! `CELLS n size` and 5.x `OFFSETS`/`CONNECTIVITY`, POINT_DATA/CELL_DATA SCALARS,
//! VECTORS/NORMALS (by magnitude), FIELD arrays.

use super::cells::{assemble, DataArray, Unstructured};
use super::error::{MeshIoError, Result};
use super::loaded::{LoadedMesh, ReadOptions};
use super::text::Cursor;
use super::vtk_legacy_data::{be_int, be_value, decode_name, encode_name, type_size};
use ptkit_reference::TetMesh;
use std::path::Path;

struct Reader<'a> {
    c: Cursor<'a>,
    binary: bool,
}

impl<'a> Reader<'a> {
    /// The next non-blank line, split into tokens.
    fn line(&mut self) -> Option<(usize, Vec<&'a str>)> {
        loop {
            self.c.skip_ws();
            if self.c.pos >= self.c.data.len() {
                return None;
            }
            let line = self.c.line;
            let l = self.c.rest_of_line();
            let s = std::str::from_utf8(l).unwrap_or("\u{fffd}");
            let toks: Vec<&str> = s.split_ascii_whitespace().collect();
            if !toks.is_empty() {
                return Some((line, toks));
            }
        }
    }

    fn err_at(&self, line: usize, msg: impl std::fmt::Display) -> MeshIoError {
        MeshIoError::at_line(self.c.file.display(), line, format!("{msg}"))
    }

    /// `n` values of type `ty` as f64 (after the section's header line).
    fn values(&mut self, n: usize, ty: &str, what: &str) -> Result<Vec<f64>> {
        let ty = &ty.to_ascii_lowercase();
        let size = type_size(ty)
            .ok_or_else(|| self.c.err(format!("{what}: unsupported data type `{ty}`")))?;
        if self.binary {
            let b = self.binary_block(n, size, what)?;
            let mut out = Vec::with_capacity(n);
            for ch in b.chunks_exact(size) {
                out.push(be_value(ty, ch));
            }
            Ok(out)
        } else {
            self.ascii(n, what, Cursor::f64)
        }
    }

    /// The next `n` binary values of `size` bytes, bounds-checked, and the cursor past them.
    fn binary_block(&mut self, n: usize, size: usize, what: &str) -> Result<&[u8]> {
        let bytes = n
            .checked_mul(size)
            .ok_or_else(|| self.c.err(format!("{what}: size overflows")))?;
        let start = self.c.pos;
        if self.c.data.len() - start < bytes {
            return Err(MeshIoError::at_byte(
                self.c.file.display(),
                start,
                format!(
                    "{what}: truncated binary data (need {bytes} bytes, {} left)",
                    self.c.data.len() - start
                ),
            ));
        }
        self.c.pos += bytes;
        Ok(&self.c.data[start..start + bytes])
    }

    /// `n` ASCII numbers, each read by `read`; a count beyond the file's size is refused
    /// before anything is allocated.
    fn ascii<T>(
        &mut self,
        n: usize,
        what: &str,
        read: fn(&mut Cursor<'a>, &str) -> Result<T>,
    ) -> Result<Vec<T>> {
        if n > self.c.data.len() {
            return Err(self
                .c
                .err(format!("{what}: count {n} is larger than the file")));
        }
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            out.push(read(&mut self.c, what)?);
        }
        Ok(out)
    }

    fn ints(&mut self, n: usize, ty: &str, what: &str) -> Result<Vec<i64>> {
        let ty = &ty.to_ascii_lowercase();
        if self.binary {
            let size = type_size(ty)
                .ok_or_else(|| self.c.err(format!("{what}: unsupported data type `{ty}`")))?;
            let b = self.binary_block(n, size, what)?;
            Ok(b.chunks_exact(size).map(|ch| be_int(ty, ch)).collect())
        } else {
            self.ascii(n, what, Cursor::i64)
        }
    }
}

fn parse_count(r: &Reader, line: usize, tok: Option<&&str>, what: &str) -> Result<usize> {
    let t = tok.ok_or_else(|| r.err_at(line, format!("missing {what}")))?;
    let v: i64 = t
        .parse()
        .map_err(|_| r.err_at(line, format!("expected {what} (an integer), found `{t}`")))?;
    if v < 0 {
        return Err(r.err_at(line, format!("{what} is negative ({v})")));
    }
    if v as u64 > r.c.data.len() as u64 {
        return Err(r.err_at(
            line,
            format!(
                "{what} = {v} is larger than the file ({} bytes)",
                r.c.data.len()
            ),
        ));
    }
    Ok(v as usize)
}

/// What the sections read so far hold; `read` hands it to `assemble` at the end.
#[derive(Default)]
struct Sections {
    points: Option<Vec<[f32; 3]>>,
    offsets: Option<Vec<usize>>,
    conn: Vec<i64>,
    types: Option<Vec<u8>>,
    point_data: Vec<DataArray>,
    cell_data: Vec<DataArray>,
    /// The attribute section now open (`POINT_DATA` or `CELL_DATA`), with its count.
    section: Option<(Attach, usize)>,
}

#[derive(Clone, Copy, PartialEq)]
enum Attach {
    Point,
    Cell,
}

impl Sections {
    fn push(&mut self, to: Attach, a: DataArray) {
        match to {
            Attach::Point => self.point_data.push(a),
            Attach::Cell => self.cell_data.push(a),
        }
    }
}

impl Reader<'_> {
    /// The four header lines: version, title, ASCII/BINARY, `DATASET UNSTRUCTURED_GRID`.
    fn header(&mut self) -> Result<()> {
        let header = std::str::from_utf8(self.c.rest_of_line())
            .unwrap_or("")
            .to_string();
        // The version is checked for form only: 4.x and 5.x differ in CELLS, which is
        // told apart by its content (an OFFSETS line or not).
        let _version: f64 = header
            .trim()
            .strip_prefix("# vtk DataFile Version")
            .and_then(|v| v.trim().parse().ok())
            .ok_or_else(|| {
                MeshIoError::at_line(
                    self.c.file.display(),
                    1,
                    format!(
                        "expected `# vtk DataFile Version x.y`, found `{}`",
                        header.trim()
                    ),
                )
            })?;
        self.c.rest_of_line(); // title
        match self.line() {
            Some((_, t)) if t[0].eq_ignore_ascii_case("ASCII") => {}
            Some((_, t)) if t[0].eq_ignore_ascii_case("BINARY") => self.binary = true,
            Some((l, t)) => {
                return Err(self.err_at(l, format!("expected ASCII or BINARY, found `{}`", t[0])))
            }
            None => {
                return Err(self
                    .c
                    .err("unexpected end of file, expected ASCII or BINARY"))
            }
        }
        match self.line() {
            Some((_, t)) if t.len() >= 2 && t[0] == "DATASET" && t[1] == "UNSTRUCTURED_GRID" => {
                Ok(())
            }
            Some((l, t)) => Err(self.err_at(
                l,
                format!(
                    "expected `DATASET UNSTRUCTURED_GRID`, found `{}`",
                    t.join(" ")
                ),
            )),
            None => Err(self.c.err("unexpected end of file, expected DATASET")),
        }
    }

    /// Skips to the blank line that ends a METADATA block.
    fn skip_metadata(&mut self) {
        while self.c.pos < self.c.data.len() {
            let l = self.c.rest_of_line();
            if l.iter().all(|b| b.is_ascii_whitespace()) {
                break;
            }
        }
    }

    /// Reads the next line if it starts with `keyword` (an optional line), else leaves the
    /// cursor where it was.
    fn optional_line(&mut self, keyword: &str) {
        let save = (self.c.pos, self.c.line);
        match self.line() {
            Some((_, t)) if t[0] == keyword => {}
            _ => (self.c.pos, self.c.line) = save,
        }
    }

    fn points(&mut self, line: usize, t: &[&str]) -> Result<Vec<[f32; 3]>> {
        let n = parse_count(self, line, t.get(1), "the point count")?;
        let ty = t.get(2).copied().unwrap_or("float");
        let v = self.values(
            n.checked_mul(3)
                .ok_or_else(|| self.err_at(line, "point count overflows"))?,
            ty,
            "POINTS",
        )?;
        Ok(v.chunks_exact(3)
            .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
            .collect())
    }

    /// `CELLS a b`, either 5.x (OFFSETS and CONNECTIVITY follow) or 4.x (one list of
    /// `k i0 … ik-1` per cell): the cell offsets and the connectivity.
    fn cells(&mut self, line: usize, t: &[&str]) -> Result<(Vec<usize>, Vec<i64>)> {
        let a = parse_count(self, line, t.get(1), "the cell count")?;
        let b = parse_count(self, line, t.get(2), "the cell list size")?;
        let save = (self.c.pos, self.c.line);
        match self.line() {
            Some((l2, t2)) if t2[0] == "OFFSETS" => self.cells_5x(a, b, l2, &t2),
            _ => {
                (self.c.pos, self.c.line) = save;
                self.cells_4x(a, b, line)
            }
        }
    }

    /// 5.x: `a` = number of offsets (cells + 1), `b` = connectivity length.
    fn cells_5x(
        &mut self,
        a: usize,
        b: usize,
        l2: usize,
        t2: &[&str],
    ) -> Result<(Vec<usize>, Vec<i64>)> {
        let ty = t2.get(1).copied().unwrap_or("vtktypeint64");
        let off = self.ints(a, ty, "OFFSETS")?;
        let conn = match self.line() {
            Some((_, t3)) if t3[0] == "CONNECTIVITY" => {
                let ty = t3.get(1).copied().unwrap_or("vtktypeint64");
                self.ints(b, ty, "CONNECTIVITY")?
            }
            _ => return Err(self.err_at(l2, "expected CONNECTIVITY after OFFSETS")),
        };
        let mut o = Vec::with_capacity(off.len().max(1));
        for (i, &x) in off.iter().enumerate() {
            if x < 0 || x as usize > conn.len() || (i > 0 && (x as usize) < o[i - 1]) {
                return Err(self.err_at(
                    l2,
                    format!(
                        "offset {i} = {x} is out of order or outside the connectivity (length {})",
                        conn.len()
                    ),
                ));
            }
            o.push(x as usize);
        }
        if o.is_empty() {
            o.push(0);
        }
        Ok((o, conn))
    }

    /// 4.x: `a` cells in one list of `b` numbers.
    fn cells_4x(&mut self, a: usize, b: usize, line: usize) -> Result<(Vec<usize>, Vec<i64>)> {
        let ty = if self.binary { "int" } else { "vtktypeint64" };
        let list = self.ints(b, ty, "CELLS")?;
        let mut o = Vec::with_capacity(a + 1);
        o.push(0usize);
        let mut conn = Vec::with_capacity(b.saturating_sub(a));
        let mut i = 0usize;
        for cell in 0..a {
            let k = *list.get(i).ok_or_else(|| {
                self.err_at(line, format!("cell {cell}: list ends early (size {b})"))
            })?;
            if k < 0 || (i + 1 + k as usize) > list.len() {
                return Err(self.err_at(
                    line,
                    format!("cell {cell}: node count {k} runs past the list (size {b})"),
                ));
            }
            conn.extend_from_slice(&list[i + 1..i + 1 + k as usize]);
            i += 1 + k as usize;
            o.push(conn.len());
        }
        if i != list.len() {
            return Err(self.err_at(
                line,
                format!("CELLS size {b} does not match the {i} numbers its {a} cells use"),
            ));
        }
        Ok((o, conn))
    }

    fn cell_types(&mut self, line: usize, t: &[&str]) -> Result<Vec<u8>> {
        let n = parse_count(self, line, t.get(1), "the cell-type count")?;
        let v = self.ints(n, "int", "CELL_TYPES")?;
        let mut ty = Vec::with_capacity(n);
        for (i, x) in v.into_iter().enumerate() {
            if !(0..=255).contains(&x) {
                return Err(self.err_at(line, format!("cell {i}: cell type {x} out of range")));
            }
            ty.push(x as u8);
        }
        Ok(ty)
    }

    /// One attribute array (`SCALARS`, `VECTORS`, `NORMALS`, `TENSORS`,
    /// `TEXTURE_COORDINATES`, `COLOR_SCALARS`) of `count` tuples.
    fn attribute(&mut self, line: usize, t: &[&str], count: usize) -> Result<DataArray> {
        let name = decode_name(
            t.get(1)
                .ok_or_else(|| self.err_at(line, "missing array name"))?,
        );
        let (ncomp, ty) = match t[0] {
            "SCALARS" => {
                let ty = t.get(2).copied().unwrap_or("float");
                let nc = match t.get(3) {
                    Some(x) => parse_count(self, line, Some(x), "the component count")?.max(1),
                    None => 1,
                };
                self.optional_line("LOOKUP_TABLE");
                (nc, ty)
            }
            "VECTORS" | "NORMALS" => (3, t.get(2).copied().unwrap_or("float")),
            "TENSORS" => (9, t.get(2).copied().unwrap_or("float")),
            "TEXTURE_COORDINATES" => (
                parse_count(self, line, t.get(2), "the dimension")?,
                t.get(3).copied().unwrap_or("float"),
            ),
            _ => (
                parse_count(self, line, t.get(2), "the component count")?,
                if self.binary {
                    "unsigned_char"
                } else {
                    "float"
                },
            ),
        };
        let n = count
            .checked_mul(ncomp)
            .ok_or_else(|| self.err_at(line, "array size overflows"))?;
        let values = self.values(n, ty, &format!("array `{name}`"))?;
        Ok(DataArray {
            name,
            ncomp,
            values,
        })
    }

    /// `FIELD name n`: n arrays; those with one tuple per point or cell of the open
    /// attribute section become its arrays, the others (time, …) are skipped.
    fn field(&mut self, line: usize, t: &[&str], s: &mut Sections) -> Result<()> {
        let n = parse_count(self, line, t.get(2), "the field array count")?;
        for _ in 0..n {
            let (l, ft) = self
                .line()
                .ok_or_else(|| self.c.err("unexpected end of file in FIELD"))?;
            if ft[0] == "NULL_ARRAY" {
                continue;
            }
            let name = decode_name(ft[0]);
            let nc = parse_count(self, l, ft.get(1), "the component count")?;
            let nt = parse_count(self, l, ft.get(2), "the tuple count")?;
            let ty = ft.get(3).copied().unwrap_or("float");
            let total = nc
                .checked_mul(nt)
                .ok_or_else(|| self.err_at(l, "array size overflows"))?;
            let values = self.values(total, ty, &format!("field array `{name}`"))?;
            // VTK 5+ may follow an array with a METADATA block.
            let save = (self.c.pos, self.c.line);
            match self.line() {
                Some((_, t2)) if t2[0] == "METADATA" => self.skip_metadata(),
                _ => (self.c.pos, self.c.line) = save,
            }
            let a = DataArray {
                name,
                ncomp: nc.max(1),
                values,
            };
            match s.section {
                Some((to, count)) if nt == count => s.push(to, a),
                _ => {} // data-set level field data (time, …): not a mesh attribute
            }
        }
        Ok(())
    }
}

pub fn read(path: &Path, data: &[u8], opts: &ReadOptions) -> Result<LoadedMesh> {
    let mut r = Reader {
        c: Cursor::new(path, data),
        binary: false,
    };
    r.header()?;
    let mut s = Sections::default();
    while let Some((line, t)) = r.line() {
        match t[0] {
            "POINTS" => s.points = Some(r.points(line, &t)?),
            "METADATA" => r.skip_metadata(),
            "CELLS" => {
                let (offsets, conn) = r.cells(line, &t)?;
                (s.offsets, s.conn) = (Some(offsets), conn);
            }
            "CELL_TYPES" => s.types = Some(r.cell_types(line, &t)?),
            "POINT_DATA" | "CELL_DATA" => {
                let to = if t[0] == "POINT_DATA" {
                    Attach::Point
                } else {
                    Attach::Cell
                };
                s.section = Some((to, parse_count(&r, line, t.get(1), "the data count")?));
            }
            "SCALARS"
            | "VECTORS"
            | "NORMALS"
            | "TENSORS"
            | "TEXTURE_COORDINATES"
            | "COLOR_SCALARS" => {
                let Some((to, count)) = s.section else {
                    return Err(r.err_at(line, format!("{} before POINT_DATA or CELL_DATA", t[0])));
                };
                let a = r.attribute(line, &t, count)?;
                s.push(to, a);
            }
            "LOOKUP_TABLE" => {
                let n = parse_count(&r, line, t.get(2), "the table size")?;
                let ty = if r.binary { "unsigned_char" } else { "float" };
                r.values(n.saturating_mul(4), ty, "LOOKUP_TABLE")?;
            }
            "FIELD" => r.field(line, &t, &mut s)?,
            other => return Err(r.err_at(line, format!("unknown keyword `{other}`"))),
        }
    }
    let points = s
        .points
        .ok_or_else(|| MeshIoError::in_file(path.display(), "no POINTS section"))?;
    let offsets = s
        .offsets
        .ok_or_else(|| MeshIoError::in_file(path.display(), "no CELLS section"))?;
    let types = s
        .types
        .ok_or_else(|| MeshIoError::in_file(path.display(), "no CELL_TYPES section"))?;
    if types.len() + 1 != offsets.len() {
        return Err(MeshIoError::in_file(
            path.display(),
            format!(
                "CELLS has {} cells but CELL_TYPES {}",
                offsets.len() - 1,
                types.len()
            ),
        ));
    }
    let u = Unstructured {
        points,
        offsets,
        connectivity: s.conn,
        types,
        point_data: s.point_data,
        cell_data: s.cell_data,
    };
    assemble(&path.display().to_string(), u, opts)
}

/// Legacy BINARY (big-endian) version 4.2, tets only, float32 points and scalar:
/// every bit survives a round trip.
pub fn write(mesh: &TetMesh, scalar_name: &str) -> Vec<u8> {
    let (nv, nt) = (mesh.num_vertices(), mesh.num_tets());
    let mut b = Vec::with_capacity(nv * 16 + nt * 21 + 256);
    b.extend_from_slice(
        b"# vtk DataFile Version 4.2\nptkit tet mesh\nBINARY\nDATASET UNSTRUCTURED_GRID\n",
    );
    b.extend_from_slice(format!("POINTS {nv} float\n").as_bytes());
    for p in &mesh.positions {
        for c in p {
            b.extend_from_slice(&c.to_be_bytes());
        }
    }
    b.extend_from_slice(format!("\nCELLS {nt} {}\n", nt * 5).as_bytes());
    for t in &mesh.tets {
        b.extend_from_slice(&4i32.to_be_bytes());
        for &v in t {
            b.extend_from_slice(&(v as i32).to_be_bytes());
        }
    }
    b.extend_from_slice(format!("\nCELL_TYPES {nt}\n").as_bytes());
    for _ in 0..nt {
        b.extend_from_slice(&10i32.to_be_bytes());
    }
    b.extend_from_slice(
        format!(
            "\nPOINT_DATA {nv}\nSCALARS {} float 1\nLOOKUP_TABLE default\n",
            encode_name(scalar_name)
        )
        .as_bytes(),
    );
    for s in &mesh.scalars {
        b.extend_from_slice(&s.to_be_bytes());
    }
    b.push(b'\n');
    b
}
