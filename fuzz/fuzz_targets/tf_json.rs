//! libFuzzer target: transfer-function JSON (ours, or a ParaView preset, by the seed
//! corpus) through `tf_io::parse_value`; the TF, when accepted, must evaluate finitely.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(data) else {
        return;
    };
    if let Ok(tf) = ptkit::tf_io::parse_value(v, None, (0.0, 1.0), 1.0, "fuzz-input") {
        for s in [-1.0, 0.0, 0.5, 1.0, 2.0] {
            let (k, tau) = tf.eval(s);
            assert!(k.iter().all(|c| c.is_finite()) && tau.is_finite() && tau >= 0.0);
        }
    }
});
