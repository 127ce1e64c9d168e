//! Transfer-function files (our JSON format), ParaView colour-map presets and the
//! built-in presets. Formats and rules: `docs/formats.md` "Transfer functions".

use crate::file_error::FileError;
use ptkit_reference::{TfPoint, TransferFunction};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A TF that cannot be loaded: which file, spec or preset, where in it, and what was
/// expected (`what` is the file, or the file and its preset's name). As in
/// `io::MeshIoError`, a cause's text is part of the message rather than a `source()`,
/// so `{e}` and the CLI's `{e:#}` print one line. Not the oracle's
/// `reference::TfError` (control points that make no TF), which [`TfError::Points`]
/// carries.
#[derive(Debug, thiserror::Error)]
pub enum TfError {
    /// The file cannot be read.
    #[error(transparent)]
    File(#[from] crate::file_error::FileError),
    /// The file is not JSON.
    #[error("{file}: line {line}, column {column}: {cause}")]
    Json {
        file: String,
        line: usize,
        column: usize,
        cause: serde_json::Error,
    },
    /// JSON that is not a TF of the format its keys say (a missing or unknown field, a
    /// wrong type); serde's message names the field and position.
    #[error("{what}: {cause}")]
    Schema {
        what: String,
        cause: serde_json::Error,
    },
    /// Neither of the two formats.
    #[error("{what}: neither a ptkit TF (`points`) nor a ParaView preset (`RGBPoints`)")]
    UnknownFormat { what: String },
    /// A preset list without the preset asked for (`name`), or without any preset with
    /// `RGBPoints` (`name` is `None`).
    #[error("{what}: no preset {}", .name.as_ref().map_or("with RGBPoints".to_string(), |n| format!("named `{n}`")))]
    NoPreset { what: String, name: Option<String> },
    /// `unit_distance` given with `tau_mode` extinction.
    #[error("{what}: `unit_distance` is only meaningful with \"tau_mode\": \"opacity_per_unit_distance\"")]
    UnitDistanceWithoutMode { what: String },
    /// A unit distance that is zero, negative or not finite; `name` is how the message
    /// calls it (`unit_distance`, the file's key, or `unit distance`, the argument).
    #[error("{what}: {name} must be positive and finite, got {value}")]
    UnitDistance {
        what: String,
        name: &'static str,
        value: f64,
    },
    /// A ParaView list whose length is not a multiple of 4; `list` and `fields` name it
    /// and its quadruples (`RGBPoints`, `x,r,g,b`).
    #[error("{what}: {list} must hold {fields} quadruples (has {numbers} numbers)")]
    Quadruples {
        what: String,
        list: &'static str,
        fields: &'static str,
        numbers: usize,
    },
    /// A ParaView point whose x is not finite.
    #[error("{what}: {list} point {index}: non-finite x")]
    NonFiniteX {
        what: String,
        list: &'static str,
        index: usize,
    },
    /// ParaView points out of order.
    #[error("{what}: {list} point {index}: x = {x} is not greater than the previous x = {previous} (points must be sorted and distinct)")]
    UnsortedX {
        what: String,
        list: &'static str,
        index: usize,
        x: f64,
        previous: f64,
    },
    /// `load_tf`'s scalar range is empty, reversed or not finite.
    #[error("TF `{spec}`: bad scalar range {range:?}")]
    ScalarRange { spec: String, range: (f64, f64) },
    /// `builtin:NAME` with a name that is not one of [`BUILTIN_NAMES`].
    #[error("unknown built-in TF `{spec}` (expected builtin:{})", BUILTIN_NAMES.join(", builtin:"))]
    UnknownBuiltin { spec: String },
    /// Control points that make no TF (the oracle's rules: sorted, finite, τ ≥ 0, …).
    #[error("{what}: {cause}")]
    Points {
        what: String,
        cause: ptkit_reference::TfError,
    },
}

pub type Result<T, E = TfError> = std::result::Result<T, E>;

/// How the `tau` column of a file is meant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TauMode {
    /// τ is the extinction coefficient per world unit (DESIGN.md).
    #[default]
    Extinction,
    /// τ is VTK's opacity per `unit_distance` world units: τ = opacity / unit_distance.
    OpacityPerUnitDistance,
}

/// One control point of our format: `{"s":…, "r":…, "g":…, "b":…, "tau":…}`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FilePoint {
    pub s: f64,
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub tau: f64,
}

/// Our TF file, read here and written by `view::tf_file` (one type both ways).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TfFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default)]
    pub tau_mode: TauMode,
    /// World units per VTK "unit distance" (only with `opacity_per_unit_distance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit_distance: Option<f64>,
    /// Scalars given on [0,1] and rescaled to the mesh's scalar range.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub normalized: bool,
    pub points: Vec<FilePoint>,
}

/// The parts of a ParaView preset we use (read here, written by `view::tf_file`).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(rename_all = "PascalCase")]
pub(crate) struct ParaViewPreset {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Read and ignored: ptkit interpolates colours in linear RGB.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color_space: Option<String>,
    #[serde(rename = "RGBPoints")]
    pub rgb_points: Vec<f64>,
    /// Opacity (x, opacity, midpoint, sharpness) quadruples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<f64>>,
    /// Not a ParaView key: `"Normalized": true` marks points on [0,1] to be rescaled.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub normalized: bool,
}

/// Maps s ∈ [0,1] onto the scalar range (a point range for a constant field).
fn rescale(t: f64, range: (f64, f64)) -> f64 {
    range.0 + t * (range.1 - range.0)
}

fn build(points: Vec<TfPoint>, what: &str) -> Result<TransferFunction> {
    TransferFunction::new(points).map_err(|cause| TfError::Points {
        what: what.to_string(),
        cause,
    })
}

/// serde's error turning JSON into one of the file types, for `what`.
fn schema(what: &str) -> impl FnOnce(serde_json::Error) -> TfError + '_ {
    move |cause| TfError::Schema {
        what: what.to_string(),
        cause,
    }
}

/// Rescaled [0,1] points collapse when the mesh's scalar range is a single value:
/// keep the first point only (a constant TF).
fn collapse_if_constant(mut p: Vec<TfPoint>, range: (f64, f64)) -> Vec<TfPoint> {
    if range.1 <= range.0 {
        p.truncate(1);
    }
    p
}

/// Piecewise-linear interpolation of `(x, y)` samples, clamped.
fn pwl(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    let last = xs.len() - 1;
    if x >= xs[last] {
        return ys[last];
    }
    let i = xs.partition_point(|&q| q <= x);
    let w = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
    ys[i - 1] + w * (ys[i] - ys[i - 1])
}

fn parse_ours(v: serde_json::Value, range: (f64, f64), what: &str) -> Result<TransferFunction> {
    let f: TfFile = serde_json::from_value(v).map_err(schema(what))?;
    let scale = match f.tau_mode {
        TauMode::Extinction => {
            if f.unit_distance.is_some() {
                return Err(TfError::UnitDistanceWithoutMode {
                    what: what.to_string(),
                });
            }
            1.0
        }
        TauMode::OpacityPerUnitDistance => {
            let d = f.unit_distance.unwrap_or(1.0);
            if !(d.is_finite() && d > 0.0) {
                return Err(TfError::UnitDistance {
                    what: what.to_string(),
                    name: "unit_distance",
                    value: d,
                });
            }
            1.0 / d
        }
    };
    let pts: Vec<TfPoint> = f
        .points
        .iter()
        .map(|p| TfPoint {
            s: if f.normalized {
                rescale(p.s, range)
            } else {
                p.s
            },
            k: [p.r, p.g, p.b],
            tau: p.tau * scale,
        })
        .collect();
    let pts = if f.normalized {
        collapse_if_constant(pts, range)
    } else {
        pts
    };
    build(pts, what)
}

fn parse_paraview(
    v: serde_json::Value,
    range: (f64, f64),
    unit_distance: f64,
    what: &str,
) -> Result<TransferFunction> {
    let p: ParaViewPreset = serde_json::from_value(v).map_err(schema(what))?;
    let what = match &p.name {
        Some(n) => format!("{what} (preset `{n}`)"),
        None => what.to_string(),
    };
    if p.rgb_points.is_empty() || !p.rgb_points.len().is_multiple_of(4) {
        return Err(TfError::Quadruples {
            what,
            list: "RGBPoints",
            fields: "x,r,g,b",
            numbers: p.rgb_points.len(),
        });
    }
    let cx: Vec<f64> = p.rgb_points.chunks(4).map(|c| c[0]).collect();
    let cr: Vec<[f64; 3]> = p.rgb_points.chunks(4).map(|c| [c[1], c[2], c[3]]).collect();
    let (ox, oy): (Vec<f64>, Vec<f64>) = match &p.points {
        Some(o) => {
            if o.is_empty() || !o.len().is_multiple_of(4) {
                return Err(TfError::Quadruples {
                    what,
                    list: "opacity Points",
                    fields: "x,opacity,midpoint,sharpness",
                    numbers: o.len(),
                });
            }
            o.chunks(4).map(|c| (c[0], c[1])).unzip()
        }
        // No opacity: ParaView's default ramp from 0 to 1 over the colour range.
        None => (vec![cx[0], cx[cx.len() - 1]], vec![0.0, 1.0]),
    };
    let check = |xs: &[f64], list: &'static str| -> Result<()> {
        if let Some(index) = xs.iter().position(|x| !x.is_finite()) {
            return Err(TfError::NonFiniteX {
                what: what.clone(),
                list,
                index,
            });
        }
        for (i, w) in xs.windows(2).enumerate() {
            if w[1] <= w[0] {
                return Err(TfError::UnsortedX {
                    what: what.clone(),
                    list,
                    index: i + 1,
                    x: w[1],
                    previous: w[0],
                });
            }
        }
        Ok(())
    };
    check(&cx, "RGBPoints")?;
    check(&ox, "opacity")?;
    if !(unit_distance.is_finite() && unit_distance > 0.0) {
        return Err(TfError::UnitDistance {
            what,
            name: "unit distance",
            value: unit_distance,
        });
    }
    let mut xs: Vec<f64> = cx.iter().chain(&ox).copied().collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let comp = |i: usize| cr.iter().map(|c| c[i]).collect::<Vec<_>>();
    let (r, g, b) = (comp(0), comp(1), comp(2));
    let mut pts: Vec<TfPoint> = xs
        .iter()
        .map(|&x| TfPoint {
            s: x,
            k: [pwl(&cx, &r, x), pwl(&cx, &g, x), pwl(&cx, &b, x)],
            tau: pwl(&ox, &oy, x) / unit_distance,
        })
        .collect();
    if p.normalized {
        let (lo, hi) = (xs[0], xs[xs.len() - 1]);
        for q in &mut pts {
            q.s = rescale(if hi > lo { (q.s - lo) / (hi - lo) } else { 0.0 }, range);
        }
        pts = collapse_if_constant(pts, range);
    }
    build(pts, &what)
}

/// The built-in presets, defined on [0,1] with τ as opacity per unit distance.
pub const BUILTIN_NAMES: [&str; 3] = ["rainbow", "grey-ramp", "peaks"];

fn builtin_points(name: &str) -> Option<Vec<(f64, [f64; 3], f64)>> {
    Some(match name {
        // Blue → cyan → green → yellow → red, opacity rising from 0.1 to 1.
        "rainbow" => vec![
            (0.0, [0.0, 0.0, 1.0], 0.1),
            (0.25, [0.0, 1.0, 1.0], 0.325),
            (0.5, [0.0, 1.0, 0.0], 0.55),
            (0.75, [1.0, 1.0, 0.0], 0.775),
            (1.0, [1.0, 0.0, 0.0], 1.0),
        ],
        // Grey k = s, opacity = s.
        "grey-ramp" => vec![(0.0, [0.0; 3], 0.0), (1.0, [1.0; 3], 1.0)],
        // Three narrow peaks (half-width 0.02) at 0.25, 0.5, 0.75 with opacity 8,
        // transparent between: a stress case for the TF-node splitting of segments.
        "peaks" => {
            let mut v = vec![(0.0, [0.0; 3], 0.0)];
            for (c, k) in [
                (0.25, [0.2, 0.4, 1.0]),
                (0.5, [0.2, 1.0, 0.3]),
                (0.75, [1.0, 0.5, 0.1]),
            ] {
                v.push((c - 0.02, k, 0.0));
                v.push((c, k, 8.0));
                v.push((c + 0.02, k, 0.0));
            }
            v.push((1.0, [0.0; 3], 0.0));
            v
        }
        _ => return None,
    })
}

/// Loads a TF from a spec: `builtin:NAME`, a file of our format, or a ParaView preset
/// file (`FILE.json` or `FILE.json#Name` to pick from a preset list). `scalar_range`
/// places built-ins and normalised files; `unit_distance` converts opacities of
/// built-ins and ParaView presets to τ (τ = opacity / unit_distance).
pub fn load_tf(
    spec: &str,
    scalar_range: (f64, f64),
    unit_distance: f64,
) -> Result<TransferFunction> {
    if !(scalar_range.0.is_finite()
        && scalar_range.1.is_finite()
        && scalar_range.0 <= scalar_range.1)
    {
        return Err(TfError::ScalarRange {
            spec: spec.to_string(),
            range: scalar_range,
        });
    }
    if !(unit_distance.is_finite() && unit_distance > 0.0) {
        return Err(TfError::UnitDistance {
            what: format!("TF `{spec}`"),
            name: "unit distance",
            value: unit_distance,
        });
    }
    if let Some(name) = spec.strip_prefix("builtin:") {
        let p = builtin_points(name).ok_or_else(|| TfError::UnknownBuiltin {
            spec: spec.to_string(),
        })?;
        let pts = p
            .into_iter()
            .map(|(s, k, o)| TfPoint {
                s: rescale(s, scalar_range),
                k,
                tau: o / unit_distance,
            })
            .collect();
        return build(collapse_if_constant(pts, scalar_range), spec);
    }
    let (file, pick) = match spec.rsplit_once('#') {
        Some((f, n)) if Path::new(f).is_file() => (f, Some(n)),
        _ => (spec, None),
    };
    let text = std::fs::read_to_string(file).map_err(|cause| FileError::Read {
        path: PathBuf::from(file),
        cause,
    })?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|cause| TfError::Json {
        file: file.to_string(),
        line: cause.line(),
        column: cause.column(),
        cause,
    })?;
    parse_value(v, pick, scalar_range, unit_distance, file)
}

/// Parses TF JSON already in memory (see [`load_tf`]).
pub fn parse_value(
    v: serde_json::Value,
    pick: Option<&str>,
    scalar_range: (f64, f64),
    unit_distance: f64,
    what: &str,
) -> Result<TransferFunction> {
    match v {
        serde_json::Value::Array(list) => {
            let found = match pick {
                Some(n) => list
                    .into_iter()
                    .find(|p| p.get("Name").and_then(|x| x.as_str()) == Some(n)),
                None => list.into_iter().find(|p| p.get("RGBPoints").is_some()),
            };
            let p = found.ok_or_else(|| TfError::NoPreset {
                what: what.to_string(),
                name: pick.map(str::to_string),
            })?;
            parse_paraview(p, scalar_range, unit_distance, what)
        }
        v if v.get("RGBPoints").is_some() => parse_paraview(v, scalar_range, unit_distance, what),
        v if v.get("points").is_some() => parse_ours(v, scalar_range, what),
        _ => Err(TfError::UnknownFormat {
            what: what.to_string(),
        }),
    }
}

/// The length of the bounding-box diagonal.
pub fn diagonal(bounds: ([f64; 3], [f64; 3])) -> f64 {
    let (lo, hi) = bounds;
    ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt()
}

/// The default TF: `builtin:rainbow` with unit distance = diagonal / 4, so a ray along
/// the whole bounding-box diagonal through scalar s has optical depth 4·opacity(s)
/// (0.4 to 4).
pub fn default_tf(
    scalar_range: (f64, f64),
    bounds: ([f64; 3], [f64; 3]),
) -> Result<TransferFunction> {
    load_tf(
        "builtin:rainbow",
        scalar_range,
        default_unit_distance(bounds),
    )
}

/// Diagonal / 4 (or 1 for a degenerate box).
pub fn default_unit_distance(bounds: ([f64; 3], [f64; 3])) -> f64 {
    let d = diagonal(bounds) / 4.0;
    if d.is_finite() && d > 0.0 {
        d
    } else {
        1.0
    }
}
