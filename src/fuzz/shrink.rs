//! Greedy shrinking of a failing case: simpler numbers while the same check still fails.
//!
//! Each of the 16 inputs (12 coordinates, 4 scalars) is tried, in turn, at 0, rounded
//! to an integer, to a quarter, to 8 significant bits, and halved; a candidate is kept
//! when the case still fails with the same failure kind. Rounds repeat until nothing
//! changes (at most 64). Simpler numbers make a reproducer readable, and dyadic ones
//! make it exact on every path.

use super::checks::check_case;
use super::families::Case;
use crate::table::TableRow;

fn candidates(x: f32) -> Vec<f32> {
    let bits8 = if x == 0.0 || !x.is_finite() {
        x
    } else {
        f32::from_bits(x.to_bits() & 0xFFFF_0000)
    };
    vec![0.0, x.round(), (x * 4.0).round() / 4.0, bits8, x * 0.5]
}

/// Shrinks `case` (which fails with kind `kind`); returns the smallest failing case.
pub fn shrink(case: &Case, kind: &str, table: &[TableRow; 81]) -> Case {
    let fails = |c: &Case| check_case(c, table).kind() == Some(kind);
    let mut best = case.clone();
    for _round in 0..64 {
        let mut changed = false;
        for slot in 0..16 {
            let current = if slot < 12 {
                best.positions[slot / 3][slot % 3]
            } else {
                best.scalars[slot - 12]
            };
            // The non-finite value of a rejection case is what it is about.
            if !current.is_finite() {
                continue;
            }
            for cand in candidates(current) {
                if cand == current {
                    continue;
                }
                let mut trial = best.clone();
                if slot < 12 {
                    trial.positions[slot / 3][slot % 3] = cand;
                } else {
                    trial.scalars[slot - 12] = cand;
                }
                if fails(&trial) {
                    best = trial;
                    changed = true;
                    break;
                }
            }
        }
        if !changed {
            break;
        }
    }
    best
}
