//! Meshes with no file (specs `builtin:NAME[:N]`, see `docs/formats.md`).

use super::error::{MeshIoError, Result};
use super::grid::structured_tets;
use super::loaded::{finish, HexSplit, LoadedMesh, ReadOptions};
use rand::{Rng, SeedableRng};

/// Marschner & Lobb (1994) test signal on [−1,1]³ (f_M = 6, α = 0.25); range [0,1].
pub fn marschner_lobb(x: f64, y: f64, z: f64) -> f64 {
    let (fm, alpha) = (6.0, 0.25);
    let r = (x * x + y * y).sqrt();
    let rho_r = (2.0 * std::f64::consts::PI * fm * (std::f64::consts::PI * r / 2.0).cos()).cos();
    (1.0 - (std::f64::consts::PI * z / 2.0).sin() + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha))
}

/// Lattice points of an n³ grid on [−1,1]³ (i fastest).
fn lattice(n: usize) -> Vec<[f32; 3]> {
    let h = 2.0 / (n - 1) as f64;
    let mut p = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                p.push([
                    (-1.0 + h * i as f64) as f32,
                    (-1.0 + h * j as f64) as f32,
                    (-1.0 + h * k as f64) as f32,
                ]);
            }
        }
    }
    p
}

fn ml_scalars(p: &[[f32; 3]]) -> Vec<f32> {
    p.iter()
        .map(|q| marschner_lobb(q[0] as f64, q[1] as f64, q[2] as f64) as f32)
        .collect()
}

/// The Marschner–Lobb signal sampled on an n³ lattice over [−1,1]³.
pub fn marschner_lobb_mesh(n: usize, split: HexSplit) -> Result<LoadedMesh> {
    check_n(n)?;
    let p = lattice(n);
    let s = ml_scalars(&p);
    let (tets, _) = structured_tets([n; 3], &p, split, |_| true);
    finish(
        &format!("builtin:marschner-lobb:{n}"),
        p,
        s,
        tets,
        "marschner-lobb".into(),
    )
}

/// An irregular mesh: the n³ lattice with every interior vertex moved by a
/// deterministic (seeded) offset of up to ±0.15 of the spacing per axis; the boundary
/// stays on the cube. The scalar is the Marschner–Lobb signal at the moved points.
pub fn jittered_mesh(n: usize, split: HexSplit) -> Result<LoadedMesh> {
    check_n(n)?;
    let mut p = lattice(n);
    let h = 2.0 / (n - 1) as f64;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x0050_544b_4954);
    for k in 1..n - 1 {
        for j in 1..n - 1 {
            for i in 1..n - 1 {
                let q = &mut p[i + n * (j + n * k)];
                for c in q.iter_mut() {
                    *c = (*c as f64 + h * rng.random_range(-0.15..0.15)) as f32;
                }
            }
        }
    }
    let s = ml_scalars(&p);
    let (tets, _) = structured_tets([n; 3], &p, split, |_| true);
    finish(
        &format!("builtin:jittered:{n}"),
        p,
        s,
        tets,
        "marschner-lobb".into(),
    )
}

/// One tet: the unit corner tet with scalars 0, 0.25, 0.5, 1.
pub fn single_tet() -> Result<LoadedMesh> {
    finish(
        "builtin:tet",
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        vec![0.0, 0.25, 0.5, 1.0],
        vec![[0, 1, 2, 3]],
        "scalar".into(),
    )
}

fn check_n(n: usize) -> Result<()> {
    if !(2..=1024).contains(&n) {
        return Err(MeshIoError::Spec(format!(
            "grid size {n} out of range (2 ≤ N ≤ 1024 points per axis)"
        )));
    }
    Ok(())
}

/// Resolves `NAME[:N]` after `builtin:`.
pub fn builtin(rest: &str, opts: &ReadOptions) -> Result<LoadedMesh> {
    let (name, n) = match rest.split_once(':') {
        Some((a, b)) => {
            let n: usize = b.parse().map_err(|_| {
                MeshIoError::Spec(format!("builtin:{rest}: `{b}` is not a grid size"))
            })?;
            (a, Some(n))
        }
        None => (rest, None),
    };
    if opts
        .scalar
        .as_deref()
        .is_some_and(|s| s != "marschner-lobb" && s != "scalar")
    {
        return Err(MeshIoError::Spec(format!(
            "builtin:{rest}: has only one scalar (`marschner-lobb`, or `scalar` for builtin:tet)"
        )));
    }
    let mut m = match name {
        "marschner-lobb" => marschner_lobb_mesh(n.unwrap_or(41), opts.split)?,
        "jittered" => jittered_mesh(n.unwrap_or(17), opts.split)?,
        "tet" if n.is_none() => single_tet()?,
        _ => return Err(MeshIoError::Spec(format!("unknown built-in mesh `builtin:{rest}` (expected marschner-lobb[:N], jittered[:N] or tet)"))),
    };
    m.source = format!("builtin:{rest}");
    Ok(m)
}
