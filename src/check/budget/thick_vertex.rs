//! The f32 errors of the thick vertex pass 1 builds from the projected vertices: its
//! screen position, and the thickness and scalars there (docs/tolerances.md
//! "Arithmetic"); and the screen gradient of a linear function on a triangle, which the
//! fan's interpolation errors use too.

use super::terms::{ulps, U};
use crate::reference::Camera;
use glam::{DVec2, DVec3};

/// Errors of the thick vertex: its screen position (pixels), and the thickness (world
/// units) and scalars pass 1 computes there. `e_vtx`: the projected vertices' position
/// error in pixels; `l_tv`: the exact thickness there.
pub(super) fn thick_vertex_errors(
    cam: &Camera,
    q: &[DVec2; 4],
    p: &[DVec3; 4],
    s: &[f64; 4],
    class_id: u32,
    e_vtx: f64,
    l_tv: f64,
) -> (f64, f64, f64) {
    // The GPU's basis-graph order for this projection's row (L1 checks that the
    // f32 row agrees).
    let o = crate::cpu::pass1_classify::basis_order(&q.map(|v| [v.x, v.y]));
    let v = o.map(|k| q[k]);
    let pw = o.map(|k| p[k]);
    let sv = o.map(|k| s[k]);
    let m_px = q.iter().fold(0.0f64, |a, v| a.max(v.abs().max_element()));
    // Screen → 3-D parameter: perspective divides by depth ratios up to f_max / f_min.
    let warp = if cam.is_orthographic() {
        1.0
    } else {
        let f = p.map(|x| cam.view_depth(x.to_array()));
        let (lo, hi) = f
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        (hi / lo).max(1.0)
    };
    match class_id {
        1 | 2 => {
            let c = Crossing::of(&v, e_vtx, m_px);
            let e_pos = if class_id == 2 { c.e_cross } else { e_vtx };
            if c.crossed && cam.is_orthographic() {
                let z = pw.map(|x| cam.view_depth(x.to_array()));
                let ortho = if class_id == 2 {
                    Some(c.ortho_class2(&v, &z, &sv, cam.pixel_scale(), l_tv))
                } else {
                    c.ortho_class1(&v, &z, &sv, cam.pixel_scale(), l_tv)
                };
                if let Some((e_l, e_s)) = ortho {
                    return (e_pos, e_l, e_s);
                }
            }
            // Each end's whole 3-D move along its edge (perspective warps the screen
            // parameter into the 3-D one).
            let du = warp * c.sigma_a / c.n02.max(f64::MIN_POSITIVE);
            let dt = warp * c.sigma_b / c.n13.max(f64::MIN_POSITIVE);
            // Class 1's far end is interpolated again at 1/u from v0 (u > 1).
            let far_again = if class_id == 1 {
                du * (pw[3] - pw[0]).length().max((pw[1] - pw[0]).length())
            } else {
                0.0
            };
            let e_l = du * (pw[2] - pw[0]).length() + dt * (pw[3] - pw[1]).length() + far_again;
            let e_s = du * (sv[2] - sv[0]).abs()
                + dt * (sv[3] - sv[1]).abs()
                + if class_id == 1 {
                    du * (sv[3] - sv[0]).abs().max((sv[1] - sv[0]).abs())
                } else {
                    0.0
                };
            (e_pos, e_l, e_s)
        }
        3 => {
            // u = (w·d02)/|d02|²: both dot products move by ≤ 2 e_vtx (|w| + |d02|).
            let d02 = v[2] - v[0];
            let du =
                warp * (4.0 * e_vtx / d02.length().max(f64::MIN_POSITIVE) + ulps::CROSSING * U);
            // The near end A = mix(P0, P2, u) slides along edge 02 by du; the far end is
            // the vertex P1 itself, which A's exact position sees straight along the
            // view. Orthographic: the slide changes the ends' depth difference only by
            // the edge's depth change du·|z2 − z0|, and moves A sideways by du·|d02|/s,
            // which lengthens √(Φ² + L²) by `lateral`. In perspective, the whole 3-D
            // move du·|P2 − P0|.
            let e_l = if cam.is_orthographic() {
                let z = pw.map(|x| cam.view_depth(x.to_array()));
                let dphi = du * (z[2] - z[0]).abs();
                dphi + lateral(du * d02.length() / cam.pixel_scale(), dphi, l_tv)
            } else {
                du * (pw[2] - pw[0]).length()
            };
            (e_vtx, e_l, du * (sv[2] - sv[0]).abs())
        }
        _ => (e_vtx, 0.0, 0.0),
    }
}

/// Classes 1 and 2 cross the projected diagonals v0v2 and v1v3 (basis-graph order):
/// v0 + u·d02 = v1 + t·d13, by Cramer's rule on f32 differences (pass1_classify.wgsl),
/// then take the 3-D ends A = mix(P0, P2, u) and B = mix(P1, P3, t). Two errors act:
/// * the vertices' own error moves each line at the crossing by its ends' mix of e_vtx
///   (e_vtx inside the edge, (2u − 1)·e_vtx at class 1's u > 1), so the crossing
///   *slides* along both lines by up to κ times the two moves, κ = |d02||d13|/|d02 × d13|
///   (1/sin of the crossing angle); Cramer's rounding moves each parameter by
///   κ·2U·(|w| + |u||d02|) + U·|u||d02| along its line (w = v1 − v0);
/// * the two ends then disagree: A and B project to points ρ apart, ρ ≤ the two lines'
///   moves plus the two roundings (a slide moves both ends together).
///
/// All in pixels, first order in the errors.
struct Crossing {
    /// False when the diagonals are parallel: the GPU then discards the tet.
    crossed: bool,
    n02: f64,
    n13: f64,
    /// The exact crossing parameters.
    u: f64,
    /// Each end's move along its own edge (A on 02, B on 13).
    sigma_a: f64,
    sigma_b: f64,
    /// How far apart the two ends' projections may be.
    rho: f64,
    /// The thick vertex v0 + u·d02's position error: the slide, then its own rounding.
    e_cross: f64,
}

impl Crossing {
    fn of(v: &[DVec2; 4], e_vtx: f64, m_px: f64) -> Crossing {
        let (d02, d13, w) = (v[2] - v[0], v[3] - v[1], v[1] - v[0]);
        let den = d02.perp_dot(d13);
        let (n02, n13) = (d02.length(), d13.length());
        let crossed = den != 0.0 && den.is_finite();
        let kappa = if crossed {
            n02 * n13 / den.abs()
        } else {
            1.0 / U
        };
        let (u, t) = if crossed {
            (w.perp_dot(d13) / den, w.perp_dot(d02) / den)
        } else {
            (1.0, 1.0)
        };
        let ext = n02.max(n13).max(w.length());
        // The differences round relative to themselves: a move of the vertices.
        let e = e_vtx + U * ext;
        let cramer =
            |par: f64, n: f64| kappa * 2.0 * U * (w.length() + par.abs() * n) + U * par.abs() * n;
        let (cr_u, cr_t) = (cramer(u, n02), cramer(t, n13));
        let move02 = ((1.0 - u).abs() + u.abs()) * e;
        let move13 = ((1.0 - t).abs() + t.abs()) * e;
        let slide = kappa * (move02 + move13);
        Crossing {
            crossed,
            n02,
            n13,
            u,
            // The end is on the true edge, one line move off the GPU's crossing.
            sigma_a: slide + move02 + cr_u,
            sigma_b: slide + move13 + cr_t,
            rho: move02 + move13 + cr_u + cr_t,
            e_cross: slide + cr_u.max(cr_t) + U * (ext + m_px),
        }
    }

    /// Orthographic class 2: the errors of the thickness and of the
    /// scalars at the thick vertex. l = |(Φ, L)| with Φ = z_B − z_A the ends' depth
    /// difference and L = ρ/s their lateral offset (s pixels per unit). A slide moves
    /// an end in 3-D by at least 1/s per pixel, but changes Φ only by the edges' depth
    /// slopes g (depth per pixel): with the screen moves a = δu·d02, b = δt·d13 and any
    /// 2-vector G, ΔΦ = z13·δt − z02·δu = ±(g13 − G·d̂13)·|b| ∓ (g02 − G·d̂02)·|a| +
    /// G·(b − a), so |ΔΦ| ≤ σ_b·|g13 − G·d̂13| + σ_a·|g02 − G·d̂02| + |G|·ρ for every G.
    /// The bound is the least over G = 0, each edge's own slope, and the G that matches
    /// both (a plane's gradient: a flat tet's Φ moves only by |G|·ρ). Each end's whole
    /// 3-D move, κ·e_vtx·(|E02|/|d02| + |E13|/|d13|), would be the budget's largest term
    /// on thin tets: nasa:bluntfin's and nasa:post's median tightness is ten times what
    /// it would be with that.
    fn ortho_class2(
        &self,
        v: &[DVec2; 4],
        z: &[f64; 4],
        sv: &[f64; 4],
        px: f64,
        l_tv: f64,
    ) -> (f64, f64) {
        let (d02, d13) = (v[2] - v[0], v[3] - v[1]);
        let (h02, h13) = (d02 / self.n02, d13 / self.n13);
        let (g02, g13) = ((z[2] - z[0]) / self.n02, (z[3] - z[1]) / self.n13);
        let bound = |g: DVec2| {
            self.sigma_b * (g13 - g.dot(h13)).abs()
                + self.sigma_a * (g02 - g.dot(h02)).abs()
                + g.length() * self.rho
        };
        let sin = h02.perp_dot(h13);
        let plane = DVec2::new(g02 * h13.y - g13 * h02.y, g13 * h02.x - g02 * h13.x) / sin;
        let dphi = [DVec2::ZERO, g02 * h02, g13 * h13, plane]
            .into_iter()
            .map(bound)
            .fold(f64::INFINITY, f64::min);
        // Each scalar is one end's: s_A moves with δu, s_B with δt.
        let e_s = (self.sigma_a / self.n02 * (sv[2] - sv[0]).abs())
            .max(self.sigma_b / self.n13 * (sv[3] - sv[1]).abs());
        (dphi + lateral(self.rho / px, dphi, l_tv), e_s)
    }

    /// Orthographic class 1: the thick vertex is v2 itself, and the far end
    /// mix(P0, B, 1/u) lies on face (v0, v1, v3), projected at (b − a)/u from v2 (plus
    /// the rounding of 1/u): its depth and scalar move by the face's gradients times
    /// that offset. None when the face is edge-on.
    fn ortho_class1(
        &self,
        v: &[DVec2; 4],
        z: &[f64; 4],
        sv: &[f64; 4],
        px: f64,
        l_tv: f64,
    ) -> Option<(f64, f64)> {
        let off = self.rho / self.u.abs() + U * self.n02;
        let face = [v[0], v[1], v[3]];
        let gz = gradient(face, [z[0], z[1], z[3]])?;
        let gs = gradient(face, [sv[0], sv[1], sv[3]])?;
        let dphi = gz * off;
        Some((dphi + lateral(off / px, dphi, l_tv), gs * off))
    }
}

/// What a lateral offset `l_off` (world units) between the thick ray's ends adds to
/// its length √(Φ² + L²) beyond |Φ|, with |Φ| ≥ l_tv − dphi: at most L, and at most
/// L²/2|Φ|.
fn lateral(l_off: f64, dphi: f64, l_tv: f64) -> f64 {
    let room = l_tv - dphi;
    if room > 0.0 {
        l_off.min(l_off * l_off / (2.0 * room))
    } else {
        l_off
    }
}

pub(super) fn gradient(p: [DVec2; 3], v: [f64; 3]) -> Option<f64> {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let area2 = e1.perp_dot(e2);
    if area2 == 0.0 || !area2.is_finite() {
        return None;
    }
    let (a, b) = (v[1] - v[0], v[2] - v[0]);
    let g = DVec2::new(a * e2.y - b * e1.y, b * e1.x - a * e2.x) / area2;
    Some(g.length())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::record::tet_record;
    use rand::{Rng, SeedableRng};

    /// The thick vertex's bounds against the thing they bound: the GPU's construction
    /// (Cramer's crossing, the ends on the 3-D edges) on projected vertices moved by up
    /// to e_vtx, in f64, on random tets (some flattened into thin plates, where the
    /// orthographic thickness bound is far below each end's 3-D move).
    #[test]
    fn thick_vertex_bounds_cover_moved_vertices() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let cam = Camera::look_at(
            [0.3, -0.2, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            64,
            64,
            crate::reference::Projection::Orthographic { half_height: 2.0 },
        );
        let e_vtx = 1e-4;
        // Worst error / bound of the position, the thickness and the scalars.
        let mut worst = [0.0f64; 3];
        let mut cases = [0usize; 2];
        for i in 0..3000 {
            let mut p: [[f64; 3]; 4] =
                std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)));
            if i % 2 == 1 {
                // A thin plate: squash along a random axis.
                let n = DVec3::new(rng.random(), rng.random(), rng.random()).normalize();
                for v in &mut p {
                    let x = DVec3::from(*v);
                    *v = (x - 0.99 * x.dot(n) * n).to_array();
                }
            }
            let s: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let rec = tet_record(&p, &s, &cam);
            let class_id = rec.projection.class.id();
            if class_id != 1 && class_id != 2 {
                continue;
            }
            let pw = p.map(DVec3::from);
            let q = p.map(|v| {
                let r = cam.project(v);
                DVec2::new(r[0], r[1])
            });
            let (e_pos, e_l, e_s) =
                thick_vertex_errors(&cam, &q, &pw, &s, class_id, e_vtx, rec.thickness);
            let o = crate::cpu::pass1_classify::basis_order(&q.map(|v| [v.x, v.y]));
            let build = |v: [DVec2; 4]| {
                let (d02, d13, w) = (v[2] - v[0], v[3] - v[1], v[1] - v[0]);
                let den = d02.perp_dot(d13);
                let (u, t) = (w.perp_dot(d13) / den, w.perp_dot(d02) / den);
                let (p, s) = (o.map(|k| pw[k]), o.map(|k| s[k]));
                let (b, s_b) = (p[1] + t * (p[3] - p[1]), s[1] + t * (s[3] - s[1]));
                if class_id == 2 {
                    let (a, s_a) = (p[0] + u * (p[2] - p[0]), s[0] + u * (s[2] - s[0]));
                    (v[0] + u * d02, (a - b).length(), [s_a, s_b])
                } else {
                    let far = p[0] + (b - p[0]) / u;
                    let s_far = s[0] + (s_b - s[0]) / u;
                    (v[2], (p[2] - far).length(), [s[2], s_far])
                }
            };
            let exact = build(o.map(|k| q[k]));
            assert!((exact.1 - rec.thickness).abs() <= 1e-9 * (1.0 + rec.thickness));
            cases[class_id as usize - 1] += 1;
            for _ in 0..16 {
                let moved = o.map(|k| {
                    let a = rng.random_range(0.0..std::f64::consts::TAU);
                    q[k] + e_vtx * DVec2::new(a.cos(), a.sin())
                });
                let gpu = build(moved);
                let ratios = [
                    (gpu.0 - exact.0).length() / e_pos,
                    (gpu.1 - exact.1).abs() / e_l,
                    (gpu.2[0] - exact.2[0])
                        .abs()
                        .max((gpu.2[1] - exact.2[1]).abs())
                        / e_s,
                ];
                for k in 0..3 {
                    // (1e-9: the test's own f64 rounding of a move of exactly e_vtx.)
                    assert!(
                        ratios[k] <= 1.0 + 1e-9,
                        "tet {i} class {class_id}: bound {k} {ratios:?}"
                    );
                    worst[k] = worst[k].max(ratios[k]);
                }
            }
        }
        assert!(cases[0] > 100 && cases[1] > 100, "{cases:?}");
        // Tight enough to be a claim: random moves reach over half of each bound (0.96
        // of the thickness and scalar bounds, with seed 12).
        assert!(worst.iter().all(|&w| w > 0.5), "{worst:?}");
    }

    /// Class 3's orthographic thickness bound against moved projected vertices: the
    /// vertex v1 (basis order) projects exactly onto edge 02 (dyadic coordinates on an
    /// axis-aligned view), the GPU's u = (w·d02)/|d02|² on vertices moved by e_vtx puts
    /// the near end at mix(P0, P2, u), and the thickness is its distance to P1.
    #[test]
    fn class3_thickness_bound_covers_moved_vertices() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let cam = Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            64,
            64,
            crate::reference::Projection::Orthographic { half_height: 2.0 },
        );
        let e_vtx = 1e-4;
        let dyadic = |rng: &mut rand_chacha::ChaCha8Rng| rng.random_range(-64..64) as f64 / 64.0;
        let (mut worst, mut n) = (0.0f64, 0usize);
        for i in 0..2000 {
            let (p0, p2) = (
                [
                    dyadic(&mut rng),
                    dyadic(&mut rng),
                    rng.random_range(-1.0..1.0),
                ],
                [
                    dyadic(&mut rng),
                    dyadic(&mut rng),
                    rng.random_range(-1.0..1.0),
                ],
            );
            // On edge 02 in x, y; anywhere in depth (a thin tet when near the edge's).
            let z1 = if i % 2 == 0 {
                rng.random_range(-1.0..1.0)
            } else {
                0.5 * (p0[2] + p2[2]) + rng.random_range(-0.01..0.01)
            };
            let p1 = [0.5 * (p0[0] + p2[0]), 0.5 * (p0[1] + p2[1]), z1];
            let p3 = [
                dyadic(&mut rng),
                dyadic(&mut rng),
                rng.random_range(-1.0..1.0),
            ];
            let p = [p0, p1, p2, p3];
            let s: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let rec = tet_record(&p, &s, &cam);
            if rec.projection.class.id() != 3 {
                continue;
            }
            let pw = p.map(DVec3::from);
            let q = p.map(|v| {
                let r = cam.project(v);
                DVec2::new(r[0], r[1])
            });
            let (_, e_l, _) = thick_vertex_errors(&cam, &q, &pw, &s, 3, e_vtx, rec.thickness);
            let o = crate::cpu::pass1_classify::basis_order(&q.map(|v| [v.x, v.y]));
            let po = o.map(|k| pw[k]);
            let build = |v: [DVec2; 4]| {
                let (d02, w) = (v[2] - v[0], v[1] - v[0]);
                let u = w.dot(d02) / d02.length_squared();
                (po[0] + u * (po[2] - po[0]) - po[1]).length()
            };
            let exact = build(o.map(|k| q[k]));
            assert!((exact - rec.thickness).abs() <= 1e-9 * (1.0 + rec.thickness));
            n += 1;
            for _ in 0..16 {
                let moved = o.map(|k| {
                    let a = rng.random_range(0.0..std::f64::consts::TAU);
                    q[k] + e_vtx * DVec2::new(a.cos(), a.sin())
                });
                let r = (build(moved) - exact).abs() / e_l;
                assert!(r <= 1.0 + 1e-9, "tet {i}: {r}");
                worst = worst.max(r);
            }
        }
        assert!(n > 300, "{n}");
        eprintln!("class 3: {n} tets, worst {worst}");
        assert!(worst > 0.3, "{worst}");
    }

    #[test]
    fn gradient_of_a_plane() {
        let g = gradient(
            [DVec2::ZERO, DVec2::new(2.0, 0.0), DVec2::new(0.0, 4.0)],
            [1.0, 3.0, 1.0],
        )
        .unwrap();
        assert!((g - 1.0).abs() < 1e-15);
    }
}
