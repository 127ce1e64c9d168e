//! Writing transfer functions: ptkit's TF JSON and ParaView colour-map presets, both
//! read back by [`crate::tf_io::load_tf`] (docs/formats.md "Transfer functions").

use crate::file_error::FileError;
use crate::tf_io::{FilePoint, ParaViewPreset, TauMode, TfFile};
use crate::TransferFunction;
use std::path::Path;

/// Our format with absolute scalars and τ as extinction per world unit: it reloads to
/// the identical TF (serde_json writes f64 so that it round-trips).
pub fn to_ptkit_json(tf: &TransferFunction, name: &str) -> serde_json::Value {
    let points = tf
        .points()
        .iter()
        .map(|p| FilePoint {
            s: p.s,
            r: p.k[0],
            g: p.k[1],
            b: p.k[2],
            tau: p.tau,
        })
        .collect();
    let file = TfFile {
        name: Some(name.to_string()),
        tau_mode: TauMode::Extinction,
        unit_distance: None,
        normalized: false,
        points,
    };
    serde_json::to_value(file).expect("a TF file is plain data")
}

/// A ParaView preset list of one preset: `RGBPoints` (x, r, g, b) and opacity `Points`
/// (x, opacity, midpoint 0.5, sharpness 0) with opacity = τ · `unit_distance` (VTK's
/// scalar opacity unit distance), so loading it with the same unit distance gives the
/// same τ.
pub fn to_paraview_preset(
    tf: &TransferFunction,
    name: &str,
    unit_distance: f64,
) -> serde_json::Value {
    let mut rgb = Vec::new();
    let mut opacity = Vec::new();
    for p in tf.points() {
        rgb.extend_from_slice(&[p.s, p.k[0], p.k[1], p.k[2]]);
        opacity.extend_from_slice(&[p.s, p.tau * unit_distance, 0.5, 0.0]);
    }
    let preset = ParaViewPreset {
        name: Some(name.to_string()),
        color_space: Some("RGB".to_string()),
        rgb_points: rgb,
        points: Some(opacity),
        normalized: false,
    };
    serde_json::to_value([preset]).expect("a preset is plain data")
}

/// Which of the two formats to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TfFormat {
    Ptkit,
    ParaView,
}

pub fn save(
    path: &Path,
    tf: &TransferFunction,
    format: TfFormat,
    unit_distance: f64,
) -> super::Result<()> {
    let name = path
        .file_stem()
        .map_or_else(|| "ptkit".to_string(), |s| s.to_string_lossy().into_owned());
    let v = match format {
        TfFormat::Ptkit => to_ptkit_json(tf, &name),
        TfFormat::ParaView => to_paraview_preset(tf, &name, unit_distance),
    };
    let text = serde_json::to_string_pretty(&v).map_err(|cause| FileError::Encode {
        path: path.to_path_buf(),
        cause,
    })?;
    std::fs::write(path, text + "\n").map_err(|cause| FileError::Write {
        path: path.to_path_buf(),
        cause,
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TfPoint;

    fn tf() -> TransferFunction {
        TransferFunction::new(vec![
            TfPoint {
                s: -0.25,
                k: [0.1, 0.2, 0.3],
                tau: 0.0,
            },
            TfPoint {
                s: 0.1 + 0.2,
                k: [1.0, 0.5, 0.0],
                tau: 3.75,
            },
            TfPoint {
                s: 2.0,
                k: [0.0, 0.0, 1.0],
                tau: 1.0 / 3.0,
            },
        ])
        .expect("valid TF")
    }

    #[test]
    fn both_formats_reload_to_the_same_tf() {
        let dir = std::env::temp_dir().join(format!("ptkit-view-tf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let ours = dir.join("ours.json");
        let pv = dir.join("pv.json");
        save(&ours, &tf(), TfFormat::Ptkit, 1.0).expect("save ours");
        // Unit distance 0.5 both ways: opacity = τ/2 in the file, τ = opacity/0.5 back.
        save(&pv, &tf(), TfFormat::ParaView, 0.5).expect("save preset");
        let range = (-0.25, 2.0);
        let a = crate::tf_io::load_tf(ours.to_str().expect("utf-8"), range, 1.0).expect("load");
        assert_eq!(a, tf());
        let b = crate::tf_io::load_tf(pv.to_str().expect("utf-8"), range, 0.5).expect("load");
        for (p, q) in b.points().iter().zip(tf().points()) {
            assert_eq!((p.s, p.k), (q.s, q.k));
            assert!(
                (p.tau - q.tau).abs() <= 1e-15 * q.tau.max(1.0),
                "{p:?} {q:?}"
            );
        }
        assert_eq!(b.points().len(), 3);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
