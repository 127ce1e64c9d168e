//! `ptkit fuzz`: degenerate tetrahedra through the table path and the oracle.
//!
//! [`families`] draws cases (one named generator each), [`checks`] holds every case to
//! the rules of docs/fuzz.md, [`shrink`] simplifies a failing case and [`repro`] writes
//! it as a reproducer under `fixtures/fuzz/`, which `tests/fuzz_fixtures.rs` replays.

pub mod checks;
pub mod families;
pub mod gpu;
pub mod pixels;
pub mod rejection;
pub mod repro;
pub mod shrink;

use families::{generate, Case, Family};
use rayon::prelude::*;
use serde::Serialize;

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
    /// Up to four failing cases with their first failure.
    #[serde(skip)]
    pub failing: Vec<(Case, String)>,
}

impl FamilyStats {
    fn merge(mut self, o: FamilyStats) -> FamilyStats {
        self.cases += o.cases;
        self.failures += o.failures;
        self.near_degenerate += o.near_degenerate;
        self.discarded += o.discarded;
        if o.worst_disagreement > self.worst_disagreement {
            self.worst_disagreement = o.worst_disagreement;
            self.worst_case = o.worst_case;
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

/// Splits `total` cases over `families` as evenly as possible.
pub fn split_cases(total: u64, families: usize) -> Vec<u64> {
    let f = families.max(1) as u64;
    (0..f).map(|i| total / f + u64::from(i < total % f)).collect()
}

/// The per-family table printed by `ptkit fuzz`.
pub fn format_table(stats: &[FamilyStats]) -> String {
    let mut s = format!(
        "{:<14} {:>9} {:>8} {:>9} {:>9} {:>12}\n",
        "family", "cases", "failures", "near-deg", "discarded", "worst ratio"
    );
    for st in stats {
        s += &format!(
            "{:<14} {:>9} {:>8} {:>9} {:>9} {:>12.3e}\n",
            st.family,
            st.cases,
            st.failures,
            st.near_degenerate,
            st.discarded,
            st.worst_disagreement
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
