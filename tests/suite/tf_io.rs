//! Transfer-function files, presets and their validation.

use ptkit::tf_io::{default_tf, load_tf, parse_value};
use serde_json::json;

fn fx(name: &str) -> String {
    format!("{}/fixtures/tf/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn our_format_extinction_is_taken_as_is() {
    let tf = load_tf(&fx("two-peaks.json"), (5.0, 7.0), 123.0).unwrap();
    let p = tf.points();
    assert_eq!(p.len(), 4);
    assert_eq!((p[1].s, p[1].k, p[1].tau), (0.3, [0.0, 1.0, 0.0], 2.0));
    let (k, tau) = tf.eval(0.45);
    for (a, b) in k.iter().zip([0.5, 0.5, 0.0]) {
        approx::assert_abs_diff_eq!(*a, b, epsilon = 1e-12);
    }
    approx::assert_abs_diff_eq!(tau, 1.0, epsilon = 1e-12);
}

#[test]
fn our_format_vtk_opacity_and_normalised() {
    // τ = opacity / unit_distance = 1 / 0.5; s ∈ [0,1] → [−2, 6].
    let tf = load_tf(&fx("vtk-opacity.json"), (-2.0, 6.0), 1.0).unwrap();
    let p = tf.points();
    assert_eq!((p[0].s, p[1].s), (-2.0, 6.0));
    assert_eq!(p[1].tau, 2.0);
    assert_eq!(tf.eval(2.0).1, 1.0);
}

#[test]
fn paraview_preset_merges_colour_and_opacity_nodes() {
    let tf = load_tf(&fx("paraview-preset.json"), (0.0, 1.0), 2.0).unwrap();
    let p = tf.points();
    // Nodes 10, 15, 20 in data units; colour at 15 is the midpoint; τ = opacity / 2.
    assert_eq!(
        p.iter().map(|q| q.s).collect::<Vec<_>>(),
        vec![10.0, 15.0, 20.0]
    );
    assert_eq!(p[1].k, [0.5, 0.0, 0.5]);
    assert_eq!(
        p.iter().map(|q| q.tau).collect::<Vec<_>>(),
        vec![0.0, 0.4, 0.1]
    );
    // Picked by name, flagged normalised: rescaled to the range; default opacity ramp.
    let n = load_tf(
        &format!("{}#Normalised", fx("paraview-preset.json")),
        (100.0, 300.0),
        4.0,
    )
    .unwrap();
    let p = n.points();
    assert_eq!((p[0].s, p[1].s), (100.0, 300.0));
    assert_eq!((p[0].tau, p[1].tau), (0.0, 0.25));
    assert!(load_tf(
        &format!("{}#Nope", fx("paraview-preset.json")),
        (0.0, 1.0),
        1.0
    )
    .is_err());
}

#[test]
fn builtins_rescale_to_the_range() {
    for name in ptkit::tf_io::BUILTIN_NAMES {
        let tf = load_tf(&format!("builtin:{name}"), (-1.0, 3.0), 2.0).unwrap();
        assert_eq!(tf.domain(), (-1.0, 3.0), "{name}");
    }
    let g = load_tf("builtin:grey-ramp", (-1.0, 3.0), 2.0).unwrap();
    assert_eq!(g.eval(1.0), ([0.5; 3], 0.25));
    let peaks = load_tf("builtin:peaks", (0.0, 1.0), 1.0).unwrap();
    assert_eq!(peaks.eval(0.5).1, 8.0);
    assert_eq!(peaks.eval(0.4).1, 0.0);
    // A constant field still gets a valid (constant) TF.
    assert_eq!(
        load_tf("builtin:rainbow", (2.0, 2.0), 1.0)
            .unwrap()
            .points()
            .len(),
        1
    );
    assert!(load_tf("builtin:nope", (0.0, 1.0), 1.0).is_err());
}

#[test]
fn default_tf_has_optical_depth_four_along_the_diagonal_at_full_opacity() {
    let bounds = ([0.0, 0.0, 0.0], [3.0, 4.0, 12.0]); // diagonal 13
    let tf = default_tf((0.0, 1.0), bounds).unwrap();
    let (_, tau) = tf.eval(1.0);
    approx::assert_abs_diff_eq!(tau * 13.0, 4.0, epsilon = 1e-12);
}

fn bad(v: serde_json::Value) -> String {
    format!(
        "{:#}",
        parse_value(v, None, (0.0, 1.0), 1.0, "t.json").unwrap_err()
    )
}

fn pt(s: f64, tau: f64) -> serde_json::Value {
    json!({"s": s, "r": 1.0, "g": 1.0, "b": 1.0, "tau": tau})
}

#[test]
fn validation_errors_are_clear() {
    assert!(bad(json!({"points": []})).contains("no control points"));
    assert!(bad(json!({"points": [pt(0.5, 1.0), pt(0.2, 1.0)]})).contains("not greater"));
    assert!(bad(json!({"points": [pt(0.5, 1.0), pt(0.5, 1.0)]})).contains("control point 1"));
    assert!(bad(json!({"points": [pt(0.0, -1.0)]})).contains("negative extinction"));
    assert!(bad(json!({"points": [pt(0.0, 1.0)], "unit_distance": 2.0})).contains("unit_distance"));
    assert!(bad(json!({"points": [pt(0.0, 1.0)], "tau_mode": "opacity_per_unit_distance", "unit_distance": 0.0})).contains("positive"));
    assert!(bad(json!({"points": [{"s": 0.0, "r": 1.0}]})).contains("missing field"));
    assert!(bad(json!({"RGBPoints": [0.0, 1.0, 1.0]})).contains("quadruples"));
    assert!(
        bad(json!({"RGBPoints": [1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0]})).contains("not greater")
    );
    assert!(
        bad(json!({"RGBPoints": [0.0, 1.0, 1.0, 1.0], "Points": [0.0, -0.5, 0.5, 0.0]}))
            .contains("negative")
    );
    assert!(bad(json!({"colours": []})).contains("neither"));
    assert!(load_tf("/no/such/tf.json", (0.0, 1.0), 1.0).is_err());
    let dir = std::env::temp_dir().join(format!("ptkit-tf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("broken.json");
    std::fs::write(&p, "{\n \"points\": [\n").unwrap();
    let e = format!(
        "{:#}",
        load_tf(p.to_str().unwrap(), (0.0, 1.0), 1.0).unwrap_err()
    );
    assert!(e.contains("broken.json") && e.contains("line 3"), "{e}");
    // JSON has no NaN literal; an out-of-range number (infinite) is refused by name.
    let p = dir.join("inf.json");
    std::fs::write(&p, r#"{"points":[{"s":1e400,"r":0,"g":0,"b":0,"tau":0}]}"#).unwrap();
    let e = format!(
        "{:#}",
        load_tf(p.to_str().unwrap(), (0.0, 1.0), 1.0).unwrap_err()
    );
    assert!(e.contains("inf.json") && e.contains("line 1"), "{e}");
    assert!(load_tf("builtin:rainbow", (0.0, 1.0), 0.0).is_err());
    assert!(load_tf("builtin:rainbow", (1.0, 0.0), 1.0).is_err());
}
