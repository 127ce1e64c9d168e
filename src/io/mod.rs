//! Mesh readers and writers (.off, VTK legacy, VTK XML, PLOT3D), built-in meshes and
//! the splitting of non-tet cells. Specs and formats are described in `docs/formats.md`.

use crate::file_error::FileError;
use error::Result;
use ptkit_reference::TetMesh;
use std::path::{Path, PathBuf};

mod cells;
mod error;
mod grid;
mod loaded;
mod off;
mod plot3d;
pub mod synth;
mod text;
mod vtk_legacy;
mod vtk_legacy_data;
mod vtu;
mod vtu_data;
mod xml;

pub use cells::{assemble, split_cell_count, CellType, DataArray, Unstructured};
pub use error::{MeshIoError, Place};
pub use grid::structured_tets;
pub use loaded::{CellDataMode, HexSplit, LoadedMesh, ReadOptions};

/// The data-set folder: `PTKIT_DATASETS` if set; else the first `shared/datasets`
/// found beside the current directory or one of its ancestors (`../shared/datasets`
/// for a checkout next to `shared/`), then the same search from this crate's source
/// tree (so worktrees one level deeper find it too).
pub fn datasets_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("PTKIT_DATASETS") {
        let p = PathBuf::from(d);
        return p.is_dir().then_some(p);
    }
    let starts = [
        std::env::current_dir().ok(),
        Some(PathBuf::from(env!("CARGO_MANIFEST_DIR"))),
    ];
    for start in starts.into_iter().flatten() {
        for dir in start.ancestors().skip(1) {
            let p = dir.join("shared/datasets");
            if p.is_dir() {
                return Some(p);
            }
        }
    }
    None
}

/// Reads a mesh from a spec: a file path (format from extension/content) or a
/// built-in name. See `docs/formats.md`.
pub fn read_mesh(spec: &str, opts: &ReadOptions) -> Result<LoadedMesh> {
    if let Some(rest) = spec.strip_prefix("builtin:") {
        return synth::builtin(rest, opts);
    }
    if let Some(name) = spec.strip_prefix("nasa:") {
        let file = match name {
            "bluntfin" => "bluntfinxyz.bin",
            "comb" => "combxyz.bin",
            "post" => "postxyz.bin",
            _ => {
                return Err(MeshIoError::Spec(format!(
                    "unknown NASA data set `{name}` in `{spec}` (expected bluntfin, comb or post)"
                )))
            }
        };
        let dir = datasets_dir().ok_or_else(|| {
            MeshIoError::Spec(format!("`{spec}`: data-set folder not found (set PTKIT_DATASETS or place it at ../shared/datasets)"))
        })?;
        let mut m = plot3d::read(&dir.join(file), opts)?;
        m.source = format!("{spec} ({})", dir.join(file).display());
        return Ok(m);
    }
    let path = Path::new(spec);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    if matches!(ext.as_str(), "bin" | "xyz" | "x" | "p3d") {
        let mut m = plot3d::read(path, opts)?;
        m.source = path.display().to_string();
        return Ok(m);
    }
    let data = std::fs::read(path).map_err(|cause| FileError::Read {
        path: path.to_path_buf(),
        cause,
    })?;
    let head = &data[..data.len().min(256)];
    let starts = |m: &[u8]| head.windows(m.len()).any(|w| w == m);
    let mut loaded = match ext.as_str() {
        "vtk" => {
            if !head.starts_with(b"# vtk DataFile") {
                return Err(MeshIoError::at_byte(path.display(), 0, "not a legacy VTK file (expected `# vtk DataFile Version`)"));
            }
            vtk_legacy::read(path, &data, opts)?
        }
        "vtu" => {
            if !starts(b"<VTKFile") {
                return Err(MeshIoError::in_file(path.display(), "not a VTK XML file (no `<VTKFile` element in the first bytes)"));
            }
            vtu::read(path, &data, opts)?
        }
        "off" => off::read(path, &data)?,
        _ if head.starts_with(b"# vtk DataFile") => vtk_legacy::read(path, &data, opts)?,
        _ if starts(b"<VTKFile") => vtu::read(path, &data, opts)?,
        _ => return Err(MeshIoError::in_file(path.display(), "unknown mesh format (expected .off, .vtk, .vtu or a PLOT3D xyz .bin; built-ins are `builtin:NAME`, NASA sets `nasa:NAME`)")),
    };
    loaded.source = path.display().to_string();
    Ok(loaded)
}

/// A mesh file format, for [`read_mesh_bytes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    Off,
    VtkLegacy,
    Vtu,
}

/// Reads a mesh file already in memory (for fuzzing and embedding); `name` stands for
/// the file in error messages. PLOT3D, which needs two files, is
/// [`read_plot3d_bytes`].
pub fn read_mesh_bytes(
    name: &str,
    data: &[u8],
    format: MeshFormat,
    opts: &ReadOptions,
) -> Result<LoadedMesh> {
    let path = Path::new(name);
    let mut loaded = match format {
        MeshFormat::Off => off::read(path, data)?,
        MeshFormat::VtkLegacy => vtk_legacy::read(path, data, opts)?,
        MeshFormat::Vtu => vtu::read(path, data, opts)?,
    };
    loaded.source = name.to_string();
    Ok(loaded)
}

/// Reads a PLOT3D whole-grid XYZ file and its Q file, both in memory.
pub fn read_plot3d_bytes(
    name: &str,
    xyz: &[u8],
    q: &[u8],
    opts: &ReadOptions,
) -> Result<LoadedMesh> {
    let path = Path::new(name);
    let q_name = plot3d::q_path(path).unwrap_or_else(|| path.with_extension("q"));
    let mut loaded = plot3d::read_bytes(path, xyz, opts, || Ok((q_name, q.to_vec())))?;
    loaded.source = name.to_string();
    Ok(loaded)
}

/// Writes a mesh; the format follows the extension (.off, .vtk, .vtu). The file is
/// written to a temporary name first, so an error leaves no partial output.
pub fn write_mesh(path: &Path, mesh: &TetMesh, scalar_name: &str) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    let bytes = match ext.as_str() {
        "off" => off::write(mesh),
        "vtk" => vtk_legacy::write(mesh, scalar_name),
        "vtu" => vtu::write(mesh, scalar_name),
        _ => {
            return Err(MeshIoError::in_file(
                path.display(),
                "cannot write this format (expected .off, .vtk or .vtu)",
            ))
        }
    };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".ptkit-tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, &bytes).map_err(|cause| FileError::Write {
        path: path.to_path_buf(),
        cause,
    })?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        FileError::Write {
            path: path.to_path_buf(),
            cause: e,
        }
    })?;
    Ok(())
}

/// Counts faces by how many tets share them: (boundary = 1, interior = 2, > 2).
pub fn face_counts(tets: &[[u32; 4]]) -> (usize, usize, usize) {
    let mut faces: Vec<[u32; 3]> = Vec::with_capacity(tets.len() * 4);
    for t in tets {
        for skip in 0..4 {
            let mut f = [0u32; 3];
            let mut k = 0;
            for (i, &v) in t.iter().enumerate() {
                if i != skip {
                    f[k] = v;
                    k += 1;
                }
            }
            f.sort_unstable();
            faces.push(f);
        }
    }
    rayon::slice::ParallelSliceMut::par_sort_unstable(&mut faces[..]);
    let (mut b, mut i, mut n) = (0, 0, 0);
    let mut at = 0;
    while at < faces.len() {
        let mut end = at + 1;
        while end < faces.len() && faces[end] == faces[at] {
            end += 1;
        }
        match end - at {
            1 => b += 1,
            2 => i += 1,
            _ => n += 1,
        }
        at = end;
    }
    (b, i, n)
}
