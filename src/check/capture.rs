//! A case's GPU work as a self-contained bundle (`ptkit capture`), and its replay on any
//! adapter and runtime (`ptkit replay`), gated against the oracle image it carries: a
//! failing case a user can attach to a bug report for a browser, a driver or wgpu.
//!
//! A bundle is a folder:
//! - `ops.jsonl`: every op of the render ([`crate::gpu::api::ops`]), one per line, from
//!   a fresh device (nothing created before is named); an op with bytes says where
//!   they lie in `data.bin` (`"at"`, `"bytes"`);
//! - `data.bin`: those bytes;
//! - `gpu.exr`, `oracle.exr`, `budget.exr`: the image the capturing adapter drew, the
//!   oracle's image in the GPU's order and the per-pixel budget (L2's, for the
//!   capturing adapter's rasterizer);
//! - `manifest.json`: what was captured, where, and each file's size and SHA-256, so
//!   that a truncated or edited bundle is refused by name.

use super::{budget, Case};
use crate::gpu::api::ops::Op;
use crate::gpu::{GpuContext, GpuDevice, GpuRenderOptions, TargetFormat};
use crate::reference::psi::PsiTable;
use crate::reference::Image;
use crate::Method;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The bundle layout this ptkit writes and reads.
pub const FORMAT: &str = "ptkit-capture";
pub const VERSION: u32 = 1;
const FILES: [&str; 5] = [
    "ops.jsonl",
    "data.bin",
    "gpu.exr",
    "oracle.exr",
    "budget.exr",
];

#[derive(Debug, thiserror::Error)]
pub enum CaptureError {
    #[error(transparent)]
    Check(#[from] super::CheckError),
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Image(#[from] crate::image_io::ImageIoError),
    #[error(transparent)]
    Oracle(#[from] crate::reference::raycast::RenderError),
    #[error(transparent)]
    Integrate(#[from] crate::reference::integrate::IntegrateError),
    #[error(transparent)]
    Tf(#[from] crate::reference::TfError),
    #[error("{}: {cause}", path.display())]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// A bundle file that is not what its manifest says, or not readable as such.
    #[error("{}: {what}", path.display())]
    Bundle { path: PathBuf, what: String },
    #[error("capturing recorded no read-back of the image")]
    NoImageRead,
}

/// `manifest.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    pub format: String,
    pub version: u32,
    /// The ptkit that wrote it (`CARGO_PKG_VERSION`).
    pub ptkit: String,
    pub case: String,
    pub method: String,
    /// The adapter that captured it.
    pub adapter: String,
    /// That adapter's rasterizer properties, which the budget assumes.
    pub rasterizer: String,
    pub width: u32,
    pub height: u32,
    /// "Rgba32Float" or "Rgba16Float".
    pub target_format: String,
    /// The op (0-based) whose reply is the image.
    pub image_read: usize,
    pub ops: usize,
    /// File name → size in bytes and SHA-256 (hex).
    pub files: BTreeMap<String, FileDigest>,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileDigest {
    pub bytes: u64,
    pub sha256: String,
}

fn digest(bytes: &[u8]) -> FileDigest {
    let hash = Sha256::digest(bytes);
    FileDigest {
        bytes: bytes.len() as u64,
        sha256: hash.iter().map(|b| format!("{b:02x}")).collect(),
    }
}

/// A case's GPU work and the images it is judged by.
pub struct Capture {
    pub manifest: Manifest,
    pub ops: Vec<(Op, Vec<u8>)>,
    pub gpu: Image,
    pub oracle: Image,
    pub budget: Image,
}

/// Renders `case` with `method` on the chosen adapter from a fresh device, recording
/// every op, and computes the oracle image and budget L2 would judge it by.
pub fn capture_case(
    case: &Case,
    method: Method,
    psi_size: usize,
    tf_texels: usize,
) -> Result<Capture, CaptureError> {
    // The rasterizer's properties come from a device of their own, so that the
    // recorded one holds the render alone.
    let raster = {
        let probe_ctx = GpuContext::new().map_err(crate::gpu::GpuError::from)?;
        crate::gpu::coverage_probe::probe_rasterizer(&probe_ctx)?.properties
    };
    // Without timestamp queries, which the image does not need and some adapters
    // (Dawn's OpenGL ES) lack.
    let ctx = GpuContext::new()
        .map_err(crate::gpu::GpuError::from)?
        .without_timestamps();
    let seen_tf = method.seen_tf(&case.tf, tf_texels)?;
    let preint = match method {
        Method::PreIntegrated => {
            let table_tf = case.tf.table_tf(tf_texels)?;
            Some(super::PreintCache::default().get(&table_tf, tf_texels, case))
        }
        _ => None,
    };
    let psi = PsiTable::build(psi_size);
    let opts = GpuRenderOptions {
        tf_texels,
        psi_size,
        preint: preint.clone(),
        ..Default::default()
    };
    ctx.device.runtime().start_recording();
    let gpu = crate::gpu::render_gpu(&ctx, &case.mesh, &case.camera, &case.tf, method, &opts)?;
    let ops = ctx
        .device
        .runtime()
        .take_recording()
        .unwrap_or_default()
        .ops;
    let image_read = ops
        .iter()
        .rposition(|(op, _)| matches!(op, Op::MapRead { .. }))
        .ok_or(CaptureError::NoImageRead)?;
    let (oracle, integrator) =
        super::run::oracle_in_order(case, method, &seen_tf, &psi, preint.as_deref(), &gpu.order)?;
    let budget = budget::budget_images(
        &case.mesh,
        &case.camera,
        &[(&seen_tf, &integrator)],
        &gpu.order,
        raster,
    )
    .remove(0);
    let manifest = Manifest {
        format: FORMAT.into(),
        version: VERSION,
        ptkit: env!("CARGO_PKG_VERSION").into(),
        case: case.name.clone(),
        method: method.name().into(),
        adapter: ctx.adapter.to_string(),
        rasterizer: raster.label(),
        width: case.camera.width,
        height: case.camera.height,
        target_format: format!("{:?}", ctx.target_format),
        image_read,
        ops: ops.len(),
        files: BTreeMap::new(),
    };
    Ok(Capture {
        manifest,
        ops,
        gpu: gpu.image,
        oracle,
        budget,
    })
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CaptureError + '_ {
    move |cause| CaptureError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

/// Writes `cap` as a bundle into `dir` (made if missing).
pub fn write_bundle(dir: &Path, cap: &Capture) -> Result<Manifest, CaptureError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut ops = Vec::new();
    let mut data = Vec::new();
    for (op, bytes) in &cap.ops {
        let mut line = serde_json::to_string(op).expect("ops serialize");
        if !bytes.is_empty() {
            line.pop();
            line.push_str(&format!(
                ",\"at\":{},\"bytes\":{}}}",
                data.len(),
                bytes.len()
            ));
            data.extend_from_slice(bytes);
        }
        ops.extend_from_slice(line.as_bytes());
        ops.push(b'\n');
    }
    let mut manifest = cap.manifest.clone();
    for (name, bytes) in [("ops.jsonl", &ops), ("data.bin", &data)] {
        let path = dir.join(name);
        std::fs::write(&path, bytes).map_err(io(&path))?;
    }
    for (name, image) in [
        ("gpu.exr", &cap.gpu),
        ("oracle.exr", &cap.oracle),
        ("budget.exr", &cap.budget),
    ] {
        crate::image_io::write_exr(&dir.join(name), image)?;
    }
    for name in FILES {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).map_err(io(&path))?;
        manifest.files.insert(name.into(), digest(&bytes));
    }
    let path = dir.join("manifest.json");
    let mut f = std::fs::File::create(&path).map_err(io(&path))?;
    f.write_all(
        serde_json::to_string_pretty(&manifest)
            .expect("manifest")
            .as_bytes(),
    )
    .map_err(io(&path))?;
    Ok(manifest)
}

fn bundle_error(path: &Path, what: impl Into<String>) -> CaptureError {
    CaptureError::Bundle {
        path: path.to_path_buf(),
        what: what.into(),
    }
}

/// Reads and verifies the bundle in `dir`: the manifest's format, version and ptkit,
/// each file's size and digest, every op line.
pub fn read_bundle(dir: &Path) -> Result<Capture, CaptureError> {
    let mpath = dir.join("manifest.json");
    let text = std::fs::read_to_string(&mpath).map_err(io(&mpath))?;
    let manifest: Manifest = serde_json::from_str(&text)
        .map_err(|e| bundle_error(&mpath, format!("not a capture manifest: {e}")))?;
    if manifest.format != FORMAT || manifest.version != VERSION {
        return Err(bundle_error(
            &mpath,
            format!(
                "format {:?} version {}; this ptkit reads {FORMAT:?} version {VERSION}",
                manifest.format, manifest.version
            ),
        ));
    }
    if manifest.ptkit != env!("CARGO_PKG_VERSION") {
        return Err(bundle_error(
            &mpath,
            format!(
                "written by ptkit {}, this is ptkit {}: capture the case again with this version",
                manifest.ptkit,
                env!("CARGO_PKG_VERSION")
            ),
        ));
    }
    let mut contents = BTreeMap::new();
    for name in FILES {
        let path = dir.join(name);
        let want = manifest
            .files
            .get(name)
            .ok_or_else(|| bundle_error(&mpath, format!("lists no {name}")))?;
        let bytes = std::fs::read(&path).map_err(io(&path))?;
        let got = digest(&bytes);
        if got.bytes != want.bytes {
            return Err(bundle_error(
                &path,
                format!(
                    "{} bytes, the manifest says {} (truncated or replaced)",
                    got.bytes, want.bytes
                ),
            ));
        }
        if got.sha256 != want.sha256 {
            return Err(bundle_error(
                &path,
                "content differs from the manifest's SHA-256 (edited after capture)",
            ));
        }
        contents.insert(name, bytes);
    }
    let opath = dir.join("ops.jsonl");
    let data = &contents["data.bin"];
    let mut ops = Vec::new();
    for (i, line) in contents["ops.jsonl"].split(|&b| b == b'\n').enumerate() {
        if line.is_empty() {
            continue;
        }
        let at = |what: String| bundle_error(&opath, format!("line {}: {what}", i + 1));
        let v: serde_json::Value =
            serde_json::from_slice(line).map_err(|e| at(format!("not JSON: {e}")))?;
        let (off, n) = (
            v["at"].as_u64().unwrap_or(0),
            v["bytes"].as_u64().unwrap_or(0),
        );
        let bytes = data
            .get(off as usize..(off + n) as usize)
            .ok_or_else(|| at(format!("bytes {off}..{} lie outside data.bin", off + n)))?
            .to_vec();
        let op: Op = serde_json::from_value(v).map_err(|e| at(format!("not an op: {e}")))?;
        ops.push((op, bytes));
    }
    if ops.len() != manifest.ops
        || !matches!(ops.get(manifest.image_read), Some((Op::MapRead { .. }, _)))
    {
        return Err(bundle_error(
            &opath,
            format!(
                "{} ops, the manifest says {} with the image read by op {}",
                ops.len(),
                manifest.ops,
                manifest.image_read
            ),
        ));
    }
    let image = |name: &str| -> Result<Image, CaptureError> {
        let img = crate::image_io::read_exr(&dir.join(name))?.image;
        if (img.width, img.height) != (manifest.width, manifest.height) {
            return Err(bundle_error(
                &dir.join(name),
                format!(
                    "{}x{}, the manifest says {}x{}",
                    img.width, img.height, manifest.width, manifest.height
                ),
            ));
        }
        Ok(img)
    };
    Ok(Capture {
        gpu: image("gpu.exr")?,
        oracle: image("oracle.exr")?,
        budget: image("budget.exr")?,
        manifest,
        ops,
    })
}

/// What a replay drew and how it compares.
pub struct Replay {
    pub image: Image,
    /// Pixels whose four channels differ in any bit from the captured image.
    pub differing_pixels: usize,
    /// Largest channel difference from the captured image.
    pub max_difference: f32,
    /// The replayed image against the bundle's oracle image and budget.
    pub l2: super::l2::L2Outcome,
    pub seconds: f64,
}

/// Runs the bundle's ops on `gpu` (a fresh device) and judges the image it reads back.
pub fn replay(gpu: &GpuDevice, cap: &Capture) -> Result<Replay, CaptureError> {
    let m = &cap.manifest;
    let format = match m.target_format.as_str() {
        "Rgba32Float" => TargetFormat::Rgba32Float,
        "Rgba16Float" => TargetFormat::Rgba16Float,
        f => {
            return Err(bundle_error(
                Path::new("manifest.json"),
                format!("target format {f:?}"),
            ))
        }
    };
    let start = std::time::Instant::now();
    let rt = gpu.device.runtime();
    let mut bytes = None;
    for (i, (op, data)) in cap.ops.iter().enumerate() {
        let reply = rt.run(op.clone(), data).map_err(|e| gpu.exec_error(e))?;
        if i == m.image_read {
            if let crate::gpu::api::ops::Reply::Bytes(b) = reply {
                bytes = Some(b);
            }
        }
    }
    let bytes = bytes.ok_or(CaptureError::NoImageRead)?;
    let image = crate::gpu::readback::decode_target(&bytes, format, m.width, m.height);
    let mut differing_pixels = 0;
    let mut max_difference = 0.0f32;
    for (a, b) in image.pixels.iter().zip(&cap.gpu.pixels) {
        if a.iter().zip(b).any(|(x, y)| x.to_bits() != y.to_bits()) {
            differing_pixels += 1;
        }
        for (x, y) in a.iter().zip(b) {
            max_difference = max_difference.max((x - y).abs());
        }
    }
    let l2 = super::l2::compare_images(&image, &cap.oracle, &cap.budget);
    Ok(Replay {
        image,
        differing_pixels,
        max_difference,
        l2,
        seconds: start.elapsed().as_secs_f64(),
    })
}
