//! Replays every reproducer under `fixtures/fuzz/`: each was a failing fuzz case (shrunk)
//! whose cause has been fixed, so each must now pass every check.

use ptkit::fuzz::checks::replay;
use ptkit::fuzz::outcome::Outcome;
use ptkit::fuzz::repro;
use std::path::Path;

/// Replays every reproducer in `fixtures/<sub>` with `replay` (here, and the GPU's in
/// `fuzz_gpu`): each must pass now.
pub fn every_reproducer_passes(sub: &str, replay: impl Fn(&Path, &repro::Reproducer) -> Outcome) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(sub);
    let files = repro::files_in(&dir).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(!files.is_empty(), "no reproducers in {}", dir.display());
    for f in &files {
        let r = repro::read(f).unwrap_or_else(|e| panic!("{e:#}"));
        let out = replay(f, &r);
        assert!(
            out.failure.is_none(),
            "{}: was `{}`, now `{}`",
            f.display(),
            r.failure,
            out.failure.unwrap_or_default()
        );
        println!("{}: ok (was: {})", f.display(), r.failure);
    }
}

#[test]
fn reproducers_pass() {
    every_reproducer_passes("fuzz", |_, r| replay(&r.case));
}

/// Inputs that crashed a reader under cargo-fuzz (`fixtures/fuzz/parsers/<target>/`):
/// each must now give a clean error, never a panic.
#[test]
fn parser_crash_inputs_are_errors() {
    use ptkit::io::{read_mesh_bytes, read_plot3d_bytes, MeshFormat, ReadOptions};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/fuzz/parsers");
    let opts = ReadOptions::default();
    let mut n = 0;
    for target in [
        "off",
        "vtk_legacy",
        "vtu",
        "plot3d",
        "tf_json",
        "tf_paraview",
    ] {
        let Ok(dir) = std::fs::read_dir(root.join(target)) else {
            continue;
        };
        for f in dir.filter_map(|e| e.ok().map(|e| e.path())) {
            let data = std::fs::read(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            let result = std::panic::catch_unwind(|| -> Result<(), String> {
                let r: anyhow::Result<()> = match target {
                    "off" => read_mesh_bytes("x.off", &data, MeshFormat::Off, &opts)
                        .map(|_| ())
                        .map_err(Into::into),
                    "vtk_legacy" => read_mesh_bytes("x.vtk", &data, MeshFormat::VtkLegacy, &opts)
                        .map(|_| ())
                        .map_err(Into::into),
                    "vtu" => read_mesh_bytes("x.vtu", &data, MeshFormat::Vtu, &opts)
                        .map(|_| ())
                        .map_err(Into::into),
                    "plot3d" => {
                        let k =
                            (u16::from_be_bytes([data[0], data[1]]) as usize).min(data.len() - 2);
                        let (xyz, q) = data[2..].split_at(k);
                        read_plot3d_bytes("xxyz.bin", xyz, q, &opts)
                            .map(|_| ())
                            .map_err(Into::into)
                    }
                    _ => serde_json::from_slice::<serde_json::Value>(&data)
                        .map_err(anyhow::Error::from)
                        .and_then(|v| {
                            ptkit::tf_io::parse_value(v, None, (0.0, 1.0), 1.0, "x")
                                .map(|_| ())
                                .map_err(Into::into)
                        }),
                };
                r.map_err(|e| format!("{e:#}"))
            });
            match result {
                Err(_) => panic!("{}: the {target} reader panics", f.display()),
                Ok(Ok(())) => panic!("{}: accepted (expected an error)", f.display()),
                Ok(Err(e)) => println!("{}: error as expected: {e}", f.display()),
            }
            n += 1;
        }
    }
    assert!(n > 0, "no parser crash inputs under {}", root.display());
}

/// Found by cargo-fuzz (`vtu` target): a `<?` or `<!` with no closing `>` made the VTU
/// reader slice past the end of its input.
#[test]
fn vtu_unterminated_declaration_is_an_error() {
    use ptkit::io::{read_mesh_bytes, MeshFormat, ReadOptions};
    for input in [
        &b"<?xml version"[..],
        b"<VTKFile type=\"UnstructuredGrid\">\n<!-- x",
    ] {
        let e = read_mesh_bytes("x.vtu", input, MeshFormat::Vtu, &ReadOptions::default())
            .expect_err("unterminated declaration");
        assert!(format!("{e:#}").contains("never closed by `>`"), "{e:#}");
    }
}
