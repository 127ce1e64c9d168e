//! `ptkit integrate`: one ray's integral from JSON lines on stdin, against closed forms.

use std::io::Write;
use std::process::{Command, Stdio};

fn integrate(tf: &str, method: &str, input: &str) -> (bool, String, String) {
    let dir = std::env::temp_dir().join(format!("ptkit-integrate-{}-{method}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tf_path = dir.join("tf.json");
    std::fs::write(&tf_path, tf).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(["integrate", "--method", method, "--tf"])
        .arg(&tf_path)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const CONSTANT: &str = r#"{"tau_mode": "extinction", "points": [
  {"s": 0.0, "r": 0.5, "g": 0.25, "b": 1.0, "tau": 2.0},
  {"s": 1.0, "r": 0.5, "g": 0.25, "b": 1.0, "tau": 2.0}]}"#;

fn rgba(line: &str) -> [f64; 4] {
    let v: serde_json::Value = serde_json::from_str(line).unwrap();
    let a = v["rgba"].as_array().unwrap();
    [0, 1, 2, 3].map(|i| a[i].as_f64().unwrap())
}

#[test]
fn constant_tf_has_the_closed_form_for_every_method() {
    // τ = 2, one segment of length 0.5 then one of 0.25: α = 1 − e^{−1.5}, C = k·α.
    let alpha: f64 = 1.0 - (-1.5f64).exp();
    for method in ["exact", "partial-pre", "average-scalar", "average-colour"] {
        let (ok, out, err) = integrate(
            CONSTANT,
            method,
            "{\"segments\": [[0.5, 0.2, 0.8], [0.25, 0.9, 0.1]]}\n",
        );
        assert!(ok, "{method}: {err}");
        let c = rgba(out.lines().next().unwrap());
        let want = [0.5 * alpha, 0.25 * alpha, alpha, alpha];
        assert!(
            approx::abs_diff_eq!(&c[..], &want[..], epsilon = 1e-14),
            "{method}: {c:?} vs {want:?}"
        );
    }
}

#[test]
fn bad_input_names_the_line() {
    let (ok, _, err) = integrate(CONSTANT, "exact", "{\"segments\": [[1, 0, 0]]}\nnot json\n");
    assert!(!ok);
    assert!(err.contains("line 2"), "{err}");
    let (ok, _, err) = integrate(CONSTANT, "exact", "{\"segments\": [[-1, 0, 0]]}\n");
    assert!(!ok);
    assert!(err.contains("l >= 0"), "{err}");
}
