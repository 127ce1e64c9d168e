//! The tetrahedral mesh shared by the oracle and the GPU path.
//!
//! Storage follows DESIGN.md: f32 positions and one f32 scalar per vertex, four u32
//! indices per tet. Every derived quantity (volumes, bounds) is computed in f64.

use thiserror::Error;

/// A validated tetrahedral mesh: finite data, indices in range, positive or zero
/// signed volume for every tet (inverted tets are re-oriented on construction).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TetMesh {
    pub positions: Vec<[f32; 3]>,
    pub scalars: Vec<f32>,
    pub tets: Vec<[u32; 4]>,
}

/// What validation found and fixed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ValidationReport {
    /// Tets whose signed volume was negative; their last two indices were swapped.
    pub reoriented: usize,
    /// Tets of exactly zero volume (kept; they must contribute nothing anywhere).
    pub zero_volume: usize,
}

#[derive(Clone, Debug, Error, PartialEq)]
pub enum MeshError {
    #[error("empty mesh: {vertices} vertices, {tets} tets (need at least 4 vertices and 1 tet)")]
    Empty { vertices: usize, tets: usize },
    #[error("{positions} positions but {scalars} scalars: need one scalar per vertex")]
    LengthMismatch { positions: usize, scalars: usize },
    #[error("vertex {vertex}: non-finite coordinate {value:?}")]
    NonFinitePosition { vertex: usize, value: [f32; 3] },
    #[error("vertex {vertex}: non-finite scalar {value}")]
    NonFiniteScalar { vertex: usize, value: f32 },
    #[error("tet {tet}: vertex index {index} out of range (mesh has {vertices} vertices)")]
    IndexOutOfRange {
        tet: usize,
        index: u32,
        vertices: usize,
    },
}

impl TetMesh {
    /// Validates and re-orients. Errors name the offending element.
    pub fn new(
        positions: Vec<[f32; 3]>,
        scalars: Vec<f32>,
        tets: Vec<[u32; 4]>,
    ) -> Result<(Self, ValidationReport), MeshError> {
        if positions.len() != scalars.len() {
            return Err(MeshError::LengthMismatch {
                positions: positions.len(),
                scalars: scalars.len(),
            });
        }
        if positions.len() < 4 || tets.is_empty() {
            return Err(MeshError::Empty {
                vertices: positions.len(),
                tets: tets.len(),
            });
        }
        if let Some((vertex, p)) = positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.iter().all(|c| c.is_finite()))
        {
            return Err(MeshError::NonFinitePosition { vertex, value: *p });
        }
        if let Some((vertex, s)) = scalars.iter().enumerate().find(|(_, s)| !s.is_finite()) {
            return Err(MeshError::NonFiniteScalar { vertex, value: *s });
        }
        let n = positions.len();
        for (tet, t) in tets.iter().enumerate() {
            if let Some(&index) = t.iter().find(|&&i| i as usize >= n) {
                return Err(MeshError::IndexOutOfRange {
                    tet,
                    index,
                    vertices: n,
                });
            }
        }
        let mut mesh = TetMesh {
            positions,
            scalars,
            tets,
        };
        let report = mesh.orient();
        Ok((mesh, report))
    }

    fn orient(&mut self) -> ValidationReport {
        let mut report = ValidationReport::default();
        for t in 0..self.tets.len() {
            let v = self.signed_volume(t);
            if v < 0.0 {
                self.tets[t].swap(2, 3);
                report.reoriented += 1;
            } else if v == 0.0 {
                report.zero_volume += 1;
            }
        }
        report
    }

    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    pub fn num_tets(&self) -> usize {
        self.tets.len()
    }

    pub fn position(&self, v: u32) -> [f64; 3] {
        let p = self.positions[v as usize];
        [p[0] as f64, p[1] as f64, p[2] as f64]
    }

    pub fn tet_positions(&self, t: usize) -> [[f64; 3]; 4] {
        self.tets[t].map(|v| self.position(v))
    }

    pub fn tet_scalars(&self, t: usize) -> [f64; 4] {
        self.tets[t].map(|v| self.scalars[v as usize] as f64)
    }

    /// Signed volume, positive when (v1−v0, v2−v0, v3−v0) is right-handed.
    pub fn signed_volume(&self, t: usize) -> f64 {
        signed_volume(&self.tet_positions(t))
    }

    /// Axis-aligned bounding box (min, max).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.positions {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a] as f64);
                hi[a] = hi[a].max(p[a] as f64);
            }
        }
        (lo, hi)
    }

    pub fn scalar_range(&self) -> (f64, f64) {
        self.scalars
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &s| {
                (lo.min(s as f64), hi.max(s as f64))
            })
    }
}

/// Signed volume of a tet given by its four corners.
pub fn signed_volume(p: &[[f64; 3]; 4]) -> f64 {
    let a = sub(p[1], p[0]);
    let b = sub(p[2], p[0]);
    let c = sub(p[3], p[0]);
    dot(a, cross(b, c)) / 6.0
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> (Vec<[f32; 3]>, Vec<f32>) {
        (
            vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            vec![0., 1., 2., 3.],
        )
    }

    #[test]
    fn unit_tet_volume_is_one_sixth() {
        let (p, s) = unit();
        let (m, r) = TetMesh::new(p, s, vec![[0, 1, 2, 3]]).unwrap();
        assert_eq!(m.signed_volume(0), 1.0 / 6.0);
        assert_eq!(r, ValidationReport::default());
    }

    #[test]
    fn inverted_tet_is_reoriented() {
        let (p, s) = unit();
        let (m, r) = TetMesh::new(p, s, vec![[0, 2, 1, 3]]).unwrap();
        assert_eq!(r.reoriented, 1);
        assert!(m.signed_volume(0) > 0.0);
    }

    #[test]
    fn zero_volume_is_counted_and_kept() {
        let p = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.]];
        let (m, r) = TetMesh::new(p, vec![0.; 4], vec![[0, 1, 2, 3]]).unwrap();
        assert_eq!(r.zero_volume, 1);
        assert_eq!(m.num_tets(), 1);
    }

    #[test]
    fn bad_input_names_the_element() {
        let (mut p, s) = unit();
        assert_eq!(
            TetMesh::new(p.clone(), s.clone(), vec![[0, 1, 2, 4]]),
            Err(MeshError::IndexOutOfRange {
                tet: 0,
                index: 4,
                vertices: 4
            })
        );
        p[2][1] = f32::NAN;
        assert!(matches!(
            TetMesh::new(p, s, vec![[0, 1, 2, 3]]),
            Err(MeshError::NonFinitePosition { vertex: 2, .. })
        ));
        assert!(matches!(
            TetMesh::new(vec![], vec![], vec![]),
            Err(MeshError::Empty { .. })
        ));
    }
}
