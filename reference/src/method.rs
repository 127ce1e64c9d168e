//! The integration methods of DESIGN.md "Integration methods", shared by both paths.

use serde::{Deserialize, Serialize};

/// How one ray segment (l, s_front, s_back) becomes premultiplied (C, α).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Shirley–Tuchman: average k and τ of the two ends.
    AverageColour,
    /// The seed: TF of the average scalar.
    AverageScalar,
    /// Moreland & Angel 2004: Ψ(D_f, D_b), exact or from a table.
    PartialPre,
    /// Engel et al. 2001: (C, α) from a 3-D table over (s_f, s_b, l).
    PreIntegrated,
    /// Split at every TF node between s_f and s_b, exact Ψ per piece.
    Exact,
    /// Moreland & Angel's own scheme on the GPU: the segment split at every TF control
    /// point strictly between s_f and s_b, partial pre-integration per piece (Ψ from
    /// the table), pieces composited front to back. Exact up to Ψ's table error.
    SplitPartialPre,
}

impl Method {
    pub const ALL: [Method; 6] = [
        Method::AverageColour,
        Method::AverageScalar,
        Method::PartialPre,
        Method::PreIntegrated,
        Method::Exact,
        Method::SplitPartialPre,
    ];

    /// The methods the GPU path implements.
    pub const GPU: [Method; 5] = [
        Method::AverageColour,
        Method::AverageScalar,
        Method::PartialPre,
        Method::PreIntegrated,
        Method::SplitPartialPre,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::AverageColour => "average-colour",
            Method::AverageScalar => "average-scalar",
            Method::PartialPre => "partial-pre",
            Method::PreIntegrated => "pre-integrated",
            Method::Exact => "exact",
            Method::SplitPartialPre => "split-partial-pre",
        }
    }

    /// Whether the method reads the TF's control points themselves rather than the
    /// N-texel table the other GPU methods sample. The oracle image an L2 check
    /// compares it with must integrate the same TF: [`Method::seen_tf`].
    pub fn reads_control_points(self) -> bool {
        self == Method::SplitPartialPre
    }

    /// The TF the GPU's method `self` integrates when the user gives `tf` and the
    /// table has `texels` texels: the control points for
    /// [`Method::SplitPartialPre`], the table's interpolant (`tf.table_tf(texels)`)
    /// for the others. The oracle integrates this one in L2 (same TF, same Ψ table).
    pub fn seen_tf(
        self,
        tf: &crate::tf::TransferFunction,
        texels: usize,
    ) -> Result<crate::tf::TransferFunction, crate::tf::TfError> {
        if self.reads_control_points() {
            Ok(tf.clone())
        } else {
            tf.table_tf(texels)
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Method::ALL
            .iter()
            .copied()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown method '{s}'; expected one of: {}",
                    Method::ALL.map(|m| m.name()).join(", ")
                )
            })
    }
}
