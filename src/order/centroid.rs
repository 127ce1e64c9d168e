//! The seed's centroid sort: tets by centroid depth, back to front.
//!
//! The sort key is a 32-bit quantised centroid depth computed in exact integer
//! arithmetic ([`CentroidKey`]), so that the CPU sort here and the GPU radix sort
//! (`shaders/centroid_keys.wgsl`, `src/gpu/sort.rs`) produce the same permutation bit
//! for bit on any device: an f32 or f64 depth would round differently on each side
//! (and a GPU may fuse multiply-adds), reordering near-ties. Resolution: one key step
//! is 2⁻²⁷…2⁻²⁸ of the largest coordinate magnitude (far below f32's own resolution
//! of the coordinates, 2⁻²³), so the order only differs from an f64 sort between tets
//! whose centroid depths agree to ~8 significant digits.

use crate::frame::MeshFrame;
use ptkit_reference::{Camera, TetMesh};
use rayon::prelude::*;

/// Centroid depth of every tet, f64: distance from the eye along `forward`
/// (orthographic) or from the eye (perspective), as `Camera::project` defines depth.
pub fn centroid_depths(mesh: &TetMesh, cam: &Camera) -> Vec<f64> {
    mesh.tets
        .par_iter()
        .map(|t| {
            let mut c = [0.0f64; 3];
            for &v in t {
                let p = mesh.positions[v as usize];
                for a in 0..3 {
                    c[a] += 0.25 * p[a] as f64;
                }
            }
            cam.project(c)[2]
        })
        .collect()
}

/// Quantised coordinates stay below this magnitude (2²⁸), so a sum of four fits an
/// i32 with room for the perspective eye offset, and the 64-bit products below
/// cannot overflow.
const COORD_BOUND: f64 = (1u64 << 28) as f64;
/// The orthographic view direction is held as `forward · 2³⁰` (|F| ≤ 2³⁰ < 2³¹).
const DIR_SCALE: f64 = (1u64 << 30) as f64;

/// How a tet's centroid depth becomes a 32-bit key for one mesh and view; the host
/// half of the GPU key pass (`CentroidKeyParams` in `shaders/centroid_keys.wgsl`).
///
/// Coordinates p are quantised to q = ⌊p·2ᵏ⌋ (exact: p·2ᵏ only moves the binary
/// point), k chosen so every |q| < 2²⁸; S = q₀+q₁+q₂+q₃ is four times the centroid.
/// * Orthographic: K = F·S with F = round(forward·2³⁰), exact in i64; larger K is
///   farther. Key = the high 32 bits of K + 2⁶³, inverted (farthest first).
/// * Perspective: D = S − E with E = round(4·eye·2ᵏ), K = |D|² exact in u64 (the
///   squared distance orders like the distance). Key = high 32 bits of K, inverted.
///
/// The coordinates are those the GPU holds: positions and eye in the mesh frame
/// (`crate::frame`, (p − centre)/2ʲ rounded to f32), so the key pass reads the resident
/// vertex buffer and agrees with the CPU bit for bit; the frame is a translation and a
/// positive scale, so it changes no depth comparison beyond that rounding.
///
/// The order is ascending key, ties by ascending tet id: back to front.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CentroidKey {
    pub scale_exp: i32,
    pub perspective: bool,
    /// Orthographic: F; perspective: E.
    pub dir_or_eye: [i32; 3],
}

impl CentroidKey {
    pub fn new(mesh: &TetMesh, cam: &Camera) -> CentroidKey {
        let frame = MeshFrame::for_mesh(mesh);
        let (lo, hi) = mesh.bounds();
        // The frame map is monotone per axis, so the frame's bounds are the mapped ones.
        let (lo, hi) = (frame.to_frame(lo), frame.to_frame(hi));
        let eye = [0, 1, 2].map(|a| (cam.eye[a] - frame.origin[a]) / frame.scale);
        let perspective = !cam.is_orthographic();
        let mut m = 0.0f64;
        for a in 0..3 {
            m = m.max((lo[a] as f64).abs()).max((hi[a] as f64).abs());
            if perspective {
                m = m.max(eye[a].abs());
            }
        }
        let scale_exp = scale_exponent(m);
        let s = 2f64.powi(scale_exp);
        let dir_or_eye = if perspective {
            eye.map(|e| (4.0 * e * s).round() as i32)
        } else {
            cam.forward.map(|f| (f * DIR_SCALE).round() as i32)
        };
        CentroidKey {
            scale_exp,
            perspective,
            dir_or_eye,
        }
    }

    /// The key of a tet with these four vertices, in the mesh frame.
    pub fn key(&self, p: [[f32; 3]; 4]) -> u32 {
        let mut s = [0i64; 3];
        for v in p {
            for a in 0..3 {
                s[a] += quantise(v[a], self.scale_exp) as i64;
            }
        }
        let e = self.dir_or_eye.map(|x| x as i64);
        if self.perspective {
            let k: u64 = (0..3).map(|a| ((s[a] - e[a]) * (s[a] - e[a])) as u64).sum();
            !((k >> 32) as u32)
        } else {
            let k: i64 = (0..3).map(|a| e[a] * s[a]).sum();
            !((((k as u64) ^ (1 << 63)) >> 32) as u32)
        }
    }
}

/// The k of [`CentroidKey`]: the largest with m·2ᵏ < 2²⁸ (0 for an all-zero mesh),
/// clamped so 2ᵏ stays a normal f64.
fn scale_exponent(m: f64) -> i32 {
    if m.is_nan() || m <= 0.0 || !m.is_finite() {
        return 0;
    }
    let mut k = (27 - m.log2().floor() as i32).clamp(-1000, 1000);
    while k > -1000 && m * 2f64.powi(k) >= COORD_BOUND {
        k -= 1;
    }
    while k < 1000 && m * 2f64.powi(k + 1) < COORD_BOUND {
        k += 1;
    }
    k
}

/// ⌊p·2ᵏ⌋, exact (p·2ᵏ is exact in f64 for every finite f32 p and the k above).
pub fn quantise(p: f32, k: i32) -> i32 {
    (p as f64 * 2f64.powi(k)).floor() as i32
}

/// [`quantise`] as the shader computes it, from the f32's bits in integer arithmetic
/// only (WGSL has no f64). Kept to test the two against each other.
pub fn quantise_bits(p: f32, k: i32) -> i32 {
    let bits = p.to_bits();
    let e = ((bits >> 23) & 0xff) as i32;
    let mut mant = bits & 0x7f_ffff;
    let mut ex = e;
    if e == 0 {
        ex = 1;
    } else {
        mant |= 0x80_0000;
    }
    // |p| = mant · 2^s.
    let s = ex - 150 + k;
    let (mag, frac) = if s >= 0 {
        (mant << s as u32, false)
    } else if s > -32 {
        let r = (-s) as u32;
        (mant >> r, mant & ((1u32 << r) - 1) != 0)
    } else {
        (0, mant != 0)
    };
    if bits >> 31 == 1 {
        -(mag as i32) - frac as i32
    } else {
        mag as i32
    }
}

/// Every tet's [`CentroidKey`] key.
pub fn centroid_keys(mesh: &TetMesh, cam: &Camera) -> Vec<u32> {
    let key = CentroidKey::new(mesh, cam);
    let frame = MeshFrame::for_mesh(mesh);
    let resident: Vec<[f32; 3]> = mesh
        .positions
        .par_iter()
        .map(|p| frame.to_frame(p.map(f64::from)))
        .collect();
    mesh.tets
        .par_iter()
        .map(|t| key.key(t.map(|v| resident[v as usize])))
        .collect()
}

/// The seed's centroid sort: tet ids back to front (farthest centroid first), ties
/// broken by ascending tet id so the order, and hence the image, is deterministic.
pub fn centroid_order(mesh: &TetMesh, cam: &Camera) -> Vec<u32> {
    let mut packed: Vec<u64> = centroid_keys(mesh, cam)
        .into_par_iter()
        .enumerate()
        .map(|(t, k)| ((k as u64) << 32) | t as u64)
        .collect();
    // (key, id) pairs are distinct, so the unstable sort is deterministic.
    packed.par_sort_unstable();
    packed.into_par_iter().map(|p| p as u32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ptkit_reference::Projection;

    fn stack(zs: &[f32]) -> TetMesh {
        let tet_at = |z: f32| {
            [
                [0.0, 0.0, z],
                [1.0, 0.0, z],
                [0.0, 1.0, z],
                [0.0, 0.0, z + 1.0],
            ]
        };
        let mut positions = Vec::new();
        let mut tets = Vec::new();
        for (i, &z) in zs.iter().enumerate() {
            positions.extend(tet_at(z));
            let b = 4 * i as u32;
            tets.push([b, b + 1, b + 2, b + 3]);
        }
        let scalars = vec![0.0; positions.len()];
        TetMesh::new(positions, scalars, tets).unwrap().0
    }

    #[test]
    fn farthest_first_and_ties_by_index() {
        // Two tets at z = -5 (tie), one at z = 0, one at z = -10; eye at z = 10
        // looking down -z, so z = -10 is farthest.
        let mesh = stack(&[-5.0, 0.0, -10.0, -5.0]);
        for projection in [
            Projection::Orthographic { half_height: 1.0 },
            Projection::Perspective { fov_y_deg: 40.0 },
        ] {
            let cam = Camera::look_at(
                [0.0, 0.0, 10.0],
                [0.0; 3],
                [0.0, 1.0, 0.0],
                8,
                8,
                projection,
            );
            assert_eq!(centroid_order(&mesh, &cam), vec![2, 0, 3, 1]);
        }
    }

    #[test]
    fn key_follows_the_f64_depth() {
        // Tets 1e-3 apart in depth: far above the key's resolution (2^-27 of 10).
        let zs: Vec<f32> = (0..50)
            .map(|i| ((i * 37) % 50) as f32 * 1e-3 - 9.0)
            .collect();
        let mesh = stack(&zs);
        for projection in [
            Projection::Orthographic { half_height: 1.0 },
            Projection::Perspective { fov_y_deg: 40.0 },
        ] {
            let cam = Camera::look_at(
                [0.3, 0.2, 10.0],
                [0.0; 3],
                [0.0, 1.0, 0.0],
                8,
                8,
                projection,
            );
            let depth = centroid_depths(&mesh, &cam);
            let mut by_f64: Vec<u32> = (0..zs.len() as u32).collect();
            by_f64.sort_by(|&a, &b| depth[b as usize].total_cmp(&depth[a as usize]));
            assert_eq!(centroid_order(&mesh, &cam), by_f64, "{projection:?}");
        }
    }

    #[test]
    fn scale_keeps_coordinates_below_the_bound() {
        for m in [1e-30, 0.3, 1.0, 1.5, 2.0, 1000.0, 3.0e38] {
            let k = scale_exponent(m);
            assert!(m * 2f64.powi(k) < COORD_BOUND, "{m}");
            assert!(m * 2f64.powi(k + 1) >= COORD_BOUND, "{m}");
        }
        assert_eq!(scale_exponent(0.0), 0);
    }

    #[test]
    fn bit_quantisation_is_the_floor() {
        let mut vals = vec![
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            0.75,
            -0.75,
            1e-40,
            -1e-40,
            f32::MIN_POSITIVE,
            -3.0e-7,
            123.456,
            -123.456,
        ];
        let mut x = 0x1234_5678u32;
        for _ in 0..2000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            vals.push(((x as f32 / u32::MAX as f32) - 0.5) * 2000.0);
        }
        for &v in &vals {
            // m = 1000 (the largest |v| of the random ones) gives k = 18.
            for k in [18, -3, 60, 140] {
                if (v as f64 * 2f64.powi(k)).abs() < COORD_BOUND {
                    assert_eq!(quantise_bits(v, k), quantise(v, k), "{v} at k = {k}");
                }
            }
        }
    }
}
