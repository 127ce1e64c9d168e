//! The L3 table of docs/orders.md: per data set and order, the sort error (oracle with
//! the order vs. oracle per-ray exact, both exact integral) and the sort's CPU time.
//! Slow (five oracle renders per data set), so ignored by default:
//! `cargo test --test suite order_table:: -- --ignored --nocapture` (PTKIT_ORDER_SIZE, default
//! 256, sets the image side).

use ptkit::check::l3::{exact_image, sort_error};
use ptkit::io::{datasets_dir, read_mesh, ReadOptions};
use ptkit::order::{face_adjacency, visibility_order, Order, OrderOptions};
use ptkit::Camera;

#[test]
#[ignore = "slow: builds the docs/orders.md table"]
fn l3_table() {
    let size: u32 = std::env::var("PTKIT_ORDER_SIZE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256);
    let mut specs = vec!["builtin:marschner-lobb"];
    if datasets_dir().is_some() {
        specs.extend(["nasa:bluntfin", "nasa:comb", "nasa:post"]);
    } else if std::env::var("PTKIT_REQUIRE_DATASETS").as_deref() == Ok("1") {
        panic!("PTKIT_REQUIRE_DATASETS=1 but the data-set folder was not found");
    } else {
        eprintln!("SKIPPED the NASA data sets: data-set folder not found (set PTKIT_DATASETS)");
    }
    println!("| data set | tets | order | max-abs | RMSE | wrong pixels | cycles | sort s |");
    println!("|---|---|---|---|---|---|---|---|");
    for spec in specs {
        let mesh = read_mesh(spec, &ReadOptions::default()).unwrap().mesh;
        let adj = face_adjacency(&mesh);
        eprintln!(
            "{spec}: {} tets, {} boundary faces, {} non-manifold",
            mesh.num_tets(),
            adj.boundary_faces,
            adj.non_manifold_faces
        );
        // The view `ptkit check` uses.
        let cam = Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, size, size, false);
        let tf = ptkit::tf_io::default_tf(mesh.scalar_range(), mesh.bounds()).unwrap();
        let exact = exact_image(&mesh, &cam, &tf).unwrap();
        for order in Order::ALL {
            let r = visibility_order(order, &mesh, &cam, &OrderOptions::default()).unwrap();
            let e = sort_error(&mesh, &cam, &tf, &r.order, &exact).unwrap();
            println!(
                "| {spec} | {} | {order} | {:.2e} | {:.2e} | {:.2}% | {} | {:.3} |",
                mesh.num_tets(),
                e.max_abs,
                e.rmse,
                100.0 * e.wrong_fraction,
                r.cycles,
                r.seconds
            );
        }
    }
}
