//! `ptkit check`: the GPU pipeline against the oracle on levels L1 (per-tet records)
//! and L2 (images with the same method, the GPU's order and the same tables) of
//! DESIGN.md's verification ladder. Tolerances: docs/tolerances.md.

pub mod budget;
pub mod corpus;
pub mod f32_bounds;
pub mod l1;
pub mod l2;
pub mod l3;
pub mod l4;

use crate::gpu::{GpuContext, GpuRenderOptions};
use crate::reference::integrate::PsiSource;
use crate::reference::preint::PreIntTable;
use crate::reference::psi::{PsiLookup, PsiTable};
use crate::reference::raycast::{RayOrder, RenderSettings};
use crate::reference::Image;
use crate::Method;
use crate::TransferFunction;
pub use corpus::Case;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;

/// `check`'s error (the levels, L3, L4): the typed error of the stage that failed,
/// unchanged (`transparent`), or the output folder that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Order(#[from] crate::order::OrderError),
    /// A TF the oracle cannot sample into a table.
    #[error(transparent)]
    Tf(#[from] crate::reference::TfError),
    #[error(transparent)]
    Oracle(#[from] crate::reference::raycast::RenderError),
    #[error(transparent)]
    Integrate(#[from] crate::reference::integrate::IntegrateError),
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),
    #[error(transparent)]
    ErrorMaps(#[from] crate::compare::ErrorMapsError),
    #[error(transparent)]
    Image(#[from] crate::image_io::ImageIoError),
    /// The folder for failing cases' images cannot be made.
    #[error("{}: cannot create: {cause}", path.display())]
    OutDir {
        path: PathBuf,
        cause: std::io::Error,
    },
}

pub type Result<T, E = CheckError> = std::result::Result<T, E>;

impl CheckError {
    /// The [`crate::gpu::NoAdapter`] inside, if that is what this is.
    pub fn no_adapter(&self) -> Option<&crate::gpu::NoAdapter> {
        match self {
            CheckError::Gpu(e) => e.no_adapter(),
            _ => None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct CheckOptions {
    pub methods: Vec<Method>,
    pub psi_size: usize,
    pub tf_texels: usize,
    /// Where failing cases leave their images and error maps.
    pub out_dir: PathBuf,
    /// Every L2 comparison leaves its maps there, not only the failing ones.
    pub all_maps: bool,
    /// The visibility order the GPU draws (and the oracle reproduces for L2).
    pub order: crate::order::Order,
    /// Where the GPU's centroid sort runs (the oracle replays the order it produced).
    pub sort: crate::gpu::SortBackend,
    /// The adapter's rasterizer for the L2 budget (`gpu::coverage_probe`), or
    /// `RasterProperties::CONFORMANT`.
    pub raster: crate::raster_rule::RasterProperties,
}

/// One line of the gate's table.
#[derive(Clone, Debug, Serialize)]
pub struct LevelResult {
    pub case: String,
    pub level: &'static str,
    pub method: Option<Method>,
    /// L1: worst conditioned ulps (or class failures); L2: worst error / tolerance.
    pub worst: f64,
    pub tolerance: f64,
    pub pass: bool,
    pub detail: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l1: Option<l1::L1Outcome>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l2: Option<l2::L2Outcome>,
}

/// Pre-integration tables already built, by (seen TF, l_max): the single-tet corpus
/// shares one.
#[derive(Default)]
pub struct PreintCache(Vec<(TransferFunction, u64, Arc<PreIntTable>)>);

impl PreintCache {
    fn get(
        &mut self,
        seen_tf: &TransferFunction,
        tf_texels: usize,
        case: &Case,
    ) -> Arc<PreIntTable> {
        let l_max = case
            .preint_l_max
            .unwrap_or_else(|| crate::gpu::tables::max_edge(&case.mesh));
        if let Some((_, _, t)) = self
            .0
            .iter()
            .find(|(tf, l, _)| tf == seen_tf && *l == l_max.to_bits())
        {
            return t.clone();
        }
        let t = Arc::new(crate::gpu::tables::preint_with_l_max_cached(
            seen_tf, tf_texels, l_max,
        ));
        self.0.push((seen_tf.clone(), l_max.to_bits(), t.clone()));
        t
    }
}

/// Mesh sizes whose draw level also runs frames on kept buffers: big enough for
/// the culled frame's chunk to leave whole scan blocks of the previous frame past its
/// count (256 records per block), small enough to cost little.
const REUSE_TETS: std::ops::RangeInclusive<u32> = 1_000..=100_000;

/// `tf` with τ = 0 below `cut`: its points there zeroed, and a τ = 0 point at the cut
/// (so that the cut need not fall on a point).
fn transparent_below(tf: &TransferFunction, cut: f64) -> TransferFunction {
    let mut points: Vec<crate::reference::TfPoint> = tf
        .points()
        .iter()
        .map(|p| crate::reference::TfPoint {
            tau: if p.s < cut { 0.0 } else { p.tau },
            ..*p
        })
        .collect();
    if let Some(i) = points.iter().position(|p| p.s > cut) {
        if i > 0 && points[i - 1].s < cut {
            let k = tf.eval(cut).0;
            points.insert(
                i,
                crate::reference::TfPoint {
                    s: cut,
                    k,
                    tau: 0.0,
                },
            );
        }
    }
    TransferFunction::new(points).unwrap_or_else(|_| tf.clone())
}

/// Level `draw`'s culled frames on kept buffers, in the order they draw after the
/// case's own frame: each TF transparent below a cut.
/// * The middle of the domain.
/// * Where one is, the nearest cut above it whose count is ≡ 0 or 255 mod the
///   compaction's scan block (`SCAN_GROUP` records) and at least a block below the
///   middle frame's. There the scan's block count sits on its rounding edge, and one
///   block too many (mutant #798) reads the total of a block that this frame
///   did not write and the one before did.
///
/// Other stale reads past the count (#769, #838) show best where the count falls inside
/// a block, which the middle frame's mostly does.
fn culled_frames(
    case: &Case,
    method: Method,
    opts: &GpuRenderOptions,
) -> Result<Vec<TransferFunction>> {
    let block = crate::gpu::layout::SCAN_GROUP as usize;
    let all: Vec<u32> = (0..case.mesh.num_tets() as u32).collect();
    let drawn = |tf: &TransferFunction| -> Result<usize> {
        Ok(match crate::gpu::empty_space(tf, method, opts)? {
            Some(space) => crate::gpu::cull::cull_order(&case.mesh, &all, &space).len(),
            None => all.len(),
        })
    };
    let (s0, s1) = case.tf.domain();
    let at = |f: f64| transparent_below(&case.tf, s0 + f * (s1 - s0));
    let middle = at(0.5);
    let middle_drawn = drawn(&middle)?;
    let mut frames = vec![middle];
    // Cuts at texel centres, where the counts change, up to 0.95 of the domain.
    let texels = opts.tf_texels.max(2);
    for k in 0..(0.45 * texels as f64) as usize {
        let tf = at(0.5 + (k as f64 + 0.5) / texels as f64);
        let count = drawn(&tf)?;
        let edge = count % block == 0 || count % block == block - 1;
        if count >= block - 1 && edge && middle_drawn > count.div_ceil(block) * block {
            frames.push(tf);
            break;
        }
    }
    Ok(frames)
}

/// The full draw (12 vertices per tet through `raster_vs` / `raster_split_vs`, no
/// frustum cull) must give the compacted draw's image bit for bit (docs/gpu.md): the
/// gate's L2 runs the compacted draw, so without this a bug in the other path, which
/// users reach with `--no-compact`, would pass. One method per case, chosen by the case
/// name, so the corpus covers every method's vertex path for the cost of one render.
///
/// On meshes of `REUSE_TETS` tets the compacted draw runs more frames on one [`Scene`],
/// as a viewer's frames do: the case's own frame (in reverse order), then the
/// `culled_frames`, each with a TF transparent below a cut, which the empty-space cull
/// thins, so that its chunk is shorter than the compaction buffers kept from the frame
/// before, whose lists, records and block totals lie past its count. Each such frame
/// must give a fresh scene's render of it bit for bit. In the fresh buffers of every
/// other render those entries are zero, so a read past the chunk's count goes unseen
/// there (mutants #769, #838 and #798).
fn draw_paths_result(
    ctx: &GpuContext,
    case: &Case,
    gpu_base: &GpuRenderOptions,
    runs: &[MethodRun<'_>],
) -> Result<Option<LevelResult>> {
    if runs.is_empty() {
        return Ok(None);
    }
    let k = case
        .name
        .bytes()
        .fold(0usize, |a, b| a.wrapping_mul(31).wrapping_add(b as usize))
        % runs.len();
    let (method, _, compacted, _, _) = &runs[k];
    let mut scene = crate::gpu::Scene::new(ctx, &case.mesh)?;
    let n_tets = scene.gmesh.n_tets;
    let reuse = REUSE_TETS.contains(&n_tets);
    let same_order = GpuRenderOptions {
        order: Some(compacted.order.clone()),
        ..gpu_base.clone()
    };
    let differ = |a: &crate::reference::Image, b: &crate::reference::Image| {
        a.pixels
            .iter()
            .zip(&b.pixels)
            .filter(|(a, b)| a.map(f32::to_bits) != b.map(f32::to_bits))
            .count()
    };
    let (reused, reuse_detail) = if reuse {
        // The previous frame draws in reverse, so that the records it leaves past the
        // next frame's count are the back-most tets, which that frame mostly draws too:
        // one drawn again from a stale list shows.
        let reversed = GpuRenderOptions {
            order: Some(compacted.order.iter().rev().copied().collect()),
            ..gpu_base.clone()
        };
        scene.render(&case.camera, &case.tf, *method, &reversed)?;
        let block = crate::gpu::layout::SCAN_GROUP as usize;
        let mut reused = 0;
        let mut frames = Vec::new();
        for cut in culled_frames(case, *method, gpu_base)? {
            let kept = scene.render(&case.camera, &cut, *method, &same_order)?;
            let fresh = crate::gpu::Scene::new(ctx, &case.mesh)?.render(
                &case.camera,
                &cut,
                *method,
                &same_order,
            )?;
            let n = differ(&kept.image, &fresh.image);
            reused += n;
            let drawn = kept.timings.drawn;
            frames.push(format!(
                "{} culled ({drawn} drawn, ≡ {} mod {block}): {n} differ",
                kept.timings.tets - drawn,
                drawn % block
            ));
        }
        let detail = format!(
            "; frames of {} tets on the kept buffers vs fresh ones, {}",
            n_tets,
            frames.join(", ")
        );
        (reused, detail)
    } else {
        (0, String::new())
    };
    // Three pages or more (a mesh of a few hundred tets and up), as a mesh larger than
    // one storage binding would be: pass 1 then classifies each page's tets in its own
    // dispatch, and a slip in the page arithmetic reads another page's tets.
    scene.gmesh.limit_page_tets(ctx, n_tets.div_ceil(3));
    let pages = n_tets.div_ceil(scene.gmesh.page_tets.max(1));
    let full = scene.render(
        &case.camera,
        &case.tf,
        *method,
        &GpuRenderOptions {
            draw: crate::gpu::DrawOptions {
                compact: false,
                frustum: false,
            },
            ..same_order
        },
    )?;
    let full_differ = differ(&full.image, &compacted.image);
    Ok(Some(LevelResult {
        case: case.name.clone(),
        level: "draw",
        method: None,
        worst: (full_differ + reused) as f64,
        tolerance: 0.0,
        pass: full_differ + reused == 0,
        detail: format!(
            "{method}: full draw ({pages} tet page{}) vs compacted draw, {full_differ} of {} pixels differ{reuse_detail}",
            if pages == 1 { "" } else { "s" },
            full.image.pixels.len()
        ),
        l1: None,
        l2: None,
    }))
}

/// One method's renders of a case: the method, the TF it sees, the GPU's render, the
/// oracle's image in the GPU's order, and the oracle's integrator.
type MethodRun<'t> = (
    Method,
    TransferFunction,
    crate::gpu::GpuRender,
    Image,
    crate::reference::integrate::Integrator<'t>,
);

/// The per-pixel budget of each run ([`budget::budget_images`]), through the oracle
/// cache. A budget depends only on what the oracle's image of the run depends on (mesh,
/// camera, seen TF, method, tables, the GPU's order) and on ptkit's own code, so its
/// key is the oracle image's key with ptkit's source fingerprint: a mutant that leaves
/// the order alone, or a second check, reads the budgets instead of deriving them again
/// (they were half of a warm check). Methods that drew in one order share a budget
/// pass (all of them, unless a mutant made the GPU's sort depend on the method).
fn budgets_cached(
    case: &Case,
    psi: &PsiTable,
    preint: Option<&PreIntTable>,
    runs: &[MethodRun<'_>],
    raster: crate::raster_rule::RasterProperties,
) -> Vec<Image> {
    use crate::reference::cache::{cache_key, derived_key, OracleCache};
    let cache = OracleCache::from_env();
    let keys: Vec<_> = runs
        .iter()
        .map(|(method, seen_tf, gpu, _, _)| {
            let settings = RenderSettings {
                method: *method,
                psi: PsiSource::Table(psi, PsiLookup::Bilinear),
                preint,
                order: RayOrder::Given(&gpu.order),
            };
            let base = cache_key(&case.mesh, &case.camera, seen_tf, &settings);
            let what = format!("check budget, rasterizer {}", raster.label());
            derived_key(&base, &what, env!("PTKIT_SOURCE_HASH"))
        })
        .collect();
    let mut budgets: Vec<Option<Image>> = keys
        .iter()
        .map(|k| {
            let img = cache.as_ref()?.get(k)?;
            (img.width == case.camera.width && img.height == case.camera.height).then_some(img)
        })
        .collect();
    for i in 0..runs.len() {
        if budgets[i].is_some() {
            continue;
        }
        let group: Vec<usize> = (i..runs.len())
            .filter(|&j| budgets[j].is_none() && runs[j].2.order == runs[i].2.order)
            .collect();
        let methods: Vec<(&TransferFunction, &crate::reference::integrate::Integrator)> =
            group.iter().map(|&j| (&runs[j].1, &runs[j].4)).collect();
        let images =
            budget::budget_images(&case.mesh, &case.camera, &methods, &runs[i].2.order, raster);
        for (&j, img) in group.iter().zip(images) {
            if let Some(c) = &cache {
                // A cache that cannot be written costs only the next run a budget pass.
                let _ = c.put(&keys[j], &img);
            }
            budgets[j] = Some(img);
        }
    }
    budgets
        .into_iter()
        .map(|b| b.expect("every method has its budget"))
        .collect()
}

/// The GPU's centroid sort (the key pass and the radix sort of `--sort gpu`) against the
/// CPU's `order::centroid_order`: the same permutation, entry for entry (the keys are
/// exact integers and both sorts are stable). L2 replays whatever order the GPU drew,
/// so it cannot see a wrong sort, and on a software adapter the default sort runs on the
/// CPU: without this level no check ran `centroid_keys.wgsl` or `radix_sort.wgsl`. The
/// tets are bound in three pages, as a mesh larger than one binding would be.
fn sort_result(ctx: &GpuContext, case: &Case) -> Result<LevelResult> {
    let mut gmesh = crate::gpu::GpuMesh::upload(ctx, &case.mesh)?;
    let n = gmesh.n_tets;
    gmesh.limit_page_tets(ctx, n.div_ceil(3));
    let result = |pass: bool, worst: f64, detail: String| LevelResult {
        case: case.name.clone(),
        level: "sort",
        method: None,
        worst,
        tolerance: 0.0,
        pass,
        detail,
        l1: None,
        l2: None,
    };
    if let Some(why) = crate::gpu::sort::GpuSort::unsupported(ctx, n) {
        return Ok(result(true, 0.0, format!("not run: {why}")));
    }
    let key = crate::order::CentroidKey::new(&case.mesh, &case.camera);
    let cpu = crate::order::centroid_order(&case.mesh, &case.camera);
    // With the empty-space cull's partition pass too (the radix sort's `mode` 1), which
    // no corpus TF would trigger (none has a transparent range): every third tet
    // culled, the drawn ones in the CPU's order. One sort gives both: the partition
    // writes its own buffer and leaves the whole order as it was.
    let culled = |t: u32| t % 3 == 1;
    let mut mask = vec![0u32; (n as usize).div_ceil(32)];
    (0..n)
        .filter(|&t| culled(t))
        .for_each(|t| mask[t as usize / 32] |= 1 << (t % 32));
    let drawn_cpu: Vec<u32> = cpu.iter().copied().filter(|&t| !culled(t)).collect();
    let sorted = ctx.pipelines().gpu_sort(ctx).centroid_order(
        ctx,
        &gmesh,
        &key,
        Some((&mask, drawn_cpu.len() as u32)),
    )?;
    let gpu = sorted.read_order(ctx)?;
    let drawn_gpu = sorted.read_drawn(ctx)?;
    let mismatch = |cpu: &[u32], gpu: &[u32]| {
        let differ =
            cpu.iter().zip(gpu).filter(|(a, b)| a != b).count() + cpu.len().abs_diff(gpu.len());
        let first = cpu.iter().zip(gpu).position(|(a, b)| a != b);
        (differ, first)
    };
    let (differ, first) = mismatch(&cpu, &gpu);
    let (differ_drawn, first_drawn) = mismatch(&drawn_cpu, &drawn_gpu);
    let pages = n.div_ceil(gmesh.page_tets.max(1));
    let detail = match (first, first_drawn) {
        (Some(i), _) => format!(
            "GPU radix sort vs CPU centroid order: {differ} of {} entries differ, the first at {i} (GPU {}, CPU {})",
            cpu.len(),
            gpu[i],
            cpu[i]
        ),
        _ if differ > 0 => format!("GPU radix sort gave {} entries for {} tets", gpu.len(), cpu.len()),
        (None, Some(i)) => format!(
            "GPU culled partition vs CPU: {differ_drawn} of {} drawn entries differ, the first at {i} (GPU {}, CPU {})",
            drawn_cpu.len(),
            drawn_gpu[i],
            drawn_cpu[i]
        ),
        _ if differ_drawn > 0 => format!(
            "GPU culled partition gave {} drawn entries for {}",
            drawn_gpu.len(),
            drawn_cpu.len()
        ),
        _ => format!(
            "GPU radix sort = CPU centroid order ({} tets, {pages} pages), and its culled partition ({} drawn)",
            cpu.len(),
            drawn_cpu.len()
        ),
    };
    let differ = differ + differ_drawn;
    Ok(result(differ == 0, differ as f64, detail))
}

/// L1 on one case: the GPU's pass-1 records against the oracle's.
fn l1_result(ctx: &GpuContext, case: &Case) -> Result<LevelResult> {
    let records = crate::gpu::dump_records(ctx, &case.mesh, &case.camera)?;
    let o1 = l1::compare_records(&case.mesh, &case.camera, &records);
    let detail = match &o1.first_class_failure {
        Some(f) => f.clone(),
        None => format!(
            "{} tets: {} exact, {} near-degenerate ({} other class), {} zero-volume",
            o1.tets, o1.exact, o1.near_degenerate, o1.near_other_class, o1.zero_volume
        ),
    };
    Ok(LevelResult {
        case: case.name.clone(),
        level: "L1",
        method: None,
        worst: if o1.class_failures > 0 {
            f64::INFINITY
        } else {
            o1.worst_ulps
        },
        tolerance: l1::L1_ULPS,
        pass: o1.pass(),
        detail,
        l1: Some(o1),
        l2: None,
    })
}

/// Runs L1 and, per method, L2 on one case, and the draw-path identity.
pub fn run_case(
    ctx: &GpuContext,
    case: &Case,
    opts: &CheckOptions,
    psi: &PsiTable,
    preint_cache: &mut PreintCache,
) -> Result<Vec<LevelResult>> {
    let mut results = vec![l1_result(ctx, case)?];
    if case.mesh.num_tets() > 1 {
        results.push(sort_result(ctx, case)?);
    }

    let seen_tf = case.tf.table_tf(opts.tf_texels)?;
    let preint = opts
        .methods
        .contains(&Method::PreIntegrated)
        .then(|| preint_cache.get(&seen_tf, opts.tf_texels, case));
    let order = (opts.order != crate::order::Order::Centroid)
        .then(|| {
            crate::order::visibility_order(
                opts.order,
                &case.mesh,
                &case.camera,
                &Default::default(),
            )
        })
        .transpose()?
        .map(|r| r.order);
    // What every GPU render of this case shares.
    let gpu_base = GpuRenderOptions {
        tf_texels: opts.tf_texels,
        psi_size: opts.psi_size,
        preint: preint.clone(),
        sort: opts.sort,
        ..Default::default()
    };
    // Each method's GPU image and oracle image first, so that one budget pass serves
    // them all (the budget's geometry and the oracle's segments do not depend on the
    // method).
    let mut runs = Vec::with_capacity(opts.methods.len());
    for &method in &opts.methods {
        let seen_tf = method.seen_tf(&case.tf, opts.tf_texels)?;
        let gpu_opts = GpuRenderOptions {
            order: order.clone(),
            ..gpu_base.clone()
        };
        let gpu =
            crate::gpu::render_gpu(ctx, &case.mesh, &case.camera, &case.tf, method, &gpu_opts)?;
        let settings = RenderSettings {
            method,
            psi: PsiSource::Table(psi, PsiLookup::Bilinear),
            preint: preint.as_deref(),
            order: RayOrder::Given(&gpu.order),
        };
        // Content-keyed: a second check, or a mutant that leaves the order alone, reuses it.
        let oracle = crate::reference::cache::render_cached(
            &case.mesh,
            &case.camera,
            &seen_tf,
            &settings,
            None,
        )?;
        let integrator = crate::reference::integrate::Integrator::new(
            method,
            PsiSource::Table(psi, PsiLookup::Bilinear),
            preint.as_deref(),
        )?;
        runs.push((method, seen_tf, gpu, oracle, integrator));
    }
    if let Some(r) = draw_paths_result(ctx, case, &gpu_base, &runs)? {
        results.push(r);
    }
    let budgets = budgets_cached(case, psi, preint.as_deref(), &runs, opts.raster);
    for ((method, _, gpu, oracle, _), budget) in runs.into_iter().zip(budgets) {
        let o2 = l2::compare_images(&gpu.image, &oracle, &budget);
        let pass = o2.pass();
        if !pass || opts.all_maps {
            std::fs::create_dir_all(&opts.out_dir).map_err(|cause| CheckError::OutDir {
                path: opts.out_dir.clone(),
                cause,
            })?;
            let stem = opts
                .out_dir
                .join(format!("{}-{}", file_stem(&case.name), method.name()));
            crate::compare::write_error_maps(
                &stem,
                &gpu.image,
                &oracle,
                &crate::compare::CompareOptions::default(),
                (o2.worst_error as f32).max(1e-6),
            )?;
            crate::image_io::write_exr(
                &opts.out_dir.join(format!(
                    "{}-{}_budget.exr",
                    file_stem(&case.name),
                    method.name()
                )),
                &budget,
            )?;
        }
        results.push(LevelResult {
            case: case.name.clone(),
            level: "L2",
            method: Some(method),
            worst: o2.worst_ratio,
            tolerance: 1.0,
            pass,
            detail: format!(
                "max err {:.2e} at ({}, {}) (tol there {:.2e}); tightness median {:.2e}, {:.1} % of pixels >100× loose; {} of {} covered pixels over budget; ≤ {} segments/ray",
                o2.worst_error, o2.worst_pixel[0], o2.worst_pixel[1], o2.tolerance_there,
                o2.median_tightness, 100.0 * o2.loose_fraction,
                o2.failing_pixels, o2.covered_pixels, o2.max_segments
            ),
            l1: None,
            l2: Some(o2),
        });
    }
    Ok(results)
}

/// A case's name as a file name: a mesh file's case is named after its path
/// (`nasa:bluntfin (/…/bluntfinxyz.bin)`), so separators and spaces become `-`.
fn file_stem(case_name: &str) -> String {
    let mut out = String::with_capacity(case_name.len());
    for c in case_name.chars() {
        if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '+') {
            out.push(c);
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    out.trim_matches('-').to_string()
}

#[cfg(test)]
mod tests {
    #[test]
    fn file_stem_has_no_separators() {
        assert_eq!(
            super::file_stem("nasa:bluntfin (/data/bluntfinxyz.bin)"),
            "nasa-bluntfin-data-bluntfinxyz.bin"
        );
        assert_eq!(
            super::file_stem("far-vertex-ortho-2^14"),
            "far-vertex-ortho-2-14"
        );
    }
}
