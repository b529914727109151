//! The steps of one episode, replayed: the belief before each execution, the likelihood of its
//! reading over every world state, and the belief after, for the picture sequence of the paper's
//! Figure 2 (`wrt episode`).
//!
//! The controllers record what they decided and what they read ([`Decision`]), not every
//! intermediate belief. Replaying the recorded readings through the same update (the
//! trajectory's observation function placed where it was placed, the same transition and
//! failure function) rebuilds those beliefs exactly, without the controllers keeping copies.

use super::{ControllerKind, Decision, Episode, Role, WrtModels, goal_probability, observe_placed};
use crate::belief::{Belief, GaussianLikelihood, Likelihood, UpdateReport};
use crate::{ErrorKind, Result};

/// One execution of an episode and the belief update it caused.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayedStep {
    /// What was decided and read.
    pub decision: Decision,
    /// The belief the decision was made in.
    pub prior: Belief,
    /// `P(o | s')` of the step's reading for every cell of the grid, in cell order.
    pub likelihood: Vec<f64>,
    /// The belief after the update (the prior itself when the controller does not update, or
    /// when the reading was impossible under the prior).
    pub posterior: Belief,
    /// What the update did; `None` when there was none.
    pub report: Option<UpdateReport>,
    /// `P(goal)` under the prior of every goal trajectory placed where this step's was, by
    /// trajectory index (whether the belief was in a goal's pre-image, and how far from it).
    pub goal_probabilities: Vec<(usize, f64)>,
}

/// Whether a controller updates its belief from the readings (the open-loop baselines and the
/// script do not).
pub fn updates_belief(controller: ControllerKind) -> bool {
    matches!(
        controller,
        ControllerKind::Robust
            | ControllerKind::RobustIg
            | ControllerKind::Lookahead
            | ControllerKind::GoalDirected
    )
}

/// Replays `episode`, which started from `prior`, step by step.
///
/// # Arguments
/// * `updates`: whether the controller updated its belief ([`updates_belief`]); when not, every
///   step's prior and posterior are `prior` and only the likelihoods are computed.
///
/// # Behaviour
/// For a belief-updating controller the last posterior equals `episode.belief`. A reading that
/// is impossible under the prior (the episode ended with `ImpossibleObservation`) leaves the
/// posterior equal to the prior, as the controller did.
///
/// # Errors
/// Errors of the models and the update (a reading of the wrong shape, a non-finite likelihood).
///
/// # Performance
/// One likelihood per grid cell per step, plus one belief update per step.
pub fn replay(
    models: &impl WrtModels,
    prior: &Belief,
    episode: &Episode,
    updates: bool,
) -> Result<Vec<ReplayedStep>> {
    let mut b = prior.clone();
    let cells = b.grid().len() as u32;
    let mut steps = Vec::with_capacity(episode.decisions.len());
    for d in &episode.decisions {
        let at = &d.planned.placed_at;
        let placed = models.placed(d.planned.wrt, at);
        let likelihood =
            GaussianLikelihood::new(&placed, models.sensor(), &d.executed.observation)?;
        let dense = (0..cells).map(|c| likelihood.likelihood(c)).collect();
        let goal_probabilities = (0..models.roles().len())
            .filter(|&i| models.roles()[i] == Role::Goal)
            .map(|i| (i, goal_probability(&b, &models.placed(i, at))))
            .collect();
        let mut posterior = b.clone();
        let report = if updates {
            match observe_placed(models, &placed, &d.executed.observation, &mut posterior) {
                Ok(report) => Some(report),
                Err(e) if e.kind() == ErrorKind::ImpossibleObservation => None,
                Err(e) => return Err(e),
            }
        } else {
            None
        };
        steps.push(ReplayedStep {
            decision: d.clone(),
            prior: std::mem::replace(&mut b, posterior.clone()),
            likelihood: dense,
            posterior,
            report,
            goal_probabilities,
        });
    }
    Ok(steps)
}
