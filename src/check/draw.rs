//! Level `draw`: the full draw against the compacted draw, and frames on kept buffers
//! against fresh scenes, bit for bit (docs/gpu.md).

use super::{Case, LevelResult, MethodRun, Result};
use crate::gpu::{GpuContext, GpuRenderOptions};
use crate::Method;
use crate::TransferFunction;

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
pub(super) fn draw_paths_result(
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
