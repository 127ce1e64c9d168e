//! The oracle, one key away: three f64 ray-cast images of the frame on screen, in a
//! background thread with progress, and the per-pixel errors of the verification
//! ladder (DESIGN.md):
//!
//! * L2 shader: GPU image vs. the oracle with the same method, the GPU's own order and
//!   the same Ψ (and pre-integration) table;
//! * L3 sort: that oracle image vs. the oracle with the exact per-ray order;
//! * L4 method: the exact-order image vs. the exact integral (method `exact`).
//!
//! The three differences telescope: GPU − exact = L2 + L3 + L4 terms, pixel by pixel.

use super::render_worker::Frame;
use crate::compare::{max_abs_map, ErrorMap};
use crate::reference::cache::render_cached;
use crate::reference::integrate::PsiSource;
use crate::reference::psi::{PsiLookup, PsiTable};
use crate::reference::raycast::{RayOrder, RenderSettings};
use crate::{Image, Method, TetMesh};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// The rungs of the ladder the heat map can show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    L2,
    L3,
    L4,
}

impl Level {
    pub const ALL: [Level; 3] = [Level::L2, Level::L3, Level::L4];

    pub fn name(self) -> &'static str {
        match self {
            Level::L2 => "L2 shader",
            Level::L3 => "L3 sort",
            Level::L4 => "L4 method",
        }
    }

    fn index(self) -> usize {
        match self {
            Level::L2 => 0,
            Level::L3 => 1,
            Level::L4 => 2,
        }
    }
}

/// Tiles done of the three oracle images (`stage` 0..3), for the progress bar.
#[derive(Default)]
pub struct Progress {
    pub stage: AtomicUsize,
    pub done: AtomicUsize,
    pub total: AtomicUsize,
}

impl Progress {
    /// Fraction of all three renders done.
    pub fn fraction(&self) -> f32 {
        let total = self.total.load(Ordering::Relaxed).max(1) as f32;
        let done = self.done.load(Ordering::Relaxed) as f32;
        let stage = self.stage.load(Ordering::Relaxed).min(3) as f32;
        ((stage + (done / total).min(1.0)) / 3.0).min(1.0)
    }
}

/// One level's error map and its worst pixel.
pub struct LevelErrors {
    pub map: ErrorMap,
    /// (x, y) of the largest finite error, and the error.
    pub worst: Option<(u32, u32, f32)>,
}

/// The oracle's answer for one frame.
pub struct OracleResult {
    /// Serial of the frame it checks.
    pub serial: u64,
    pub gpu: Image,
    /// Oracle, same method, GPU's order (the L2 reference).
    pub given_order: Image,
    /// Oracle, same method, exact per-ray order.
    pub exact_order: Image,
    /// Oracle, exact integral, exact order.
    pub exact: Image,
    pub levels: [LevelErrors; 3],
    pub seconds: f64,
}

impl OracleResult {
    pub fn level(&self, l: Level) -> &LevelErrors {
        &self.levels[l.index()]
    }

    /// The two images a level compares (the GPU-side one first).
    pub fn pair(&self, l: Level) -> (&Image, &Image) {
        match l {
            Level::L2 => (&self.gpu, &self.given_order),
            Level::L3 => (&self.given_order, &self.exact_order),
            Level::L4 => (&self.exact_order, &self.exact),
        }
    }
}

fn level_errors(a: &Image, b: &Image) -> super::Result<LevelErrors> {
    let diff = crate::compare::difference_image(a, b)?;
    let map = max_abs_map(&diff);
    let worst = map
        .values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .max_by(|x, y| x.1.total_cmp(y.1))
        .map(|(i, &v)| ((i as u32) % map.width, (i as u32) / map.width, v));
    Ok(LevelErrors { map, worst })
}

/// Computes the three oracle images of `frame` (blocking; run it on a thread).
pub fn compute(mesh: &TetMesh, frame: &Frame, progress: &Progress) -> super::Result<OracleResult> {
    let t0 = std::time::Instant::now();
    let req = &frame.request;
    // The TF the GPU's method integrates: the table, or split-partial-pre's control
    // points (then L4 is against their exact integral too).
    let seen = req.method.seen_tf(&req.tf, req.tf_texels)?;
    let psi = PsiTable::build(crate::gpu::tables::PSI_SIDE);
    let cam = &req.camera;
    let tick = |done: usize, total: usize| {
        progress.total.store(total, Ordering::Relaxed);
        progress.done.store(done, Ordering::Relaxed);
    };
    let psi_source = PsiSource::Table(&psi, PsiLookup::Bilinear);
    let preint = frame.preint.as_deref();
    fn same<'a>(
        method: Method,
        psi: PsiSource<'a>,
        preint: Option<&'a ptkit_reference::preint::PreIntTable>,
        order: RayOrder<'a>,
    ) -> RenderSettings<'a> {
        RenderSettings {
            method,
            psi,
            preint,
            order,
        }
    }
    progress.stage.store(0, Ordering::Relaxed);
    let given_order = render_cached(
        mesh,
        cam,
        &seen,
        &same(
            req.method,
            psi_source,
            preint,
            RayOrder::Given(&frame.order),
        ),
        Some(&tick),
    )?;
    progress.stage.store(1, Ordering::Relaxed);
    let exact_order = render_cached(
        mesh,
        cam,
        &seen,
        &same(req.method, psi_source, preint, RayOrder::Exact),
        Some(&tick),
    )?;
    progress.stage.store(2, Ordering::Relaxed);
    let exact = render_cached(mesh, cam, &seen, &RenderSettings::exact(), Some(&tick))?;
    progress.stage.store(3, Ordering::Relaxed);
    let levels = [
        level_errors(&frame.image, &given_order)?,
        level_errors(&given_order, &exact_order)?,
        level_errors(&exact_order, &exact)?,
    ];
    Ok(OracleResult {
        serial: req.serial,
        gpu: frame.image.clone(),
        given_order,
        exact_order,
        exact,
        levels,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Starts [`compute`] on a thread; `done` receives the result and wakes the window.
pub fn spawn(
    mesh: Arc<TetMesh>,
    frame: Arc<Frame>,
    progress: Arc<Progress>,
    done: impl FnOnce(super::Result<OracleResult>) + Send + 'static,
) -> std::io::Result<std::thread::JoinHandle<()>> {
    std::thread::Builder::new()
        .name("ptkit-view-oracle".into())
        .spawn(move || done(compute(&mesh, &frame, &progress)))
}
