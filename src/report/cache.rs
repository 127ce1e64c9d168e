//! The restart cache: one file per measurement under `DIR/cache/`, named by a 64-bit
//! FNV-1a hash of the JSON of its parameters (the JSON is stored beside the value and
//! compared on read, so a hash collision is a miss, never a wrong number).

use super::error::{ReportError, Result};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub struct Cache {
    dir: PathBuf,
}

#[derive(Serialize, Deserialize)]
struct Entry<T> {
    key: String,
    value: T,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Cache {
    pub fn new(dir: &Path) -> Result<Cache> {
        std::fs::create_dir_all(dir).map_err(ReportError::file(dir, "cannot create"))?;
        Ok(Cache {
            dir: dir.to_path_buf(),
        })
    }

    fn key_text(key: &impl Serialize) -> String {
        serde_json::to_string(key).unwrap_or_default()
    }

    /// Where the value for `key` lives, with extension `ext`.
    pub fn path_for(&self, key: &impl Serialize, ext: &str) -> PathBuf {
        let text = Self::key_text(key);
        self.dir
            .join(format!("{:016x}.{ext}", fnv1a(text.as_bytes())))
    }

    /// The cached value, or `None` (absent, unreadable, or stored for another key).
    pub fn get<T: DeserializeOwned>(&self, key: &impl Serialize) -> Option<T> {
        let text = std::fs::read_to_string(self.path_for(key, "json")).ok()?;
        let entry: Entry<T> = serde_json::from_str(&text).ok()?;
        (entry.key == Self::key_text(key)).then_some(entry.value)
    }

    /// Stores `value`, written to a temporary name and renamed, so an interrupted run
    /// never leaves a truncated entry.
    pub fn put<T: Serialize>(&self, key: &impl Serialize, value: &T) -> Result<()> {
        let path = self.path_for(key, "json");
        let tmp = path.with_extension("json.tmp");
        let entry = Entry {
            key: Self::key_text(key),
            value,
        };
        std::fs::write(&tmp, serde_json::to_vec(&entry)?)
            .map_err(ReportError::file(&tmp, "cannot write"))?;
        std::fs::rename(&tmp, &path)
            .map_err(ReportError::file(&path, "cannot rename into place"))?;
        Ok(())
    }
}
