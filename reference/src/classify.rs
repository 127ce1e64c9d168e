//! Shirley–Tuchman classification of a projected tet by direct geometry.
//!
//! The oracle never looks at the 81-row table: it asks which of the four screen points
//! coincide, which lies on the segment of two others, which lies inside the triangle of
//! the other three, and otherwise finds the convex quadrilateral. Every such question is
//! answered by the sign of an orientation determinant, evaluated *exactly* on the given
//! f64 coordinates (error-free transformations, Shewchuk 1997), so exact zeros are
//! exact. (Overflow and underflow of the products are out of scope: screen coordinates
//! are pixels.)

use serde::Serialize;

/// The class of a projection, with the vertices (local indices 0..3) that make it so.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "class")]
pub enum ProjectionClass {
    /// Fewer than three distinct points, or all four on one line: zero projected area.
    Degenerate,
    /// `inner` lies strictly inside the triangle of the other three.
    Class1 { inner: usize },
    /// A convex quadrilateral; its diagonals `diagonals[0]` and `diagonals[1]` cross.
    Class2 { diagonals: [[usize; 2]; 2] },
    /// `on_edge` lies strictly inside the segment `edge`; `apex` is the fourth vertex.
    Class3 {
        on_edge: usize,
        edge: [usize; 2],
        apex: usize,
    },
    /// `pair` project onto one point; `others` are the two remaining vertices.
    Class4 {
        pair: [usize; 2],
        others: [usize; 2],
    },
}

impl ProjectionClass {
    /// 0 for degenerate, else the Shirley–Tuchman class 1..4.
    pub fn id(&self) -> u32 {
        match self {
            ProjectionClass::Degenerate => 0,
            ProjectionClass::Class1 { .. } => 1,
            ProjectionClass::Class2 { .. } => 2,
            ProjectionClass::Class3 { .. } => 3,
            ProjectionClass::Class4 { .. } => 4,
        }
    }
}

/// A classified projection.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Projection2D {
    pub class: ProjectionClass,
    /// Screen position of the thick vertex (class 1: the inner vertex; 2: the crossing of
    /// the diagonals; 3: the vertex on the edge; 4: the coincident point). For a
    /// degenerate projection, the first vertex.
    pub thick_vertex: [f64; 2],
    /// The vertices on the convex hull's corners, positively oriented in the given
    /// coordinates (`orient2d > 0` turning left); one vertex per distinct corner point.
    /// Empty when degenerate.
    pub hull: Vec<usize>,
}

/// Sign (−1, 0, 1) of (b − a) × (c − a), exact for any finite f64 inputs.
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> i32 {
    match filtered(a, b, c) {
        Some(det) if det > 0.0 => 1,
        Some(_) => -1,
        None => orient2d_exact(a, b, c),
    }
}

/// Shewchuk's static filter: (a − c) × (b − c) in floating point, where it has the
/// exact value's sign (it exceeds ccwerrboundA · (|left| + |right|)); else `None`.
fn filtered(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Option<f64> {
    let left = (a[0] - c[0]) * (b[1] - c[1]);
    let right = (a[1] - c[1]) * (b[0] - c[0]);
    let det = left - right;
    const CCW_ERR_BOUND_A: f64 = (3.0 + 16.0 * f64::EPSILON / 2.0) * f64::EPSILON / 2.0;
    (det.abs() > CCW_ERR_BOUND_A * (left.abs() + right.abs())).then_some(det)
}

fn orient2d_exact(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> i32 {
    // The components are non-overlapping and increasing in magnitude: the last non-zero
    // one carries the sign of the exact sum.
    match orient2d_expansion(a, b, c)
        .iter()
        .rev()
        .find(|&&x| x != 0.0)
    {
        Some(&x) if x > 0.0 => 1,
        Some(_) => -1,
        None => 0,
    }
}

/// (b − a) × (c − a) to within a few ulps of its exact value, for any finite f64
/// inputs (where the plain product's cancellation may leave nothing, or the wrong
/// sign): the fast path where its static filter holds, else the exact expansion
/// summed smallest component first.
pub fn orient2d_value(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    filtered(a, b, c).unwrap_or_else(|| orient2d_expansion(a, b, c).iter().sum())
}

/// The exact (b − a) × (c − a) as a non-overlapping expansion, increasing in magnitude.
fn orient2d_expansion(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Vec<f64> {
    // det = bx·cy − bx·ay − ax·cy − by·cx + by·ax + ay·cx, expanded so every term is a
    // product of two inputs; each product is split exactly into two doubles.
    let terms = [
        (b[0], c[1]),
        (-b[0], a[1]),
        (-a[0], c[1]),
        (-b[1], c[0]),
        (b[1], a[0]),
        (a[1], c[0]),
    ];
    let mut expansion: Vec<f64> = Vec::with_capacity(12);
    for (x, y) in terms {
        let p = x * y;
        let e = x.mul_add(y, -p);
        grow_expansion(&mut expansion, e);
        grow_expansion(&mut expansion, p);
    }
    expansion
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    (s, err)
}

/// Shewchuk's Grow-Expansion: adds `b` to the expansion exactly.
fn grow_expansion(e: &mut Vec<f64>, b: f64) {
    let mut q = b;
    for x in e.iter_mut() {
        let (s, err) = two_sum(q, *x);
        *x = err;
        q = s;
    }
    e.push(q);
}

/// `p` strictly between `a` and `b` on their segment (the three already collinear).
fn strictly_between(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    let axis = if a[0] != b[0] { 0 } else { 1 };
    let (lo, hi) = if a[axis] < b[axis] {
        (a[axis], b[axis])
    } else {
        (b[axis], a[axis])
    };
    lo < p[axis] && p[axis] < hi
}

/// Classifies the projection `p` of a tet's four vertices (screen coordinates).
pub fn classify_projection(p: &[[f64; 2]; 4]) -> Projection2D {
    let degenerate = Projection2D {
        class: ProjectionClass::Degenerate,
        thick_vertex: p[0],
        hull: Vec::new(),
    };
    // Coincident points: exactly one pair and the other three distinct points not
    // collinear is class 4; anything more coincident is degenerate.
    let mut pairs = Vec::new();
    for i in 0..4 {
        for j in i + 1..4 {
            if p[i] == p[j] {
                pairs.push([i, j]);
            }
        }
    }
    match pairs.len() {
        0 => {}
        1 => {
            let [i, j] = pairs[0];
            let others: Vec<usize> = (0..4).filter(|&k| k != i && k != j).collect();
            let (a, b) = (others[0], others[1]);
            let o = orient2d(p[i], p[a], p[b]);
            if o == 0 {
                return degenerate;
            }
            return Projection2D {
                class: ProjectionClass::Class4 {
                    pair: [i, j],
                    others: [a, b],
                },
                thick_vertex: p[i],
                hull: ccw(p, [i, a, b]),
            };
        }
        _ => return degenerate,
    }
    // All points distinct from here on.
    let triangles = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
    let orient: Vec<i32> = (0..4)
        .map(|k| {
            let [a, b, c] = triangles[k];
            orient2d(p[a], p[b], p[c])
        })
        .collect();
    let zeros = orient.iter().filter(|&&o| o == 0).count();
    if zeros >= 2 {
        // Two collinear triples of four distinct points share two points: all collinear.
        return degenerate;
    }
    if zeros == 1 {
        let apex = orient.iter().position(|&o| o == 0).expect("one zero");
        // `triangles[k]` omits vertex k, so the collinear triple is the one without apex.
        let triple = triangles[apex];
        let missing = apex;
        for (m, &k) in triple.iter().enumerate() {
            let (a, b) = (triple[(m + 1) % 3], triple[(m + 2) % 3]);
            if strictly_between(p[k], p[a], p[b]) {
                return Projection2D {
                    class: ProjectionClass::Class3 {
                        on_edge: k,
                        edge: [a.min(b), a.max(b)],
                        apex: missing,
                    },
                    thick_vertex: p[k],
                    hull: ccw(p, [a, b, missing]),
                };
            }
        }
        unreachable!("three distinct collinear points: one lies between the others");
    }
    // General position: is some vertex inside the triangle of the others?
    for k in 0..4 {
        let [a, b, c] = triangles[k];
        let o = orient[k];
        let inside = orient2d(p[a], p[b], p[k]) == o
            && orient2d(p[b], p[c], p[k]) == o
            && orient2d(p[c], p[a], p[k]) == o;
        if inside {
            return Projection2D {
                class: ProjectionClass::Class1 { inner: k },
                thick_vertex: p[k],
                hull: ccw(p, [a, b, c]),
            };
        }
    }
    // Convex position: the diagonals are the pairs whose segments cross, i.e. the pair
    // (i, j) such that the other two lie on opposite sides of line ij.
    let splits = [[[0, 1], [2, 3]], [[0, 2], [1, 3]], [[0, 3], [1, 2]]];
    for [d0, d1] in splits {
        let s1 = orient2d(p[d0[0]], p[d0[1]], p[d1[0]]);
        let s2 = orient2d(p[d0[0]], p[d0[1]], p[d1[1]]);
        let s3 = orient2d(p[d1[0]], p[d1[1]], p[d0[0]]);
        let s4 = orient2d(p[d1[0]], p[d1[1]], p[d0[1]]);
        if s1 != s2 && s3 != s4 {
            let thick_vertex = segment_crossing(p[d0[0]], p[d0[1]], p[d1[0]], p[d1[1]]);
            let mut hull = vec![d0[0], d1[0], d0[1], d1[1]];
            if orient2d(p[hull[0]], p[hull[1]], p[hull[2]]) < 0 {
                hull.swap(1, 3);
            }
            return Projection2D {
                class: ProjectionClass::Class2 {
                    diagonals: [d0, d1],
                },
                thick_vertex,
                hull,
            };
        }
    }
    unreachable!("four points in general position, none inside the others' triangle, are convex")
}

fn ccw(p: &[[f64; 2]; 4], t: [usize; 3]) -> Vec<usize> {
    if orient2d(p[t[0]], p[t[1]], p[t[2]]) >= 0 {
        t.to_vec()
    } else {
        vec![t[0], t[2], t[1]]
    }
}

/// The crossing point of segments ab and cd (which are known to cross): a + u·(b − a)
/// with u = A_a / (A_a − A_b), A_x the signed area (d − c) × (x − c). The areas have
/// opposite signs (or one is 0), so the denominator has no cancellation, and each is
/// accurate to a few ulps (`orient2d_value`): the float cross product r × s of nearly
/// parallel diagonals can round to 0 where the exact tests see them cross.
fn segment_crossing(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> [f64; 2] {
    let area_a = orient2d_value(c, d, a);
    let area_b = orient2d_value(c, d, b);
    let u = (area_a / (area_a - area_b)).clamp(0.0, 1.0);
    [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]
}

/// Twice the signed area of the polygon `hull` (shoelace).
pub fn polygon_area2(p: &[[f64; 2]; 4], hull: &[usize]) -> f64 {
    let n = hull.len();
    (0..n)
        .map(|i| {
            let (a, b) = (p[hull[i]], p[hull[(i + 1) % n]]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum()
}

#[cfg(test)]
mod tests {
    #[test]
    fn nearly_parallel_diagonals_cross_where_the_exact_tests_say() {
        // Diagonals 2⁻¹⁰⁴ rad apart (the fuzzer's `scales` family makes such projections
        // of a 10⁻²² tet seen edge-on): the float cross product of their directions is
        // 0 although the exact tests see them cross, at u = 0.01987921129751788 along
        // a–b (exact rational arithmetic).
        let e = f64::EPSILON;
        let (a, b, c, d) = (
            [0.0, 0.0],
            [1.0 + e, 1.0 + 2.0 * e],
            [0.0, -1e-33],
            [1.0, 1.0 + e],
        );
        assert_ne!(orient2d(c, d, a), orient2d(c, d, b));
        assert_ne!(orient2d(a, b, c), orient2d(a, b, d));
        let x = segment_crossing(a, b, c, d);
        let u = 0.019_879_211_297_517_88;
        assert!((x[0] - u * (1.0 + e)).abs() <= 4.0 * e * u, "{x:?}");
        assert!((x[1] - u * (1.0 + 2.0 * e)).abs() <= 4.0 * e * u, "{x:?}");
        // Plainly crossing diagonals cross where the textbook formula says.
        assert_eq!(
            segment_crossing([0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]),
            [1.0, 1.0]
        );
    }

    use super::*;

    #[test]
    fn orient_is_exact_near_zero() {
        // 0.1 is not representable; the naive formula rounds, the exact sign does not.
        let a = [0.1, 0.1];
        let b = [0.3, 0.3];
        let c = [0.7, 0.7];
        let naive = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        assert_eq!(naive, 0.0);
        assert_eq!(orient2d(a, b, c), 0);
        let c2 = [0.7, f64::from_bits(0.7f64.to_bits() + 1)];
        assert_eq!(orient2d(a, b, c2), 1);
        assert_eq!(orient2d(a, c2, b), -1);
    }

    #[test]
    fn filter_agrees_with_the_exact_sign() {
        // Nearly collinear triples on y = 0.3x + 0.1 with tiny offsets, where the filter
        // must either be right or defer.
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..20_000 {
            let pts: Vec<[f64; 2]> = (0..3)
                .map(|_| {
                    let t = 100.0 * next() - 50.0;
                    [t, 0.3 * t + 0.1 + (next() - 0.5) * 1e-13]
                })
                .collect();
            assert_eq!(
                orient2d(pts[0], pts[1], pts[2]),
                orient2d_exact(pts[0], pts[1], pts[2])
            );
        }
    }
}
