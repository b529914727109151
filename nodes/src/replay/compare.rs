//! Whether a replayed belief is the recorded one.

use std::collections::BTreeMap;

use wrt::belief::{CellIndex, Grid};
use wrt::world::Pose2;
use wrt_msgs::msg::Belief as BeliefMsg;

/// The largest difference of a probability (or of entropy, goal and failed probability) that
/// still counts as the same belief. The replay runs the same code on the same input, so the
/// numbers agree to the last bit on one machine; the margin absorbs another build's rounding.
pub const TOLERANCE: f64 = 1e-12;

/// The outcome of [`compare`].
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The most likely cell of the recorded belief (`None` when all its mass is on the knocked
    /// state, or its most likely pose is off the grid).
    pub recorded_cell: Option<CellIndex>,
    /// The most likely cell of the replayed belief.
    pub replayed_cell: Option<CellIndex>,
    /// The largest `|p_recorded(w) - p_replayed(w)|` over the cells of either (a cell missing
    /// from one side has 0 there), the failed state included.
    pub max_dp: f64,
    /// What differed first, in words; `None` when the beliefs agree.
    pub difference: Option<String>,
}

/// The cell of `msg`'s most likely pose on `grid`.
fn most_likely_cell(msg: &BeliefMsg, grid: &Grid) -> Option<CellIndex> {
    if msg.probabilities.is_empty() {
        return None;
    }
    let p = &msg.most_likely_pose;
    grid.locate(&Pose2::new(p.x, p.y, p.theta))
}

/// Compares a recorded belief message with the replayed one, both on `grid` (the replaying
/// estimator's). Headers (stamp, frame) are not compared: they say when and where, not what.
///
/// # Behaviour
/// The first difference reported is, in this order: the grid, the most likely cell, the set of
/// cells with mass, a probability (or the failed state's) off by more than [`TOLERANCE`], then
/// entropy, goal probability and most likely probability. `max_dp` is computed in every case.
pub fn compare(recorded: &BeliefMsg, replayed: &BeliefMsg, grid: &Grid) -> Comparison {
    let recorded_cell = most_likely_cell(recorded, grid);
    let replayed_cell = most_likely_cell(replayed, grid);
    let mut dp = BTreeMap::<CellIndex, f64>::new();
    for (&c, &p) in recorded.cell_indices.iter().zip(&recorded.probabilities) {
        *dp.entry(c).or_default() += p;
    }
    for (&c, &p) in replayed.cell_indices.iter().zip(&replayed.probabilities) {
        *dp.entry(c).or_default() -= p;
    }
    let failed_dp = (recorded.failed_probability - replayed.failed_probability).abs();
    let (worst_cell, worst) = dp
        .iter()
        .map(|(&c, d)| (Some(c), d.abs()))
        .chain(std::iter::once((None, failed_dp)))
        .fold((None, 0.0_f64), |best, (c, d)| {
            // NaN counts as the largest difference: it must never pass as agreement.
            if !best.1.is_nan() && (d.is_nan() || d > best.1) {
                (c, d)
            } else {
                best
            }
        });
    let difference = first_difference(
        recorded,
        replayed,
        (recorded_cell, replayed_cell),
        (worst_cell, worst),
    );
    Comparison {
        recorded_cell,
        replayed_cell,
        max_dp: worst,
        difference,
    }
}

fn first_difference(
    recorded: &BeliefMsg,
    replayed: &BeliefMsg,
    (rec_cell, rep_cell): (Option<CellIndex>, Option<CellIndex>),
    (worst_cell, worst): (Option<CellIndex>, f64),
) -> Option<String> {
    if recorded.grid != replayed.grid {
        return Some(format!(
            "the grid differs (recorded {:?}, replayed {:?}): are these the recording's parameters?",
            recorded.grid, replayed.grid
        ));
    }
    if rec_cell != rep_cell {
        return Some(format!(
            "most likely cell: recorded {}, replayed {}",
            cell_text(rec_cell),
            cell_text(rep_cell)
        ));
    }
    if recorded.cell_indices != replayed.cell_indices {
        let (nr, np) = (recorded.cell_indices.len(), replayed.cell_indices.len());
        let at = recorded
            .cell_indices
            .iter()
            .zip(&replayed.cell_indices)
            .position(|(a, b)| a != b)
            .unwrap_or(nr.min(np));
        return Some(format!(
            "cells with mass: recorded {nr}, replayed {np}, first different at position {at}"
        ));
    }
    if !within_tolerance(worst) {
        let what = match worst_cell {
            Some(c) => format!("p(cell {c})"),
            None => "p(failed)".to_owned(),
        };
        return Some(format!(
            "{what} differs by {worst:.3e} (more than {TOLERANCE:e})"
        ));
    }
    for (field, a, b) in [
        ("entropy", recorded.entropy, replayed.entropy),
        (
            "goal_probability",
            recorded.goal_probability,
            replayed.goal_probability,
        ),
        (
            "most_likely_probability",
            recorded.most_likely_probability,
            replayed.most_likely_probability,
        ),
    ] {
        if !within_tolerance(a - b) {
            return Some(format!("{field}: recorded {a}, replayed {b}"));
        }
    }
    None
}

/// `|d| <= TOLERANCE`; false for NaN.
fn within_tolerance(d: f64) -> bool {
    d.abs() <= TOLERANCE
}

/// A cell for the table: its index, or `-` for none.
pub fn cell_text(c: Option<CellIndex>) -> String {
    c.map_or_else(|| "-".to_owned(), |c| c.to_string())
}
