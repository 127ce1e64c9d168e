//! The oracle's tiled ray caster: every pixel-centre ray is clipped exactly against the
//! face planes of every tet whose screen bounding box covers the pixel, and the
//! resulting segments are integrated and composited in exact per-ray depth order or in
//! a given global visibility order (to reproduce the GPU's sort, DESIGN.md L2/L3).

use crate::camera::{Camera, Ray};
use crate::clip::Segment;
pub use crate::clip::TetPlanes;
use crate::image::Image;
use crate::integrate::{back_to_front, front_to_back, IntegrateError, Integrator, PsiSource, Rgba};
use crate::mesh::{cross, dot, sub, TetMesh};
use crate::method::Method;
use crate::preint::PreIntTable;
use crate::tf::TransferFunction;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Tile edge in pixels.
pub const TILE: u32 = 32;

/// Rows of a tile's band, the work item of a render with few tiles
/// ([`TileBins::units`]).
const BAND: u32 = 8;

/// A render with fewer tiles than this per thread is cut into bands.
const MIN_UNITS_PER_THREAD: usize = 8;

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

/// Cuts a segment to the part at depth ≥ 0 (in front of the eye / image plane).
pub fn clip_to_eye(seg: Segment) -> Option<Segment> {
    if seg.t_back <= 0.0 {
        return None;
    }
    if seg.t_front >= 0.0 {
        return Some(seg);
    }
    let w = -seg.t_front / (seg.t_back - seg.t_front);
    Some(Segment {
        t_front: 0.0,
        t_back: seg.t_back,
        s_front: seg.s_front + (seg.s_back - seg.s_front) * w,
        s_back: seg.s_back,
    })
}

/// Inclusive pixel range [x0, x1] × [y0, y1] whose centres may see the tet, or `None`
/// when it is off screen. Conservative: padded by a pixel, and the whole screen when
/// a vertex is at or behind the eye (perspective). `scale` is `cam.pixel_scale()`
/// (a tangent under perspective: once per render, not once per vertex).
fn pixel_bbox(cam: &Camera, scale: f64, p: &[[f64; 3]; 4]) -> Option<[u32; 4]> {
    let (w, h) = (cam.width as f64, cam.height as f64);
    if !cam.is_orthographic() && p.iter().any(|&v| cam.view_depth(v) <= 0.0) {
        return Some([0, cam.width - 1, 0, cam.height - 1]);
    }
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for &v in p {
        let q = cam.project_scaled(v, scale);
        for a in 0..2 {
            lo[a] = lo[a].min(q[a]);
            hi[a] = hi[a].max(q[a]);
        }
    }
    // Centre x + 0.5 ∈ [lo, hi] ⇔ x ∈ [lo − 0.5, hi − 0.5]; one pixel of slack covers
    // projection rounding (the clip decides exactly).
    let x0 = (lo[0] - 1.5).ceil().max(0.0);
    let y0 = (lo[1] - 1.5).ceil().max(0.0);
    let x1 = (hi[0] + 0.5).floor().min(w - 1.0);
    let y1 = (hi[1] + 0.5).floor().min(h - 1.0);
    if !(x0 <= x1 && y0 <= y1) {
        return None;
    }
    Some([x0 as u32, x1 as u32, y0 as u32, y1 as u32])
}

/// The pixel rows and spans a tet's footprint may cover: its four projected vertices,
/// or every pixel when a vertex is at or behind the eye (perspective).
struct Footprint {
    /// The six vertex pairs: (x_a, x_b − x_a, y_a, y_b, 1/(y_b − y_a)), the reciprocal
    /// taken once per tet instead of twice per pair and row.
    pairs: [[f64; 5]; 6],
    /// How far (pixels, per axis) outside the computed projected tet a pixel centre
    /// may lie and still have its ray clipped to a segment ([`clip_slack`]).
    slack: f64,
    everywhere: bool,
}

/// ⌈x⌉ and ⌊x⌋ without libm's call (the baseline x86-64 target has no rounding
/// instruction): exact for |x| < 2⁶³, and for larger or infinite x the saturated
/// cast lies beyond every pixel index, as the true value does. Only ever clamped to a
/// pixel range afterwards.
fn ceil_px(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

fn floor_px(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// The footprint's slack for a well-conditioned tet in an orthographic view.
const TIGHT_SLACK: f64 = 1.0 / 1024.0;

/// A pair whose |Δy| is below this (pixels) counts as level: its whole x-range is taken
/// when its y-range meets the band, because the band border's crossing, (b − y_a)/Δy,
/// is ill-conditioned there.
const LEVEL_DY: f64 = 1.0 / 16.0;

/// |v|₁ ≥ |v|: the bound below needs upper bounds of lengths only, without a root.
fn norm1(v: [f64; 3]) -> f64 {
    v[0].abs() + v[1].abs() + v[2].abs()
}

/// How far (pixels, per axis) outside the computed projected tet `q` a pixel centre may
/// lie and still have [`TetPlanes::clip`] give its ray a segment: [`TIGHT_SLACK`] where
/// the rounding bound below is at most a quarter of it, else one pixel (the slack of
/// [`pixel_bbox`], so the search never leaves the tet's box). Perspective views keep
/// the pixel (their rays' rounding depends on the depth, and they are not the bench).
///
/// The bound, for an orthographic camera (ε = 2⁻⁵², twice the unit roundoff; e = the
/// longest edge, r = 6V/e³ the tet's relative volume, D = |eye| + |p₀| + |eye − p₀| + e +
/// the image's half diagonal in world units, s = pixels per world unit; lengths are
/// bounded above by their 1-norms, which only makes B larger):
/// - a hit needs some t with the computed a_i + b_i·t ≥ −ε|a_i| on every face (the
///   division −a_i/b_i rounds once); a_i, b_i are dot products of f64 differences, so
///   the point o + t·dir lies within ρ₁ = 10εD of each face plane through p_j with the
///   *computed* normal (6ε|o − p_j| + 3ε|t| + rounding of the ray's origin; |o − p_j|
///   and |t| are both ≤ D);
/// - the computed normal n' = (p_k − p_j) × (p_l − p_j) is within 4εe² of the true n,
///   and |n| = 2·area ≥ 6V/e = r·e², so that plane passes within ρ₂ = 4εe/r of the
///   face's other vertices: the point lies within ρ = ρ₁ + ρ₂ outside each true face;
/// - moving each face of a tet out by ρ moves each vertex by at most 3ρ/det(n̂_a, n̂_b,
///   n̂_c) over the three faces meeting there, and that determinant of unit normals is
///   (6V)²/(8·A_a·A_b·A_c) ≥ r² (areas ≤ e²/2): the ray passes within 3ρ/r² (world,
///   an orthographic projection does not stretch it) of the true projected tet;
/// - the projected vertices `q` and the pixel ray's origin are off by ≤ 16ε(s·D + W + H
///   + max|q|) pixels, the span's band crossings (Δy ≥ [`LEVEL_DY`]) by less.
///
/// So B = 3sρ/r² + 32ε(s·D + W + H + max|q|) pixels, with a factor 2 to spare on the
/// last term and 4 on the whole; NaN or infinite terms give the pixel. `s` is
/// `cam.pixel_scale()`.
fn clip_slack(cam: &Camera, s: f64, p: &[[f64; 3]; 4], q: &[[f64; 2]; 4]) -> f64 {
    if !cam.is_orthographic() {
        return 1.0;
    }
    let (w, h) = (cam.width as f64, cam.height as f64);
    let edges = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let e = edges
        .iter()
        .map(|&(i, j)| norm1(sub(p[j], p[i])))
        .fold(0.0f64, f64::max);
    let vol6 = dot(cross(sub(p[1], p[0]), sub(p[2], p[0])), sub(p[3], p[0])).abs();
    // A lower bound of r, as e is an upper bound of the longest edge.
    let r = vol6 / (e * e * e);
    let half_diagonal = 0.5 * (w + h) / s;
    let d = norm1(cam.eye) + norm1(p[0]) + norm1(sub(cam.eye, p[0])) + e + half_diagonal;
    let rho = f64::EPSILON * (10.0 * d + 4.0 * e / r);
    let q_max = q.iter().flatten().fold(0.0f64, |m, c| m.max(c.abs()));
    let bound = 3.0 * s * rho / (r * r) + 32.0 * f64::EPSILON * (s * d + w + h + q_max);
    if bound <= 0.25 * TIGHT_SLACK {
        TIGHT_SLACK
    } else {
        1.0
    }
}

impl Footprint {
    /// `scale` is `cam.pixel_scale()`.
    fn new(cam: &Camera, scale: f64, p: &[[f64; 3]; 4]) -> Footprint {
        let q = p.map(|v| {
            let s = cam.project_scaled(v, scale);
            [s[0], s[1]]
        });
        let everywhere = (!cam.is_orthographic() && p.iter().any(|&v| cam.view_depth(v) <= 0.0))
            || !q.iter().flatten().all(|c| c.is_finite());
        let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)].map(|(i, j)| {
            let (a, b) = (q[i], q[j]);
            [a[0], b[0] - a[0], a[1], b[1], 1.0 / (b[1] - a[1])]
        });
        let slack = clip_slack(cam, scale, p, &q);
        Footprint {
            pairs,
            slack,
            everywhere,
        }
    }

    /// Inclusive pixel columns [x0, x1] of row `y` whose centres lie within `slack`
    /// (per axis) of the projected tet, clamped to [lo, hi]; `None` when there are none.
    ///
    /// The projected tet is the convex hull of its four projected vertices (straight
    /// lines stay straight under both projections in front of the eye). Its part in the
    /// band |y' − y_c| ≤ slack around the row's centre y_c is convex, with its extreme x
    /// at a vertex inside the band or where a hull edge crosses the band's border; all
    /// hull edges are among the six vertex pairs, and each pair's segment lies in the
    /// hull, so the pairs' parts in the band span exactly its x-range (a level pair, see
    /// [`LEVEL_DY`], adds its whole x-range, which only widens the span). A centre whose
    /// ray meets the tet lies within the slack of the computed hull ([`clip_slack`]).
    fn span(&self, y: u32, lo: u32, hi: u32) -> Option<(u32, u32)> {
        if self.everywhere {
            return Some((lo, hi));
        }
        let sl = self.slack;
        let yc = y as f64 + 0.5;
        let (b0, b1) = (yc - sl, yc + sl);
        let mut x_lo = f64::INFINITY;
        let mut x_hi = f64::NEG_INFINITY;
        for &[xa, dx, ya, yb, inv_dy] in &self.pairs {
            if (ya < b0 && yb < b0) || (ya > b1 && yb > b1) {
                continue;
            }
            // The pair's parameter range [u0, u1] inside the band.
            let (mut u0, mut u1) = (0.0f64, 1.0f64);
            if (yb - ya).abs() >= LEVEL_DY {
                let (ua, ub) = ((b0 - ya) * inv_dy, (b1 - ya) * inv_dy);
                let (ua, ub) = if ua <= ub { (ua, ub) } else { (ub, ua) };
                u0 = u0.max(ua);
                u1 = u1.min(ub);
                if u0 > u1 {
                    continue;
                }
            }
            for u in [u0, u1] {
                let x = xa + dx * u;
                x_lo = x_lo.min(x);
                x_hi = x_hi.max(x);
            }
        }
        // Centre x + 0.5 ∈ [x_lo − slack, x_hi + slack].
        let x0 = ceil_px(x_lo - 0.5 - sl).max(lo as f64);
        let x1 = floor_px(x_hi - 0.5 + sl).min(hi as f64);
        (x0 <= x1).then_some((x0 as u32, x1 as u32))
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

/// A worker's per-tile buffers, reused across its tiles: each pixel's segment list and
/// the tile's rays.
type TileScratch = (Vec<Vec<(u32, Segment)>>, Vec<Ray>);

/// The tets binned into the tiles their pixel boxes meet.
struct TileBins {
    /// Each tet's pixel box ([`pixel_bbox`]): only these are kept for the whole mesh
    /// (16 B per tet); each tile rebuilds the face planes of its candidates, which costs
    /// a few clips per tet and tile, instead of holding 264 B of planes per tet for the
    /// whole render.
    boxes: Vec<Option<[u32; 4]>>,
    tiles_x: usize,
    /// Tile i's candidates are `tets[start[i]..start[i + 1]]`, ascending.
    start: Vec<usize>,
    tets: Vec<u32>,
}

impl TileBins {
    fn new(mesh: &TetMesh, cam: &Camera) -> TileBins {
        let scale = cam.pixel_scale();
        let boxes: Vec<Option<[u32; 4]>> = (0..mesh.num_tets())
            .into_par_iter()
            .map(|t| pixel_bbox(cam, scale, &mesh.tet_positions(t)))
            .collect();
        let tiles_x = cam.width.div_ceil(TILE) as usize;
        let n_tiles = tiles_x * cam.height.div_ceil(TILE) as usize;
        let tile_range = |bb: &[u32; 4]| {
            let (tx0, tx1) = ((bb[0] / TILE) as usize, (bb[1] / TILE) as usize);
            let (ty0, ty1) = ((bb[2] / TILE) as usize, (bb[3] / TILE) as usize);
            (ty0..=ty1).flat_map(move |ty| (tx0..=tx1).map(move |tx| ty * tiles_x + tx))
        };
        // A counting sort: count per tile, prefix sums, fill.
        let mut start = vec![0usize; n_tiles + 1];
        for bb in boxes.iter().flatten() {
            for tile in tile_range(bb) {
                start[tile + 1] += 1;
            }
        }
        for i in 0..n_tiles {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut tets = vec![0u32; start[n_tiles]];
        for (t, bb) in boxes.iter().enumerate() {
            let Some(bb) = bb else { continue };
            for tile in tile_range(bb) {
                tets[fill[tile]] = t as u32;
                fill[tile] += 1;
            }
        }
        TileBins {
            boxes,
            tiles_x,
            start,
            tets,
        }
    }

    fn n_tiles(&self) -> usize {
        self.start.len() - 1
    }

    /// The work items of a render: (tile, pixel rect). Whole tiles when there are
    /// enough of them to keep every thread busy; otherwise each tile cut into bands of
    /// [`BAND`] rows. A check renders mostly 64×64 images, 4 tiles, and a single tet
    /// often lies in one or two of them, so whole tiles left one of two cores idle for
    /// much of the render (and of the budget's pass, which shades through the same
    /// tiles). A band repeats its candidates' set-up (planes, footprint), which only
    /// few-tile images can afford; the segments are the same either way.
    fn units(&self, cam: &Camera) -> Vec<(usize, [u32; 4])> {
        let n = self.n_tiles();
        let split = n < MIN_UNITS_PER_THREAD * rayon::current_num_threads();
        let mut units = Vec::with_capacity(if split { n * (TILE / BAND) as usize } else { n });
        for tile in 0..n {
            let [x0, x1, y0, y1] = self.rect(cam, tile);
            if !split {
                units.push((tile, [x0, x1, y0, y1]));
                continue;
            }
            let mut y = y0;
            while y < y1 {
                let y_end = (y + BAND).min(y1);
                units.push((tile, [x0, x1, y, y_end]));
                y = y_end;
            }
        }
        units
    }

    /// The tile's pixels [x0, x1) × [y0, y1).
    fn rect(&self, cam: &Camera, tile: usize) -> [u32; 4] {
        let (tx, ty) = ((tile % self.tiles_x) as u32, (tile / self.tiles_x) as u32);
        let (x0, y0) = (tx * TILE, ty * TILE);
        [
            x0,
            (x0 + TILE).min(cam.width),
            y0,
            (y0 + TILE).min(cam.height),
        ]
    }
}

/// Fills `lists` with the segments of the pixels of `rect` (part of the tile's rows,
/// [`TileBins::units`]; row-major within it), given their centre rays.
///
/// Each candidate visits only the rect's pixels near its footprint, in the tile's
/// candidate order (ascending tet index), so every pixel's list holds the same segments
/// in the same order as a per-pixel scan, however the tile is cut.
fn tile_segments(
    mesh: &TetMesh,
    cam: &Camera,
    bins: &TileBins,
    tile: usize,
    rect: [u32; 4],
    rays: &[Ray],
    lists: &mut [Vec<(u32, Segment)>],
) {
    let [x0, x1, y0, y1] = rect;
    let tw = (x1 - x0) as usize;
    let orthographic = cam.is_orthographic();
    let scale = cam.pixel_scale();
    for &t in &bins.tets[bins.start[tile]..bins.start[tile + 1]] {
        let Some(bb) = &bins.boxes[t as usize] else {
            continue;
        };
        let p = mesh.tet_positions(t as usize);
        let Some(planes) = TetPlanes::new(&p, &mesh.tet_scalars(t as usize)) else {
            continue;
        };
        let footprint = Footprint::new(cam, scale, &p);
        let (xa, xb) = (bb[0].max(x0), bb[1].min(x1 - 1));
        let (ya, yb) = (bb[2].max(y0), bb[3].min(y1 - 1));
        // Orthographic rays share one direction: its four dot products once per tet
        // instead of once per pixel.
        let dots = orthographic.then(|| planes.dir_dots(cam.forward));
        for y in ya..=yb {
            let Some((sa, sb)) = footprint.span(y, xa, xb) else {
                continue;
            };
            let row = (y - y0) as usize * tw;
            for x in sa..=sb {
                let i = row + (x - x0) as usize;
                let seg = match &dots {
                    Some(b) => planes.clip_with_dots(&rays[i], b),
                    None => planes.clip(&rays[i]),
                };
                if let Some(seg) = seg.and_then(clip_to_eye) {
                    lists[i].push((t, seg));
                }
            }
        }
    }
}

/// Runs `shade(x, y, segments)` on every pixel's exact segments, tile by tile in
/// parallel, and collects the results in row-major order.
fn shade_pixels<T, F>(
    mesh: &TetMesh,
    cam: &Camera,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    shade: F,
) -> Vec<T>
where
    T: Clone + Default + Send,
    F: Fn(u32, u32, &mut Vec<(u32, Segment)>) -> T + Sync,
{
    let bins = TileBins::new(mesh, cam);
    let n_tiles = bins.n_tiles();
    let scale = cam.pixel_scale();
    let units = bins.units(cam);
    // Work items left per tile: progress counts a tile when its last one is done.
    let left: Vec<AtomicUsize> = (0..n_tiles).map(|_| AtomicUsize::new(0)).collect();
    for &(tile, _) in &units {
        left[tile].fetch_add(1, Ordering::Relaxed);
    }
    let done = AtomicUsize::new(0);
    let parts: Vec<([u32; 4], Vec<T>)> = units
        .into_par_iter()
        .map_init(
            || (Vec::new(), Vec::new()),
            |(lists, rays): &mut TileScratch, (tile, rect)| {
                let [x0, x1, y0, y1] = rect;
                let tw = (x1 - x0) as usize;
                rays.clear();
                rays.extend(
                    (y0..y1)
                        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                        .map(|(x, y)| cam.pixel_ray_scaled(x as f64 + 0.5, y as f64 + 0.5, scale)),
                );
                lists.resize_with(rays.len(), Vec::new);
                for l in lists.iter_mut() {
                    l.clear();
                }
                tile_segments(mesh, cam, &bins, tile, rect, rays, &mut lists[..rays.len()]);
                let px: Vec<T> = lists[..rays.len()]
                    .iter_mut()
                    .enumerate()
                    .map(|(i, segs)| shade(x0 + (i % tw) as u32, y0 + (i / tw) as u32, segs))
                    .collect();
                if let Some(p) = progress {
                    if left[tile].fetch_sub(1, Ordering::AcqRel) == 1 {
                        p(done.fetch_add(1, Ordering::Relaxed) + 1, n_tiles);
                    }
                }
                (rect, px)
            },
        )
        .collect();
    let mut out = vec![T::default(); cam.width as usize * cam.height as usize];
    for ([x0, x1, y0, _], px) in parts {
        let w = x1 - x0;
        for (i, v) in px.into_iter().enumerate() {
            let (x, y) = (x0 + i as u32 % w, y0 + i as u32 / w);
            out[y as usize * cam.width as usize + x as usize] = v;
        }
    }
    out
}

/// An integer whose order is `f64::total_cmp`'s (the same bit map it uses).
fn total_order_key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ (((b >> 63) as u64) >> 1) as i64
}

/// Integrates and composites one pixel's segments (reordered in place for a given
/// order).
fn composite(
    integrator: &Integrator,
    tf: &TransferFunction,
    segs: &mut [(u32, Segment)],
    rank: Option<&[u32]>,
) -> Rgba {
    let seg_rgba = |s: &Segment| integrator.segment(tf, s.length(), s.s_front, s.s_back);
    match rank {
        None => {
            // Sorted by (entry depth, tet) as `total_cmp` orders depths: the keys are
            // that order's integer image, and sorting 16-byte (key, tet, index) entries
            // moves less than sorting the 40-byte segments themselves.
            thread_local! {
                static ORDER: std::cell::RefCell<Vec<(i64, u32, u32)>> =
                    const { std::cell::RefCell::new(Vec::new()) };
            }
            ORDER.with_borrow_mut(|order| {
                order.clear();
                order.extend(
                    segs.iter()
                        .enumerate()
                        .map(|(i, (t, s))| (total_order_key(s.t_front), *t, i as u32)),
                );
                order.sort_unstable();
                order.iter().fold([0.0; 4], |acc, &(_, _, i)| {
                    front_to_back(acc, seg_rgba(&segs[i as usize].1))
                })
            })
        }
        Some(rank) => {
            segs.sort_unstable_by_key(|(t, _)| rank[*t as usize]);
            segs.iter()
                .filter(|(t, _)| rank[*t as usize] != u32::MAX)
                .fold([0.0; 4], |acc, (_, s)| back_to_front(acc, seg_rgba(s)))
        }
    }
}
