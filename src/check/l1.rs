//! Level L1: the GPU's pass-1 records against the oracle's per-tet records.
//!
//! Classes must agree exactly, except for near-degenerate tets: when an orientation
//! test lies within the f32 error bound of zero (`f32_bounds::f32_test_error_bound`), the
//! GPU's row must be one the perturbed signs can reach (`table::rows_within`), with that
//! row's class; when only one side discards the tet, its projection must be an
//! ε-sliver (docs/classification.md). Floats are compared in f32 ulps of the magnitudes
//! involved, scaled by the conditioning of the diagonal crossing (docs/tolerances.md).

use super::f32_bounds::{eye_reach, f32_projection_magnitude, f32_test_error_bound};
use crate::cpu::pass1_classify::orientation_tests;
use crate::gpu::layout::{TetRecordGpu, CLASS_STRADDLE};
use crate::reference::record::tet_record;
use crate::reference::{Camera, TetMesh};
use crate::table::{classification_table, rows_within};
use glam::DVec2;
use rayon::prelude::*;
use serde::Serialize;

/// The float gate: conditioned f32 ulps. Pass 1's f32 arithmetic chains are under 30
/// operations, each within one ulp, so 256 leaves an 8× margin.
pub const L1_ULPS: f64 = 256.0;

#[derive(Clone, Debug, Default, Serialize)]
pub struct L1Outcome {
    pub tets: usize,
    /// Tets whose tests are all clear of zero: class compared exactly.
    pub exact: usize,
    /// Near-degenerate tets judged by the consistency rule.
    pub near_degenerate: usize,
    /// Of those, how many took another class than the oracle (all accepted by the rule).
    pub near_other_class: usize,
    /// Tets that break the rules (class mismatch clear of zero, row outside the
    /// reachable set, or a non-sliver discarded on one side only).
    pub class_failures: usize,
    pub first_class_failure: Option<String>,
    /// Zero-volume tets: accepted when discarded or when their thickness is zero within
    /// f32 rounding (DESIGN.md: kept, and contributing nothing).
    pub zero_volume: usize,
    /// Worst float error in conditioned ulps, and the tet it was on.
    pub worst_ulps: f64,
    pub worst_tet: Option<usize>,
    /// Non-finite values in GPU records.
    pub non_finite: usize,
}

impl L1Outcome {
    pub fn pass(&self) -> bool {
        self.class_failures == 0 && self.non_finite == 0 && self.worst_ulps <= L1_ULPS
    }
}

enum TetVerdict {
    Exact(f64),
    ZeroVolume,
    Near { other_class: bool },
    Fail(String),
    NonFinite,
}

/// Compares the GPU records (tet-id order) with the oracle's.
pub fn compare_records(mesh: &TetMesh, cam: &Camera, gpu: &[TetRecordGpu]) -> L1Outcome {
    let table = classification_table();
    let verdicts: Vec<TetVerdict> = (0..mesh.num_tets())
        .into_par_iter()
        .map(|t| {
            let g = &gpu[t];
            let floats = [g.thick_vertex[0], g.thick_vertex[1], g.s_front, g.s_back, g.thickness, g.depth_key];
            if floats.iter().any(|v| !v.is_finite()) {
                return TetVerdict::NonFinite;
            }
            let p = mesh.tet_positions(t);
            let s = mesh.tet_scalars(t);
            if mesh.signed_volume(t) == 0.0 {
                let depth_scale = p.iter().map(|&v| cam.project(v)[2].abs()).fold(0.0, f64::max);
                let zero = g.class_id == 0 || (g.thickness as f64) <= L1_ULPS * f64::powi(2.0, -24) * depth_scale;
                return if zero {
                    TetVerdict::ZeroVolume
                } else {
                    TetVerdict::Fail(format!(
                        "tet {t}: zero volume, but the GPU gives class {} with thickness {}",
                        g.class_id, g.thickness
                    ))
                };
            }
            if let Some(v) = straddle_verdict(t, g, &p, cam) {
                return v;
            }
            let oracle = tet_record(&p, &s, cam);
            let q = p.map(|v| cam.project(v));
            let screen = q.map(|v| [v[0], v[1]]);
            let c = orientation_tests(&screen);
            let m = screen.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            // ε from M' ≥ M: the f32 projection's rounding is relative to the world
            // magnitudes, not only to the screen's (`f32_projection_magnitude`).
            let eps = f32_test_error_bound(f32_projection_magnitude(cam, &p));
            let near = c.iter().any(|x| x.abs() <= eps);
            if near {
                let ok = rows_within(c, eps);
                if !ok.contains(&(g.row as usize)) || g.class_id != table[g.row as usize].class_id {
                    return TetVerdict::Fail(format!(
                        "tet {t}: near-degenerate, GPU row {} (class {}) is not reachable: {ok:?}",
                        g.row, g.class_id
                    ));
                }
                if (g.class_id == 0) != (oracle.class_id == 0) {
                    let twice_area: f64 = c.iter().map(|x| x.abs()).sum::<f64>() / 2.0;
                    if twice_area > 4.0 * eps {
                        return TetVerdict::Fail(format!(
                            "tet {t}: discarded on one side only (GPU class {} row {}, oracle class {}), but its projection is no sliver (2·area {twice_area:.3e}, ε {eps:.3e})",
                            g.class_id, g.row, oracle.class_id
                        ));
                    }
                    return TetVerdict::Near { other_class: true };
                }
            } else if g.class_id != oracle.class_id {
                return TetVerdict::Fail(format!(
                    "tet {t}: GPU class {} (row {}), oracle class {}",
                    g.class_id, g.row, oracle.class_id
                ));
            }
            let ulps = if oracle.class_id == 0 || g.class_id != oracle.class_id {
                0.0
            } else {
                let den = crossing_denominator(&screen, c, g.class_id);
                float_ulps(g, &oracle, &p, &s, den, m, cam)
            };
            if near {
                TetVerdict::Near { other_class: g.class_id != oracle.class_id }
            } else {
                TetVerdict::Exact(ulps)
            }
        })
        .collect();
    let mut out = L1Outcome {
        tets: mesh.num_tets(),
        ..Default::default()
    };
    for (t, v) in verdicts.into_iter().enumerate() {
        match v {
            TetVerdict::Exact(u) => {
                out.exact += 1;
                if u > out.worst_ulps {
                    out.worst_ulps = u;
                    out.worst_tet = Some(t);
                }
            }
            TetVerdict::Near { other_class, .. } => {
                // Near-degenerate floats are ill-conditioned by construction: a sanity
                // check belongs to the fuzzer, not this gate (docs/classification.md).
                out.near_degenerate += 1;
                out.near_other_class += other_class as usize;
            }
            TetVerdict::ZeroVolume => out.zero_volume += 1,
            TetVerdict::Fail(msg) => {
                out.class_failures += 1;
                out.first_class_failure.get_or_insert(msg);
            }
            TetVerdict::NonFinite => out.non_finite += 1,
        }
    }
    out
}

/// Perspective tets with vertices on both sides of the eye plane get no fan but
/// [`CLASS_STRADDLE`] with their longest edge as thickness (the oracle's record has no
/// class for them: its rays are clipped at the eye one by one). A view depth within its
/// f32 error of zero may put the tet on either side. Tets wholly behind the eye are
/// discarded. `None`: wholly in front on both sides, judged by the table rules.
fn straddle_verdict(
    t: usize,
    g: &TetRecordGpu,
    p: &[[f64; 3]; 4],
    cam: &Camera,
) -> Option<TetVerdict> {
    if cam.is_orthographic() {
        return None;
    }
    let u = f64::powi(2.0, -24);
    let f = p.map(|v| cam.view_depth(v));
    let reach = eye_reach(cam, p);
    let e_f = L1_ULPS * u * reach;
    let behind = f.iter().any(|&x| x <= 0.0);
    let straddles = behind && f.iter().any(|&x| x > 0.0);
    let gpu_straddles = g.class_id == CLASS_STRADDLE;
    if !behind && !gpu_straddles {
        return None;
    }
    if behind && !straddles && g.class_id == 0 {
        // Wholly behind the eye: discarded, whatever its (meaningless) projection.
        return Some(TetVerdict::Exact(0.0));
    }
    if straddles != gpu_straddles {
        return Some(if f.iter().any(|x| x.abs() <= e_f) {
            TetVerdict::Near { other_class: true }
        } else {
            TetVerdict::Fail(format!(
                "tet {t}: view depths {f:?} {} the eye plane, but the GPU gives class {}",
                if straddles {
                    "straddle"
                } else {
                    "do not straddle"
                },
                g.class_id
            ))
        });
    }
    // A straddler has no thick ray: pass 1 leaves its thickness 0.
    Some(if g.thickness == 0.0 {
        TetVerdict::Exact(0.0)
    } else {
        TetVerdict::Fail(format!(
            "tet {t}: straddler with thickness {}, expected 0 (no thick ray)",
            g.thickness
        ))
    })
}

/// |den| of pass 1's crossing parameters, u = (w×d13)/den and t = (w×d02)/den with
/// den = d02×d13 over the diagonals of the basis-graph order (classes 1 and 2): the
/// crossing, and every float of the record after it, is conditioned by 1/|den|. Other
/// classes have no crossing; for them the smallest |cᵢ| stands in (a bound, since a
/// zero test makes the tet near-degenerate and its floats go unjudged).
fn crossing_denominator(screen: &[[f64; 2]; 4], c: [f64; 4], class_id: u32) -> f64 {
    let smallest = c.iter().fold(f64::INFINITY, |a, x| a.min(x.abs()));
    if class_id != 1 && class_id != 2 {
        return smallest;
    }
    let v = crate::cpu::pass1_classify::basis_order(screen).map(|k| DVec2::from(screen[k]));
    (v[2] - v[0]).perp_dot(v[3] - v[1]).abs()
}

/// Worst of the record's float errors in conditioned f32 ulps; `den` from
/// [`crossing_denominator`].
fn float_ulps(
    g: &TetRecordGpu,
    o: &crate::reference::record::OracleRecord,
    p: &[[f64; 3]; 4],
    s: &[f64; 4],
    den: f64,
    m: f64,
    cam: &Camera,
) -> f64 {
    let u = f64::powi(2.0, -24);
    // The crossing of the diagonals is ill-conditioned by |w||d13|/|den| ≤ 4M²/|den|.
    let cond = (4.0 * m * m / den).max(1.0);
    let extent = p.iter().flatten().fold(1.0f64, |a, x| a.max(x.abs()));
    let depth_scale = cam.project([0.0; 3])[2].abs().max(extent) + extent;
    let s_scale = s.iter().fold(1.0f64, |a, x| a.max(x.abs()));
    let d = |a: f32, b: f64| (a as f64 - b).abs();
    let scalars = d(g.s_front, o.s_front).max(d(g.s_back, o.s_back));
    // Pass 1 orders the thick ray's ends by depth; when they are closer than the gate's
    // own thickness tolerance, f32 may order them the other way round.
    let scalars = if o.thickness <= L1_ULPS * depth_scale * cond * u {
        scalars.min(d(g.s_front, o.s_back).max(d(g.s_back, o.s_front)))
    } else {
        scalars
    };
    [
        d(g.thick_vertex[0], o.thick_vertex[0]).max(d(g.thick_vertex[1], o.thick_vertex[1]))
            / (m.max(1.0) * cond * u),
        d(g.thickness, o.thickness) / (depth_scale * cond * u),
        scalars / (s_scale * cond * u),
        d(g.depth_key, o.depth_key) / (depth_scale * u),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}
