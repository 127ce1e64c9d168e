//! The oracle's direct-geometry classification: hand cases and symmetry properties.
//! (Its agreement with the 81-row table is tested in `tests/table_props.rs` of ptkit.)

use proptest::prelude::*;
use ptkit_reference::classify::{classify_projection, polygon_area2, ProjectionClass};

#[test]
fn hand_cases_of_each_class() {
    let c = classify_projection(&[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0], [1.0, 1.0]]);
    assert_eq!(c.class, ProjectionClass::Class1 { inner: 3 });
    assert_eq!(c.thick_vertex, [1.0, 1.0]);
    assert_eq!(c.hull.len(), 3);

    let c = classify_projection(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
    assert_eq!(
        c.class,
        ProjectionClass::Class2 {
            diagonals: [[0, 2], [1, 3]]
        }
    );
    assert_eq!(c.thick_vertex, [1.0, 1.0]);
    assert_eq!(
        polygon_area2(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], &c.hull),
        8.0
    );

    let c = classify_projection(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [0.0, 3.0]]);
    assert_eq!(
        c.class,
        ProjectionClass::Class3 {
            on_edge: 2,
            edge: [0, 1],
            apex: 3
        }
    );
    assert_eq!(c.thick_vertex, [1.0, 0.0]);

    let c = classify_projection(&[[5.0, 5.0], [2.0, 0.0], [5.0, 5.0], [0.0, 3.0]]);
    assert_eq!(
        c.class,
        ProjectionClass::Class4 {
            pair: [0, 2],
            others: [1, 3]
        }
    );
    assert_eq!(c.thick_vertex, [5.0, 5.0]);

    // Degenerate: all on a line; a coincident pair on the line of the others; two pairs.
    for p in [
        [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [5.0, 5.0]],
        [[0.0, 0.0], [0.0, 0.0], [2.0, 2.0], [5.0, 5.0]],
        [[0.0, 0.0], [0.0, 0.0], [2.0, 2.0], [2.0, 2.0]],
    ] {
        assert_eq!(classify_projection(&p).class.id(), 0, "{p:?}");
    }
}

#[test]
fn non_representable_collinear_points_are_exactly_collinear() {
    // Points on y = x are exactly collinear whatever their rounding; the exact predicate
    // says so, and one ulp off the line is seen as off it.
    let p = [[0.1, 0.1], [0.7, 0.7], [0.3, 0.3], [0.0, 1.0]];
    assert_eq!(
        classify_projection(&p).class,
        ProjectionClass::Class3 {
            on_edge: 2,
            edge: [0, 1],
            apex: 3
        }
    );
    let nudged = [
        p[0],
        p[1],
        [0.3, f64::from_bits(0.3f64.to_bits() + 1)],
        p[3],
    ];
    assert_eq!(classify_projection(&nudged).class.id(), 1);
}

fn permute(p: &[[f64; 2]; 4], perm: [usize; 4]) -> [[f64; 2]; 4] {
    perm.map(|i| p[i])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2048, failure_persistence: None, ..ProptestConfig::default() })]

    /// The class and the thick vertex do not depend on vertex numbering, translation or
    /// a mirror image; the thick vertex lies in the hull; the hull is positively oriented.
    #[test]
    fn class_is_a_property_of_the_point_set(
        pts in prop::array::uniform4(prop::array::uniform2(-3i32..=3)),
        shift in prop::array::uniform2(-100i32..=100),
        perm_code in 0usize..24,
    ) {
        let p = pts.map(|v| v.map(f64::from));
        let base = classify_projection(&p);
        let mut perm = [0usize, 1, 2, 3];
        let mut code = perm_code;
        for i in (1..4).rev() {
            perm.swap(i, code % (i + 1));
            code /= i + 1;
        }
        let q = permute(&p, perm);
        let moved = p.map(|v| [v[0] + f64::from(shift[0]), -v[1] + f64::from(shift[1])]);
        for other in [classify_projection(&q), classify_projection(&moved)] {
            prop_assert_eq!(other.class.id(), base.class.id());
        }
        let tv = classify_projection(&q).thick_vertex;
        if base.class.id() != 0 {
            prop_assert!((tv[0] - base.thick_vertex[0]).abs() < 1e-12);
            prop_assert!((tv[1] - base.thick_vertex[1]).abs() < 1e-12);
            prop_assert!(polygon_area2(&p, &base.hull) > 0.0);
            let h = &base.hull;
            for i in 0..h.len() {
                let (a, b) = (p[h[i]], p[h[(i + 1) % h.len()]]);
                let cross = (b[0] - a[0]) * (base.thick_vertex[1] - a[1])
                    - (b[1] - a[1]) * (base.thick_vertex[0] - a[0]);
                prop_assert!(cross >= -1e-12, "thick vertex outside the hull");
            }
        } else {
            prop_assert!(base.hull.is_empty());
        }
    }
}
