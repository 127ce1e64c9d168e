//! The ray caster against hand-computed images.

use ptkit_reference::clip::clip_ray_tet;
use ptkit_reference::integrate::PsiSource;
use ptkit_reference::raycast::{pixel_segments, render, RayOrder, RenderSettings, TetPlanes};
use ptkit_reference::{Camera, Method, Projection, TetMesh, TfPoint, TransferFunction};

fn constant_tf(k: [f64; 3], tau: f64) -> TransferFunction {
    TransferFunction::new(vec![
        TfPoint { s: 0.0, k, tau },
        TfPoint { s: 10.0, k, tau },
    ])
    .unwrap()
}

fn ramp_tf() -> TransferFunction {
    TransferFunction::new(vec![
        TfPoint {
            s: 0.0,
            k: [1.0, 0.0, 0.0],
            tau: 0.5,
        },
        TfPoint {
            s: 0.5,
            k: [0.0, 1.0, 0.0],
            tau: 4.0,
        },
        TfPoint {
            s: 1.0,
            k: [0.0, 0.0, 1.0],
            tau: 1.0,
        },
    ])
    .unwrap()
}

/// A box split into nx·ny·nz cells of five tets each, alternating the split so faces
/// match (a conforming mesh); scalar `f(x, y, z)`.
fn grid_5tet(n: [usize; 3], lo: [f64; 3], hi: [f64; 3], f: impl Fn([f64; 3]) -> f64) -> TetMesh {
    let vid = |i: usize, j: usize, k: usize| (i + (n[0] + 1) * (j + (n[1] + 1) * k)) as u32;
    let mut pos = Vec::new();
    let mut sc = Vec::new();
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                let p = [
                    lo[0] + (hi[0] - lo[0]) * i as f64 / n[0] as f64,
                    lo[1] + (hi[1] - lo[1]) * j as f64 / n[1] as f64,
                    lo[2] + (hi[2] - lo[2]) * k as f64 / n[2] as f64,
                ];
                pos.push([p[0] as f32, p[1] as f32, p[2] as f32]);
                sc.push(f(p) as f32);
            }
        }
    }
    let mut tets = Vec::new();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let v = |b: usize| vid(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
                let even: [[usize; 4]; 5] = [
                    [1, 2, 4, 7],
                    [0, 1, 2, 4],
                    [3, 1, 2, 7],
                    [5, 1, 4, 7],
                    [6, 2, 4, 7],
                ];
                let odd: [[usize; 4]; 5] = [
                    [0, 3, 5, 6],
                    [1, 0, 3, 5],
                    [2, 0, 3, 6],
                    [4, 0, 5, 6],
                    [7, 3, 5, 6],
                ];
                let split = if (i + j + k) % 2 == 0 { even } else { odd };
                for t in split {
                    tets.push(t.map(v));
                }
            }
        }
    }
    TetMesh::new(pos, sc, tets).unwrap().0
}

fn top_camera(w: u32, h: u32, half_height: f64) -> Camera {
    Camera::look_at(
        [0.0, 0.0, 5.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        w,
        h,
        Projection::Orthographic { half_height },
    )
}

fn unit_tet(scalars: [f32; 4]) -> TetMesh {
    TetMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        scalars.to_vec(),
        vec![[0, 1, 2, 3]],
    )
    .unwrap()
    .0
}

#[test]
fn single_tet_constant_tf_closed_form() {
    let mesh = unit_tet([0.0; 4]);
    let cam = top_camera(64, 64, 1.0);
    let (k, tau) = ([0.8, 0.5, 0.2], 3.0);
    let tf = constant_tf(k, tau);
    let img = render(&mesh, &cam, &tf, &RenderSettings::exact(), None).unwrap();
    // Pixel (px, py) looks down −z at x = (px + 0.5 − 32)/32, y = (31.5 − py)/32, and sees
    // the tet over z ∈ [0, 1 − x − y] when x, y ≥ 0 and x + y ≤ 1.
    let mut inside = 0;
    for &(px, py) in &[
        (32, 31),
        (40, 20),
        (33, 5),
        (60, 30),
        (34, 28),
        (20, 20),
        (50, 10),
        (63, 0),
        (32, 32),
    ] {
        let (x, y) = ((px as f64 + 0.5 - 32.0) / 32.0, (31.5 - py as f64) / 32.0);
        let l = if x >= 0.0 && y >= 0.0 && x + y <= 1.0 {
            1.0 - x - y
        } else {
            0.0
        };
        let alpha = 1.0 - (-tau * l).exp();
        let got = img.get(px, py);
        inside += (l > 0.0) as usize;
        assert!(
            (got[3] as f64 - alpha).abs() < 1e-6,
            "({px},{py}): α {} vs {alpha}",
            got[3]
        );
        for c in 0..3 {
            assert!((got[c] as f64 - k[c] * alpha).abs() < 1e-6);
        }
    }
    assert!(inside >= 5);
    // Nothing outside the projected triangle.
    let lit = img.pixels.iter().filter(|p| p[3] > 0.0).count();
    assert!(lit > 400 && lit < 32 * 32 / 2 + 40, "{lit}");
}

#[test]
fn split_tet_equals_the_union() {
    // The unit tet with the linear field s = 0.2 + 0.3x + 0.5y + 0.6z, and the same tet cut
    // in two through edge v0v1 and the midpoint m of v2v3 (the field continuous across).
    let s = |p: [f32; 3]| 0.2 + 0.3 * p[0] + 0.5 * p[1] + 0.6 * p[2];
    let pos = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.5, 0.5],
    ];
    let sc: Vec<f32> = pos.iter().map(|&p| s(p)).collect();
    let whole = TetMesh::new(pos[..4].to_vec(), sc[..4].to_vec(), vec![[0, 1, 2, 3]])
        .unwrap()
        .0;
    let split = TetMesh::new(pos.clone(), sc.clone(), vec![[0, 1, 2, 4], [0, 1, 4, 3]])
        .unwrap()
        .0;
    let tf = ramp_tf();
    for persp in [false, true] {
        let cam = Camera::fit(whole.bounds(), 30.0, 25.0, 1.0, 48, 40, persp);
        let a = render(&whole, &cam, &tf, &RenderSettings::exact(), None).unwrap();
        let b = render(&split, &cam, &tf, &RenderSettings::exact(), None).unwrap();
        let worst = a
            .pixels
            .iter()
            .zip(&b.pixels)
            .flat_map(|(p, q)| (0..4).map(move |c| (p[c] - q[c]).abs()))
            .fold(0.0f32, f32::max);
        assert!(worst < 2e-6, "persp {persp}: max diff {worst}");
        assert!(a.pixels.iter().filter(|p| p[3] > 0.01).count() > 100);
    }
}

#[test]
fn slab_of_constant_tau() {
    let (tau, depth) = (1.7, 0.8);
    let mesh = grid_5tet([3, 3, 2], [-1.0, -1.0, -0.4], [1.0, 1.0, 0.4], |p| {
        0.3 * p[0] + 0.1
    });
    let tf = constant_tf([0.3, 0.6, 0.9], tau);
    let cam = top_camera(32, 32, 1.25);
    let img = render(&mesh, &cam, &tf, &RenderSettings::exact(), None).unwrap();
    let want = 1.0 - (-tau * depth).exp();
    for y in 6..26 {
        for x in 6..26 {
            let p = img.get(x, y);
            assert!(
                (p[3] as f64 - want).abs() < 1e-6,
                "({x},{y}) α {} vs {want}",
                p[3]
            );
            assert!((p[0] as f64 - 0.3 * want).abs() < 1e-6);
        }
    }
    // Perspective: the centre ray crosses the slab perpendicularly; an off-centre ray
    // through the slab at angle θ sees depth/cos θ.
    let cam = Camera::look_at(
        [0.0, 0.0, 5.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        32,
        32,
        Projection::Perspective { fov_y_deg: 20.0 },
    );
    let img = render(&mesh, &cam, &tf, &RenderSettings::exact(), None).unwrap();
    for &(x, y) in &[(16u32, 16u32), (10, 20), (22, 12)] {
        let r = cam.pixel_ray(x as f64 + 0.5, y as f64 + 0.5);
        let l = depth / r.dir[2].abs();
        let want = 1.0 - (-tau * l).exp();
        assert!(
            (img.get(x, y)[3] as f64 - want).abs() < 1e-6,
            "persp ({x},{y})"
        );
    }
    // Every method agrees on a constant TF.
    for m in [
        Method::AverageColour,
        Method::AverageScalar,
        Method::PartialPre,
    ] {
        let s = RenderSettings {
            method: m,
            psi: PsiSource::Exact,
            preint: None,
            order: RayOrder::Exact,
        };
        let other = render(&mesh, &cam, &tf, &s, None).unwrap();
        for (p, q) in other.pixels.iter().zip(&img.pixels) {
            assert!((p[3] - q[3]).abs() < 1e-6);
        }
    }
}

#[test]
fn given_order_reproduces_exact_order_when_centroids_sort_exactly() {
    // Four tets stacked along the view axis, disjoint in depth: sorting centroids
    // back to front is exact, and the reverse order is wrong.
    let mut pos = Vec::new();
    let mut sc = Vec::new();
    let mut tets = Vec::new();
    for i in 0..4 {
        let z = -1.5 + i as f32 * 0.8;
        let base = pos.len() as u32;
        pos.extend([
            [-1.0, -1.0, z],
            [1.2, -0.8, z],
            [-0.7, 1.1, z],
            [0.1, 0.0, z + 0.6],
        ]);
        sc.extend([0.1 * i as f32, 0.3, 0.9, 0.5]);
        tets.push([base, base + 1, base + 2, base + 3]);
    }
    let mesh = TetMesh::new(pos, sc, tets).unwrap().0;
    let tf = ramp_tf();
    let cam = top_camera(40, 40, 1.3);
    let exact = render(&mesh, &cam, &tf, &RenderSettings::exact(), None).unwrap();
    // Camera looks down −z: the lowest z is farthest, drawn first.
    let order = [0u32, 1, 2, 3];
    let given = |o: &[u32]| {
        let s = RenderSettings {
            method: Method::Exact,
            psi: PsiSource::Exact,
            preint: None,
            order: RayOrder::Given(o),
        };
        render(&mesh, &cam, &tf, &s, None).unwrap()
    };
    let g = given(&order);
    let worst = exact
        .pixels
        .iter()
        .zip(&g.pixels)
        .flat_map(|(p, q)| (0..4).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-6, "{worst}");
    let rev = given(&[3, 2, 1, 0]);
    let worst = exact
        .pixels
        .iter()
        .zip(&rev.pixels)
        .map(|(p, q)| (p[0] - q[0]).abs())
        .fold(0.0f32, f32::max);
    assert!(worst > 1e-3, "reversed order should differ");
    // A bad order is an error, not a panic.
    let s = RenderSettings {
        method: Method::Exact,
        psi: PsiSource::Exact,
        preint: None,
        order: RayOrder::Given(&[9]),
    };
    assert!(render(&mesh, &cam, &tf, &s, None).is_err());
}

#[test]
fn zero_volume_tets_contribute_nothing_and_progress_reports() {
    let mesh = TetMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ],
        vec![0.0; 4],
        vec![[0, 1, 2, 3]],
    )
    .unwrap()
    .0;
    // 2×2 tiles, the last row and column partial.
    let side = 2 * ptkit_reference::raycast::TILE - 4;
    let cam = Camera::fit(
        ([0.0, 0.0, -0.5], [1.0, 1.0, 0.5]),
        20.0,
        30.0,
        1.0,
        side,
        side,
        false,
    );
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let progress = |done: usize, total: usize| {
        assert!(done >= 1 && done <= total && total == 4);
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    let img = render(
        &mesh,
        &cam,
        &constant_tf([1.0; 3], 100.0),
        &RenderSettings::exact(),
        Some(&progress),
    )
    .unwrap();
    assert!(img.pixels.iter().all(|p| *p == [0.0; 4]));
    assert_eq!(calls.load(std::sync::atomic::Ordering::Relaxed), 4);
    assert!(pixel_segments(&mesh, &cam, 10, 10).is_empty());
}

/// `clip_ray_tet` is `TetPlanes::clip`, so this checks the clip against geometry
/// computed another way: barycentric coordinates from signed volumes (Cramer's rule),
/// not face planes. At the segment's midpoint all four are ≥ 0, at either end one is 0,
/// and the scalars are the barycentric interpolant there (tolerances: a few hundred ε
/// for coordinates O(1) on tets of volume ≳ 10⁻⁴). The orthographic path's
/// `clip_with_dots` gives the same segment bit for bit.
#[test]
fn clip_segments_lie_in_the_tet() {
    use rand::{Rng, SeedableRng};
    fn vol(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
        let (u, v, w) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
            [d[0] - a[0], d[1] - a[1], d[2] - a[2]],
        );
        u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0])
    }
    let bary = |p: &[[f64; 3]; 4], x: [f64; 3]| {
        let total = vol(p[0], p[1], p[2], p[3]);
        [0, 1, 2, 3].map(|i| {
            let mut q = *p;
            q[i] = x;
            vol(q[0], q[1], q[2], q[3]) / total
        })
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut hits = 0;
    for _ in 0..20000 {
        let mut p = [[0.0f64; 3]; 4];
        for v in &mut p {
            for c in v.iter_mut() {
                *c = rng.random_range(-1.0..1.0);
            }
        }
        let s = [
            rng.random::<f64>(),
            rng.random(),
            rng.random(),
            rng.random(),
        ];
        let d = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0f64..1.0),
        ];
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let ray = ptkit_reference::Ray {
            origin: [
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
            ],
            dir: [d[0] / n, d[1] / n, d[2] / n],
        };
        let seg = clip_ray_tet(&ray, &p, &s);
        let planes = TetPlanes::new(&p, &s);
        let with_dots = planes.and_then(|t| t.clip_with_dots(&ray, &t.dir_dots(ray.dir)));
        assert_eq!(with_dots, seg);
        if vol(p[0], p[1], p[2], p[3]).abs() < 1e-4 {
            continue;
        }
        let Some(seg) = seg else { continue };
        hits += 1;
        let at = |t: f64| [0, 1, 2].map(|k| ray.origin[k] + t * ray.dir[k]);
        let mid = bary(&p, at(0.5 * (seg.t_front + seg.t_back)));
        assert!(
            mid.iter().all(|&l| l >= -1e-12),
            "midpoint outside: {mid:?}"
        );
        for (t, scalar) in [(seg.t_front, seg.s_front), (seg.t_back, seg.s_back)] {
            let l = bary(&p, at(t));
            let lowest = l.iter().fold(f64::INFINITY, |m, &x| m.min(x.abs()));
            assert!(lowest < 1e-10, "end not on a face: {l:?}");
            let want: f64 = (0..4).map(|i| l[i].clamp(0.0, 1.0) * s[i]).sum();
            assert!((want - scalar).abs() < 1e-10, "scalar {scalar} vs {want}");
        }
    }
    assert!(hits > 1000, "{hits} hits");
}

#[test]
fn table_methods_render_close_to_exact() {
    use ptkit_reference::preint::PreIntTable;
    use ptkit_reference::psi::{PsiLookup, PsiTable};
    let mesh = grid_5tet([3, 3, 2], [-1.0, -1.0, -0.4], [1.0, 1.0, 0.4], |p| {
        0.5 + 0.4 * p[0]
    });
    let tf = ramp_tf();
    let cam = Camera::fit(mesh.bounds(), 25.0, 35.0, 1.0, 40, 40, false);
    let exact = render(&mesh, &cam, &tf, &RenderSettings::exact(), None).unwrap();
    let max_diff = |img: &ptkit_reference::Image| {
        img.pixels
            .iter()
            .zip(&exact.pixels)
            .flat_map(|(p, q)| (0..4).map(move |c| (p[c] - q[c]).abs()))
            .fold(0.0f32, f32::max)
    };
    // The ramp TF has one interior node, so partial pre-integration with exact Ψ differs
    // from exact only on segments crossing s = 0.5; with a Ψ table it adds ≤ 6e-6 per
    // segment; pre-integration with a fine l axis interpolates the exact integral.
    let psi_table = PsiTable::build(1024);
    let preint = PreIntTable::build(&tf, 64, 64, 1.5);
    let run = |method, psi, preint| {
        let s = RenderSettings {
            method,
            psi,
            preint,
            order: RayOrder::Exact,
        };
        render(&mesh, &cam, &tf, &s, None).unwrap()
    };
    let pp_exact = run(Method::PartialPre, PsiSource::Exact, None);
    let pp_table = run(
        Method::PartialPre,
        PsiSource::Table(&psi_table, PsiLookup::Bilinear),
        None,
    );
    let pre = run(Method::PreIntegrated, PsiSource::Exact, Some(&preint));
    let d_table = pp_table
        .pixels
        .iter()
        .zip(&pp_exact.pixels)
        .flat_map(|(p, q)| (0..4).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0f32, f32::max);
    assert!(d_table < 1e-4, "Ψ table vs exact Ψ: {d_table}");
    assert!(max_diff(&pp_exact) < 0.1, "{}", max_diff(&pp_exact));
    assert!(
        max_diff(&pre) < 0.02,
        "pre-integrated vs exact: {}",
        max_diff(&pre)
    );
    println!(
        "40×40 grid image, max abs vs exact: partial-pre {:.2e}, Ψ table vs exact Ψ {:.2e}, pre-integrated {:.2e}",
        max_diff(&pp_exact),
        d_table,
        max_diff(&pre)
    );
}

/// The tiled caster culls candidates by each tet's projected footprint; the brute-force
/// [`pixel_segments`] clips every tet. Both must give every pixel exactly the same
/// segments, bit for bit: on a jittered grid (irregular slivers and projections), from
/// views where tets project small and large, along grid axes (rays in face planes),
/// and in perspective with the eye inside the mesh (tets behind the eye).
#[test]
fn footprint_culling_keeps_every_segment() {
    use ptkit_reference::raycast::per_pixel_at;
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
    let mut mesh = grid_5tet([4, 3, 3], [-1.0, -0.8, -0.7], [1.0, 0.8, 0.7], |p| {
        0.5 + 0.3 * p[0] - 0.2 * p[1] * p[2]
    });
    for p in &mut mesh.positions {
        for c in p.iter_mut() {
            *c += rng.random_range(-0.08f32..0.08);
        }
    }
    let views = [
        Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 37, 29, false),
        Camera::fit(mesh.bounds(), 0.0, 0.0, 3.0, 40, 40, false),
        Camera::fit(mesh.bounds(), 90.0, 0.0, 0.5, 33, 31, false),
        Camera::fit(mesh.bounds(), -60.0, 45.0, 1.5, 36, 30, true),
        Camera::look_at(
            [0.1, 0.05, 0.0],
            [1.0, 0.2, 0.3],
            [0.0, 1.0, 0.0],
            34,
            34,
            Projection::Perspective { fov_y_deg: 70.0 },
        ),
    ];
    // An unjittered grid seen along −z with its vertices on pixel centres: many centres
    // lie exactly on projected edges and vertices, where the tight slack is thinnest.
    let aligned = grid_5tet([4, 4, 2], [-1.0, -1.0, -0.5], [1.0, 1.0, 0.5], |p| {
        0.5 + 0.3 * p[0] - 0.2 * p[1] * p[2]
    });
    let on_centres = Camera::look_at(
        [1.0 / 32.0, -1.0 / 32.0, 5.0],
        [1.0 / 32.0, -1.0 / 32.0, 0.0],
        [0.0, 1.0, 0.0],
        32,
        32,
        Projection::Orthographic { half_height: 1.0 },
    );
    let cases = views
        .iter()
        .map(|cam| (&mesh, cam))
        .chain([(&aligned, &on_centres)]);
    for (v, (mesh, cam)) in cases.enumerate() {
        let total = std::sync::atomic::AtomicUsize::new(0);
        let matches = per_pixel_at(mesh, cam, |x, y, segs| {
            let mut got = segs.clone();
            let mut want = pixel_segments(mesh, cam, x, y);
            let key = |a: &(u32, ptkit_reference::clip::Segment)| a.0;
            got.sort_by_key(key);
            want.sort_by_key(key);
            total.fetch_add(want.len(), std::sync::atomic::Ordering::Relaxed);
            got == want
        });
        let bad = matches.iter().filter(|&&ok| !ok).count();
        assert_eq!(bad, 0, "view {v}: {bad} pixels differ from the brute force");
        assert!(
            total.into_inner() > 500,
            "view {v} sees too little of the mesh"
        );
    }
}
