//! Visibility orders for the GPU path (DESIGN.md "Visibility orders", docs/orders.md):
//! every order is a list of tet ids, back to front (first entry drawn first).

mod centroid;
pub mod delaunay;
mod mpvonc;
pub mod power;
mod slab;

pub use centroid::{centroid_depths, centroid_keys, centroid_order, quantise_bits, CentroidKey};
pub use mpvonc::{face_adjacency, mpvonc_order, Adjacency};
pub use power::{power_keys, power_order};
pub use slab::slab_order;

use ptkit_reference::{Camera, TetMesh};
use std::time::Instant;

/// The orders' error: options no sort can honour, and the Delaunay test meshes'
/// failures (points too degenerate for Bowyer–Watson, a mesh `TetMesh::new` refuses).
#[derive(Debug, thiserror::Error)]
pub enum OrderError {
    /// `--slabs` past what the slab sort takes.
    #[error("slab count {slabs} is absurd (at most 2^24)")]
    SlabCount { slabs: usize },
    /// Fewer than 4 points for a tetrahedralisation.
    #[error("Delaunay needs at least 4 points, got {points}")]
    TooFewPoints { points: usize },
    /// A new Bowyer–Watson cell without a circumsphere.
    #[error("Bowyer–Watson: flat tet {tet:?} (points not in general position)")]
    FlatTet { tet: [usize; 4] },
    /// A point inside no cell's circumsphere.
    #[error("Bowyer–Watson: point {point} lies in no circumsphere (duplicate point?)")]
    OutsideEverySphere { point: usize },
    /// The tetrahedralisation does not make a valid mesh (the oracle's error, unchanged).
    #[error(transparent)]
    Mesh(#[from] ptkit_reference::MeshError),
}

/// A visibility order the GPU can draw (and the oracle can reproduce, `RayOrder::Given`).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    clap::ValueEnum,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Order {
    /// The seed's sort by centroid depth, ties by tet id.
    #[default]
    Centroid,
    /// The seed's O(n) layer sort: centroid depth bucketed into slabs, slabs back to
    /// front, tet-id order inside a slab.
    Slab,
    /// Williams' MPVO topological sort of the face-adjacency graph, with a
    /// centroid-depth fallback for cycles and non-convex meshes (MPVONC).
    Mpvonc,
    /// Sort by power distance from the eye to each tet's circumsphere (exact for
    /// Delaunay meshes).
    Power,
}

impl Order {
    pub const ALL: [Order; 4] = [Order::Centroid, Order::Slab, Order::Mpvonc, Order::Power];

    pub fn name(self) -> &'static str {
        match self {
            Order::Centroid => "centroid",
            Order::Slab => "slab",
            Order::Mpvonc => "mpvonc",
            Order::Power => "power",
        }
    }
}

impl std::fmt::Display for Order {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Knobs of the orders that have any.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OrderOptions {
    /// Slab count of the layer sort; 0 picks `max(1, n / 1000)` clamped to 4096.
    pub slabs: usize,
}

impl Default for OrderOptions {
    fn default() -> Self {
        OrderOptions { slabs: 256 }
    }
}

impl OrderOptions {
    /// The slab count used for a mesh of `n` tets.
    pub fn slab_count(&self, n: usize) -> usize {
        if self.slabs == 0 {
            (n / 1000).clamp(1, 4096)
        } else {
            self.slabs
        }
    }
}

/// An order with what it cost.
#[derive(Clone, Debug, PartialEq)]
pub struct OrderResult {
    /// Tet ids, back to front; a permutation of `0..n`.
    pub order: Vec<u32>,
    /// MPVONC: times the topological sort found no ready tet and had to force one
    /// (each is at least one cycle of the behind-relation, or a non-convex gap). 0 for
    /// the other orders.
    pub cycles: usize,
    /// Wall time of the sort on the CPU.
    pub seconds: f64,
}

/// Computes `order` for `mesh` seen by `cam`.
pub fn visibility_order(
    order: Order,
    mesh: &TetMesh,
    cam: &Camera,
    opts: &OrderOptions,
) -> Result<OrderResult, OrderError> {
    if opts.slabs > 1 << 24 {
        return Err(OrderError::SlabCount { slabs: opts.slabs });
    }
    let t0 = Instant::now();
    let (ids, cycles) = match order {
        Order::Centroid => (centroid_order(mesh, cam), 0),
        Order::Slab => (slab_order(mesh, cam, opts.slab_count(mesh.num_tets())), 0),
        Order::Mpvonc => {
            let adj = face_adjacency(mesh);
            mpvonc_order(mesh, cam, &adj)
        }
        Order::Power => (power_order(mesh, cam), 0),
    };
    Ok(OrderResult {
        order: ids,
        cycles,
        seconds: t0.elapsed().as_secs_f64(),
    })
}
