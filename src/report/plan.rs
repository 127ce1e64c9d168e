//! What a report measures: the cases (mesh, TF, image size, TF table, opacity scale)
//! and the method variants, each a plain serialisable value so that its JSON form is
//! also its cache key.

use crate::Method;
use serde::{Deserialize, Serialize};

/// Which TF a case uses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TfSpec {
    /// A `tf_io::load_tf` spec (`builtin:rainbow`, a file, …), unit distance = diagonal/4.
    Named(String),
    /// `builtin:peaks` with the bumps' half-width on [0, 1] as given (the built-in's is
    /// 0.02): the TF-sharpness sweep.
    Peaks { half_width: f64 },
}

impl TfSpec {
    pub fn label(&self) -> String {
        match self {
            TfSpec::Named(s) => s.strip_prefix("builtin:").unwrap_or(s).to_string(),
            TfSpec::Peaks { half_width } => format!("peaks(w={half_width})"),
        }
    }
}

/// One image the methods are measured on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// `io::read_mesh` spec.
    pub mesh: String,
    pub tf: TfSpec,
    /// Square image side in pixels.
    pub size: u32,
    /// Texels of the TF table the GPU sees; the oracle integrates `table_tf(tf_texels)`.
    pub tf_texels: usize,
    /// `TransferFunction::scale_tau` factor.
    pub tau_scale: f64,
}

/// How partial pre-integration reads Ψ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PsiChoice {
    Exact,
    Table { side: usize, floor: bool },
}

/// What is compared with the exact image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// L4: exact per-ray order, this method.
    Method {
        method: Method,
        psi: PsiChoice,
        /// Pre-integration: scalar nodes per axis and thickness nodes.
        preint: Option<(usize, usize)>,
    },
    /// L3: the GPU's centroid order, exact integral.
    CentroidOrder,
    /// The TF table itself: exact integral of the control points vs. of `table_tf`.
    TfTable,
}

impl Variant {
    pub fn method(method: Method) -> Variant {
        Variant::Method {
            method,
            psi: PsiChoice::Exact,
            preint: None,
        }
    }

    pub fn psi(side: usize, floor: bool) -> Variant {
        Variant::Method {
            method: Method::PartialPre,
            psi: PsiChoice::Table { side, floor },
            preint: None,
        }
    }

    /// Split partial pre-integration as the GPU runs it: the control points, Ψ from a
    /// `side`² table read bilinear.
    pub fn split(side: usize) -> Variant {
        Variant::Method {
            method: Method::SplitPartialPre,
            psi: PsiChoice::Table { side, floor: false },
            preint: None,
        }
    }

    pub fn preint(n_s: usize, n_l: usize) -> Variant {
        Variant::Method {
            method: Method::PreIntegrated,
            psi: PsiChoice::Exact,
            preint: Some((n_s, n_l)),
        }
    }

    pub fn level(&self) -> &'static str {
        match self {
            Variant::Method { .. } => "L4",
            Variant::CentroidOrder => "L3",
            Variant::TfTable => "TF table",
        }
    }

    /// A short name for tables and charts.
    pub fn label(&self) -> String {
        match *self {
            Variant::Method {
                method: Method::PartialPre,
                psi: PsiChoice::Exact,
                ..
            } => "partial-pre (exact Ψ)".into(),
            Variant::Method {
                method: Method::PartialPre,
                psi: PsiChoice::Table { side, floor },
                ..
            } => format!(
                "partial-pre (Ψ {side}² {})",
                if floor { "floor" } else { "bilinear" }
            ),
            Variant::Method {
                method: Method::PreIntegrated,
                preint: Some((n_s, n_l)),
                ..
            } => format!("pre-integrated ({n_s}²×{n_l})"),
            Variant::Method {
                method: Method::SplitPartialPre,
                psi: PsiChoice::Table { side, floor },
                ..
            } => format!(
                "split-partial-pre (Ψ {side}² {})",
                if floor { "floor" } else { "bilinear" }
            ),
            Variant::Method { method, .. } => method.name().into(),
            Variant::CentroidOrder => "exact, centroid order".into(),
            Variant::TfTable => "exact, control points vs table".into(),
        }
    }

    /// A file-name-safe form of [`Variant::label`].
    pub fn slug(&self) -> String {
        slug(&self.label())
    }
}

pub fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        match c {
            'a'..='z' | 'A'..='Z' | '0'..='9' => out.push(c.to_ascii_lowercase()),
            '²' => out.push('2'),
            _ => {
                if !out.ends_with('-') {
                    out.push('-')
                }
            }
        }
    }
    out.trim_matches('-').to_string()
}

/// Sizes of everything; `full()` is the default report, `quick()` the test's.
#[derive(Clone, Debug, Serialize)]
pub struct Plan {
    pub meshes: Vec<String>,
    pub tfs: Vec<String>,
    pub size: u32,
    pub tf_texels: usize,
    /// Ψ table sides (each read bilinear and floor).
    pub psi_sides: Vec<usize>,
    /// Pre-integration tables: (scalar nodes, thickness nodes).
    pub preint_sizes: Vec<(usize, usize)>,
    /// The pre-integration table the sweeps and the GPU use.
    pub preint_default: (usize, usize),
    /// Image sides of the image-size sweep.
    pub sweep_sizes: Vec<u32>,
    /// Half-widths of the sharpness sweep's peaks.
    pub sweep_half_widths: Vec<f64>,
    pub sweep_tf_texels: Vec<usize>,
    pub sweep_tau_scales: Vec<f64>,
    /// GPU renders per (mesh, method) for the timings (the median is reported).
    pub gpu_repeats: usize,
    pub flip: bool,
}

impl Plan {
    pub fn full() -> Plan {
        Plan {
            meshes: vec![
                "nasa:bluntfin".into(),
                "nasa:comb".into(),
                "nasa:post".into(),
                "builtin:marschner-lobb".into(),
            ],
            tfs: vec!["builtin:rainbow".into(), "builtin:peaks".into()],
            size: 256,
            tf_texels: 256,
            psi_sides: vec![512, 1024],
            preint_sizes: vec![(32, 32), (64, 32), (128, 32)],
            preint_default: (64, 32),
            sweep_sizes: vec![64, 128, 256],
            sweep_half_widths: vec![0.12, 0.06, 0.03, 0.015, 0.0075],
            sweep_tf_texels: vec![16, 64, 256, 1024],
            sweep_tau_scales: vec![0.25, 1.0, 4.0, 16.0],
            gpu_repeats: 3,
            flip: true,
        }
    }

    pub fn quick() -> Plan {
        Plan {
            meshes: vec!["builtin:marschner-lobb:7".into()],
            tfs: vec!["builtin:rainbow".into(), "builtin:peaks".into()],
            size: 32,
            tf_texels: 64,
            psi_sides: vec![64, 128],
            preint_sizes: vec![(8, 8), (16, 8)],
            preint_default: (16, 8),
            sweep_sizes: vec![16, 32],
            sweep_half_widths: vec![0.12, 0.02],
            sweep_tf_texels: vec![16, 64],
            sweep_tau_scales: vec![0.5, 4.0],
            gpu_repeats: 1,
            flip: true,
        }
    }

    /// The main comparison's variants.
    pub fn main_variants(&self) -> Vec<Variant> {
        let mut v = vec![
            Variant::method(Method::AverageColour),
            Variant::method(Method::AverageScalar),
            Variant::method(Method::PartialPre),
        ];
        for &side in &self.psi_sides {
            v.push(Variant::psi(side, false));
            v.push(Variant::psi(side, true));
        }
        for &(n_s, n_l) in &self.preint_sizes {
            v.push(Variant::preint(n_s, n_l));
        }
        v.push(Variant::split(self.psi_sides[0]));
        v.push(Variant::CentroidOrder);
        v.push(Variant::TfTable);
        v
    }

    /// The sweeps' smaller set: one variant per method.
    pub fn sweep_variants(&self) -> Vec<Variant> {
        vec![
            Variant::method(Method::AverageColour),
            Variant::method(Method::AverageScalar),
            Variant::method(Method::PartialPre),
            Variant::psi(self.psi_sides[0], false),
            Variant::preint(self.preint_default.0, self.preint_default.1),
            Variant::split(self.psi_sides[0]),
        ]
    }

    /// (sweep name, parameter value, case) for every point of every sweep, on `mesh`.
    pub fn sweeps(&self, mesh: &str) -> Vec<(&'static str, f64, Case)> {
        let base = Case {
            mesh: mesh.to_string(),
            tf: TfSpec::Named("builtin:rainbow".into()),
            size: self.size,
            tf_texels: self.tf_texels,
            tau_scale: 1.0,
        };
        let mut out = Vec::new();
        for &s in &self.sweep_sizes {
            out.push((
                "image size",
                s as f64,
                Case {
                    size: s,
                    ..base.clone()
                },
            ));
        }
        for &w in &self.sweep_half_widths {
            out.push((
                "TF sharpness",
                1.0 / w,
                Case {
                    tf: TfSpec::Peaks { half_width: w },
                    ..base.clone()
                },
            ));
        }
        for &n in &self.sweep_tf_texels {
            out.push((
                "TF table size",
                n as f64,
                Case {
                    tf: TfSpec::Peaks { half_width: 0.02 },
                    tf_texels: n,
                    ..base.clone()
                },
            ));
        }
        for &k in &self.sweep_tau_scales {
            out.push((
                "opacity scale",
                k,
                Case {
                    tau_scale: k,
                    ..base.clone()
                },
            ));
        }
        out
    }
}
