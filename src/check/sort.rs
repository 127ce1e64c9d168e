//! Level `sort`: the GPU's centroid sort against the CPU's, entry for entry.

use super::{Case, LevelResult, Result};
use crate::gpu::GpuContext;

/// The GPU's centroid sort (the key pass and the radix sort of `--sort gpu`) against the
/// CPU's `order::centroid_order`: the same permutation, entry for entry (the keys are
/// exact integers and both sorts are stable). L2 replays whatever order the GPU drew,
/// so it cannot see a wrong sort, and on a software adapter the default sort runs on the
/// CPU: without this level no check ran `centroid_keys.wgsl` or `radix_sort.wgsl`. The
/// tets are bound in three pages, as a mesh larger than one binding would be.
pub(super) fn sort_result(ctx: &GpuContext, case: &Case) -> Result<LevelResult> {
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
