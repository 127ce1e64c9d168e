//! The oracle cache's content keys: a SHA-256 over everything a cached result depends on.
//!
//! An image's key hashes, in this order and length-prefixed: a format tag; the
//! fingerprint of the oracle's own source (`reference/src/**` and its Cargo.toml, hashed
//! by `build.rs`), the crate version and the target architecture; the mesh (positions,
//! scalars and tet indices, bytes as stored); the camera (every field, as f64 bits); the
//! transfer function (every control point, as f64 bits); the method; the Ψ source
//! (exact, or the table's size, values and lookup mode); the pre-integration table
//! (none, or its axes and values); the order (exact, or the given tet list). Any change
//! to any of them is another key, hence a miss; a changed oracle never serves an image
//! of older code.

use super::store::CacheKey;
use crate::camera::{Camera, Projection};
use crate::digest_memo::DigestMemo;
use crate::integrate::PsiSource;
use crate::mesh::TetMesh;
use crate::psi::PsiLookup;
use crate::raycast::{RayOrder, RenderSettings};
use crate::tf::TransferFunction;
use sha2::{Digest, Sha256};

/// The fingerprint of the oracle's source that `build.rs` computed.
pub const ORACLE_SOURCE_HASH: &str = env!("PTKIT_ORACLE_SOURCE_HASH");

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
        self.words(v.len(), v.iter().map(|x| x.to_bits().to_le_bytes()));
    }
    fn u32s(&mut self, v: &[u32]) {
        self.words(v.len(), v.iter().map(|x| x.to_le_bytes()));
    }
    /// `len` four-byte words, count first. Hashed in chunks: one `update` per word
    /// would dominate for 10⁷ of them.
    fn words(&mut self, len: usize, words: impl Iterator<Item = [u8; 4]>) {
        self.u64(len as u64);
        let mut buf = Vec::with_capacity(4 * 4096);
        for w in words {
            buf.extend_from_slice(&w);
            if buf.len() == buf.capacity() {
                self.0.update(&buf);
                buf.clear();
            }
        }
        self.0.update(&buf);
    }
    /// A table's content, as its memoized digest (`fill` hashes the content).
    fn table(&mut self, memo: &DigestMemo, fill: impl FnOnce(&mut KeyHasher)) {
        let digest = memo.get_or_init(|| {
            let mut inner = KeyHasher(Sha256::new());
            fill(&mut inner);
            inner.0.finalize().into()
        });
        self.bytes(digest);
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
