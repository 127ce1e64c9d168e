//! The oracle result cache: images rendered by [`raycast::render`], stored on disk
//! under a key computed from everything the image depends on, so that a second
//! `ptkit check`, `ptkit report` or mutants run does not render them again.
//!
//! **Key.** SHA-256 over, in this order and length-prefixed: a format tag; the
//! fingerprint of the oracle's own source (`reference/src/**` and its Cargo.toml,
//! hashed by `build.rs`), the crate version and the target architecture; the mesh
//! (positions, scalars and tet indices, bytes as stored); the camera (every field, as
//! f64 bits); the transfer function (every control point, as f64 bits); the method;
//! the Ψ source (exact, or the table's size, values and lookup mode); the
//! pre-integration table (none, or its axes and values); the order (exact, or the
//! given tet list). Any change to any of them is another key, hence a miss; a changed
//! oracle never serves an image of older code.
//!
//! **Location.** `$PTKIT_CACHE_DIR` if set, else `$XDG_CACHE_HOME/ptkit/oracle`, else
//! `$HOME/.cache/ptkit/oracle`. `PTKIT_NO_CACHE=1` bypasses the cache (nothing read or
//! written). One file per image, `<key hex>.img`: a header (magic, the key again,
//! width, height, the wall seconds the render took, the SHA-256 of the pixel bytes)
//! and the RGBA f32 pixels, little-endian. A file whose header, length or pixel digest
//! does not match is a miss.
//!
//! **Concurrency.** An entry is written to a temporary file unique to the process and
//! call, then renamed into place (atomic on one file system), so readers see either no
//! entry or a whole one; two runs writing the same key write the same bytes. Entries
//! are not synced to disk before the rename: a check writes thousands, and a sync each
//! made a cold check's wall time five times its CPU time. An entry a crash of the
//! machine leaves torn fails its pixel digest, so it is a miss, never a wrong image.
//!
//! **Size.** The directory is trimmed to `$PTKIT_CACHE_MAX_MB` (default 2048) by
//! deleting the least recently used entries (a hit refreshes an entry's modification
//! time): on a process's first write, then each time it has written another 1/32 of
//! the limit. So a run overshoots the limit by at most that much; trimming after every
//! write listed the whole directory (tens of thousands of entries) thousands of times
//! per check. To clear it, delete the directory, or call
//! [`OracleCache::clear`].

use crate::camera::{Camera, Projection};
use crate::image::Image;
use crate::integrate::PsiSource;
use crate::mesh::TetMesh;
use crate::preint::PreIntTable;
use crate::psi::PsiLookup;
use crate::raycast::{self, RayOrder, RenderError, RenderSettings};
use crate::tf::TransferFunction;
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// The fingerprint of the oracle's source that `build.rs` computed.
pub const ORACLE_SOURCE_HASH: &str = env!("PTKIT_ORACLE_SOURCE_HASH");

const MAGIC: &[u8; 8] = b"PTKORC2\n";
/// Magic, key, width, height, render seconds, pixel digest.
const HEADER: usize = 8 + 32 + 4 + 4 + 8 + 32;
const DEFAULT_MAX_MB: u64 = 2048;

/// A content key: SHA-256 of every input of a render (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CacheKey(pub [u8; 32]);

impl CacheKey {
    pub fn hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// A table's content digest, computed on its first cache lookup and kept with the
/// table: a check run looks the same Ψ table (and pre-integration table) up for every
/// case and method, and hashing megabytes each time cost a tenth of the run. A clone
/// starts empty and the memo never takes part in equality; a table's data must not
/// change after its first lookup (tables are built, then only read).
#[derive(Default)]
pub struct DigestMemo(OnceLock<[u8; 32]>);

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

/// Feeds length-prefixed fields to SHA-256, so that no two different inputs give the
/// same byte stream.
struct KeyHasher(Sha256);

impl KeyHasher {
    /// A hasher for keys of `kind`, versioned by the oracle's source fingerprint, the
    /// crate version and the target architecture.
    fn versioned(kind: &str) -> KeyHasher {
        let mut h = KeyHasher(Sha256::new());
        h.tag(kind);
        h.tag(ORACLE_SOURCE_HASH);
        h.tag(env!("CARGO_PKG_VERSION"));
        h.tag(std::env::consts::ARCH);
        h
    }
    fn finish(self) -> CacheKey {
        CacheKey(self.0.finalize().into())
    }
    /// Every control point of `tf`, as f64 bits.
    fn tf(&mut self, tf: &TransferFunction) {
        self.tag("tf");
        self.u64(tf.points().len() as u64);
        for p in tf.points() {
            self.f64s(&[p.s, p.k[0], p.k[1], p.k[2], p.tau]);
        }
    }
    fn bytes(&mut self, b: &[u8]) {
        self.0.update((b.len() as u64).to_le_bytes());
        self.0.update(b);
    }
    fn tag(&mut self, s: &str) {
        self.bytes(s.as_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.update(v.to_le_bytes());
    }
    fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for x in v {
            self.0.update(x.to_bits().to_le_bytes());
        }
    }
    fn f32s(&mut self, v: &[f32]) {
        self.u64(v.len() as u64);
        // Hashed in chunks: one `update` per value would dominate for 10⁷ values.
        let mut buf = Vec::with_capacity(4 * 4096);
        for x in v {
            buf.extend_from_slice(&x.to_bits().to_le_bytes());
            if buf.len() == buf.capacity() {
                self.0.update(&buf);
                buf.clear();
            }
        }
        self.0.update(&buf);
    }
    /// A table's content, as its memoized digest (`fill` hashes the content).
    fn table(&mut self, memo: &DigestMemo, fill: impl FnOnce(&mut KeyHasher)) {
        let digest = memo.0.get_or_init(|| {
            let mut inner = KeyHasher(Sha256::new());
            fill(&mut inner);
            inner.0.finalize().into()
        });
        self.bytes(digest);
    }
    fn u32s(&mut self, v: &[u32]) {
        self.u64(v.len() as u64);
        let mut buf = Vec::with_capacity(4 * 4096);
        for x in v {
            buf.extend_from_slice(&x.to_le_bytes());
            if buf.len() == buf.capacity() {
                self.0.update(&buf);
                buf.clear();
            }
        }
        self.0.update(&buf);
    }
}

/// The key of `raycast::render(mesh, cam, tf, settings, _)`.
pub fn cache_key(
    mesh: &TetMesh,
    cam: &Camera,
    tf: &TransferFunction,
    settings: &RenderSettings,
) -> CacheKey {
    let mut h = KeyHasher::versioned("ptkit oracle image v2");

    h.tag("mesh");
    h.f32s(mesh.positions.as_flattened());
    h.f32s(&mesh.scalars);
    h.u32s(mesh.tets.as_flattened());

    h.tag("camera");
    h.f64s(&[cam.eye, cam.forward, cam.up, cam.right].concat());
    h.u64(cam.width as u64);
    h.u64(cam.height as u64);
    match cam.projection {
        Projection::Orthographic { half_height } => {
            h.tag("orthographic");
            h.f64s(&[half_height]);
        }
        Projection::Perspective { fov_y_deg } => {
            h.tag("perspective");
            h.f64s(&[fov_y_deg]);
        }
    }

    h.tf(tf);

    h.tag("method");
    h.tag(settings.method.name());

    h.tag("psi");
    match settings.psi {
        PsiSource::Exact => h.tag("exact"),
        PsiSource::Table(table, mode) => {
            h.tag(match mode {
                PsiLookup::Bilinear => "table-bilinear",
                PsiLookup::Floor => "table-floor",
            });
            h.table(&table.digest, |h| {
                h.u64(table.n as u64);
                h.f32s(&table.data);
            });
        }
    }

    h.tag("preint");
    match settings.preint {
        None => h.tag("none"),
        Some(t) => {
            h.tag("table");
            h.table(&t.digest, |h| {
                h.u64(t.n_s as u64);
                h.u64(t.n_l as u64);
                h.f64s(&[t.s0, t.s1, t.l_max]);
                h.f32s(t.data.as_flattened());
            });
        }
    }

    h.tag("order");
    match settings.order {
        RayOrder::Exact => h.tag("exact"),
        RayOrder::Given(order) => {
            h.tag("given");
            h.u32s(order);
        }
    }
    h.finish()
}

/// The key of `PreIntTable::build(tf, n_s, n_l, l_max)`: the table is the oracle's
/// exact integral at its nodes, so it depends on the oracle's code and these inputs only.
pub fn preint_key(tf: &TransferFunction, n_s: usize, n_l: usize, l_max: f64) -> CacheKey {
    let mut h = KeyHasher::versioned("ptkit pre-integration table v1");
    h.tf(tf);
    h.u64(n_s as u64);
    h.u64(n_l as u64);
    h.f64s(&[l_max]);
    h.finish()
}

/// The key of something code outside this crate derives from a render's inputs and
/// nothing else (the check's per-pixel error budgets): `base` is the render's
/// [`cache_key`], `tag` names what is derived, and `code` fingerprints the deriving
/// code, so that changed code never reads an entry of older code.
pub fn derived_key(base: &CacheKey, tag: &str, code: &str) -> CacheKey {
    let mut h = KeyHasher(Sha256::new());
    h.tag("ptkit derived entry v1");
    h.tag(tag);
    h.tag(code);
    h.bytes(&base.0);
    h.finish()
}

/// `PreIntTable::build` through the cache the environment names ([`OracleCache::preint`]),
/// or straight through when it is bypassed.
pub fn preint_cached(tf: &TransferFunction, n_s: usize, n_l: usize, l_max: f64) -> PreIntTable {
    match OracleCache::from_env() {
        Some(cache) => cache.preint(tf, n_s, n_l, l_max),
        None => PreIntTable::build(tf, n_s, n_l, l_max),
    }
}

/// An image through the cache, with where it came from and what rendering it cost.
#[derive(Clone, Debug)]
pub struct Cached {
    pub image: Image,
    pub outcome: Outcome,
    /// Wall seconds of the render that made the image: this call's, or on a hit the
    /// first render's as stored with it (so reports of oracle cost stay meaningful).
    pub render_s: f64,
}

/// Whether a render came from the cache.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Hit,
    /// Rendered and stored (or storing failed, which never fails the render).
    Miss,
    /// No cache in use (`PTKIT_NO_CACHE=1`, or no directory could be named).
    Bypassed,
}

/// An on-disk directory of oracle images (see the module docs).
#[derive(Clone, Debug)]
pub struct OracleCache {
    dir: PathBuf,
    max_bytes: u64,
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);
/// Bytes this process has written since it last trimmed (+1 once it has trimmed).
static UNTRIMMED_BYTES: AtomicU64 = AtomicU64::new(0);

impl OracleCache {
    /// The cache at `dir` (created on first write), holding at most `max_bytes`.
    pub fn at(dir: impl Into<PathBuf>, max_bytes: u64) -> OracleCache {
        OracleCache {
            dir: dir.into(),
            max_bytes,
        }
    }

    /// The cache the environment names, or `None` when it is bypassed: see the module
    /// docs for the variables.
    pub fn from_env() -> Option<OracleCache> {
        Self::from_vars(|k| std::env::var_os(k).map(|v| v.to_string_lossy().into_owned()))
    }

    /// [`OracleCache::from_env`] reading variables through `var` (for tests).
    pub fn from_vars(var: impl Fn(&str) -> Option<String>) -> Option<OracleCache> {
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
        Some(OracleCache::at(dir, max_mb.saturating_mul(1 << 20)))
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn path(&self, key: &CacheKey) -> PathBuf {
        self.dir.join(format!("{}.img", key.hex()))
    }

    /// The stored image for `key`, or `None` (absent, or not a whole entry for it).
    pub fn get(&self, key: &CacheKey) -> Option<Image> {
        self.get_timed(key).map(|(img, _)| img)
    }

    /// [`OracleCache::get`] with the stored render's wall seconds.
    pub fn get_timed(&self, key: &CacheKey) -> Option<(Image, f64)> {
        let path = self.path(key);
        let bytes = std::fs::read(&path).ok()?;
        if bytes.len() < HEADER || &bytes[..8] != MAGIC || bytes[8..40] != key.0 {
            return None;
        }
        let word = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap());
        let (width, height) = (word(40), word(44));
        let render_s = f64::from_le_bytes(bytes[48..56].try_into().unwrap());
        let n = width as usize * height as usize;
        if bytes.len() != HEADER + 16 * n || bytes[56..88] != Sha256::digest(&bytes[HEADER..])[..] {
            return None;
        }
        let pixels = bytes[HEADER..]
            .chunks_exact(16)
            .map(|px| {
                [0, 1, 2, 3].map(|c| f32::from_le_bytes(px[4 * c..4 * c + 4].try_into().unwrap()))
            })
            .collect();
        // Least recently used eviction reads modification times; best effort.
        if let Ok(f) = std::fs::File::options().append(true).open(&path) {
            let _ = f.set_modified(std::time::SystemTime::now());
        }
        Some((
            Image {
                width,
                height,
                pixels,
            },
            render_s,
        ))
    }

    /// Stores `img` under `key`: written to a temporary file, then renamed into place.
    pub fn put(&self, key: &CacheKey, img: &Image) -> std::io::Result<()> {
        self.put_timed(key, img, 0.0)
    }

    /// [`OracleCache::put`] noting that the render took `render_s` wall seconds.
    pub fn put_timed(&self, key: &CacheKey, img: &Image, render_s: f64) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let mut bytes = Vec::with_capacity(HEADER + 16 * img.pixels.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&key.0);
        bytes.extend_from_slice(&img.width.to_le_bytes());
        bytes.extend_from_slice(&img.height.to_le_bytes());
        bytes.extend_from_slice(&render_s.to_le_bytes());
        bytes.extend_from_slice(&[0; 32]);
        for px in &img.pixels {
            for c in px {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        let digest = Sha256::digest(&bytes[HEADER..]);
        bytes[56..88].copy_from_slice(&digest);
        let tmp = self.dir.join(format!(
            ".{}.{}.{}.tmp",
            key.hex(),
            std::process::id(),
            TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let written = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&bytes)?;
            std::fs::rename(&tmp, self.path(key))
        })();
        if written.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        written?;
        // The first write of the process trims (the directory may be over the limit
        // from earlier runs), and then every 1/32 of the limit written.
        let since = UNTRIMMED_BYTES.fetch_add(bytes.len() as u64, Ordering::Relaxed);
        if since == 0 || since + bytes.len() as u64 >= self.max_bytes / 32 {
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

    /// Deletes every entry (and stray temporary file) of this cache.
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

    /// `PreIntTable::build` through this cache: a check builds one table per mesh case
    /// (each mesh has its own longest edge), and every mutant's check builds them again.
    /// The table is stored as an image `n_s` wide and `n_s · n_l` high (its nodes in
    /// their storage order); a hit is the built table bit for bit.
    pub fn preint(&self, tf: &TransferFunction, n_s: usize, n_l: usize, l_max: f64) -> PreIntTable {
        let key = preint_key(tf, n_s, n_l, l_max);
        if let Some(img) = self.get(&key) {
            if let Some(table) = PreIntTable::from_nodes(tf, n_s, n_l, l_max, img.pixels) {
                return table;
            }
        }
        let table = PreIntTable::build(tf, n_s, n_l, l_max);
        let img = Image {
            width: table.n_s as u32,
            height: (table.n_s * table.n_l) as u32,
            pixels: table.data.clone(),
        };
        // A cache that cannot be written costs only the next run a build.
        let _ = self.put(&key, &img);
        table
    }

    /// `raycast::render` through this cache: the stored image when there is one,
    /// otherwise the render, stored for next time. `progress` is called only when it
    /// renders.
    pub fn render(
        &self,
        mesh: &TetMesh,
        cam: &Camera,
        tf: &TransferFunction,
        settings: &RenderSettings,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<Cached, RenderError> {
        let key = cache_key(mesh, cam, tf, settings);
        if let Some((image, render_s)) = self.get_timed(&key) {
            if image.width == cam.width && image.height == cam.height {
                return Ok(Cached {
                    image,
                    outcome: Outcome::Hit,
                    render_s,
                });
            }
        }
        let t = std::time::Instant::now();
        let image = raycast::render(mesh, cam, tf, settings, progress)?;
        let render_s = t.elapsed().as_secs_f64();
        // A cache that cannot be written (read-only, full disk) costs only the next run
        // a render.
        let _ = self.put_timed(&key, &image, render_s);
        Ok(Cached {
            image,
            outcome: Outcome::Miss,
            render_s,
        })
    }
}

/// `raycast::render` through the cache the environment names ([`OracleCache::from_env`]),
/// or straight through when it is bypassed. Same result as `raycast::render` (bit for
/// bit: the stored image is the rendered one).
pub fn render_cached(
    mesh: &TetMesh,
    cam: &Camera,
    tf: &TransferFunction,
    settings: &RenderSettings,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<Image, RenderError> {
    render_cached_timed(mesh, cam, tf, settings, progress).map(|c| c.image)
}

/// [`render_cached`], also saying whether the image came from the cache and what its
/// render cost.
pub fn render_cached_timed(
    mesh: &TetMesh,
    cam: &Camera,
    tf: &TransferFunction,
    settings: &RenderSettings,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<Cached, RenderError> {
    match OracleCache::from_env() {
        Some(cache) => cache.render(mesh, cam, tf, settings, progress),
        None => {
            let t = std::time::Instant::now();
            let image = raycast::render(mesh, cam, tf, settings, progress)?;
            Ok(Cached {
                image,
                outcome: Outcome::Bypassed,
                render_s: t.elapsed().as_secs_f64(),
            })
        }
    }
}
