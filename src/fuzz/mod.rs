//! `ptkit fuzz`: degenerate tetrahedra through the table path and the oracle.
//!
//! [`families`] draws cases (one named generator each), [`checks`] holds every case to
//! the rules of docs/fuzz.md, [`shrink`] simplifies a failing case and [`repro`] writes
//! it as a reproducer under `fixtures/fuzz/`, which `tests/suite/fuzz_fixtures.rs` replays.

pub mod checks;
pub mod families;
pub mod gpu;
pub mod outcome;
pub mod pixels;
pub mod rejection;
pub mod repro;
pub mod shrink;

use families::{generate, Case, Family};
use rayon::prelude::*;
use serde::Serialize;

pub use repro::ReproError;

/// `ptkit fuzz --gpu`'s error ([`gpu::run_family`], [`gpu::replay_gpu`]): the GPU
/// pipeline's, or a batch the pipeline could not be given or answered wrongly. Reading
/// and writing reproducers is [`ReproError`]'s.
#[derive(Debug, thiserror::Error)]
pub enum FuzzError {
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    /// The batch's cases do not make a mesh (only finite cases are batched, so this is
    /// a bug in the batching).
    #[error("fuzz batch mesh: {cause}")]
    BatchMesh { cause: ptkit_reference::MeshError },
    /// Pass 1 returned a record count other than the batch's tet count.
    #[error("{records} GPU records for {tets} tets")]
    RecordCount { records: usize, tets: usize },
}

impl FuzzError {
    /// The [`crate::gpu::NoAdapter`] inside, if that is what this is.
    pub fn no_adapter(&self) -> Option<&crate::gpu::NoAdapter> {
        match self {
            FuzzError::Gpu(e) => e.no_adapter(),
            _ => None,
        }
    }
}

/// Failures kept per family for shrinking and reproducers.
const KEEP_FAILURES: usize = 4;

/// Per-family results of a run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FamilyStats {
    pub family: String,
    pub cases: u64,
    pub failures: u64,
    /// Cases whose classes differ, accepted by the consistency rule.
    pub near_degenerate: u64,
    /// Cases both paths discarded.
    pub discarded: u64,
    /// Largest |difference| / tolerance of a compared record field.
    pub worst_disagreement: f64,
    /// Index of the case with the worst disagreement.
    pub worst_case: Option<u64>,
    /// Smallest world magnitude R (largest |p|, |p − eye|, |eye|) among failing cases:
    /// shows whether failures are confined to f32's range limit (GPU path).
    pub min_failing_magnitude: Option<f64>,
    /// Failures (GPU path) of cases beyond f32's range or resolution
    /// ([`gpu::f32_limit`]): explained, still counted as failures.
    pub beyond_f32: u64,
    /// Failures per kind and world-magnitude decade: "kind@1e±k" → count.
    pub failure_kinds: std::collections::BTreeMap<String, u64>,
    /// Up to four failing cases with their first failure.
    #[serde(skip)]
    pub failing: Vec<(Case, String)>,
}

impl FamilyStats {
    /// Counts a failure by kind and by the decade of the case's world magnitude.
    pub fn count_failure(&mut self, case: &Case, failure: &str) {
        let r = world_magnitude(case);
        self.min_failing_magnitude = Some(self.min_failing_magnitude.map_or(r, |m| m.min(r)));
        let kind = failure.split(':').next().unwrap_or(failure);
        let decade = if r > 0.0 {
            r.log10().floor() as i32
        } else {
            -400
        };
        *self
            .failure_kinds
            .entry(format!("{kind}@1e{decade}"))
            .or_insert(0) += 1;
    }

    fn merge(mut self, o: FamilyStats) -> FamilyStats {
        self.cases += o.cases;
        self.failures += o.failures;
        self.near_degenerate += o.near_degenerate;
        self.beyond_f32 += o.beyond_f32;
        self.discarded += o.discarded;
        if o.worst_disagreement > self.worst_disagreement {
            self.worst_disagreement = o.worst_disagreement;
            self.worst_case = o.worst_case;
        }
        self.min_failing_magnitude = match (self.min_failing_magnitude, o.min_failing_magnitude) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        for (k, v) in o.failure_kinds {
            *self.failure_kinds.entry(k).or_insert(0) += v;
        }
        for f in o.failing {
            if self.failing.len() < KEEP_FAILURES {
                self.failing.push(f);
            }
        }
        self
    }
}

/// Runs cases `0..n` of `family` with run seed `seed` on the CPU paths; `progress` is
/// called with the number of cases just finished.
pub fn run_family(
    family: Family,
    n: u64,
    seed: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> FamilyStats {
    let table = crate::table::classification_table();
    const CHUNK: u64 = 1024;
    let chunks = n.div_ceil(CHUNK);
    let mut stats = (0..chunks)
        .into_par_iter()
        .map(|k| {
            let mut st = FamilyStats::default();
            let end = ((k + 1) * CHUNK).min(n);
            for i in k * CHUNK..end {
                let case = generate(family, seed, i);
                let out = checks::check_case(&case, table);
                st.cases += 1;
                st.near_degenerate += out.near_degenerate as u64;
                st.discarded += out.discarded as u64;
                if out.disagreement > st.worst_disagreement {
                    st.worst_disagreement = out.disagreement;
                    st.worst_case = Some(i);
                }
                if let Some(f) = out.failure {
                    st.failures += 1;
                    st.count_failure(&case, &f);
                    if st.failing.len() < KEEP_FAILURES {
                        st.failing.push((case, f));
                    }
                }
            }
            progress(end - k * CHUNK);
            st
        })
        .reduce(FamilyStats::default, FamilyStats::merge);
    stats.family = family.name().to_string();
    stats
}

/// The largest of |pᵢ|, |pᵢ − eye| and |eye|: the magnitude f32 arithmetic must hold.
pub fn world_magnitude(case: &Case) -> f64 {
    crate::check::f32_bounds::world_magnitude(
        &case.camera,
        &case.positions.map(|v| v.map(f64::from)),
    )
}

/// Splits `total` cases over `families` as evenly as possible.
pub fn split_cases(total: u64, families: usize) -> Vec<u64> {
    let f = families.max(1) as u64;
    (0..f)
        .map(|i| total / f + u64::from(i < total % f))
        .collect()
}

/// The per-family table printed by `ptkit fuzz`.
pub fn format_table(stats: &[FamilyStats]) -> String {
    let mut s = format!(
        "{:<14} {:>9} {:>8} {:>9} {:>9} {:>12}\n",
        "family", "cases", "failures", "near-deg", "discarded", "worst ratio"
    );
    for st in stats {
        s += &format!(
            "{:<14} {:>9} {:>8} {:>9} {:>9} {:>12.3e}{}\n",
            st.family,
            st.cases,
            st.failures,
            st.near_degenerate,
            st.discarded,
            st.worst_disagreement,
            st.min_failing_magnitude.map_or(String::new(), |m| format!(
                "  (failing cases: world magnitude ≥ {m:.2e})"
            ))
        );
    }
    let total = |f: fn(&FamilyStats) -> u64| stats.iter().map(f).sum::<u64>();
    s += &format!(
        "{:<14} {:>9} {:>8} {:>9} {:>9} {:>12.3e}\n",
        "total",
        total(|s| s.cases),
        total(|s| s.failures),
        total(|s| s.near_degenerate),
        total(|s| s.discarded),
        stats
            .iter()
            .map(|s| s.worst_disagreement)
            .fold(0.0, f64::max)
    );
    s
}
