//! The belief pre-image of the goal and the failure probability (Section 3.5).

use super::{Outcome, ResultFn};
use crate::belief::{Belief, Delta};

/// `P_b(G(R_tau(e, w)))`: the probability, under `b`, that executing the trajectory whose result
/// function is `result` ends in the goal. The `failed` state never does.
pub fn goal_probability(b: &Belief, result: &(impl ResultFn + ?Sized)) -> f64 {
    b.probability(|c, _| matches!(result.outcome(c), Outcome::Ended { goal: true }))
}

/// Whether `b` lies in the belief pre-image `BPre(G_delta, tau(e))`:
/// `P_b(G(R_tau(e, w))) > 1 - delta`.
pub fn belief_preimage(b: &Belief, result: &(impl ResultFn + ?Sized), delta: Delta) -> bool {
    delta.accepts(goal_probability(b, result))
}

/// The failure probability `FP(tau(e), b) = P_b(R_tau(e, w) = fail)`.
pub fn failure_probability(b: &Belief, result: &(impl ResultFn + ?Sized)) -> f64 {
    b.probability(|c, _| result.outcome(c) == Outcome::Failed)
}
