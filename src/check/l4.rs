//! L4 of DESIGN.md's ladder: the error an integration method alone causes, measured as
//! the oracle with its exact per-ray order and method M against the oracle with the
//! exact integral of the TF that M integrates (so nothing but the integration differs).
//!
//! Every method integrates the TF the GPU sees (the interpolant of its table), except
//! those that read the control points themselves (split-partial-pre, on the GPU too):
//! their truth is the control points' exact integral, so their error is their whole
//! error against the TF the user gave. `report` measures and formats these; it adds
//! only its restart cache and its pictures.

use crate::compare::{compare, CompareOptions};
use crate::reference::cache::render_cached_timed;
use crate::reference::integrate::PsiSource;
use crate::reference::preint::PreIntTable;
use crate::reference::raycast::{RayOrder, RenderSettings};
use crate::{Camera, Image, Method, TetMesh, TransferFunction};
use serde::{Deserialize, Serialize};

/// One view of one mesh under one TF, given both ways.
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    pub mesh: &'a TetMesh,
    pub camera: &'a Camera,
    /// The TF as given (control points).
    pub tf: &'a TransferFunction,
    /// The TF the GPU sees: the piecewise-linear interpolant of its table's texels.
    pub seen: &'a TransferFunction,
}

/// How a method integrates: the method, the Ψ it reads, the pre-integration table.
#[derive(Clone, Copy)]
pub struct Integration<'a> {
    pub method: Method,
    pub psi: PsiSource<'a>,
    /// Pre-integration only.
    pub preint: Option<&'a PreIntTable>,
}

/// An oracle image and the wall seconds of the render that made it (on an oracle-cache
/// hit, the seconds of the render that filled the cache).
pub struct Timed {
    pub image: Image,
    pub render_s: f64,
}

/// The error of an image against its truth, over all four channels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImageError {
    pub max_abs: f64,
    pub rmse: f64,
    /// `None` when the images are identical.
    pub psnr_db: Option<f64>,
    /// Mean FLIP of the images over black, when asked for.
    pub flip_mean: Option<f64>,
}

impl<'a> Scene<'a> {
    /// The TF `method` integrates: the control points for a method that reads them,
    /// else the table's interpolant.
    pub fn integrated(&self, method: Method) -> &'a TransferFunction {
        if method.reads_control_points() {
            self.tf
        } else {
            self.seen
        }
    }

    /// The exact integral of `tf` in exact per-ray order (through the oracle cache).
    pub fn exact(&self, tf: &TransferFunction) -> super::Result<Timed> {
        self.render(tf, &RenderSettings::exact())
    }

    /// L4's truth for `method`: the exact image of the TF it integrates.
    pub fn truth(&self, method: Method) -> super::Result<Timed> {
        self.exact(self.integrated(method))
    }

    /// The oracle with `integration`, exact per-ray order.
    pub fn method_image(&self, integration: &Integration) -> super::Result<Timed> {
        let settings = RenderSettings {
            method: integration.method,
            psi: integration.psi,
            preint: integration.preint,
            order: RayOrder::Exact,
        };
        self.render(self.integrated(integration.method), &settings)
    }

    /// The oracle compositing the table TF's exact integral in a given global order:
    /// against [`Scene::exact`] of the table TF this is L3 for that order (the report
    /// shows the centroid order's beside the methods, with the same metrics).
    pub fn order_image(&self, order: &[u32]) -> super::Result<Timed> {
        let settings = RenderSettings {
            order: RayOrder::Given(order),
            ..RenderSettings::exact()
        };
        self.render(self.seen, &settings)
    }

    fn render(&self, tf: &TransferFunction, settings: &RenderSettings) -> super::Result<Timed> {
        let c = render_cached_timed(self.mesh, self.camera, tf, settings, None)?;
        Ok(Timed {
            image: c.image,
            render_s: c.render_s,
        })
    }
}

/// `image` against `truth`: max-abs, RMSE, PSNR and (with `flip`) mean FLIP.
pub fn image_error(image: &Image, truth: &Image, flip: bool) -> super::Result<ImageError> {
    let cmp = compare(
        image,
        truth,
        &CompareOptions {
            flip,
            ..CompareOptions::default()
        },
    )?;
    Ok(ImageError {
        max_abs: cmp.metrics.overall.max_abs,
        rmse: cmp.metrics.overall.rmse,
        psnr_db: cmp.metrics.psnr_db,
        flip_mean: cmp.flip.map(|f| f.mean),
    })
}
