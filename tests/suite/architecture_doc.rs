//! docs/ARCHITECTURE.md matches the tree file by file: every Rust module under `src/`
//! and `reference/src/` is named there (a file by its name, a folder's `mod.rs` by the
//! folder's name and a slash), so a module added without its line fails here.

#[test]
fn architecture_doc_names_every_module() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let mut missing = Vec::new();
    let mut seen = 0;
    for top in ["src", "reference/src"] {
        let mut stack = vec![root.join(top)];
        while let Some(dir) = stack.pop() {
            for entry in std::fs::read_dir(&dir).expect("source folder") {
                let path = entry.expect("entry").path();
                if path.is_dir() {
                    stack.push(path);
                    continue;
                }
                let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
                    continue;
                };
                if !name.ends_with(".rs") {
                    continue;
                }
                seen += 1;
                let wanted = if name == "mod.rs" {
                    let folder = dir.file_name().and_then(|n| n.to_str()).unwrap_or_default();
                    format!("{folder}/")
                } else {
                    name.to_string()
                };
                if !doc.contains(&wanted) {
                    missing.push(
                        path.strip_prefix(root)
                            .unwrap_or(&path)
                            .display()
                            .to_string(),
                    );
                }
            }
        }
    }
    assert!(seen > 100, "only {seen} modules found");
    assert!(
        missing.is_empty(),
        "docs/ARCHITECTURE.md does not name: {missing:?}"
    );
}
