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
    Belief, GaussianLikelihood, Observation, ObservationFn, SensorModel, Transition, UpdateReport,
};
use crate::world::Pose2;
use crate::{Error, ErrorKind, Result};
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

    /// Runs a guarded script (controller 3) from the pre-grasp pose of goal WRT `goal` placed
    /// at `e`, scored by that WRT's goal predicate; see [`super::script`].
    ///
    /// # Errors
    /// By default [`ErrorKind::InvalidConfig`]: the world cannot run scripts. Implementations:
    /// whatever stops the world from executing.
    fn execute_script(
        &mut self,
        script: &super::script::GuardedScript,
        goal: usize,
        e: &Pose2,
    ) -> Result<super::script::ScriptRun> {
        let _ = (script, goal, e);
        Err(crate::Error::invalid_config(
            "controllers",
            "this world cannot run a guarded script",
        ))
    }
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
    /// The attempt budget ran out, nothing could be chosen, or a guarded script met a touch
    /// where it expected none.
    GaveUp,
    /// A reading had zero likelihood under the belief (the model did not cover what happened).
    ImpossibleObservation,
}

impl Ending {
    /// The name used in CSV files and statuses (`success`, `gave-up`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Ending::Success => "success",
            Ending::WrongGrasp => "wrong-grasp",
            Ending::Knocked => "knocked",
            Ending::Infeasible => "infeasible",
            Ending::GaveUp => "gave-up",
            Ending::ImpossibleObservation => "impossible-observation",
        }
    }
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

/// A decision of the robust controller, before it is executed: what to run, where, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// Index of the trajectory to execute.
    pub wrt: usize,
    /// Whether it was chosen to reach the goal or to gain information.
    pub role: Role,
    /// The estimate `w*(b)` it is placed at.
    pub placed_at: Pose2,
    /// Its goal probability under the belief it was chosen on.
    pub goal_probability: f64,
    /// Its failure probability under that belief.
    pub failure_probability: f64,
    /// Its information gain, nats, when the rule computed it.
    pub info_gain: Option<f64>,
    /// The information gain of every trajectory the rule scored, by trajectory index.
    pub info_gains: Vec<(usize, f64)>,
    /// Wall time of the decision (selection, not execution), seconds.
    pub decide_seconds: f64,
}

/// What the robust controller wants next.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// Execute this trajectory, then report with [`Robust::observed`].
    Execute(Planned),
    /// The episode is over before executing anything more: [`Ending::Infeasible`] or
    /// [`Ending::GaveUp`].
    Done(Ending),
}

/// What the robust controller concludes from the belief after an execution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Not done: ask [`Robust::next`] again.
    Continue,
    /// The execution knocked the object (an unsensed contact): the episode is over.
    Knocked,
    /// A goal trajectory ran and the updated belief satisfies the goal condition `G_delta` for
    /// its result: the episode is over, believed a success.
    GoalReached,
}

/// The robust controller (Section 3.4) or, with information gathering, the controller of
/// Section 3.6, one step at a time, so that a simulated loop ([`run_robust`]) and a ROS node,
/// where the world and the belief update live in other processes, share one implementation.
///
/// # Behaviour
/// [`Robust::next`] takes the current belief and chooses (the nominal goal WRT, or the selection
/// rule over every feasible trajectory, all placed at `w*(b)`); whoever owns the world executes
/// it and updates the belief (for example with [`Robust::update`]); [`Robust::observed`] then
/// takes the updated belief and says whether the episode is over. After `max_attempts`
/// executions, [`Robust::next`] gives up.
pub struct Robust<'m, M: WrtModels> {
    models: &'m M,
    params: ControllerParams,
    information: bool,
    attempts: usize,
    pending: Option<Pending<'m, M>>,
}

/// The decision awaiting its outcome, with its tables placed at the estimate.
struct Pending<'m, M: WrtModels + 'm> {
    wrt: usize,
    placed: M::Placed<'m>,
}

impl<'m, M: WrtModels> std::fmt::Debug for Robust<'m, M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Robust")
            .field("params", &self.params)
            .field("information", &self.information)
            .field("attempts", &self.attempts)
            .field("pending", &self.pending.as_ref().map(|p| p.wrt))
            .finish_non_exhaustive()
    }
}

impl<'m, M: WrtModels> Robust<'m, M> {
    /// A controller on `models`: robust execution of the nominal goal WRT (`information =
    /// false`) or with information gathering (`information = true`).
    pub fn new(models: &'m M, params: ControllerParams, information: bool) -> Self {
        Robust {
            models,
            params,
            information,
            attempts: 0,
            pending: None,
        }
    }

    /// Trajectories chosen so far (each counts as an attempt once chosen).
    pub fn attempts(&self) -> usize {
        self.attempts
    }

    /// The trajectory chosen by the last [`Robust::next`] and not yet reported.
    pub fn pending(&self) -> Option<usize> {
        self.pending.as_ref().map(|p| p.wrt)
    }

    /// The next decision on belief `b`.
    ///
    /// # Behaviour
    /// [`Step::Done`] with [`Ending::GaveUp`] once `max_attempts` trajectories were chosen, when
    /// all the mass is on the knocked state, or when the rule chooses nothing among feasible
    /// trajectories; with [`Ending::Infeasible`] when no usable trajectory is feasible at `w*(b)`.
    /// A decision replaces one still pending.
    ///
    /// # Errors
    /// The selection rule's errors (a bad failure penalty, shapes).
    pub fn next(&mut self, b: &Belief) -> Result<Step> {
        self.pending = None;
        if self.attempts >= self.params.max_attempts {
            return Ok(Step::Done(Ending::GaveUp));
        }
        let Some(e) = b.most_likely_pose() else {
            return Ok(Step::Done(Ending::GaveUp));
        };
        let models = self.models;
        let roles = models.roles();
        let start = Instant::now();
        let feasible: Vec<usize> = (0..roles.len())
            .filter(|&i| models.feasible(i, &e))
            .collect();
        let mut placed: Vec<_> = feasible.iter().map(|&i| models.placed(i, &e)).collect();
        let mut info_gains = Vec::new();
        let (chosen, p_goal, fp, info_gain) = if self.information {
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
                b,
                &candidates,
                models.sensor(),
                models.transition(),
                &self.params.selection,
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
                None if feasible.is_empty() => return Ok(Step::Done(Ending::Infeasible)),
                None => return Ok(Step::Done(Ending::GaveUp)),
            }
        } else {
            let nominal = nominal_goal(models);
            let Some(k) = nominal.and_then(|g| feasible.iter().position(|&i| i == g)) else {
                return Ok(Step::Done(Ending::Infeasible));
            };
            let p = &placed[k];
            (
                k,
                goal_probability(b, p),
                super::failure_probability(b, p),
                None,
            )
        };
        let decide_seconds = start.elapsed().as_secs_f64();
        let wrt = feasible[chosen];
        self.attempts += 1;
        self.pending = Some(Pending {
            wrt,
            placed: placed.swap_remove(chosen),
        });
        Ok(Step::Execute(Planned {
            wrt,
            role: roles[wrt],
            placed_at: e,
            goal_probability: p_goal,
            failure_probability: fp,
            info_gain,
            info_gains,
            decide_seconds,
        }))
    }

    /// Takes `step`, a decision [`Robust::next`] made on a belief equal to this controller's
    /// (for the same models and parameters, before any attempt), as its own: the experiment's
    /// trials of one level all open on the same prior, and the opening decision, the costliest
    /// (the prior is the widest belief), is made once for all of them.
    ///
    /// # Behaviour
    /// As if [`Robust::next`] had returned `step`: an [`Step::Execute`] becomes the pending
    /// decision and counts as an attempt.
    pub fn adopt(&mut self, step: &Step) {
        self.pending = None;
        if let Step::Execute(p) = step {
            self.attempts += 1;
            self.pending = Some(Pending {
                wrt: p.wrt,
                placed: self.models.placed(p.wrt, &p.placed_at),
            });
        }
    }

    /// `b <- UB(b, tau(e), o)`: updates `b` with the reading of the pending decision.
    ///
    /// # Errors
    /// [`ErrorKind::OutOfOrder`] without a pending decision;
    /// the update's errors, among them
    /// [`ErrorKind::ImpossibleObservation`] (the belief
    /// is then unchanged).
    pub fn update(&self, b: &mut Belief, observation: &Observation) -> Result<UpdateReport> {
        let p = self.pending_placed("update")?;
        let likelihood = GaussianLikelihood::new(p, self.models.sensor(), observation)?;
        b.update(self.models.transition(), &FailuresOf(p), &likelihood)
    }

    /// Ends the pending decision: `knocked` says whether the execution reported an unsensed
    /// contact, `b` is the belief updated with its reading.
    ///
    /// # Errors
    /// [`ErrorKind::OutOfOrder`] without a pending decision.
    pub fn observed(&mut self, b: &Belief, knocked: bool) -> Result<Verdict> {
        let p = self.pending_placed("observed")?;
        let wrt = self.pending.as_ref().map_or(0, |p| p.wrt);
        let verdict = if knocked {
            Verdict::Knocked
        } else if self.models.roles()[wrt] == Role::Goal
            && self.params.selection.delta.accepts(goal_probability(b, p))
        {
            Verdict::GoalReached
        } else {
            Verdict::Continue
        };
        self.pending = None;
        Ok(verdict)
    }

    fn pending_placed(&self, call: &str) -> Result<&M::Placed<'m>> {
        self.pending.as_ref().map(|p| &p.placed).ok_or_else(|| {
            Error::out_of_order(format!(
                "Robust::{call} without a pending decision (call Robust::next first)"
            ))
        })
    }
}

/// Robust execution (Section 3.4, `information = false`) or robust execution with information
/// gathering (Section 3.6, `information = true`), from belief `b`: [`Robust`] run against `world`.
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
    b: Belief,
    params: &ControllerParams,
    information: bool,
) -> Result<Episode> {
    run_robust_from(models, world, b, params, information, None)
}

/// [`run_robust`], opening with `opening` when given: the first decision, made already by
/// [`Robust::next`] on a belief equal to `b` ([`Robust::adopt`]).
///
/// # Errors
/// As [`run_robust`].
pub fn run_robust_from(
    models: &impl WrtModels,
    world: &mut impl TrueWorld,
    mut b: Belief,
    params: &ControllerParams,
    information: bool,
    opening: Option<&Step>,
) -> Result<Episode> {
    let mut decisions = Vec::new();
    let mut controller = Robust::new(models, *params, information);
    let mut opening = opening;
    let ending = loop {
        let step = match opening.take() {
            Some(step) => {
                controller.adopt(step);
                step.clone()
            }
            None => controller.next(&b)?,
        };
        let planned = match step {
            Step::Execute(p) => p,
            Step::Done(ending) => break ending,
        };
        let executed = world.execute(planned.wrt, &planned.placed_at)?;
        let updated = controller.update(&mut b, &executed.observation);
        let outcome = executed.outcome;
        decisions.push(Decision {
            wrt: planned.wrt,
            role: planned.role,
            placed_at: planned.placed_at,
            goal_probability: planned.goal_probability,
            failure_probability: planned.failure_probability,
            info_gain: planned.info_gain,
            info_gains: planned.info_gains,
            decide_seconds: planned.decide_seconds,
            executed,
            entropy_after: b.entropy(),
            support_after: b.cells().len(),
        });
        match updated {
            Ok(_) => {}
            Err(err) if err.kind() == ErrorKind::ImpossibleObservation => {
                break Ending::ImpossibleObservation;
            }
            Err(err) => return Err(err),
        }
        match controller.observed(&b, outcome == Outcome::Failed)? {
            Verdict::Continue => {}
            Verdict::Knocked => break Ending::Knocked,
            Verdict::GoalReached => {
                break match outcome {
                    Outcome::Ended { goal: true } => Ending::Success,
                    _ => Ending::WrongGrasp,
                };
            }
        }
    };
    Ok(Episode {
        decisions,
        ending,
        belief: b,
    })
}
