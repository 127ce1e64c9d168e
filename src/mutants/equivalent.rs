//! The mutants classified as equivalent (`shaders/mutants-equivalent.json`), how an
//! entry names its mutant, and the classification applied to a finished outcome.

use super::error::MutantsError;
use super::mutant::Mutant;
use super::shader_files::source;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A mutant classified as equivalent (it cannot change any picture of valid input), with
/// the reason: `shaders/mutants-equivalent.json`. `ptkit mutants` still runs it, so
/// a classification that stops being true (the gate kills the mutant) is reported.
///
/// An entry names its mutant by the line's text before and after the edit, which
/// survives edits elsewhere in the file. Where the same edit of the same text occurs
/// on several lines (a loop bound repeated in one function), `line` says which: such a
/// mutant shares its text with others that are not equivalent, and an entry matching
/// them too would skip their full-corpus stage. If the file is edited above it, the
/// entry then matches nothing and its mutant shows as a survivor again: never as a
/// silent misclassification. A unit test holds every built-in entry to exactly one
/// mutant.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Equivalent {
    pub file: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    pub before: String,
    pub after: String,
    pub reason: String,
}

/// The built-in classification of the built-in shaders.
pub const EQUIVALENT_JSON: &str = include_str!("../../shaders/mutants-equivalent.json");

/// Parses a classification file (`shaders/mutants-equivalent.json`'s format).
pub fn parse_equivalent(text: &str) -> Result<Vec<Equivalent>, serde_json::Error> {
    serde_json::from_str(text)
}

impl Equivalent {
    /// Whether this entry classifies mutant `m` of `source`.
    pub fn matches(&self, m: &Mutant, source: &str) -> bool {
        if self.file != m.file || self.line.is_some_and(|l| l != m.line) {
            return false;
        }
        let (before, after) = m.line_change(source);
        self.before == before && self.after == after
    }
}

/// The equivalence classification: DIR's own when it has one (its shaders are not the
/// built-in ones), else the built-in.
pub fn load_classification(shaders: Option<&Path>) -> Result<Vec<Equivalent>, MutantsError> {
    Ok(
        match shaders
            .map(|d| d.join("mutants-equivalent.json"))
            .filter(|p| p.exists())
        {
            Some(p) => parse_equivalent(&std::fs::read_to_string(&p)?)
                .map_err(|cause| MutantsError::Classification { path: p, cause })?,
            None => parse_equivalent(EQUIVALENT_JSON).expect("the built-in classification parses"),
        },
    )
}

/// The `mutants-equivalent.json` entry that lists mutant `m`, if one does.
pub fn listed<'c>(
    classification: &'c [Equivalent],
    base: &[(&'static str, String)],
    m: &Mutant,
) -> Option<&'c Equivalent> {
    let src = source(base, m.file);
    classification.iter().find(|e| e.matches(m, src))
}
