//! Mutation testing of the WGSL (`ptkit mutants`): the catalogue of small edits a shader
//! developer could plausibly make by mistake, kept when naga still accepts the shader.
//! The gate (`ptkit check`) must reject each non-equivalent one; cargo-mutants does the
//! same for a Rust test suite.
//!
//! Mutants are token edits located in the source text (not IR rewrites), so a mutant's
//! diff is one readable line. The lexer knows WGSL's comments, numbers, identifiers and
//! operators; whether an edit is still a valid shader is naga's verdict
//! (`gpu::shaders::ShaderSet::validate`), so the lexer only has to avoid edits that are
//! pointless (template brackets are not comparisons, a zero constant scaled is zero).
//!
//! One file per part: `mutant` (the edit), `catalogue` (the lexer and the operators),
//! `equivalent` (the classification of the mutants that cannot change a picture),
//! `shader_files` (the shaders a mutant edits), `runner` (each mutant through the gate's
//! corpora in child `ptkit check` processes), `report` (`mutants.json`).

mod catalogue;
mod equivalent;
mod error;
mod mutant;
mod report;
mod runner;
mod shader_files;

pub use catalogue::candidates;
pub use equivalent::{listed, load_classification, parse_equivalent, Equivalent, EQUIVALENT_JSON};
pub use error::MutantsError;
pub use mutant::{Mutant, Operator};
pub use report::write_report;
pub use runner::{baseline, classify, gate, run_mutants, Outcome, Plan, Status};
pub use shader_files::{base_shaders, catalogue, shader_set, source};
