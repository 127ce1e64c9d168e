//! A directory of content-keyed entries on disk: bytes in, bytes out. It knows a key, a
//! few fixed bytes of metadata and a body; what they encode is its callers' business.
//!
//! **Location.** `$PTKIT_CACHE_DIR` if set, else `$XDG_CACHE_HOME/ptkit/oracle`, else
//! `$HOME/.cache/ptkit/oracle`. `PTKIT_NO_CACHE=1` bypasses the store (nothing read or
//! written). One file per entry, `<key hex>.img`: a header (magic, the key again, the
//! [`META`] bytes of metadata, the SHA-256 of the body) and the body. A file whose
//! header or body digest does not match its key is a miss.
//!
//! **Concurrency.** An entry is written to a temporary file unique to the process and
//! call, then renamed into place (atomic on one file system), so readers see either no
//! entry or a whole one; two runs writing the same key write the same bytes. Entries
//! are not synced to disk before the rename: a check writes thousands, and a sync each
//! made a cold check's wall time five times its CPU time. An entry a crash of the
//! machine leaves torn fails its body digest, so it is a miss, never wrong bytes.
//!
//! **Size.** The directory is trimmed to `$PTKIT_CACHE_MAX_MB` (default 2048) by
//! deleting the least recently used entries (a hit refreshes an entry's modification
//! time): on a process's first write, then each time it has written another 1/32 of
//! the limit. So a run overshoots the limit by at most that much; trimming after every
//! write listed the whole directory (tens of thousands of entries) thousands of times
//! per check. To clear it, delete the directory, or call [`EntryStore::clear`].

use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Bytes of metadata an entry carries ahead of its body, outside the body's digest.
pub const META: usize = 16;

const MAGIC: &[u8; 8] = b"PTKORC2\n";
/// Magic, key, metadata, body digest.
const HEADER: usize = 8 + 32 + META + 32;
const DEFAULT_MAX_MB: u64 = 2048;

/// A content key: a SHA-256 of everything an entry's bytes depend on (its callers
/// compute it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CacheKey(pub [u8; 32]);

impl CacheKey {
    pub fn hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// One stored entry: fixed metadata and a body.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    pub meta: [u8; META],
    pub body: Vec<u8>,
}

/// An on-disk directory of entries (see the module docs).
#[derive(Clone, Debug)]
pub struct EntryStore {
    dir: PathBuf,
    max_bytes: u64,
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);
/// Bytes this process has written since it last trimmed (+1 once it has trimmed).
static UNTRIMMED_BYTES: AtomicU64 = AtomicU64::new(0);

impl EntryStore {
    /// The store at `dir` (created on first write), holding at most `max_bytes`.
    pub fn at(dir: impl Into<PathBuf>, max_bytes: u64) -> EntryStore {
        EntryStore {
            dir: dir.into(),
            max_bytes,
        }
    }

    /// The store the variables `var` names, or `None` when it is bypassed: see the
    /// module docs for the variables.
    pub fn from_vars(var: impl Fn(&str) -> Option<String>) -> Option<EntryStore> {
        let set = |k: &str| var(k).filter(|v| !v.is_empty());
        if set("PTKIT_NO_CACHE").is_some_and(|v| v != "0") {
            return None;
        }
        let dir = match set("PTKIT_CACHE_DIR") {
            Some(d) => PathBuf::from(d),
            None => match set("XDG_CACHE_HOME") {
                Some(x) => Path::new(&x).join("ptkit").join("oracle"),
                None => Path::new(&set("HOME")?)
                    .join(".cache")
                    .join("ptkit")
                    .join("oracle"),
            },
        };
        let max_mb = set("PTKIT_CACHE_MAX_MB")
            .and_then(|v| v.parse::<u64>().ok())
            .unwrap_or(DEFAULT_MAX_MB);
        Some(EntryStore::at(dir, max_mb.saturating_mul(1 << 20)))
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn path(&self, key: &CacheKey) -> PathBuf {
        self.dir.join(format!("{}.img", key.hex()))
    }

    /// The entry stored under `key`, or `None` (absent, or not a whole entry for it).
    pub fn get(&self, key: &CacheKey) -> Option<Entry> {
        let path = self.path(key);
        let mut bytes = std::fs::read(&path).ok()?;
        if bytes.len() < HEADER || &bytes[..8] != MAGIC || bytes[8..40] != key.0 {
            return None;
        }
        if bytes[40 + META..HEADER] != Sha256::digest(&bytes[HEADER..])[..] {
            return None;
        }
        let meta = bytes[40..40 + META].try_into().expect("META bytes");
        let body = bytes.split_off(HEADER);
        // Least recently used eviction reads modification times; best effort.
        if let Ok(f) = std::fs::File::options().append(true).open(&path) {
            let _ = f.set_modified(std::time::SystemTime::now());
        }
        Some(Entry { meta, body })
    }

    /// Stores `meta` and `body` under `key`: written to a temporary file, then renamed
    /// into place.
    pub fn put(&self, key: &CacheKey, meta: &[u8; META], body: &[u8]) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let mut header = Vec::with_capacity(HEADER);
        header.extend_from_slice(MAGIC);
        header.extend_from_slice(&key.0);
        header.extend_from_slice(meta);
        header.extend_from_slice(&Sha256::digest(body));
        let tmp = self.dir.join(format!(
            ".{}.{}.{}.tmp",
            key.hex(),
            std::process::id(),
            TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let written = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&header)?;
            f.write_all(body)?;
            std::fs::rename(&tmp, self.path(key))
        })();
        if written.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        written?;
        // The first write of the process trims (the directory may be over the limit
        // from earlier runs), and then every 1/32 of the limit written.
        let len = (HEADER + body.len()) as u64;
        let since = UNTRIMMED_BYTES.fetch_add(len, Ordering::Relaxed);
        if since == 0 || since + len >= self.max_bytes / 32 {
            UNTRIMMED_BYTES.store(1, Ordering::Relaxed);
            self.trim();
        }
        Ok(())
    }

    /// Entries (`.img` files) with their sizes and modification times.
    fn entries(&self) -> Vec<(PathBuf, u64, std::time::SystemTime)> {
        let Ok(rd) = std::fs::read_dir(&self.dir) else {
            return Vec::new();
        };
        rd.flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "img"))
            .filter_map(|e| {
                let m = e.metadata().ok()?;
                Some((e.path(), m.len(), m.modified().ok()?))
            })
            .collect()
    }

    /// Total bytes of the stored entries.
    pub fn size(&self) -> u64 {
        self.entries().iter().map(|e| e.1).sum()
    }

    /// Deletes the least recently used entries until the total fits `max_bytes`.
    /// Another run may delete the same files at the same time; losing an entry is only
    /// a later miss.
    fn trim(&self) {
        let mut entries = self.entries();
        let mut total: u64 = entries.iter().map(|e| e.1).sum();
        if total <= self.max_bytes {
            return;
        }
        entries.sort_by_key(|e| e.2);
        for (path, len, _) in entries {
            if total <= self.max_bytes {
                break;
            }
            let _ = std::fs::remove_file(path);
            total = total.saturating_sub(len);
        }
    }

    /// Deletes every entry (and stray temporary file) of this store.
    pub fn clear(&self) -> std::io::Result<()> {
        let Ok(rd) = std::fs::read_dir(&self.dir) else {
            return Ok(());
        };
        for e in rd.flatten() {
            let p = e.path();
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.ends_with(".img") || name.ends_with(".tmp") {
                std::fs::remove_file(p)?;
            }
        }
        Ok(())
    }
}
