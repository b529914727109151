//! The result function `R_tau(e, w)` of a trajectory placed at an estimate, with the goal
//! predicate applied.

use crate::belief::{CellIndex, FailureFn};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// What executing `tau(e)` in true state `w` leads to (Section 3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Outcome {
    /// An unsensed contact: the object is knocked, `R_tau(w, e) = fail`.
    Failed,
    /// The trajectory ran to completion or stopped at a sensed contact; `goal` is the goal
    /// predicate `G` evaluated on the resulting robot pose and world state.
    Ended {
        /// Whether `G(R_tau(e, w))` holds.
        goal: bool,
    },
}

/// `R_tau(e, .)` for one trajectory placed at one estimate `e`, as a function of the true state.
pub trait ResultFn {
    /// The outcome of executing the trajectory if the true state is `cell`.
    fn outcome(&self, cell: CellIndex) -> Outcome;

    /// The fraction of cell `cell` whose true states reach the goal, in [0, 1]: what the cell
    /// adds to `P_b(G(R_tau(e, w)))` per unit of mass. By default 1 when
    /// [`ResultFn::outcome`] is `Ended { goal: true }` and 0 otherwise; a result function that
    /// knows more than the cell's centre (a finer table) says how much of the cell succeeds.
    fn goal_fraction(&self, cell: CellIndex) -> f64 {
        f64::from(u8::from(
            self.outcome(cell) == Outcome::Ended { goal: true },
        ))
    }

    /// The fraction of cell `cell` whose true states the trajectory knocks, in [0, 1]: the
    /// cell's `P(failed | s, a)` in the belief update ([`FailuresOf`]) and what it adds to the
    /// failure probability per unit of mass. By default 1 when [`ResultFn::outcome`] is `Failed`
    /// and 0 otherwise; a result function that samples the cell must use the same points and
    /// weights as its observation function's [`cell_nominals`](crate::belief::ObservationFn::cell_nominals),
    /// so that the mass it knocks and the likelihood of the mass it leaves agree.
    fn failure_fraction(&self, cell: CellIndex) -> f64 {
        f64::from(u8::from(self.outcome(cell) == Outcome::Failed))
    }

    /// The fraction of cell `cell` where the model has no prediction at all (relative transforms
    /// beyond an off-line table), in [0, 1]; 0 by default. Counted, so that a run can report how
    /// much of its beliefs the models did not cover.
    fn uncovered_fraction(&self, _cell: CellIndex) -> f64 {
        0.0
    }
}

/// A result function given as one outcome per grid cell.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TabulatedResultFn(Vec<Outcome>);

impl TabulatedResultFn {
    /// A table of `outcomes`, one per cell of a grid of `cells` cells.
    ///
    /// # Errors
    /// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) when the lengths differ.
    pub fn new(outcomes: Vec<Outcome>, cells: usize) -> Result<Self> {
        if outcomes.len() != cells {
            return Err(Error::shape_mismatch(
                "result table (one outcome per cell)",
                cells,
                outcomes.len(),
            ));
        }
        Ok(TabulatedResultFn(outcomes))
    }
}

impl ResultFn for TabulatedResultFn {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        self.0[cell as usize]
    }
}

/// The transition into `failed` that a result function implies: an action knocks the object
/// from a state with probability [`ResultFn::failure_fraction`], exactly where its result is
/// `fail`.
#[derive(Debug, Clone, Copy)]
pub struct FailuresOf<'a, R: ?Sized>(pub &'a R);

impl<R: ResultFn + ?Sized> FailureFn for FailuresOf<'_, R> {
    fn p_fail(&self, cell: CellIndex) -> f64 {
        self.0.failure_fraction(cell)
    }
}
