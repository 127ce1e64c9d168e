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
}

impl Method {
    pub const ALL: [Method; 5] = [
        Method::AverageColour,
        Method::AverageScalar,
        Method::PartialPre,
        Method::PreIntegrated,
        Method::Exact,
    ];

    /// The methods the GPU path implements.
    pub const GPU: [Method; 4] = [
        Method::AverageColour,
        Method::AverageScalar,
        Method::PartialPre,
        Method::PreIntegrated,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::AverageColour => "average-colour",
            Method::AverageScalar => "average-scalar",
            Method::PartialPre => "partial-pre",
            Method::PreIntegrated => "pre-integrated",
            Method::Exact => "exact",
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
