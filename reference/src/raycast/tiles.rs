//! The ray caster's driver: tets binned into screen tiles, tiles (or bands of them) run
//! in parallel, and each pixel's exact segments handed to a shading function.

use super::footprint::{pixel_bbox, Footprint};
use crate::camera::{Camera, Ray};
use crate::clip::{clip_to_eye, Segment, TetPlanes};
use crate::mesh::TetMesh;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Tile edge in pixels.
pub const TILE: u32 = 32;

/// Rows of a tile's band, the work item of a render with few tiles
/// ([`TileBins::units`]).
const BAND: u32 = 8;

/// A render with fewer tiles than this per thread is cut into bands.
const MIN_UNITS_PER_THREAD: usize = 8;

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
pub(super) fn shade_pixels<T, F>(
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
