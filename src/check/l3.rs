//! L3 of DESIGN.md's ladder: the error a visibility order alone causes, measured as
//! the oracle with that order against the oracle with its exact per-ray order, both
//! with the exact integral (so nothing but the order differs).

use crate::compare::{compare, CompareOptions};
use ptkit_reference::cache::render_cached;
use ptkit_reference::raycast::{RayOrder, RenderSettings};
use ptkit_reference::{Camera, Image, TetMesh, TransferFunction};
use serde::Serialize;

/// A pixel whose max-abs channel error exceeds this is "wrong" (f32 compositing noise
/// of a few hundred segments stays near 1e-6).
pub const WRONG_PIXEL: f32 = 1e-4;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SortError {
    pub max_abs: f64,
    pub rmse: f64,
    /// Fraction of all pixels with error > [`WRONG_PIXEL`].
    pub wrong_fraction: f64,
}

/// The oracle's image with its exact per-ray order and the exact integral (through the
/// oracle cache, `reference/src/cache/`, like every oracle image of a report).
pub fn exact_image(mesh: &TetMesh, cam: &Camera, tf: &TransferFunction) -> super::Result<Image> {
    Ok(render_cached(
        mesh,
        cam,
        tf,
        &RenderSettings::exact(),
        None,
    )?)
}

/// L3 error of `order` against `exact` (from [`exact_image`] with the same inputs).
pub fn sort_error(
    mesh: &TetMesh,
    cam: &Camera,
    tf: &TransferFunction,
    order: &[u32],
    exact: &Image,
) -> super::Result<SortError> {
    let settings = RenderSettings {
        order: RayOrder::Given(order),
        ..RenderSettings::exact()
    };
    let img = render_cached(mesh, cam, tf, &settings, None)?;
    let opts = CompareOptions {
        threshold: WRONG_PIXEL,
        flip: false,
        ..Default::default()
    };
    let m = compare(&img, exact, &opts)?.metrics;
    Ok(SortError {
        max_abs: m.overall.max_abs,
        rmse: m.overall.rmse,
        wrong_fraction: m.over_threshold_fraction,
    })
}
