//! The belief pre-image of the goal and the failure probability (Section 3.5).

use super::ResultFn;
use crate::belief::{Belief, Delta};

/// `P_b(G(R_tau(e, w)))`: the probability, under `b`, that executing the trajectory whose result
/// function is `result` ends in the goal: the sum over cells of mass times
/// [`ResultFn::goal_fraction`]. The `failed` state never does.
pub fn goal_probability(b: &Belief, result: &(impl ResultFn + ?Sized)) -> f64 {
    b.cells()
        .iter()
        .zip(b.masses())
        // fold from +0.0: an empty f64 sum is -0.0, which prints as a negative probability
        .fold(0.0, |acc, (&c, m)| acc + m * result.goal_fraction(c))
}

/// Whether `b` lies in the belief pre-image `BPre(G_delta, tau(e))`:
/// `P_b(G(R_tau(e, w))) > 1 - delta`.
pub fn belief_preimage(b: &Belief, result: &(impl ResultFn + ?Sized), delta: Delta) -> bool {
    delta.accepts(goal_probability(b, result))
}

/// The failure probability `FP(tau(e), b) = P_b(R_tau(e, w) = fail)`: the sum over cells of
/// mass times [`ResultFn::failure_fraction`], the same knocked share the belief update moves to
/// `failed` ([`super::FailuresOf`]).
pub fn failure_probability(b: &Belief, result: &(impl ResultFn + ?Sized)) -> f64 {
    b.cells()
        .iter()
        .zip(b.masses())
        // fold from +0.0: an empty f64 sum is -0.0, which prints as a negative probability
        .fold(0.0, |acc, (&c, m)| acc + m * result.failure_fraction(c))
}

/// `P_b(no prediction)`: the mass of `b` that lies where the trajectory's model has no
/// prediction ([`ResultFn::uncovered_fraction`], relative transforms beyond its table).
pub fn uncovered_probability(b: &Belief, result: &(impl ResultFn + ?Sized)) -> f64 {
    b.cells()
        .iter()
        .zip(b.masses())
        .fold(0.0, |acc, (&c, m)| acc + m * result.uncovered_fraction(c))
}
