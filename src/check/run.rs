//! One case through the gate: L1, the sort and draw levels, and L2 per method, with
//! the budgets through the oracle cache and the error maps of a failing L2.

use super::{budget, Case, CheckError, CheckOptions, LevelResult, MethodRun, PreintCache, Result};
use super::{draw::draw_paths_result, l1, l2, sort::sort_result};
use crate::gpu::{GpuContext, GpuRenderOptions};
use crate::reference::integrate::PsiSource;
use crate::reference::preint::PreIntTable;
use crate::reference::psi::{PsiLookup, PsiTable};
use crate::reference::raycast::{RayOrder, RenderSettings};
use crate::reference::Image;
use crate::Method;
use crate::TransferFunction;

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

/// The oracle's image of `case` with `method` in the GPU's `order` and the same tables,
/// through the oracle cache (a second check, or a mutant that leaves the order alone,
/// reads it), and the integrator the budget judges that method's segments by.
pub(crate) fn oracle_in_order<'a>(
    case: &Case,
    method: Method,
    seen_tf: &TransferFunction,
    psi: &'a PsiTable,
    preint: Option<&'a PreIntTable>,
    order: &[u32],
) -> Result<(Image, crate::reference::integrate::Integrator<'a>)> {
    let source = PsiSource::Table(psi, PsiLookup::Bilinear);
    let settings = RenderSettings {
        method,
        psi: source,
        preint,
        order: RayOrder::Given(order),
    };
    let oracle =
        crate::reference::cache::render_cached(&case.mesh, &case.camera, seen_tf, &settings, None)?;
    let integrator = crate::reference::integrate::Integrator::new(method, source, preint)?;
    Ok((oracle, integrator))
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
        let (oracle, integrator) =
            oracle_in_order(case, method, &seen_tf, psi, preint.as_deref(), &gpu.order)?;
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
