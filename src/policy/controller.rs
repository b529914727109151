//! The on-line controllers: robust execution of a WRT (Section 3.4) and robust execution with
//! information gathering (Section 3.6), plus the open-loop baselines of the experiment.
//!
//! A controller only sees the belief, the off-line models of the trajectories ([`WrtModels`]) and
//! the readings the world returns ([`TrueWorld`]); the true world decides what really happened.
//! The same loop therefore runs against the simulator, a replayed log or a real arm.

use super::{
    Candidate, Choice, FailuresOf, Outcome, ResultFn, Role, SelectionParams, goal_probability,
    select,
};
use crate::belief::{
    Belief, GaussianLikelihood, Observation, ObservationFn, SensorModel, Transition,
};
use crate::world::Pose2;
use crate::{ErrorKind, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What executing a trajectory in the true world gave.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed {
    /// The reading `<phi, c>` the robot reports.
    pub observation: Observation,
    /// What really happened: knocked, or ended with the goal holding or not. A controller never
    /// reads this to decide; the experiment scores with it.
    pub outcome: Outcome,
}

/// The world trajectories are executed in: the simulator with a hidden true pose, or a robot.
pub trait TrueWorld {
    /// `guardedExecute(tau(e))`: runs trajectory `wrt` placed at estimate `e` from the home pose.
    ///
    /// # Errors
    /// Whatever stops the world from executing (a driver fault, an infeasible path).
    fn execute(&mut self, wrt: usize, e: &Pose2) -> Result<Executed>;
}

/// The off-line models of a set of WRTs.
pub trait WrtModels {
    /// A trajectory placed at an estimate: `Omega_tau(., e)` and `R_tau(e, .)`.
    type Placed<'a>: ObservationFn + ResultFn
    where
        Self: 'a;

    /// The trajectories' roles, in index order.
    fn roles(&self) -> &[Role];

    /// Trajectory `wrt` placed at `e`.
    fn placed(&self, wrt: usize, e: &Pose2) -> Self::Placed<'_>;

    /// `F_tau(e)`: whether trajectory `wrt` is kinematically feasible at `e`.
    fn feasible(&self, wrt: usize, e: &Pose2) -> bool;

    /// The observation noise model.
    fn sensor(&self) -> &SensorModel;

    /// The transition model of every trajectory.
    fn transition(&self) -> &Transition {
        &Transition::IDENTITY
    }
}

/// The controllers of the paper's experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Best WRT, open loop, perfect information: the nominal goal WRT placed at the true pose.
    PerfectInfo,
    /// Best WRT, open loop, imperfect information: placed once at the initial most likely pose.
    OpenLoop,
    /// The hand-written script of guarded moves.
    GuardedScript,
    /// Robust execution of the nominal goal WRT (Section 3.4).
    Robust,
    /// Robust execution with information gathering (Section 3.6).
    RobustIg,
}

impl ControllerKind {
    /// The name used in config files, CSV files and on the command line (`robust-ig`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::PerfectInfo => "perfect-info",
            ControllerKind::OpenLoop => "open-loop",
            ControllerKind::GuardedScript => "guarded-script",
            ControllerKind::Robust => "robust",
            ControllerKind::RobustIg => "robust-ig",
        }
    }
}

/// Parameters shared by the belief-based controllers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// The selection rule (delta and the failure penalty c).
    pub selection: SelectionParams,
    /// Most trajectories to execute before giving up.
    pub max_attempts: usize,
}

/// Why an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ending {
    /// The final grasp satisfies the goal in the true world.
    Success,
    /// The last grasp was believed good but misses the goal in the true world (or an open-loop
    /// grasp missed it).
    WrongGrasp,
    /// An unsensed contact knocked the object.
    Knocked,
    /// No trajectory was feasible at the most likely pose.
    Infeasible,
    /// The attempt budget ran out, or nothing could be chosen.
    GaveUp,
    /// A reading had zero likelihood under the belief (the model did not cover what happened).
    ImpossibleObservation,
}

/// One decision and what followed.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// Index of the trajectory executed.
    pub wrt: usize,
    /// Whether it was chosen to reach the goal or to gain information.
    pub role: Role,
    /// The estimate it was placed at.
    pub placed_at: Pose2,
    /// Its goal probability under the belief before executing.
    pub goal_probability: f64,
    /// Its failure probability under the belief before executing.
    pub failure_probability: f64,
    /// Its information gain, nats, when the rule computed it.
    pub info_gain: Option<f64>,
    /// The information gain of every trajectory the rule scored, by trajectory index.
    pub info_gains: Vec<(usize, f64)>,
    /// Wall time of the decision (selection, not execution), seconds.
    pub decide_seconds: f64,
    /// What the true world did.
    pub executed: Executed,
    /// Entropy after the update, nats.
    pub entropy_after: f64,
    /// Cells with mass after the update.
    pub support_after: usize,
}

/// A whole episode of one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The decisions, in order.
    pub decisions: Vec<Decision>,
    /// How it ended.
    pub ending: Ending,
    /// The belief at the end.
    pub belief: Belief,
}

impl Episode {
    /// Trajectories executed.
    pub fn executions(&self) -> usize {
        self.decisions.len()
    }

    /// Information trajectories executed.
    pub fn information_actions(&self) -> usize {
        self.decisions
            .iter()
            .filter(|d| d.role == Role::Information)
            .count()
    }
}

/// The index of the first goal trajectory: the nominal one of the open-loop and robust controllers.
fn nominal_goal(models: &impl WrtModels) -> Option<usize> {
    models.roles().iter().position(|r| *r == Role::Goal)
}

/// Best WRT open loop: the first goal WRT feasible at `e`, in library order (the intended grasp
/// first, then those that cover the poses where it is infeasible), placed once at `e` (the true
/// pose for perfect information, the initial most likely pose otherwise), no belief update.
///
/// # Errors
/// Errors of the world.
pub fn run_open_loop(
    models: &impl WrtModels,
    world: &mut impl TrueWorld,
    b: Belief,
    e: &Pose2,
) -> Result<Episode> {
    let mut goals = (0..models.roles().len()).filter(|&i| models.roles()[i] == Role::Goal);
    let Some(first) = goals.next() else {
        return Ok(Episode {
            decisions: vec![],
            ending: Ending::GaveUp,
            belief: b,
        });
    };
    let Some(g) = std::iter::once(first)
        .chain(goals)
        .find(|&i| models.feasible(i, e))
    else {
        return Ok(Episode {
            decisions: vec![],
            ending: Ending::Infeasible,
            belief: b,
        });
    };
    let start = Instant::now();
    let placed = models.placed(g, e);
    let (p_goal, fp) = (
        goal_probability(&b, &placed),
        super::failure_probability(&b, &placed),
    );
    let decide_seconds = start.elapsed().as_secs_f64();
    let executed = world.execute(g, e)?;
    let ending = match executed.outcome {
        Outcome::Failed => Ending::Knocked,
        Outcome::Ended { goal: true } => Ending::Success,
        Outcome::Ended { goal: false } => Ending::WrongGrasp,
    };
    let entropy_after = b.entropy();
    Ok(Episode {
        decisions: vec![Decision {
            wrt: g,
            role: Role::Goal,
            placed_at: *e,
            goal_probability: p_goal,
            failure_probability: fp,
            info_gain: None,
            info_gains: vec![],
            decide_seconds,
            executed,
            entropy_after,
            support_after: b.cells().len(),
        }],
        ending,
        belief: b,
    })
}

/// Robust execution (Section 3.4, `information = false`) or robust execution with information
/// gathering (Section 3.6, `information = true`), from belief `b`.
///
/// # Behaviour
/// Repeats: place the trajectories at `w*(b)`; choose (the nominal goal WRT, or the selection
/// rule over every feasible trajectory); execute from home; update the belief with the reading.
/// Stops with success when, after a goal trajectory, the updated belief gives that execution's
/// result the goal with probability above `1 - delta` (the goal condition `G_delta`), with
/// `Knocked` on an unsensed contact, and with `GaveUp` after `max_attempts` executions.
///
/// # Errors
/// Errors of the world and of the models (shapes, non-finite readings). An impossible reading is
/// not an error: the episode ends with [`Ending::ImpossibleObservation`] and the belief as it was.
pub fn run_robust(
    models: &impl WrtModels,
    world: &mut impl TrueWorld,
    mut b: Belief,
    params: &ControllerParams,
    information: bool,
) -> Result<Episode> {
    let mut decisions = Vec::new();
    let delta = params.selection.delta;
    let roles = models.roles();
    let nominal = nominal_goal(models);
    for _ in 0..params.max_attempts {
        let Some(e) = b.most_likely_pose() else { break };
        let start = Instant::now();
        let feasible: Vec<usize> = (0..roles.len())
            .filter(|&i| models.feasible(i, &e))
            .collect();
        let placed: Vec<_> = feasible.iter().map(|&i| models.placed(i, &e)).collect();
        let mut info_gains = Vec::new();
        let (chosen, p_goal, fp, info_gain) = if information {
            let candidates: Vec<Candidate<'_>> = feasible
                .iter()
                .zip(&placed)
                .map(|(&i, p)| Candidate {
                    role: roles[i],
                    omega: p,
                    result: p,
                })
                .collect();
            let sel = select(
                &b,
                &candidates,
                models.sensor(),
                models.transition(),
                &params.selection,
            )?;
            info_gains = feasible
                .iter()
                .zip(&sel.scores)
                .filter_map(|(&i, s)| s.info_gain.map(|g| (i, g)))
                .collect();
            match sel.choice {
                Some(Choice::Goal(k) | Choice::Information(k)) => {
                    let s = sel.scores[k];
                    (k, s.goal_probability, s.failure_probability, s.info_gain)
                }
                None => {
                    let ending = if feasible.is_empty() {
                        Ending::Infeasible
                    } else {
                        Ending::GaveUp
                    };
                    return Ok(Episode {
                        decisions,
                        ending,
                        belief: b,
                    });
                }
            }
        } else {
            let Some(k) = nominal.and_then(|g| feasible.iter().position(|&i| i == g)) else {
                return Ok(Episode {
                    decisions,
                    ending: Ending::Infeasible,
                    belief: b,
                });
            };
            let p = &placed[k];
            (
                k,
                goal_probability(&b, p),
                super::failure_probability(&b, p),
                None,
            )
        };
        let decide_seconds = start.elapsed().as_secs_f64();
        let wrt = feasible[chosen];
        let executed = world.execute(wrt, &e)?;
        let p = &placed[chosen];
        let likelihood = GaussianLikelihood::new(p, models.sensor(), &executed.observation)?;
        let updated = b.update(models.transition(), &FailuresOf(p), &likelihood);
        let outcome = executed.outcome;
        decisions.push(Decision {
            wrt,
            role: roles[wrt],
            placed_at: e,
            goal_probability: p_goal,
            failure_probability: fp,
            info_gain,
            info_gains,
            decide_seconds,
            executed,
            entropy_after: b.entropy(),
            support_after: b.cells().len(),
        });
        match updated {
            Ok(_) => {}
            Err(err) if err.kind() == ErrorKind::ImpossibleObservation => {
                return Ok(Episode {
                    decisions,
                    ending: Ending::ImpossibleObservation,
                    belief: b,
                });
            }
            Err(err) => return Err(err),
        }
        if outcome == Outcome::Failed {
            return Ok(Episode {
                decisions,
                ending: Ending::Knocked,
                belief: b,
            });
        }
        if roles[wrt] == Role::Goal && delta.accepts(goal_probability(&b, p)) {
            let ending = match outcome {
                Outcome::Ended { goal: true } => Ending::Success,
                _ => Ending::WrongGrasp,
            };
            return Ok(Episode {
                decisions,
                ending,
                belief: b,
            });
        }
    }
    Ok(Episode {
        decisions,
        ending: Ending::GaveUp,
        belief: b,
    })
}
