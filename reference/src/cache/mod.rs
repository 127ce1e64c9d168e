//! The oracle result cache: images rendered by [`raycast::render`] and pre-integration
//! tables built by [`PreIntTable::build`], stored on disk under a key computed from
//! everything they depend on, so that a second `ptkit check`, `ptkit report` or mutants
//! run does not render or build them again.
//!
//! Three layers, each importing only those below it: [`store`] keeps bytes under a key
//! (where, how written, how large; it knows none of the oracle's types), [`key`] computes
//! the keys from the oracle's inputs, and this module encodes what is cached as the
//! store's bytes and renders or builds on a miss.
//!
//! **Image entry.** Metadata: width and height (u32) and the wall seconds the render took
//! (f64); body: the RGBA f32 pixels; all little-endian. A body of the wrong length for its
//! size is a miss. A pre-integration table is stored as an image `n_s` wide and
//! `n_s · n_l` high, its nodes in their storage order.

pub mod key;
pub mod store;

pub use crate::digest_memo::DigestMemo;
pub use key::{cache_key, derived_key, preint_key, ORACLE_SOURCE_HASH};
pub use store::CacheKey;

use crate::camera::Camera;
use crate::image::Image;
use crate::mesh::TetMesh;
use crate::preint::PreIntTable;
use crate::raycast::{self, RenderError, RenderSettings};
use crate::tf::TransferFunction;
use std::path::{Path, PathBuf};
use store::{Entry, EntryStore, META};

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

/// The store's entry for `img`, rendered in `render_s` wall seconds.
fn image_entry(img: &Image, render_s: f64) -> ([u8; META], Vec<u8>) {
    let mut meta = [0; META];
    meta[0..4].copy_from_slice(&img.width.to_le_bytes());
    meta[4..8].copy_from_slice(&img.height.to_le_bytes());
    meta[8..16].copy_from_slice(&render_s.to_le_bytes());
    let mut body = Vec::with_capacity(16 * img.pixels.len());
    for c in img.pixels.iter().flatten() {
        body.extend_from_slice(&c.to_le_bytes());
    }
    (meta, body)
}

/// The image and render seconds of an entry [`image_entry`] made, or `None` when its
/// body is not its size's pixels.
fn entry_image(entry: Entry) -> Option<(Image, f64)> {
    let meta = entry.meta;
    let word = |i: usize| u32::from_le_bytes(meta[i..i + 4].try_into().unwrap());
    let (width, height) = (word(0), word(4));
    let render_s = f64::from_le_bytes(meta[8..16].try_into().unwrap());
    if entry.body.len() != 16 * width as usize * height as usize {
        return None;
    }
    let pixels = entry
        .body
        .chunks_exact(16)
        .map(|px| {
            [0, 1, 2, 3].map(|c| f32::from_le_bytes(px[4 * c..4 * c + 4].try_into().unwrap()))
        })
        .collect();
    let image = Image {
        width,
        height,
        pixels,
    };
    Some((image, render_s))
}

/// `make()`'s result with the wall seconds it took.
fn timed<T, E>(make: impl FnOnce() -> Result<T, E>) -> Result<(T, f64), E> {
    let t = std::time::Instant::now();
    let made = make()?;
    Ok((made, t.elapsed().as_secs_f64()))
}

/// An on-disk directory of oracle images (see the module docs and [`store`]).
#[derive(Clone, Debug)]
pub struct OracleCache {
    store: EntryStore,
}

impl OracleCache {
    /// The cache at `dir` (created on first write), holding at most `max_bytes`.
    pub fn at(dir: impl Into<PathBuf>, max_bytes: u64) -> OracleCache {
        OracleCache {
            store: EntryStore::at(dir, max_bytes),
        }
    }

    /// The cache the environment names, or `None` when it is bypassed: see [`store`]
    /// for the variables.
    pub fn from_env() -> Option<OracleCache> {
        Self::from_vars(|k| std::env::var_os(k).map(|v| v.to_string_lossy().into_owned()))
    }

    /// [`OracleCache::from_env`] reading variables through `var` (for tests).
    pub fn from_vars(var: impl Fn(&str) -> Option<String>) -> Option<OracleCache> {
        EntryStore::from_vars(var).map(|store| OracleCache { store })
    }

    pub fn dir(&self) -> &Path {
        self.store.dir()
    }

    /// Total bytes of the stored entries.
    pub fn size(&self) -> u64 {
        self.store.size()
    }

    /// Deletes every entry (and stray temporary file) of this cache.
    pub fn clear(&self) -> std::io::Result<()> {
        self.store.clear()
    }

    /// The stored image for `key`, or `None` (absent, or not a whole entry for it).
    pub fn get(&self, key: &CacheKey) -> Option<Image> {
        self.get_timed(key).map(|(img, _)| img)
    }

    /// [`OracleCache::get`] with the stored render's wall seconds.
    pub fn get_timed(&self, key: &CacheKey) -> Option<(Image, f64)> {
        entry_image(self.store.get(key)?)
    }

    /// Stores `img` under `key`: written to a temporary file, then renamed into place.
    pub fn put(&self, key: &CacheKey, img: &Image) -> std::io::Result<()> {
        self.put_timed(key, img, 0.0)
    }

    /// [`OracleCache::put`] noting that the render took `render_s` wall seconds.
    pub fn put_timed(&self, key: &CacheKey, img: &Image, render_s: f64) -> std::io::Result<()> {
        let (meta, body) = image_entry(img, render_s);
        self.store.put(key, &meta, &body)
    }

    /// The image stored under `key` when it is `width`×`height`; otherwise `render()`'s,
    /// stored under `key` for next time. A cache that cannot be written (read-only, full
    /// disk) costs only the next run a render.
    pub fn image_or<E>(
        &self,
        key: &CacheKey,
        (width, height): (u32, u32),
        render: impl FnOnce() -> Result<Image, E>,
    ) -> Result<Cached, E> {
        if let Some((image, render_s)) = self.get_timed(key) {
            if image.width == width && image.height == height {
                return Ok(Cached {
                    image,
                    outcome: Outcome::Hit,
                    render_s,
                });
            }
        }
        let (image, render_s) = timed(render)?;
        let _ = self.put_timed(key, &image, render_s);
        Ok(Cached {
            image,
            outcome: Outcome::Miss,
            render_s,
        })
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
        self.image_or(&key, (cam.width, cam.height), || {
            raycast::render(mesh, cam, tf, settings, progress)
        })
    }

    /// `PreIntTable::build` through this cache: a check builds one table per mesh case
    /// (each mesh has its own longest edge), and every mutant's check builds them again.
    /// A hit is the built table bit for bit.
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
}

/// `PreIntTable::build` through the cache the environment names ([`OracleCache::preint`]),
/// or straight through when it is bypassed.
pub fn preint_cached(tf: &TransferFunction, n_s: usize, n_l: usize, l_max: f64) -> PreIntTable {
    match OracleCache::from_env() {
        Some(cache) => cache.preint(tf, n_s, n_l, l_max),
        None => PreIntTable::build(tf, n_s, n_l, l_max),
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
            let (image, render_s) = timed(|| raycast::render(mesh, cam, tf, settings, progress))?;
            Ok(Cached {
                image,
                outcome: Outcome::Bypassed,
                render_s,
            })
        }
    }
}
