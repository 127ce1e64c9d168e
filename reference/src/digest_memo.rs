//! A table's content digest, computed once and kept with the table.
//!
//! A check run looks the same Ψ table (and pre-integration table) up in the oracle cache
//! for every case and method, and hashing megabytes each time cost a tenth of the run, so
//! the cache's key reads a table's digest through this memo. It knows nothing of the
//! cache or of the tables: it holds 32 bytes once they are computed.

use std::sync::OnceLock;

/// A SHA-256 digest computed on first use. A clone starts empty and the memo never takes
/// part in equality; the data it digests must not change after its first use (tables are
/// built, then only read).
#[derive(Default)]
pub struct DigestMemo(OnceLock<[u8; 32]>);

impl DigestMemo {
    /// The memoized digest, computed by `digest` on the first call.
    pub fn get_or_init(&self, digest: impl FnOnce() -> [u8; 32]) -> &[u8; 32] {
        self.0.get_or_init(digest)
    }
}

impl Clone for DigestMemo {
    fn clone(&self) -> Self {
        DigestMemo::default()
    }
}

impl PartialEq for DigestMemo {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for DigestMemo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("DigestMemo")
    }
}
