//! The selection step of Section 3.6: a goal trajectory if the belief is in its pre-image, else
//! the trajectory with the best `IG - c * FP` among the information ones (and, with
//! `goals_inform`, the goal ones too, as the paper's pseudo-code does).

use super::{
    FailuresOf, ResultFn, failure_probability, goal_info_gain, goal_probability, info_gain,
};
use crate::belief::{Belief, Delta, ObservationFn, SensorModel, Transition};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// What a trajectory is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Ends in the intended grasp.
    Goal,
    /// Meant to localise the object.
    Information,
}

/// One trajectory of the policy, already placed at the most likely state `w*(b)`.
pub struct Candidate<'a> {
    /// What the trajectory is for.
    pub role: Role,
    /// `Omega_tau(., w*(b))`.
    pub omega: &'a dyn ObservationFn,
    /// `R_tau(w*(b), .)` with the goal predicate applied.
    pub result: &'a dyn ResultFn,
    /// Whether this trajectory already ran at this placement in the episode while the object
    /// stays put under the action (the identity transition): its reading is then known, the
    /// same as last time, so it tells nothing new and is not a candidate for information (see
    /// [`select`]). It may still be chosen as a goal with the belief in its pre-image.
    pub repeat: bool,
}

/// The parameters of the selection rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelectionParams {
    /// Confidence of the goal condition: the pre-image needs `P_b(G) > 1 - delta`.
    pub delta: Delta,
    /// Weight `c` of the failure probability against information gain (nats per unit of
    /// probability); the system's risk aversion. Non-negative.
    pub failure_penalty: f64,
    /// When no goal trajectory has the belief in its pre-image, whether goal trajectories compete
    /// with the information ones on `IG - c * FP`, as in the paper's pseudo-code (`argmax` over
    /// every trajectory). It has no default: every file states it (`config/experiment.toml` turns
    /// it on, `config/demo.toml` off), and the `wrt_selector` node's parameter defaults to the
    /// built-in `config/experiment.toml`'s.
    pub goals_inform: bool,
}

/// How the selection rule scored one candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// `P_b(G(R_tau(w*, w)))`.
    pub goal_probability: f64,
    /// `FP(tau(w*), b)`.
    pub failure_probability: f64,
    /// Whether `b` is in the belief pre-image of the goal under this candidate.
    pub in_preimage: bool,
    /// The information term in nats (`IG(tau, b)`, or `GIG(tau, b)` for the goal-directed rule:
    /// [`select_with`]), computed only when no goal candidate is in its pre-image, and then for
    /// the information candidates (with `goals_inform`, for every candidate) that are not
    /// repeats.
    pub info_gain: Option<f64>,
}

/// What the selection rule weighs against the failure probability when no goal is in its
/// pre-image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InformationTerm {
    /// The paper's information gain `IG(tau, b)` ([`info_gain`]): what the reading tells about
    /// the pose.
    #[default]
    InfoGain,
    /// The goal-directed information gain `GIG(tau, b)` ([`goal_info_gain`]) about the goal
    /// candidates: what the reading tells about whether a goal trajectory placed at `w*(b)`
    /// would succeed.
    GoalDirected,
}

/// The candidate chosen, by index into the candidate list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choice {
    /// A goal trajectory with `b` in its pre-image (the one with the lowest failure probability).
    Goal(usize),
    /// The trajectory maximising `IG - c * FP`: an information one, or with `goals_inform`
    /// possibly a goal one, run for what its contacts tell.
    Information(usize),
}

/// The outcome of the selection step.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// What to execute, or `None` when no goal trajectory is in its pre-image and there is no
    /// information trajectory (none that is not a repeat).
    pub choice: Option<Choice>,
    /// One score per candidate, in the candidates' order.
    pub scores: Vec<Score>,
}

/// The selection step of Section 3.6.
///
/// # Behaviour
/// If some goal candidate has `b` in its belief pre-image, choose the one among them with the
/// lowest failure probability (then the highest goal probability, then the first). Otherwise
/// choose the information candidate (or, with `goals_inform`, any candidate) with the largest
/// `IG - c * FP` (ties to the first), leaving out repeats ([`Candidate::repeat`]).
///
/// The paper's formula would score a repeat as if its second reading were drawn afresh: the
/// update multiplies the same likelihood in again, the belief sharpens on no new evidence, and
/// the rule can spend every attempt re-running one trajectory at one `w*` (the box's gave-ups
/// did: issue #14). A repeat's information is nothing, so it is not scored.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a negative or non-finite
/// failure penalty; the errors of [`info_gain`].
pub fn select(
    b: &Belief,
    candidates: &[Candidate<'_>],
    sensor: &SensorModel,
    transition: &Transition,
    params: &SelectionParams,
) -> Result<Selection> {
    select_with(
        b,
        candidates,
        sensor,
        transition,
        params,
        InformationTerm::InfoGain,
    )
}

/// [`select`] with `term` as the information term: the paper's rule with
/// [`InformationTerm::InfoGain`], the goal-directed one with [`InformationTerm::GoalDirected`]
/// (its goals are the goal candidates, feasible ones placed at `w*(b)`). [`Score::info_gain`]
/// holds the term's value.
///
/// # Errors
/// As [`select`]; with [`InformationTerm::GoalDirected`], those of [`goal_info_gain`].
pub fn select_with(
    b: &Belief,
    candidates: &[Candidate<'_>],
    sensor: &SensorModel,
    transition: &Transition,
    params: &SelectionParams,
    term: InformationTerm,
) -> Result<Selection> {
    let c = params.failure_penalty;
    if !(c.is_finite() && c >= 0.0) {
        return Err(Error::invalid_config(
            "failure_penalty",
            format!("must be non-negative and finite, got {c}"),
        ));
    }
    let mut scores: Vec<Score> = candidates
        .iter()
        .map(|cand| {
            cand.omega.prepare(b.cells());
            let goal_probability = goal_probability(b, cand.result);
            Score {
                goal_probability,
                failure_probability: failure_probability(b, cand.result),
                in_preimage: cand.role == Role::Goal && params.delta.accepts(goal_probability),
                info_gain: None,
            }
        })
        .collect();

    let best_goal = scores
        .iter()
        .enumerate()
        .filter(|(_, s)| s.in_preimage)
        .min_by(|(_, a), (_, b)| {
            a.failure_probability
                .total_cmp(&b.failure_probability)
                .then(b.goal_probability.total_cmp(&a.goal_probability))
        })
        .map(|(i, _)| i);
    if let Some(i) = best_goal {
        return Ok(Selection {
            choice: Some(Choice::Goal(i)),
            scores,
        });
    }

    let goals: Vec<&dyn ResultFn> = candidates
        .iter()
        .filter(|cand| cand.role == Role::Goal)
        .map(|cand| cand.result)
        .collect();
    let mut best: Option<(usize, f64)> = None;
    for (i, cand) in candidates.iter().enumerate() {
        if cand.repeat || (cand.role != Role::Information && !params.goals_inform) {
            continue;
        }
        let failure = FailuresOf(cand.result);
        let ig = match term {
            InformationTerm::InfoGain => info_gain(b, cand.omega, sensor, transition, &failure)?,
            InformationTerm::GoalDirected => {
                goal_info_gain(b, cand.omega, sensor, transition, &failure, &goals)?
            }
        };
        scores[i].info_gain = Some(ig);
        let value = ig - c * scores[i].failure_probability;
        if best.is_none_or(|(_, v)| value > v) {
            best = Some((i, value));
        }
    }
    Ok(Selection {
        choice: best.map(|(i, _)| Choice::Information(i)),
        scores,
    })
}
