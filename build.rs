//! Fingerprints ptkit's own source (`src/**`) for what it stores in the oracle cache
//! beside the oracle's images (the check's per-pixel budgets, `src/check/budget.rs`):
//! changed code gets new keys, so it never reads budgets derived by older code.

include!("reference/fingerprint.rs");

fn main() {
    println!("cargo:rerun-if-changed=reference/fingerprint.rs");
    emit_source_fingerprint("PTKIT_SOURCE_HASH");
}
