//! Per-ray compositing: one pixel's segments integrated and blended, in exact depth order
//! (front to back) or in a given global tet order (back to front, as the GPU draws).

use crate::clip::Segment;
use crate::integrate::{back_to_front, front_to_back, Rgba};
use crate::integrator::Integrator;
use crate::tf::TransferFunction;

/// An integer whose order is `f64::total_cmp`'s (the same bit map it uses).
fn total_order_key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ (((b >> 63) as u64) >> 1) as i64
}

/// Integrates and composites one pixel's segments (reordered in place for a given
/// order).
pub(super) fn composite(
    integrator: &Integrator,
    tf: &TransferFunction,
    segs: &mut [(u32, Segment)],
    rank: Option<&[u32]>,
) -> Rgba {
    let seg_rgba = |s: &Segment| integrator.segment(tf, s.length(), s.s_front, s.s_back);
    match rank {
        None => {
            // Sorted by (entry depth, tet) as `total_cmp` orders depths: the keys are
            // that order's integer image, and sorting 16-byte (key, tet, index) entries
            // moves less than sorting the 40-byte segments themselves.
            thread_local! {
                static ORDER: std::cell::RefCell<Vec<(i64, u32, u32)>> =
                    const { std::cell::RefCell::new(Vec::new()) };
            }
            ORDER.with_borrow_mut(|order| {
                order.clear();
                order.extend(
                    segs.iter()
                        .enumerate()
                        .map(|(i, (t, s))| (total_order_key(s.t_front), *t, i as u32)),
                );
                order.sort_unstable();
                order.iter().fold([0.0; 4], |acc, &(_, _, i)| {
                    front_to_back(acc, seg_rgba(&segs[i as usize].1))
                })
            })
        }
        Some(rank) => {
            segs.sort_unstable_by_key(|(t, _)| rank[*t as usize]);
            segs.iter()
                .filter(|(t, _)| rank[*t as usize] != u32::MAX)
                .fold([0.0; 4], |acc, (_, s)| back_to_front(acc, seg_rgba(s)))
        }
    }
}
