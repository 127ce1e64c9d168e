//! What a fuzz case produced and the tolerances it is judged by (a leaf of `fuzz`: the
//! record, pixel and rejection checks all report through it).

use std::panic::{catch_unwind, AssertUnwindSafe};

/// Unit roundoff of f64.
const U64: f64 = 1.0 / 9_007_199_254_740_992.0;

/// Ulps of the conditioned magnitude a record field may differ by between the f64 twin
/// and the oracle. Both are < 40 f64 operations from the same projected points, each
/// error amplified at most by the conditioning factor 4M²/min|cᵢ| (the crossing
/// parameters divide by a test; the clip divides by a face's projected area, which is a
/// test); 256 leaves a margin of ~6× over the longest chain and is the same figure the
/// GPU gate uses in f32 ulps.
pub const RECORD_ULPS: f64 = 256.0;

/// Wall time after which a case counts as a hang (both paths are straight-line code:
/// microseconds per case).
pub const SLOW_CASE_S: f64 = 1.0;

/// What a case produced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    /// The first check that failed: `kind: details`.
    pub failure: Option<String>,
    /// Largest |difference| / tolerance over the compared record fields (0 when the
    /// records were not compared); > 1 fails.
    pub disagreement: f64,
    /// Accepted by the consistency rule although the classes differ.
    pub near_degenerate: bool,
    /// Both paths discarded the tet.
    pub discarded: bool,
}

impl Outcome {
    pub(crate) fn fail(&mut self, msg: String) {
        if self.failure.is_none() {
            self.failure = Some(msg);
        }
    }

    /// The failure's kind (text before the first colon), for shrinking.
    pub fn kind(&self) -> Option<&str> {
        self.failure
            .as_deref()
            .map(|f| f.split(':').next().unwrap_or(f))
    }
}

fn panic_message(e: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = e.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = e.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".into()
    }
}

/// Runs `f`, turning a panic into an error message.
pub fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(panic_message)
}

/// The tolerances of one case (docs/fuzz.md "Tolerances").
#[derive(Clone, Copy, Debug)]
pub struct Tolerances {
    /// ε₆₄ = 32·2⁻⁵³·M²: the f64 error bound of an orientation test (pixels²).
    pub eps_test: f64,
    /// World-unit tolerance of thickness and depth key.
    pub length: f64,
    /// Pixel tolerance of the thick vertex.
    pub pixels: f64,
    /// Tolerance of s_front, s_back.
    pub scalar: f64,
}

/// Tolerances from the projected tests `c`, the largest |screen coordinate| `m`, the
/// largest distance of a vertex from the eye `dist` and the largest |scalar| `smax`.
pub fn tolerances(c: [f64; 4], m: f64, dist: f64, smax: f64) -> Tolerances {
    let eps_test = 32.0 * U64 * m * m;
    let min_c = c
        .iter()
        .map(|x| x.abs())
        .filter(|&x| x > 0.0)
        .fold(f64::INFINITY, f64::min);
    let cond = if min_c.is_finite() {
        (4.0 * m * m / min_c).max(1.0)
    } else {
        1.0
    };
    let k = RECORD_ULPS * U64 * cond;
    Tolerances {
        eps_test,
        length: k * dist.max(f64::MIN_POSITIVE),
        pixels: k * m.max(1.0),
        scalar: k * smax.max(f64::MIN_POSITIVE),
    }
}
