//! The oracle's tiled ray caster: every pixel-centre ray is clipped exactly against the
//! face planes of every tet whose screen bounding box covers the pixel, and the
//! resulting segments are integrated and composited in exact per-ray depth order or in
//! a given global visibility order (to reproduce the GPU's sort, DESIGN.md L2/L3).
//!
//! Its stages, one module each: `footprint` (which pixels' rays may meet a tet),
//! `tiles` (tets binned into tiles, tiles run in parallel, each pixel's segments handed
//! to a shading function) and `composite` (one pixel's segments integrated and blended).

use crate::camera::Camera;
use crate::clip::Segment;
pub use crate::clip::{clip_to_eye, TetPlanes};
use crate::image::Image;
use crate::integrate::PsiSource;
use crate::integrator::{IntegrateError, Integrator};
use crate::mesh::TetMesh;
use crate::method::Method;
use crate::preint::PreIntTable;
use crate::tf::TransferFunction;
use composite::composite;
use tiles::shade_pixels;
pub use tiles::TILE;

mod composite;
mod footprint;
mod tiles;

/// In which order a pixel's segments are composited.
#[derive(Clone, Copy, Debug)]
pub enum RayOrder<'a> {
    /// Sorted by entry depth along the ray (segments of a conforming mesh do not
    /// overlap, so this is the exact visibility order per ray).
    Exact,
    /// A global back-to-front tet order (first entry drawn first, i.e. farthest), as
    /// the GPU draws: the pixel's segments are composited in that order, back to front.
    /// Tets missing from the list are not drawn.
    Given(&'a [u32]),
}

pub struct RenderSettings<'a> {
    pub method: Method,
    pub psi: PsiSource<'a>,
    pub preint: Option<&'a PreIntTable>,
    pub order: RayOrder<'a>,
}

impl<'a> RenderSettings<'a> {
    /// Exact order, exact integral.
    pub fn exact() -> Self {
        RenderSettings {
            method: Method::Exact,
            psi: PsiSource::Exact,
            preint: None,
            order: RayOrder::Exact,
        }
    }
}

/// Every tet's segment on the centre ray of pixel (x, y), unsorted: (tet index,
/// segment). For looking at one ray.
pub fn pixel_segments(mesh: &TetMesh, cam: &Camera, x: u32, y: u32) -> Vec<(u32, Segment)> {
    let ray = cam.pixel_ray(x as f64 + 0.5, y as f64 + 0.5);
    (0..mesh.num_tets())
        .filter_map(|t| {
            let planes = TetPlanes::new(&mesh.tet_positions(t), &mesh.tet_scalars(t))?;
            let seg = clip_to_eye(planes.clip(&ray)?)?;
            Some((t as u32, seg))
        })
        .collect()
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum RenderError {
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
    #[error("given visibility order names tet {tet} at position {position}, but the mesh has {tets} tets")]
    OrderOutOfRange {
        tet: u32,
        position: usize,
        tets: usize,
    },
    #[error("image size {0}×{1} is empty")]
    EmptyImage(u32, u32),
}

/// Renders `mesh` as the oracle sees it: premultiplied linear RGBA f32.
/// `progress(done, total)` is called after each tile.
pub fn render(
    mesh: &TetMesh,
    cam: &Camera,
    tf: &TransferFunction,
    settings: &RenderSettings,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<Image, RenderError> {
    let integrator = Integrator::new(settings.method, settings.psi, settings.preint)?;
    if cam.width == 0 || cam.height == 0 {
        return Err(RenderError::EmptyImage(cam.width, cam.height));
    }
    let rank: Option<Vec<u32>> = match settings.order {
        RayOrder::Exact => None,
        RayOrder::Given(order) => {
            let mut rank = vec![u32::MAX; mesh.num_tets()];
            for (position, &tet) in order.iter().enumerate() {
                let slot = rank
                    .get_mut(tet as usize)
                    .ok_or(RenderError::OrderOutOfRange {
                        tet,
                        position,
                        tets: mesh.num_tets(),
                    })?;
                *slot = position as u32;
            }
            Some(rank)
        }
    };
    Ok(image(
        cam,
        shade_pixels(mesh, cam, progress, |_, _, segs| {
            let c = composite(&integrator, tf, segs, rank.as_deref());
            [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32]
        }),
    ))
}

fn image(cam: &Camera, pixels: Vec<[f32; 4]>) -> Image {
    Image {
        width: cam.width,
        height: cam.height,
        pixels,
    }
}

/// Runs `shade` on every pixel's exact segments (tet id, segment; unsorted) and
/// collects what it returns into an image: the ray caster without the integration,
/// for maps other than colour (segment counts, error budgets).
pub fn per_pixel<F>(mesh: &TetMesh, cam: &Camera, shade: F) -> Image
where
    F: Fn(&mut Vec<(u32, Segment)>) -> [f32; 4] + Sync,
{
    image(cam, shade_pixels(mesh, cam, None, |_, _, segs| shade(segs)))
}

/// [`per_pixel`] with the pixel's coordinates, `shade(x, y, segments)`, and any
/// per-pixel value: the pixels in row-major order.
pub fn per_pixel_at<T, F>(mesh: &TetMesh, cam: &Camera, shade: F) -> Vec<T>
where
    T: Clone + Default + Send,
    F: Fn(u32, u32, &mut Vec<(u32, Segment)>) -> T + Sync,
{
    shade_pixels(mesh, cam, None, shade)
}
