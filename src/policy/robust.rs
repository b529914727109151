//! Robust execution of a WRT (Section 3.4) and robust execution with information gathering
//! (Section 3.6): [`Robust`] one decision at a time, [`run_robust`] against a [`TrueWorld`].

use super::controllers::nominal_goal;
use super::{
    Candidate, Choice, ControllerParams, Decision, Ending, Episode, InformationTerm,
    LookaheadParams, Outcome, Planned, Role, TrueWorld, WrtModels, failure_probability,
    goal_probability, lookahead, observe_placed, select_with, uncovered_probability,
};
use crate::belief::{Belief, Observation, ObservationFn, UpdateReport};
use crate::world::Pose2;
use crate::{Error, ErrorKind, Result};
use std::time::Instant;

/// How [`Robust`] chooses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// The nominal goal WRT, repeated at `w*(b)` (Section 3.4).
    Nominal,
    /// The selection rule of Section 3.6: a goal WRT in its pre-image, else the best
    /// `IG - c FP`.
    Information,
    /// The first action of a receding-horizon search ([`lookahead`]).
    Lookahead(LookaheadParams),
    /// The selection rule of Section 3.6 with the goal-directed information gain as its
    /// information term ([`InformationTerm::GoalDirected`]).
    GoalDirected,
}

/// What the robust controller wants next.
#[derive(Debug, Clone, PartialEq)]
pub enum Next {
    /// Execute this trajectory, then report with [`Robust::observed`].
    Execute(Planned),
    /// The episode is over before executing anything more: [`Ending::Infeasible`] or
    /// [`Ending::GaveUp`].
    Done(Ending),
}

/// What the robust controller concludes from the belief after an execution.
///
/// It sees only the belief (updated with the reading): whether the object was knocked, the true
/// world's business, is not among its conclusions. The loop that runs it against a true world
/// ([`run_robust`], a node's driver) ends a knocked trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Conclusion {
    /// Not done: ask [`Robust::next`] again.
    Continue,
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
/// executions, [`Robust::next`] gives up. With information gathering, a trajectory that already
/// ran at the same placement is not chosen again for its information ([`Candidate::repeat`]).
pub struct Robust<'m, M: WrtModels> {
    models: &'m M,
    params: ControllerParams,
    mode: Mode,
    attempts: usize,
    /// Every (trajectory, placement) chosen so far, in order.
    ran: Vec<(usize, Pose2)>,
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
            .field("mode", &self.mode)
            .field("attempts", &self.attempts)
            .field("pending", &self.pending.as_ref().map(|p| p.wrt))
            .finish_non_exhaustive()
    }
}

impl<'m, M: WrtModels> Robust<'m, M> {
    /// A controller on `models`: robust execution of the nominal goal WRT (`information =
    /// false`) or with information gathering (`information = true`).
    pub fn new(models: &'m M, params: ControllerParams, information: bool) -> Self {
        let mode = if information {
            Mode::Information
        } else {
            Mode::Nominal
        };
        Robust::with_mode(models, params, mode)
    }

    /// A controller on `models` choosing as `mode` says.
    pub fn with_mode(models: &'m M, params: ControllerParams, mode: Mode) -> Self {
        Robust {
            models,
            params,
            mode,
            attempts: 0,
            ran: Vec::new(),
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
    /// [`Next::Done`] with [`Ending::GaveUp`] once `max_attempts` trajectories were chosen, when
    /// all the mass is on the knocked state, or when the rule chooses nothing among feasible
    /// trajectories; with [`Ending::Infeasible`] when no usable trajectory is feasible at `w*(b)`.
    /// A decision replaces one still pending.
    ///
    /// # Errors
    /// The selection rule's errors (a bad failure penalty, shapes).
    pub fn next(&mut self, b: &Belief) -> Result<Next> {
        self.pending = None;
        if self.attempts >= self.params.max_attempts {
            return Ok(Next::Done(Ending::GaveUp));
        }
        let Some(e) = b.most_likely_pose() else {
            return Ok(Next::Done(Ending::GaveUp));
        };
        let models = self.models;
        let roles = models.roles();
        let start = Instant::now();
        let mut info_gains = Vec::new();
        // Each mode checks feasibility (an inverse-kinematics run of the path for the arm) and
        // places only what it weighs: the search does both itself, the nominal mode needs one.
        let (wrt, placed, chosen_for, p_goal, fp, info_gain) = match self.mode {
            Mode::Lookahead(la) => {
                let sel = &self.params.selection;
                let found = lookahead(models, b, sel.delta, sel.failure_penalty, la, &self.ran)?;
                let Some(plan) = found else {
                    let any = (0..roles.len()).any(|i| models.feasible(i, &e));
                    return Ok(Next::Done(if any {
                        Ending::GaveUp
                    } else {
                        Ending::Infeasible
                    }));
                };
                let p = models.placed(plan.wrt, &e);
                p.prepare(b.cells());
                // The search weighs goal and information alike: a trajectory runs for its own
                // role.
                let (p_goal, fp) = (goal_probability(b, &p), failure_probability(b, &p));
                (plan.wrt, p, roles[plan.wrt], p_goal, fp, None)
            }
            Mode::Information | Mode::GoalDirected => {
                let feasible: Vec<usize> = (0..roles.len())
                    .filter(|&i| models.feasible(i, &e))
                    .collect();
                let mut placed: Vec<_> = feasible.iter().map(|&i| models.placed(i, &e)).collect();
                let repeats_known = models.transition().is_identity();
                let candidates: Vec<Candidate<'_>> = feasible
                    .iter()
                    .zip(&placed)
                    .map(|(&i, p)| Candidate {
                        role: roles[i],
                        omega: p,
                        result: p,
                        repeat: repeats_known && self.ran.contains(&(i, e)),
                    })
                    .collect();
                let term = match self.mode {
                    Mode::GoalDirected => InformationTerm::GoalDirected,
                    _ => InformationTerm::InfoGain,
                };
                let sel = select_with(
                    b,
                    &candidates,
                    models.sensor(),
                    models.transition(),
                    &self.params.selection,
                    term,
                )?;
                info_gains = feasible
                    .iter()
                    .zip(&sel.scores)
                    .filter_map(|(&i, s)| s.info_gain.map(|g| (i, g)))
                    .collect();
                let (k, reason) = match sel.choice {
                    Some(Choice::Goal(k)) => (k, Role::Goal),
                    Some(Choice::Information(k)) => (k, Role::Information),
                    None if feasible.is_empty() => return Ok(Next::Done(Ending::Infeasible)),
                    None => return Ok(Next::Done(Ending::GaveUp)),
                };
                let s = sel.scores[k];
                (
                    feasible[k],
                    placed.swap_remove(k),
                    reason,
                    s.goal_probability,
                    s.failure_probability,
                    s.info_gain,
                )
            }
            Mode::Nominal => {
                let nominal = nominal_goal(models).filter(|&g| models.feasible(g, &e));
                let Some(g) = nominal else {
                    return Ok(Next::Done(Ending::Infeasible));
                };
                let p = models.placed(g, &e);
                p.prepare(b.cells());
                let (p_goal, fp) = (goal_probability(b, &p), failure_probability(b, &p));
                (g, p, Role::Goal, p_goal, fp, None)
            }
        };
        let decide_seconds = start.elapsed().as_secs_f64();
        let uncovered = uncovered_probability(b, &placed);
        self.attempts += 1;
        self.ran.push((wrt, e));
        self.pending = Some(Pending { wrt, placed });
        Ok(Next::Execute(Planned {
            wrt,
            chosen_for,
            placed_at: e,
            goal_probability: p_goal,
            failure_probability: fp,
            uncovered_probability: uncovered,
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
    /// As if [`Robust::next`] had returned `step`: an [`Next::Execute`] becomes the pending
    /// decision and counts as an attempt.
    pub fn adopt(&mut self, step: &Next) {
        self.pending = None;
        if let Next::Execute(p) = step {
            self.attempts += 1;
            self.ran.push((p.wrt, p.placed_at));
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
        observe_placed(self.models, p, observation, b)
    }

    /// Ends the pending decision: `b` is the belief updated with its reading. The verdict reads
    /// the belief only, never what really happened.
    ///
    /// # Errors
    /// [`ErrorKind::OutOfOrder`] without a pending decision.
    pub fn observed(&mut self, b: &Belief) -> Result<Conclusion> {
        let p = self.pending_placed("observed")?;
        let wrt = self.pending.as_ref().map_or(0, |p| p.wrt);
        let verdict = if self.models.roles()[wrt] == Role::Goal
            && self.params.selection.delta.accepts(goal_probability(b, p))
        {
            Conclusion::GoalReached
        } else {
            Conclusion::Continue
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
/// The controller ([`Robust`]) repeats: place the trajectories at `w*(b)`; choose (the nominal
/// goal WRT, or the selection rule over every feasible trajectory); have it executed from home;
/// update the belief with the reading; conclude from the belief. It stops when, after a goal
/// trajectory, the updated belief gives that execution's result the goal with probability above
/// `1 - delta` (the goal condition `G_delta`: success if the grasp really holds, else
/// `WrongGrasp`), and with `GaveUp` after `max_attempts` executions.
///
/// This loop is the trial's harness around the controller: it alone looks at what really
/// happened ([`Executed::outcome`](super::Executed::outcome)). After an unsensed contact it ends
/// the trial as [`Ending::Knocked`], whatever the belief made of the reading (an impossible
/// one included): the knock is the cause.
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
    let mode = if information {
        Mode::Information
    } else {
        Mode::Nominal
    };
    run_robust_from(models, world, b, params, mode, None)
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
    mode: Mode,
    opening: Option<&Next>,
) -> Result<Episode> {
    let mut decisions = Vec::new();
    let mut controller = Robust::with_mode(models, *params, mode);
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
            Next::Execute(p) => p,
            Next::Done(ending) => break ending,
        };
        let executed = world.execute(planned.wrt, &planned.placed_at)?;
        let updated = controller.update(&mut b, &executed.observation);
        let outcome = executed.outcome;
        decisions.push(Decision {
            planned,
            executed,
            entropy_after: b.entropy(),
            support_after: b.cells().len(),
        });
        // The harness's check, before the controller's: a knocked object ends the trial.
        if outcome == Outcome::Failed {
            break Ending::Knocked;
        }
        match updated {
            Ok(_) => {}
            Err(err) if err.kind() == ErrorKind::ImpossibleObservation => {
                break Ending::ImpossibleObservation;
            }
            Err(err) => return Err(err),
        }
        match controller.observed(&b)? {
            Conclusion::Continue => {}
            Conclusion::GoalReached => {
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
