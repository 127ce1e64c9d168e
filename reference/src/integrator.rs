//! A method together with the tables it reads: the one entry point through which the ray
//! caster integrates a segment by any method (DESIGN.md "Integration methods"). It sits
//! above both the segment integrals ([`crate::integrate`]) and the tables built from them
//! ([`crate::preint`], [`crate::psi`]).

use crate::integrate::{exact_segment, front_to_back, linear_piece, split_segment};
use crate::integrate::{PsiSource, Rgba};
use crate::method::Method;
use crate::preint::PreIntTable;
use crate::tf::TransferFunction;
use thiserror::Error;

/// A method together with the tables it reads.
#[derive(Clone, Copy, Debug)]
pub enum Integrator<'a> {
    AverageColour,
    AverageScalar,
    PartialPre(PsiSource<'a>),
    PreIntegrated(&'a PreIntTable),
    Exact,
    /// The CPU twin of the GPU's `split-partial-pre` ([`split_segment`]): split at the
    /// TF's nodes, Ψ per piece from the source (the GPU's table for L2, exact for L4).
    SplitPartialPre(PsiSource<'a>),
}

#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum IntegrateError {
    #[error("method pre-integrated needs a pre-integration table (none was built)")]
    MissingPreIntTable,
}

impl<'a> Integrator<'a> {
    /// The integrator for `method`; `psi` is used by partial pre-integration only,
    /// `preint` by pre-integration only.
    pub fn new(
        method: Method,
        psi: PsiSource<'a>,
        preint: Option<&'a PreIntTable>,
    ) -> Result<Self, IntegrateError> {
        Ok(match method {
            Method::AverageColour => Integrator::AverageColour,
            Method::AverageScalar => Integrator::AverageScalar,
            Method::PartialPre => Integrator::PartialPre(psi),
            Method::PreIntegrated => {
                Integrator::PreIntegrated(preint.ok_or(IntegrateError::MissingPreIntTable)?)
            }
            Method::Exact => Integrator::Exact,
            Method::SplitPartialPre => Integrator::SplitPartialPre(psi),
        })
    }

    pub fn method(&self) -> Method {
        match self {
            Integrator::AverageColour => Method::AverageColour,
            Integrator::AverageScalar => Method::AverageScalar,
            Integrator::PartialPre(_) => Method::PartialPre,
            Integrator::PreIntegrated(_) => Method::PreIntegrated,
            Integrator::Exact => Method::Exact,
            Integrator::SplitPartialPre(_) => Method::SplitPartialPre,
        }
    }

    /// (C, α) of one segment of length `l` whose scalar runs linearly from `s_front`
    /// to `s_back`. Never negative; α ∈ [0, 1].
    pub fn segment(&self, tf: &TransferFunction, l: f64, s_front: f64, s_back: f64) -> Rgba {
        let l = l.max(0.0);
        if l == 0.0 {
            return [0.0; 4];
        }
        match *self {
            Integrator::AverageColour => {
                let (kf, tf_) = tf.eval(s_front);
                let (kb, tb) = tf.eval(s_back);
                let alpha = -(-0.5 * (tf_ + tb) * l).exp_m1();
                let k = [
                    0.5 * (kf[0] + kb[0]),
                    0.5 * (kf[1] + kb[1]),
                    0.5 * (kf[2] + kb[2]),
                ];
                [k[0] * alpha, k[1] * alpha, k[2] * alpha, alpha]
            }
            Integrator::AverageScalar => {
                let (k, tau) = tf.eval(0.5 * (s_front + s_back));
                let alpha = -(-tau * l).exp_m1();
                [k[0] * alpha, k[1] * alpha, k[2] * alpha, alpha]
            }
            Integrator::PartialPre(source) => {
                let (kf, tf_) = tf.eval(s_front);
                let (kb, tb) = tf.eval(s_back);
                linear_piece(kf, tf_ * l, kb, tb * l, source)
            }
            Integrator::PreIntegrated(table) => table.lookup(s_front, s_back, l),
            Integrator::Exact => exact_segment(tf, l, s_front, s_back),
            Integrator::SplitPartialPre(source) => split_segment(tf, l, s_front, s_back, source),
        }
    }

    /// Composites a front-to-back list of segments (l, s_front, s_back).
    pub fn ray(&self, tf: &TransferFunction, segments: &[[f64; 3]]) -> Rgba {
        let mut acc = [0.0; 4];
        for s in segments {
            acc = front_to_back(acc, self.segment(tf, s[0], s[1], s[2]));
        }
        acc
    }
}
