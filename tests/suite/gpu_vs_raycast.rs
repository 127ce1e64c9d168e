//! The whole GPU pipeline (table pass 1, fans, integration, blending) against an f64
//! per-pixel composite over the exact ray/tet clip, in the GPU's own order, with the
//! same TF table and Ψ table. (Split partial pre-integration reads the TF's control
//! points instead of its table.)
//!
//! A third implementation of the four GPU methods on purpose: it takes only the ray/tet
//! clip from the oracle crate and writes the methods, the bilinear Ψ lookup and the
//! pre-integration lookup again from DESIGN.md's formulas, apart from both the shaders
//! and the oracle's `integrate` module. So a misreading of a formula that the shader
//! and the oracle share, and that `ptkit check` (GPU against oracle) therefore cannot
//! see, still fails here.

use crate::gpu_support::*;
use ptkit::gpu::{self, tables};
use ptkit::reference::clip::clip_ray_tet;
use ptkit::{Image, Method, TetMesh, TransferFunction};
use rayon::prelude::*;

/// (C, α) of one segment, DESIGN.md's formulas in f64 on the table TF.
/// The CPU twin of the shader's `preint_lookup`: trilinear over the 3-D table.
struct Preint {
    data: Vec<[f32; 4]>,
    domain: (f64, f64),
    l_max: f64,
}

impl Preint {
    fn lookup(&self, s_f: f64, s_b: f64, l: f64) -> [f64; 4] {
        let (ns, nl) = (tables::PREINT_SCALARS, tables::PREINT_THICKNESSES);
        let sc = |s: f64| {
            ((s - self.domain.0) / (self.domain.1 - self.domain.0)).clamp(0.0, 1.0)
                * (ns - 1) as f64
        };
        let u = [
            sc(s_f),
            sc(s_b),
            (l / self.l_max).clamp(0.0, 1.0) * (nl - 1) as f64,
        ];
        let n = [ns, ns, nl];
        let i: [usize; 3] = std::array::from_fn(|a| (u[a].floor() as usize).min(n[a] - 2));
        let w: [f64; 3] = std::array::from_fn(|a| u[a] - i[a] as f64);
        let mut acc = [0.0; 4];
        for corner in 0..8 {
            let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let wt: f64 = (0..3)
                .map(|a| if o[a] == 1 { w[a] } else { 1.0 - w[a] })
                .product();
            let t = self.data[(i[0] + o[0]) + ns * ((i[1] + o[1]) + ns * (i[2] + o[2]))];
            for c in 0..4 {
                acc[c] += wt * t[c] as f64;
            }
        }
        acc
    }
}

fn segment(
    method: Method,
    tf: &TransferFunction,
    psi: &[f32],
    pre: &Preint,
    l: f64,
    s_f: f64,
    s_b: f64,
) -> [f64; 4] {
    let (k_f, t_f) = tf.eval(s_f);
    let (k_b, t_b) = tf.eval(s_b);
    match method {
        Method::AverageColour => {
            let a = -(-(0.5 * (t_f + t_b) * l)).exp_m1();
            [0, 1, 2]
                .map(|c| 0.5 * (k_f[c] + k_b[c]) * a)
                .into_iter()
                .chain([a])
                .collect::<Vec<_>>()
                .try_into()
                .unwrap()
        }
        Method::AverageScalar => {
            let (k, t) = tf.eval(0.5 * (s_f + s_b));
            let a = -(-(t * l)).exp_m1();
            [k[0] * a, k[1] * a, k[2] * a, a]
        }
        Method::PartialPre => {
            let (d_f, d_b) = (t_f * l, t_b * l);
            let zeta = (-(d_f + d_b) / 2.0).exp();
            let p = psi_bilinear(psi, tables::PSI_SIDE, d_f, d_b);
            let c = |i: usize| k_f[i] * (1.0 - p) + k_b[i] * (p - zeta);
            [c(0), c(1), c(2), 1.0 - zeta]
        }
        Method::PreIntegrated => pre.lookup(s_f, s_b, l),
        Method::SplitPartialPre => {
            // Moreland & Angel's split on `tf`'s control points: a partial-pre piece
            // between consecutive split points, composited front to back.
            let mut cuts = vec![s_f];
            cuts.extend(tf.nodes_between(s_f, s_b));
            cuts.push(s_b);
            let mut acc = [0.0; 4];
            let mut trans = 1.0;
            for w in cuts.windows(2) {
                let lp = if s_b == s_f {
                    l
                } else {
                    l * ((w[1] - w[0]) / (s_b - s_f)).abs()
                };
                let p = segment(Method::PartialPre, tf, psi, pre, lp, w[0], w[1]);
                for c in 0..3 {
                    acc[c] += trans * p[c].max(0.0);
                }
                trans *= 1.0 - p[3];
            }
            acc[3] = 1.0 - trans;
            acc
        }
        Method::Exact => unreachable!("not a GPU method"),
    }
}

fn composite(
    mesh: &TetMesh,
    cam: &ptkit::Camera,
    order: &[u32],
    method: Method,
    tf: &TransferFunction,
    psi: &[f32],
    pre: &Preint,
) -> Vec<[f64; 4]> {
    let (w, h) = (cam.width, cam.height);
    (0..w * h)
        .into_par_iter()
        .map(|i| {
            let ray = cam.pixel_ray((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
            let mut acc = [0.0f64; 4];
            for &t in order {
                let tet = mesh.tets[t as usize];
                let p = tet.map(|v| mesh.positions[v as usize].map(|c| c as f64));
                let s = tet.map(|v| mesh.scalars[v as usize] as f64);
                if let Some(seg) = clip_ray_tet(&ray, &p, &s) {
                    let c = segment(method, tf, psi, pre, seg.length(), seg.s_front, seg.s_back);
                    // Back to front: I ← C + (1 − α)·I.
                    for ch in 0..4 {
                        acc[ch] = c[ch] + (1.0 - c[3]) * acc[ch];
                    }
                }
            }
            acc
        })
        .collect()
}

/// Pixels whose centre lies within `eps` pixels of a projected tet edge: there the
/// rasterizer's coverage rule and the f64 clip may legitimately disagree (DESIGN.md's
/// "bounded count of pixels on projected edges").
fn edge_pixels(mesh: &TetMesh, cam: &ptkit::Camera, eps: f64) -> Vec<bool> {
    let (w, h) = (cam.width as usize, cam.height as usize);
    let mut on_edge = vec![false; w * h];
    for t in &mesh.tets {
        let q = t.map(|v| cam.project(mesh.positions[v as usize].map(|c| c as f64)));
        for (a, b) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
            let (pa, pb) = (q[a], q[b]);
            let (x0, x1) = (pa[0].min(pb[0]) - 1.0, pa[0].max(pb[0]) + 1.0);
            let (y0, y1) = (pa[1].min(pb[1]) - 1.0, pa[1].max(pb[1]) + 1.0);
            let d = [pb[0] - pa[0], pb[1] - pa[1]];
            let len2 = (d[0] * d[0] + d[1] * d[1]).max(1e-300);
            for y in (y0.max(0.0) as usize)..(y1.min(h as f64) as usize) {
                for x in (x0.max(0.0) as usize)..(x1.min(w as f64) as usize) {
                    let c = [x as f64 + 0.5 - pa[0], y as f64 + 0.5 - pa[1]];
                    let u = ((c[0] * d[0] + c[1] * d[1]) / len2).clamp(0.0, 1.0);
                    let (ex, ey) = (c[0] - u * d[0], c[1] - u * d[1]);
                    if (ex * ex + ey * ey).sqrt() < eps {
                        on_edge[y * w + x] = true;
                    }
                }
            }
        }
    }
    on_edge
}

/// (max-abs off projected edges, its pixel, pixels on edges above `tol`).
fn max_abs(a: &Image, b: &[[f64; 4]], on_edge: &[bool], tol: f64) -> (f64, usize, usize) {
    let mut worst = (0.0, 0, 0);
    for (i, (p, q)) in a.pixels.iter().zip(b).enumerate() {
        let d = (0..4)
            .map(|c| (p[c] as f64 - q[c]).abs())
            .fold(0.0, f64::max);
        if on_edge[i] {
            worst.2 += (d > tol) as usize;
        } else if d > worst.0 {
            worst = (d, i, worst.2);
        }
    }
    worst
}

#[test]
fn gpu_image_matches_f64_ray_clip_composite_in_gpu_order() {
    check_view(false);
}

/// Perspective: the fan gives coverage, the fragment clips its ray against the tet's
/// planes in f32 (screen-linear interpolation would be off by ~2e-2 here).
#[test]
fn perspective_gpu_image_matches_f64_ray_clip_composite() {
    check_view(true);
}

/// The Marschner–Lobb fixture (`fixtures/meshes/ml5.vtk`, a split 4³-cell grid, through
/// the VTK reader), both projections.
#[test]
fn marschner_lobb_fixture_matches_f64_ray_clip_composite() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/meshes/ml5.vtk");
    let mesh = ptkit::io::read_mesh(path, &Default::default())
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .mesh;
    check_mesh(&mesh, false);
    check_mesh(&mesh, true);
}

fn bounds(mesh: &TetMesh) -> ([f64; 3], [f64; 3]) {
    let mut b = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for a in 0..3 {
            b.0[a] = b.0[a].min(p[a] as f64);
            b.1[a] = b.1[a].max(p[a] as f64);
        }
    }
    b
}

fn check_view(perspective: bool) {
    check_mesh(&jittered_grid(4), perspective);
}

fn check_mesh(mesh: &TetMesh, perspective: bool) {
    let Some(ctx) = gpu() else { return };
    let (lo, hi) = mesh
        .scalars
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| {
            (a.min(s as f64), b.max(s as f64))
        });
    let cam = ptkit::Camera::fit(bounds(mesh), 33.0, 21.0, 1.0, 64, 64, perspective);
    let tf = tf(&[
        (lo, [0.1, 0.2, 1.0], 0.5),
        (0.5 * (lo + hi), [1.0, 1.0, 0.2], 3.0),
        (hi.max(lo + 1e-3), [1.0, 0.1, 0.0], 1.0),
    ]);
    let table_tf = tf.table_tf(tables::TF_TEXELS).unwrap();
    let psi = tables::psi_table(tables::PSI_SIDE);
    let t = tables::preint_for(&table_tf, tables::TF_TEXELS, mesh);
    let pre = Preint {
        data: t.data,
        domain: tf.domain(),
        l_max: t.l_max,
    };
    let on_edge = edge_pixels(mesh, &cam, 0.01);
    for method in Method::GPU {
        let r = gpu::render_gpu(&ctx, mesh, &cam, &tf, method, &Default::default()).unwrap();
        // Split-partial-pre integrates the control points themselves, the others the table.
        let seen = if method.reads_control_points() {
            &tf
        } else {
            &table_tf
        };
        let truth = composite(mesh, &cam, &r.order, method, seen, &psi, &pre);
        let (worst, at, edge_misses) = max_abs(&r.image, &truth, &on_edge, 1e-4);
        eprintln!(
            "{method} perspective={perspective}: max-abs {worst:.3e} at pixel {at} off edges; \
             {edge_misses} of {} pixels within 0.01 px of a projected edge exceed 1e-4 (adapter {})",
            on_edge.iter().filter(|&&e| e).count(),
            r.adapter
        );
        // Coverage may differ on edge pixels only; a handful per image, not whole seams.
        assert!(
            edge_misses <= 8,
            "{method}: {edge_misses} edge pixels above 1e-4"
        );
        // f32 geometry and interpolation: docs/gpu.md "Tolerance of the f32 path".
        assert!(
            worst < 1e-4,
            "{method}: max-abs {worst} at pixel {at}: GPU {:?} vs f64 {:?}",
            r.image.pixels[at],
            truth[at]
        );
    }
}
