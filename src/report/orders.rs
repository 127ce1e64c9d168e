//! The report's visibility-order section: L3 per data set and order (docs/orders.md),
//! computed with `check::l3::sort_error` (the oracle compositing in the order against
//! the oracle's exact per-ray order, both with the exact integral of the TF table the
//! GPU sees), and each order's CPU sort time. One cache entry per (case, order), so
//! an interrupted report resumes order by order.

use super::error::Result;
use super::measure::{case_camera, case_tf, Engine};
use super::plan::{Case, Plan, TfSpec};
use crate::check::l3::{exact_image, sort_error};
use crate::order::{visibility_order, Order, OrderOptions};
use serde::{Deserialize, Serialize};

/// Bumped when what a row means changes, so old caches are not reused.
const CACHE_VERSION: u32 = 1;

/// One order on one data set.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OrderRow {
    pub mesh: String,
    pub tets: usize,
    pub order: Order,
    pub max_abs: f64,
    pub rmse: f64,
    /// Fraction of all pixels whose max-abs channel error exceeds `l3::WRONG_PIXEL`.
    pub wrong_fraction: f64,
    /// MPVONC's forced tets (cycles or non-convex gaps); 0 for the others.
    pub cycles: usize,
    /// One `visibility_order` call on the CPU, wall seconds (of the run that made it).
    pub sort_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OrdersSection {
    /// The TF the rows use (the plan's first).
    pub tf: String,
    pub size: u32,
    pub rows: Vec<OrderRow>,
}

/// The plan's first TF on `mesh` at the plan's size.
fn case_for(plan: &Plan, mesh: &str) -> Case {
    Case {
        mesh: mesh.to_string(),
        tf: TfSpec::Named(plan.tfs[0].clone()),
        size: plan.size,
        tf_texels: plan.tf_texels,
        tau_scale: 1.0,
    }
}

/// Every order of [`Order::ALL`] on every mesh of the plan; `tick` runs once a mesh.
pub fn measure(plan: &Plan, engine: &mut Engine, tick: &dyn Fn()) -> Result<OrdersSection> {
    let mut rows = Vec::new();
    for spec in &plan.meshes {
        let case = case_for(plan, spec);
        let key = |o: Order| ("orders", CACHE_VERSION, &case, o);
        let mut cached: Vec<Option<OrderRow>> = Order::ALL
            .iter()
            .map(|&o| engine.cache.get(&key(o)))
            .collect();
        if cached.iter().any(Option::is_none) {
            let mesh = engine.mesh(spec)?.mesh.clone();
            let cam = case_camera(&case, &mesh);
            let seen = case_tf(&case, &mesh)?.table_tf(plan.tf_texels)?;
            let exact = exact_image(&mesh, &cam, &seen)?;
            for (slot, &order) in cached.iter_mut().zip(&Order::ALL) {
                if slot.is_some() {
                    continue;
                }
                let r = visibility_order(order, &mesh, &cam, &OrderOptions::default())?;
                let e = sort_error(&mesh, &cam, &seen, &r.order, &exact)?;
                let row = OrderRow {
                    mesh: spec.clone(),
                    tets: mesh.num_tets(),
                    order,
                    max_abs: e.max_abs,
                    rmse: e.rmse,
                    wrong_fraction: e.wrong_fraction,
                    cycles: r.cycles,
                    sort_s: r.seconds,
                };
                engine.cache.put(&key(order), &row)?;
                *slot = Some(row);
            }
        }
        rows.extend(cached.into_iter().flatten());
        tick();
    }
    Ok(OrdersSection {
        tf: case_for(plan, "").tf.label(),
        size: plan.size,
        rows,
    })
}
