//! `ptkit fuzz --gpu`: fuzz cases through the wgpu pipeline.
//!
//! Consecutive cases that share a camera and a scale go to the GPU as one mesh (one tet
//! per case; see [`batch_end`] for why the scale matters):
//! pass-1 records come back through [`crate::gpu::dump_records`] and are held to the
//! f32 version of the consistency rule against the CPU twin; the mesh is rendered
//! (partial pre-integration, the first case's TF) and every pixel must be finite with
//! C, α ∈ [0, 1]. Non-finite cases must already be rejected by [`TetMesh::new`], so
//! they never reach the GPU.

use super::families::{generate, Case, Family};
use super::outcome::{guarded, tolerances, Outcome};
use super::{FamilyStats, FuzzError};
use crate::check::f32_bounds::{
    eye_reach, f32_projection_magnitude, f32_test_error_bound, px_per_unit, world_magnitude,
};
use crate::cpu::pass1_classify;
use crate::frame::MeshFrame;
use crate::gpu::layout::{TetRecordGpu, CLASS_STRADDLE};
use crate::gpu::{dump_records, render_gpu, GpuContext, GpuRenderOptions};
use crate::table::{rows_within, TableRow};
use ptkit_reference::{Method, TetMesh, TransferFunction};
use rayon::prelude::*;

/// Unit roundoff of f32.
const U32: f64 = 1.0 / 16_777_216.0;

/// Tets per GPU batch at most.
pub const BATCH: usize = 16_384;

fn gpu_finite(r: &TetRecordGpu) -> bool {
    (r.class_id == 0 || r.thick_vertex.iter().all(|x| x.is_finite()))
        && [r.s_front, r.s_back, r.thickness, r.depth_key]
            .iter()
            .all(|x| x.is_finite())
}

/// Holds one GPU record to the rules (docs/fuzz.md "GPU"), given the tet as the mesh
/// stores it (re-oriented) and its camera.
pub fn judge_gpu(
    cam: &ptkit_reference::Camera,
    p: &[[f64; 3]; 4],
    s: &[f64; 4],
    gpu: &TetRecordGpu,
    table: &[TableRow; 81],
) -> Outcome {
    let mut out = Outcome::default();
    if !gpu_finite(gpu) {
        out.fail(format!("gpu-nonfinite: record {gpu:?}"));
        return out;
    }
    if gpu.class_id == 0 && gpu.thickness != 0.0 {
        out.fail(format!(
            "gpu-discard: discarded with thickness {}",
            gpu.thickness
        ));
    }
    // A discarded record keeps the row it computed (eye-plane and zero-denominator
    // discards), so only a kept record must have its row's class.
    let row = gpu.row as usize;
    let straddler = gpu.class_id == CLASS_STRADDLE;
    if row >= 81 || (gpu.class_id != 0 && !straddler && table[row].class_id != gpu.class_id) {
        out.fail(format!(
            "gpu-class: row {row} does not give class {}",
            gpu.class_id
        ));
        return out;
    }
    let f = p.map(|v| cam.view_depth(v));
    let behind = !cam.is_orthographic() && f.iter().any(|&x| x <= 0.0);
    if behind || straddler {
        judge_eye_plane(cam, p, gpu, (f, behind), &mut out);
    } else {
        judge_against_twin(cam, p, s, gpu, table, &mut out);
    }
    out
}

/// A tet with a vertex at or behind the eye plane (perspective: `behind`, with the view
/// depths `f`), or a GPU straddler: across the eye plane it is a straddler, whose
/// thickness is 0 (it has no thick ray); wholly behind, discarded. A view depth within f32
/// rounding of 0 may go either way.
fn judge_eye_plane(
    cam: &ptkit_reference::Camera,
    p: &[[f64; 3]; 4],
    gpu: &TetRecordGpu,
    (f, behind): ([f64; 4], bool),
    out: &mut Outcome,
) {
    let straddler = gpu.class_id == CLASS_STRADDLE;
    let reach = eye_reach(cam, p);
    let near_plane = f.iter().any(|x| x.abs() <= 64.0 * U32 * reach);
    let straddles = behind && f.iter().any(|&x| x > 0.0);
    if straddler != straddles && !near_plane {
        out.fail(format!(
            "gpu-behind-eye: class {} for view depths {f:?}",
            gpu.class_id
        ));
    }
    if straddler && gpu.thickness != 0.0 {
        out.fail(format!(
            "gpu-record: straddler thickness {}, expected 0 (no thick ray)",
            gpu.thickness
        ));
    }
    out.discarded = true;
}

/// A tet wholly in front of the eye against the f64 twin: the row within ε₃₂ of the
/// tests, the class the twin's (or an accepted near-degenerate disagreement), and every
/// record field within the f32 rescaling of the fuzzer's f64 tolerances.
fn judge_against_twin(
    cam: &ptkit_reference::Camera,
    p: &[[f64; 3]; 4],
    s: &[f64; 4],
    gpu: &TetRecordGpu,
    table: &[TableRow; 81],
    out: &mut Outcome,
) {
    let row = gpu.row as usize;
    let twin = pass1_classify::classify(cam, p, s, table);
    let q = p.map(|v| {
        let r = cam.project(v);
        [r[0], r[1]]
    });
    let c = pass1_classify::orientation_tests(&q);
    let m = q.iter().flatten().fold(0.0f64, |a, &x| a.max(x.abs()));
    let r = world_magnitude(cam, p);
    let smax = s.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    // M' = max(M, R·px per unit): docs/fuzz.md "GPU".
    let m = m.max(f32_projection_magnitude(cam, p));
    // The f64 tolerances rescaled from 2⁻⁵³ to 2⁻²⁴ (the same chains, in f32).
    let t64 = tolerances(c, m, r, smax);
    let scale = U32 * 9_007_199_254_740_992.0;
    let (tol_px, tol_l, tol_s) = (t64.pixels * scale, t64.length * scale, t64.scalar * scale);
    let eps = f32_test_error_bound(m);
    if !rows_within(c, eps).contains(&row) {
        out.fail(format!(
            "gpu-class: row {row} is not within ε₃₂ = {eps:e} of the tests {c:?}"
        ));
        return;
    }
    if gpu.class_id != twin.class_id {
        out.near_degenerate = true;
        if (gpu.class_id == 0) != (twin.class_id == 0) {
            let sliver = c.iter().map(|x| x.abs()).sum::<f64>() / 2.0 <= 4.0 * eps;
            let kept = if gpu.class_id == 0 {
                twin.thickness
            } else {
                gpu.thickness as f64
            };
            if !(sliver || kept <= tol_l) {
                out.fail(format!(
                    "gpu-class: GPU class {} vs twin class {}, not an ε₃₂-sliver and thickness {kept:e} > {tol_l:e}",
                    gpu.class_id, twin.class_id
                ));
            }
        }
        return;
    }
    if gpu.class_id == 0 {
        out.discarded = true;
        return;
    }
    let l = twin.thickness.max(gpu.thickness as f64);
    let tol_sl = tol_s * (1.0 + r / l.max(f64::MIN_POSITIVE));
    let d = |a: f32, b: f64| (a as f64 - b).abs();
    let diffs = [
        (
            "thick vertex",
            d(gpu.thick_vertex[0], twin.thick_vertex[0])
                .max(d(gpu.thick_vertex[1], twin.thick_vertex[1])),
            tol_px,
        ),
        ("thickness", d(gpu.thickness, twin.thickness), tol_l),
        ("s_front", d(gpu.s_front, twin.s_front), tol_sl),
        ("s_back", d(gpu.s_back, twin.s_back), tol_sl),
        ("depth key", d(gpu.depth_key, twin.depth_key), tol_l),
    ];
    for (name, diff, tol) in diffs {
        out.disagreement = out.disagreement.max(diff / tol);
        if diff > tol {
            out.fail(format!(
                "gpu-record: {name} differs from the twin by {diff:e} > {tol:e} (class {})",
                gpu.class_id
            ));
        }
    }
}

fn mesh_of(cases: &[Case]) -> Result<TetMesh, ptkit_reference::MeshError> {
    let mut positions = Vec::with_capacity(4 * cases.len());
    let mut scalars = Vec::with_capacity(4 * cases.len());
    let mut tets = Vec::with_capacity(cases.len());
    for (i, c) in cases.iter().enumerate() {
        positions.extend_from_slice(&c.positions);
        scalars.extend_from_slice(&c.scalars);
        let b = 4 * i as u32;
        tets.push([b, b + 1, b + 2, b + 3]);
    }
    TetMesh::new(positions, scalars, tets).map(|(m, _)| m)
}

/// Why a case lies outside what f32 arithmetic can resolve, if it does. The GPU holds
/// positions in the mesh frame (`crate::frame`), so what may overflow or underflow is the
/// magnitude in that frame, R_f = max(|p − o|, |eye − o|, |p − eye|) / scale: above
/// √(f32::MAX) squared lengths overflow, below √(f32::MIN_POSITIVE) they underflow
/// (a tet far smaller than the frame's scale, or an eye 10¹⁹ frames away). Otherwise an
/// f32 rounding of the world coordinates (u₃₂·R world units, R the world magnitude,
/// which includes the camera eye's own rounding) of at least 1/16 pixel at the tet.
pub fn f32_limit(case: &Case, frame: &MeshFrame) -> Option<&'static str> {
    let r = super::world_magnitude(case);
    let o = frame.origin;
    let e = case.camera.eye;
    let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let r_frame = case.positions.iter().fold(norm(sub(e, o)), |a, p| {
        let p = p.map(|x| x as f64);
        a.max(norm(sub(p, o))).max(norm(sub(p, e)))
    }) / frame.scale;
    // The tet's own size in the frame: what underflows when the frame is far larger.
    let p0 = case.positions[0].map(|x| x as f64);
    let size = case.positions[1..]
        .iter()
        .map(|p| norm(sub(p.map(|x| x as f64), p0)))
        .fold(0.0, f64::max)
        / frame.scale;
    // Pixels per world unit: the scale itself (orthographic), or the focal length over
    // the nearest vertex's view depth (perspective).
    let p = case.positions.map(|v| v.map(|x| x as f64));
    let resolution = U32 * r * px_per_unit(&case.camera, &p);
    if r_frame > (f32::MAX as f64).sqrt() {
        Some("f32-overflow")
    } else if size > 0.0 && size < (f32::MIN_POSITIVE as f64).sqrt() {
        Some("f32-underflow")
    } else if resolution >= 1.0 / 16.0 {
        Some("f32-resolution")
    } else {
        None
    }
}

fn record(st: &mut FamilyStats, case: &Case, frame: &MeshFrame, index: u64, mut out: Outcome) {
    if let (Some(f), Some(why)) = (&out.failure, f32_limit(case, frame)) {
        let kind = f.split(':').next().unwrap_or(f);
        out.failure = Some(format!("{kind}[{why}]{}", &f[kind.len()..]));
        st.beyond_f32 += 1;
    }
    st.cases += 1;
    st.near_degenerate += out.near_degenerate as u64;
    st.discarded += out.discarded as u64;
    if out.disagreement > st.worst_disagreement {
        st.worst_disagreement = out.disagreement;
        st.worst_case = Some(index);
    }
    if let Some(f) = out.failure {
        st.failures += 1;
        st.count_failure(case, &f);
        // Keep unexplained failures first: they are the ones to look at.
        let explained = |m: &str| m.contains("[f32-");
        if st.failing.len() < 4 {
            st.failing.push((case.clone(), f));
        } else if !explained(&f) {
            if let Some(slot) = st.failing.iter_mut().find(|(_, m)| explained(m)) {
                *slot = (case.clone(), f);
            }
        }
    }
}

/// End of the batch that starts at `start`: the cases after it that share its camera,
/// as long as the batch's bounding box stays within 16 R of every case in it (R the
/// case's world magnitude, the scale of the check's tolerance, 256·u₃₂·R). A batch is
/// one mesh, so one mesh frame: a 10⁻³⁰ tet batched with a 10³⁰ one would be rounded to
/// a point in their common frame, which is a property of that made-up mesh, not of the
/// case. Within 16 R a case's f32 positions in the frame err by at most 16·u₃₂·R.
fn batch_end(cases: &[Case], start: usize) -> usize {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut smallest_r = f64::INFINITY;
    let mut end = start;
    while end < cases.len() && end - start < BATCH && cases[end].camera == cases[start].camera {
        let c = &cases[end];
        let (mut lo2, mut hi2) = (lo, hi);
        for p in &c.positions {
            for k in 0..3 {
                lo2[k] = lo2[k].min(p[k] as f64);
                hi2[k] = hi2[k].max(p[k] as f64);
            }
        }
        let r2 = smallest_r.min(super::world_magnitude(c));
        let side = (0..3).map(|k| hi2[k] - lo2[k]).fold(0.0, f64::max);
        if end > start && side > 16.0 * r2 {
            break;
        }
        (lo, hi, smallest_r) = (lo2, hi2, r2);
        end += 1;
    }
    end
}

/// Runs cases `0..n` of `family` through the GPU.
pub fn run_family(
    ctx: &GpuContext,
    family: Family,
    n: u64,
    seed: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<FamilyStats, FuzzError> {
    let table = crate::table::classification_table();
    let cases: Vec<Case> = (0..n)
        .into_par_iter()
        .map(|i| generate(family, seed, i))
        .collect();
    let mut st = FamilyStats {
        family: family.name().to_string(),
        ..FamilyStats::default()
    };
    if family == Family::NonFinite {
        for (i, c) in cases.iter().enumerate() {
            let mut out = Outcome::default();
            if mesh_of(std::slice::from_ref(c)).is_ok() {
                out.fail("rejection: TetMesh::new accepted a non-finite case".into());
            }
            record(&mut st, c, &MeshFrame::IDENTITY, i as u64, out);
        }
        progress(n);
        return Ok(st);
    }
    let mut start = 0;
    while start < cases.len() {
        let end = batch_end(&cases, start);
        let group = &cases[start..end];
        let (frame, outs) = run_batch(ctx, group, table)?;
        for (k, out) in outs.into_iter().enumerate() {
            record(&mut st, &group[k], &frame, (start + k) as u64, out);
        }
        progress((end - start) as u64);
        start = end;
    }
    Ok(st)
}

/// One GPU batch: cases sharing a camera as one mesh, pass-1 records judged against the
/// twin and the rendered image checked; the mesh frame they were judged in.
fn run_batch(
    ctx: &GpuContext,
    group: &[Case],
    table: &[TableRow; 81],
) -> Result<(MeshFrame, Vec<Outcome>), FuzzError> {
    let cam = group[0].camera;
    let mesh = mesh_of(group).map_err(|cause| FuzzError::BatchMesh { cause })?;
    let frame = MeshFrame::for_mesh(&mesh);
    let records = dump_records(ctx, &mesh, &cam)?;
    if records.len() != group.len() {
        return Err(FuzzError::RecordCount {
            records: records.len(),
            tets: group.len(),
        });
    }
    let outs: Vec<Outcome> = (0..group.len())
        .into_par_iter()
        .map(|t| {
            let p = mesh.tet_positions(t);
            let s = mesh.tet_scalars(t);
            guarded(|| judge_gpu(&cam, &p, &s, &records[t], table)).unwrap_or_else(|m| Outcome {
                failure: Some(format!("panic: GPU check: {m}")),
                ..Outcome::default()
            })
        })
        .collect();
    // f32 allowance of the image range: the blended colour of a thin tet is a
    // difference of terms ≤ 1 (k_f(1 − Ψ) + k_b(Ψ − ζ)), so it may land a few f32
    // ulps of 1 outside [0, 1].
    let slack = 4.0 * U32 as f32;
    let image_failure = match TransferFunction::new(group[0].tf.clone()) {
        Ok(tf) => {
            let r = render_gpu(
                ctx,
                &mesh,
                &cam,
                &tf,
                Method::PartialPre,
                &GpuRenderOptions::default(),
            )?;
            r.image
                .pixels
                .iter()
                .position(|px| {
                    !px.iter()
                        .all(|x| x.is_finite() && (-slack..=1.0 + slack).contains(x))
                })
                .map(|i| format!("gpu-image: pixel {i} = {:?}", r.image.pixels[i]))
        }
        Err(e) => Some(format!("tf: {e}")),
    };
    let outs = outs
        .into_iter()
        .map(|mut out| {
            if let Some(f) = &image_failure {
                out.fail(f.clone());
            }
            out
        })
        .collect();
    Ok((frame, outs))
}

/// A reproducer through the GPU path alone (one case, its own mesh): `Ok` with the
/// outcome, whose `failure` is `None` when every GPU check passes.
pub fn replay_gpu(ctx: &GpuContext, case: &Case) -> Result<Outcome, FuzzError> {
    let table = crate::table::classification_table();
    let (_, mut outs) = run_batch(ctx, std::slice::from_ref(case), table)?;
    Ok(outs.remove(0))
}
