//! `ptkit info` and `ptkit convert` run as a user would.

use std::process::Command;

fn ptkit() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ptkit"))
}

fn have_datasets() -> bool {
    match ptkit::io::datasets_dir() {
        Some(_) => true,
        None if std::env::var("PTKIT_REQUIRE_DATASETS").as_deref() == Ok("1") => {
            panic!("PTKIT_REQUIRE_DATASETS=1 but the data sets are not found")
        }
        None => {
            eprintln!("\n*** SKIPPED: data sets not found (set PTKIT_DATASETS) ***\n");
            false
        }
    }
}

fn info_json(spec: &str) -> serde_json::Value {
    let out = ptkit().args(["info", spec, "--json"]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn info_prints_the_nasa_counts() {
    if !have_datasets() {
        return;
    }
    for (spec, nv, nt, zeros, cells) in [
        (
            "nasa:bluntfin",
            40_960u64,
            187_395u64,
            77u64,
            [39u64, 31, 31],
        ),
        ("nasa:comb", 47_025, 215_040, 0, [56, 32, 24]),
        ("nasa:post", 109_744, 513_375, 0, [37, 75, 37]),
    ] {
        let j = info_json(spec);
        assert_eq!(j["vertices"], nv, "{spec}");
        assert_eq!(j["tets"], nt, "{spec}");
        assert_eq!(j["reoriented_tets"], 0, "{spec}");
        assert_eq!(j["zero_volume_tets"], zeros, "{spec}");
        assert_eq!(j["non_manifold_faces"], 0, "{spec}");
        assert_eq!(j["gpu_bytes"], 16 * nv + 16 * nt, "{spec}");
        // Each tet has 4 faces: 4·tets = boundary + 2·interior.
        let b = j["boundary_faces"].as_u64().unwrap();
        let i = j["interior_faces"].as_u64().unwrap();
        assert_eq!(b + 2 * i, 4 * nt, "{spec}");
        // Conforming split: only the grid's outer quads, two triangles each, are unshared.
        let [x, y, z] = cells;
        assert_eq!(b, 2 * 2 * (x * y + x * z + y * z), "{spec}");
        if zeros == 0 {
            assert!(j["volume_min"].as_f64().unwrap() > 0.0, "{spec}");
        }
    }
    // The human-readable table says the same.
    let out = ptkit().args(["info", "nasa:comb"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("47025") && text.contains("215040"), "{text}");
}

#[test]
fn info_of_builtin_default_and_closed_form_volume() {
    let out = ptkit().args(["info", "--json"]).output().unwrap();
    assert!(out.status.success());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["tets"], 320_000);
    approx::assert_abs_diff_eq!(j["volume_total"].as_f64().unwrap(), 8.0, epsilon = 1e-9);
    assert_eq!(j["boundary_faces"], 6 * 40 * 40 * 2);
}

#[test]
fn convert_round_trips_and_writes_nothing_on_error() {
    let dir = std::env::temp_dir().join(format!("ptkit-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let vtu = dir.join("j.vtu");
    let st = ptkit()
        .args(["convert", "builtin:jittered:5"])
        .arg(&vtu)
        .status()
        .unwrap();
    assert!(st.success());
    let off = dir.join("j.off");
    assert!(ptkit()
        .arg("convert")
        .arg(&vtu)
        .arg(&off)
        .status()
        .unwrap()
        .success());
    let a = info_json(vtu.to_str().unwrap());
    let b = info_json(off.to_str().unwrap());
    for k in [
        "vertices",
        "tets",
        "bounds_min",
        "bounds_max",
        "scalar_range",
        "volume_total",
    ] {
        assert_eq!(a[k], b[k], "{k}");
    }
    let bad = dir.join("bad.off");
    std::fs::write(&bad, "4 1\n0 0 0 0\n").unwrap();
    let out_path = dir.join("never.vtk");
    let out = ptkit()
        .arg("convert")
        .arg(&bad)
        .arg(&out_path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.off"));
    assert!(!out_path.exists());
}
