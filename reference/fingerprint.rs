// Shared by the build scripts of `ptkit-reference` and `ptkit` (through `include!`):
// a version tag of a crate's own source, for the content-keyed caches
// (`reference/src/cache/`), so that changed code never reads entries of older code.

/// Every file under `dir`, recursively.
fn source_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            source_files(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// Sets the compile-time variable `var` to a fingerprint of `src/**` and `Cargo.toml`
/// of the crate being built, and asks cargo to rerun when they change.
fn emit_source_fingerprint(var: &str) {
    // The variable cargo sets when it runs the build script, not `env!` when it compiles
    // it: a target directory shared by two checkouts reuses one compiled build script,
    // which would then fingerprint the first checkout's source for both (and a second
    // worktree's binary would read the first one's cached budgets).
    let root = std::path::PathBuf::from(
        std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"),
    );
    let root = root.as_path();
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    let mut list = Vec::new();
    source_files(&root.join("src"), &mut list);
    list.push(root.join("Cargo.toml"));
    list.sort();
    // FNV-1a, 64 bit, over (relative path, length, bytes) of each file: a version
    // tag, not a defence against crafted collisions (the cache key itself is SHA-256).
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for p in &list {
        let rel = p.strip_prefix(root).unwrap_or(p);
        let bytes = std::fs::read(p).unwrap_or_default();
        eat(rel.to_string_lossy().as_bytes());
        eat(&(bytes.len() as u64).to_le_bytes());
        eat(&bytes);
    }
    println!("cargo:rustc-env={var}={h:016x}");
}
