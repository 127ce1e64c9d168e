//! Fingerprints the oracle's own source (`src/**`) for the oracle result cache
//! (`src/cache/`): a changed oracle gets a new cache key, so it never serves images
//! rendered by older code.

include!("fingerprint.rs");

fn main() {
    println!("cargo:rerun-if-changed=fingerprint.rs");
    emit_source_fingerprint("PTKIT_ORACLE_SOURCE_HASH");
}
