//! Exact orders on meshes where they are exact: the power sort and MPVO on Delaunay
//! meshes (convex, acyclic for every view) against the oracle's per-ray order (L3), and
//! the centroid sort failing on a mesh built to break it.

use ptkit::check::l3::{exact_image, sort_error};
use ptkit::order::delaunay::{delaunay_violations, graded_delaunay, jittered_delaunay};
use ptkit::order::{visibility_order, Order, OrderOptions};
use ptkit::Camera;

fn is_permutation(order: &[u32], n: usize) -> bool {
    let mut seen = vec![false; n];
    order.len() == n
        && order
            .iter()
            .all(|&t| !std::mem::replace(&mut seen[t as usize], true))
}

#[test]
fn bowyer_watson_meshes_are_delaunay_and_fill_the_hull() {
    let m = jittered_delaunay(300, 7).unwrap();
    assert_eq!(delaunay_violations(&m), 0);
    // Every face is shared by two tets or on the hull; Euler for a 3-ball:
    // V − E + F − T = 1, with V = 300 and E, F counted from the tets.
    let (mut edges, mut faces) = (
        std::collections::HashSet::new(),
        std::collections::HashSet::new(),
    );
    for t in &m.tets {
        for i in 0..4 {
            for j in i + 1..4 {
                edges.insert((t[i].min(t[j]), t[i].max(t[j])));
            }
            let mut f = [t[(i + 1) % 4], t[(i + 2) % 4], t[(i + 3) % 4]];
            f.sort_unstable();
            faces.insert(f);
        }
    }
    let euler = 300 - edges.len() as i64 + faces.len() as i64 - m.tets.len() as i64;
    assert_eq!(euler, 1);
    // Volume of the hull equals the sum of tet volumes only if no hull tet is missing;
    // all tets have positive volume (general position).
    assert!((0..m.num_tets()).all(|t| m.signed_volume(t) > 0.0));
    let g = graded_delaunay(150, 250, 3).unwrap();
    assert_eq!(delaunay_violations(&g), 0);
}

fn views(mesh: &ptkit::TetMesh, size: u32) -> Vec<Camera> {
    let b = mesh.bounds();
    vec![
        Camera::fit(b, 30.0, 20.0, 1.0, size, size, false),
        Camera::fit(b, -70.0, 45.0, 1.0, size, size, false),
        Camera::fit(b, 30.0, 20.0, 1.0, size, size, true),
    ]
}

#[test]
fn power_and_mpvonc_are_exact_on_the_graded_delaunay_mesh_and_centroid_is_not() {
    let mesh = graded_delaunay(150, 250, 3).unwrap();
    eprintln!("graded Delaunay mesh: {} tets", mesh.num_tets());
    let tf = ptkit::tf_io::default_tf(mesh.scalar_range(), mesh.bounds()).unwrap();
    let opts = OrderOptions::default();
    let mut centroid_wrong = 0.0f64;
    for cam in views(&mesh, 96) {
        let exact = exact_image(&mesh, &cam, &tf).unwrap();
        for order in Order::ALL {
            let r = visibility_order(order, &mesh, &cam, &opts).unwrap();
            assert!(is_permutation(&r.order, mesh.num_tets()), "{order}");
            let e = sort_error(&mesh, &cam, &tf, &r.order, &exact).unwrap();
            eprintln!(
                "{order:>8} persp={} cycles={} {e:?}",
                !cam.is_orthographic(),
                r.cycles
            );
            match order {
                Order::Power | Order::Mpvonc => {
                    // Delaunay: acyclic, and its hull is convex, so no tet is forced.
                    assert_eq!(r.cycles, 0, "{order}");
                    // Same segments in the same per-ray order: f32 rounding only.
                    assert!(e.max_abs < 1e-5, "{order}: {e:?}");
                    assert_eq!(e.wrong_fraction, 0.0, "{order}: {e:?}");
                }
                Order::Centroid => centroid_wrong = centroid_wrong.max(e.wrong_fraction),
                Order::Slab => {}
            }
        }
    }
    // The mesh's point: the centroid sort misorders visibly many pixels.
    assert!(
        centroid_wrong > 0.01,
        "centroid wrong-pixel fraction {centroid_wrong}"
    );
}
