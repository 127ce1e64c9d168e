//! The report's measurements on one case: the exact image and every variant against it
//! (L4 from `check::l4`, the centroid order's L3, the TF table's error), each result
//! cached under `DIR/cache/` by the JSON of its parameters, with its heat map.

use super::cache::Cache;
use super::error::{ReportError, Result};
use super::plan::{slug, Case, PsiChoice, TfSpec, Variant};
use crate::check::l4;
use crate::io::{LoadedMesh, ReadOptions};
use crate::reference::integrate::PsiSource;
use crate::reference::preint::PreIntTable;
use crate::reference::psi::{PsiLookup, PsiTable};
use crate::{Camera, Image, Method, TfPoint, TransferFunction};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Bumped when what a measurement means changes, so old caches are not reused.
const CACHE_VERSION: u32 = 1;

/// One variant against the exact image of one case.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Measurement {
    pub case: Case,
    pub variant: Variant,
    pub level: String,
    pub label: String,
    pub max_abs: f64,
    pub rmse: f64,
    /// `None` when the images are identical.
    pub psnr_db: Option<f64>,
    pub flip_mean: Option<f64>,
    /// Wall seconds of the oracle render of this variant (on an oracle-cache hit, the
    /// seconds of the render that made the cached image).
    pub oracle_s: f64,
    /// Wall seconds to build the table this variant reads (pre-integration only; the Ψ
    /// tables are built once per run, see the costs).
    pub table_s: Option<f64>,
    /// Heat map of |variant − exact| (max over RGBA), relative to the output folder.
    pub heat: Option<String>,
    /// Error that maps to the top of the heat map's colour scale.
    pub heat_scale: Option<f64>,
}

/// The exact image of a case, with where its PNG is.
pub struct CaseImages {
    pub exact_png: Option<String>,
}

/// Loaded meshes and built Ψ tables, shared by all cases of a run.
pub struct Engine {
    pub out: PathBuf,
    pub cache: Cache,
    pub flip: bool,
    meshes: HashMap<String, LoadedMesh>,
    psi: HashMap<usize, PsiTable>,
}

impl Engine {
    pub fn new(out: &Path, flip: bool) -> Result<Engine> {
        std::fs::create_dir_all(out.join("img"))
            .map_err(ReportError::file(&out.join("img"), "cannot create"))?;
        Ok(Engine {
            out: out.to_path_buf(),
            cache: Cache::new(&out.join("cache"))?,
            flip,
            meshes: HashMap::new(),
            psi: HashMap::new(),
        })
    }

    pub fn mesh(&mut self, spec: &str) -> Result<&LoadedMesh> {
        if !self.meshes.contains_key(spec) {
            let m = crate::io::read_mesh(spec, &ReadOptions::default()).map_err(|cause| {
                ReportError::Mesh {
                    spec: spec.to_string(),
                    cause,
                }
            })?;
            self.meshes.insert(spec.to_string(), m);
        }
        Ok(&self.meshes[spec])
    }

    fn psi_table(&mut self, side: usize) -> &PsiTable {
        self.psi
            .entry(side)
            .or_insert_with(|| PsiTable::build(side))
    }

    /// Measures `variants` on `case`; with `images`, also writes the exact image's PNG
    /// and each variant's heat map under `img/`. `tick` runs after each variant.
    pub fn measure(
        &mut self,
        case: &Case,
        variants: &[Variant],
        images: bool,
        tick: &dyn Fn(),
    ) -> Result<(Vec<Measurement>, CaseImages)> {
        let case_slug = case_slug(case);
        let exact_png = images.then(|| format!("img/{case_slug}_exact.png"));
        let mut results: Vec<Option<Measurement>> = variants
            .iter()
            .map(|v| {
                let m: Option<Measurement> = self.cache.get(&key(case, v, images));
                m.filter(|m| m.heat.as_ref().is_none_or(|h| self.out.join(h).is_file()))
            })
            .collect();
        let exact_png_missing = exact_png
            .as_ref()
            .is_some_and(|p| !self.out.join(p).is_file());
        if results.iter().all(|r| r.is_some()) && !exact_png_missing {
            for _ in variants {
                tick();
            }
            return Ok((
                results.into_iter().flatten().collect(),
                CaseImages { exact_png },
            ));
        }

        let mesh = self.mesh(&case.mesh)?.mesh.clone();
        let tf = case_tf(case, &mesh)?;
        let seen = tf
            .table_tf(case.tf_texels)
            .map_err(|cause| ReportError::TfTable {
                texels: case.tf_texels,
                cause,
            })?;
        let cam = case_camera(case, &mesh);
        let scene = l4::Scene {
            mesh: &mesh,
            camera: &cam,
            tf: &tf,
            seen: &seen,
        };
        let exact = self.exact_image(case, &scene, "exact", &seen)?;
        // Split-partial-pre integrates the control points, not the table: its truth is
        // their exact integral (the TF-table row's image), made when first needed.
        let mut exact_points: Option<Image> = None;
        if let Some(p) = &exact_png {
            crate::image_io::write_png(
                &self.out.join(p),
                &exact,
                crate::image_io::Background::Black,
            )?;
        }
        for (i, v) in variants.iter().enumerate() {
            if results[i].is_some() {
                tick();
                continue;
            }
            let reads_points =
                matches!(*v, Variant::Method { method, .. } if method.reads_control_points());
            if reads_points && exact_points.is_none() {
                exact_points = Some(self.exact_image(case, &scene, "exact-points", &tf)?);
            }
            let truth = match (&exact_points, reads_points) {
                (Some(img), true) => img,
                _ => &exact,
            };
            let (image, table_s) = self.variant_image(v, &scene)?;
            let error = l4::image_error(&image.image, truth, self.flip)?;
            let (heat, heat_scale) = if images {
                let rel = format!("img/{case_slug}_{}.png", v.slug());
                let scale = self.write_heat_map(&rel, &image.image, truth)?;
                (Some(rel), Some(scale))
            } else {
                (None, None)
            };
            let m = Measurement {
                case: case.clone(),
                variant: *v,
                level: v.level().to_string(),
                label: v.label(),
                max_abs: error.max_abs,
                rmse: error.rmse,
                psnr_db: error.psnr_db,
                flip_mean: error.flip_mean,
                oracle_s: image.render_s,
                table_s,
                heat,
                heat_scale,
            };
            self.cache.put(&key(case, v, images), &m)?;
            results[i] = Some(m);
            tick();
        }
        Ok((
            results.into_iter().flatten().collect(),
            CaseImages { exact_png },
        ))
    }

    /// The oracle image of one variant (check::l4 for the methods and the TF table,
    /// the centroid order's L3 image), with the seconds its pre-integration table took.
    fn variant_image(
        &mut self,
        v: &Variant,
        scene: &l4::Scene,
    ) -> Result<(l4::Timed, Option<f64>)> {
        match *v {
            Variant::Method {
                method,
                psi,
                preint,
            } => {
                let mut table_s = None;
                let preint_table = match (method, preint) {
                    (Method::PreIntegrated, Some((n_s, n_l))) => {
                        let t = Instant::now();
                        let table = PreIntTable::build(
                            scene.seen,
                            n_s,
                            n_l,
                            crate::gpu::tables::max_edge(scene.mesh),
                        );
                        table_s = Some(t.elapsed().as_secs_f64());
                        Some(table)
                    }
                    (Method::PreIntegrated, None) => {
                        return Err(ReportError::Plan(
                            "pre-integration variant without a table size".into(),
                        ))
                    }
                    _ => None,
                };
                let psi_source = match psi {
                    PsiChoice::Exact => PsiSource::Exact,
                    PsiChoice::Table { side, floor } => {
                        self.psi_table(side);
                        let lookup = if floor {
                            PsiLookup::Floor
                        } else {
                            PsiLookup::Bilinear
                        };
                        PsiSource::Table(&self.psi[&side], lookup)
                    }
                };
                let integration = l4::Integration {
                    method,
                    psi: psi_source,
                    preint: preint_table.as_ref(),
                };
                Ok((scene.method_image(&integration)?, table_s))
            }
            Variant::CentroidOrder => {
                let order = crate::order::centroid_order(scene.mesh, scene.camera);
                Ok((scene.order_image(&order)?, None))
            }
            Variant::TfTable => Ok((scene.exact(scene.tf)?, None)),
        }
    }

    /// Writes the heat map of |image − truth| (max over RGBA) to `rel`; returns the
    /// error at the top of its colour scale.
    fn write_heat_map(&self, rel: &str, image: &Image, truth: &Image) -> Result<f64> {
        let diff = crate::compare::difference_image(image, truth)?;
        let map = crate::compare::max_abs_map(&diff);
        let scale = crate::compare::effective_scale(&map, 0.0);
        crate::image_io::save_rgb8_png(
            &self.out.join(rel),
            &crate::compare::heat_map(&map, scale),
        )?;
        Ok(scale as f64)
    }

    /// The exact image of `tf` (exact order, exact integral), cached as EXR under the
    /// restart cache by `what` ("exact": the seen TF; "exact-points": the control
    /// points, split-partial-pre's truth).
    fn exact_image(
        &mut self,
        case: &Case,
        scene: &l4::Scene,
        what: &str,
        tf: &TransferFunction,
    ) -> Result<Image> {
        let path = self.cache.path_for(&(what, CACHE_VERSION, case), "exr");
        if let Ok(img) = crate::image_io::read_exr(&path) {
            if img.image.width == case.size && img.image.height == case.size {
                return Ok(img.image);
            }
        }
        let img = scene.exact(tf)?.image;
        crate::image_io::write_exr(&path, &img)?;
        Ok(img)
    }
}

fn key<'a>(case: &'a Case, v: &Variant, images: bool) -> impl Serialize + 'a {
    (CACHE_VERSION, case, *v, images)
}

pub fn case_slug(case: &Case) -> String {
    slug(&format!(
        "{}-{}-{}-t{}-k{}",
        case.mesh,
        case.tf.label(),
        case.size,
        case.tf_texels,
        case.tau_scale
    ))
}

/// The report's camera: an oblique orthographic fit (azimuth 30°, elevation 20°).
pub fn case_camera(case: &Case, mesh: &crate::TetMesh) -> Camera {
    Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, case.size, case.size, false)
}

/// The case's TF as given (control points), before the GPU's table.
pub fn case_tf(case: &Case, mesh: &crate::TetMesh) -> Result<TransferFunction> {
    let range = mesh.scalar_range();
    let unit = crate::tf_io::default_unit_distance(mesh.bounds());
    let tf = match &case.tf {
        TfSpec::Named(spec) => crate::tf_io::load_tf(spec, range, unit)?,
        TfSpec::Peaks { half_width } => peaks(*half_width, range, unit)?,
    };
    Ok(tf.scale_tau(case.tau_scale)?)
}

/// `builtin:peaks` with another half-width: three hat bumps of opacity 8 at 0.25, 0.5,
/// 0.75 of the scalar range, transparent between.
pub fn peaks(half_width: f64, range: (f64, f64), unit_distance: f64) -> Result<TransferFunction> {
    if !(half_width > 0.0 && half_width < 0.125) {
        return Err(ReportError::Plan(format!(
            "peak half-width {half_width} must lie in (0, 0.125) so the bumps do not overlap"
        )));
    }
    let at = |t: f64| range.0 + t * (range.1 - range.0);
    let mut pts = vec![TfPoint {
        s: at(0.0),
        k: [0.0; 3],
        tau: 0.0,
    }];
    for (c, k) in [
        (0.25, [0.2, 0.4, 1.0]),
        (0.5, [0.2, 1.0, 0.3]),
        (0.75, [1.0, 0.5, 0.1]),
    ] {
        for (t, o) in [(c - half_width, 0.0), (c, 8.0), (c + half_width, 0.0)] {
            pts.push(TfPoint {
                s: at(t),
                k,
                tau: o / unit_distance,
            });
        }
    }
    pts.push(TfPoint {
        s: at(1.0),
        k: [0.0; 3],
        tau: 0.0,
    });
    Ok(TransferFunction::new(pts)?)
}
