//! The `wrt_selector` node: the executive. It runs the robust controller (Section 3.4) or the
//! controller with information gathering (Section 3.6) on the belief the `belief_estimator`
//! publishes, one trajectory at a time, over DDS.
//!
//! [`Selector`] is the logic, free of DDS: it takes decoded messages and returns the messages to
//! publish ([`Action`]), so it is unit-tested directly; [`node::run`] wires it to topics, the
//! `start_episode` service and the timeouts. The decisions themselves are the core's
//! [`Robust`] controller, the same code the experiment runs.
//!
//! An episode:
//! 1. starts (a goal of the `execute_grasp` action, a `start_episode` call, or the first belief
//!    with `autostart`) on the latest `/wrt/belief`;
//! 2. the controller chooses a WRT at `w*(b)`; the selector publishes an `ExecutionStatus` and a
//!    `TrajectoryCommand` (a fresh `command_id`, `estimated_pose = w*(b)`, the joint path);
//! 3. it waits for the `ContactObservation` answering that id (the arm's outcome) and then for
//!    the `Belief` whose `command_id` says it includes that observation;
//! 4. the controller's verdict on that belief ends the episode (goal condition) or goes back to
//!    2; so do the attempt budget and infeasibility.
//!
//! The controller decides from beliefs only. What the arm reports about the world itself ends
//! the episode outside it, as soon as the answer arrives: `OUTCOME_INFEASIBLE` (the command was
//! not run) and `OUTCOME_FAILED` (the arm's driver reports that the object was knocked: in
//! simulation the `sim_arm` knows it, on a real arm a collision the hand's sensors did not
//! register, such as a joint-torque spike). The controller's models cannot sense that contact,
//! and no decision after it means anything, so the selector ends the episode as `knocked`
//! without asking the controller, as the experiment's harness does.
//!
//! # Faults
//! - No contact observation or no updated belief within the node's timeouts: the episode is
//!   aborted (`ending = aborted`, the detail names what was missing and the command id).
//! - The `belief_estimator` restarted (or received a new prior) mid-episode: its belief no longer
//!   includes the episode's observations. The selector notices because a belief arrives whose
//!   `command_id` is neither the one the episode stands on nor the one it waits for, and aborts
//!   the episode with a detail saying so; a new episode can be started on the new belief. A
//!   restart the selector cannot see (the same prior, no command answered yet) is harmless: the
//!   belief is the same. If the restarted estimator missed the pending command, its answer is
//!   refused there and the selector's belief timeout aborts the episode.
//! - An `OUTCOME_INFEASIBLE` answer ends the episode as `infeasible`.
//!
//! # Canceling
//! [`Selector::cancel`] ends the episode as `canceled` before its next command: at once when it
//! waits for a belief (the arm stands still), or when the running command's answer arrives (or
//! its contact timeout expires). The end comes with [`Action::GoHome`] first, so the node sends
//! the arm home before it reports the end.

mod commands;
pub mod goal;
pub mod node;
mod session;

pub use commands::CommandWriter;
pub use node::{params_table, run};
pub use session::{Aborted, Timeouts};

use std::sync::Arc;

use wrt::belief::{Belief, Grid};
use wrt::policy::Role;
use wrt::policy::{Conclusion, ControllerParams, Ending, Mode, Next, Planned, Robust, WrtModels};
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::msg::{Belief as BeliefMsg, ContactObservation, ExecutionStatus, TrajectoryCommand};

use crate::convert::{grid_msg, header, pose2d};
use crate::topics::{BELIEF, CONTACT_OBSERVATION};
use crate::wire::{self, Limits, Rejected, refused};

/// The `ending` of an episode the selector stopped itself (a timeout, a lost belief).
pub const ABORTED: &str = "aborted";

/// The `ending` of an episode canceled by its action client.
pub const CANCELED: &str = "canceled";

/// What the node should publish, in order.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// On `/wrt/trajectory_command`.
    Command(TrajectoryCommand),
    /// On `/wrt/execution_status`.
    Status(ExecutionStatus),
    /// Send the arm home (the arm's `go_home` service): the episode was canceled.
    GoHome,
}

/// What the selector is waiting for, so the node can arm the matching timeout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Awaiting {
    /// No episode running.
    Nothing,
    /// The `ContactObservation` answering this command.
    Contact(u64),
    /// The `Belief` that includes the observation of this command.
    Belief(u64),
}

/// The selector's settings (from the node's parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct SelectorSettings {
    /// How the controller chooses: the nominal goal WRT (Section 3.4, `robust`), information
    /// gathering (Section 3.6, `robust-ig`), its goal-directed form (`goal-directed`) or the
    /// search (`lookahead`).
    pub mode: Mode,
    /// Delta, the failure penalty, goals-inform and the attempt budget.
    pub controller: ControllerParams,
    /// The frame of the commands' estimated poses (the belief grid's frame).
    pub frame_id: String,
}

/// The state of the running episode between messages.
#[derive(Debug, Clone, PartialEq)]
enum Phase {
    Idle,
    AwaitContact {
        id: u64,
    },
    AwaitBelief {
        id: u64,
    },
    /// Canceled while command `id` runs: the end waits for its answer.
    Canceling {
        id: u64,
    },
}

/// What the latest belief message said of itself, for the action's result.
#[derive(Debug, Clone, PartialEq)]
pub struct BeliefSummary {
    /// The last command whose observation it includes (0: a prior).
    pub command_id: u64,
    /// w*(b).
    pub most_likely_pose: wrt_msgs::geometry_msgs::Pose2D,
    /// H(b) (nats).
    pub entropy: f64,
    /// The probability of the goal condition, as the estimator computed it.
    pub goal_probability: f64,
    /// b(failed).
    pub failed_probability: f64,
}

impl BeliefSummary {
    fn of(msg: &BeliefMsg) -> BeliefSummary {
        BeliefSummary {
            command_id: msg.command_id,
            most_likely_pose: msg.most_likely_pose.clone(),
            entropy: msg.entropy,
            goal_probability: msg.goal_probability,
            failed_probability: msg.failed_probability,
        }
    }
}

/// The decision last sent, for the statuses that follow it.
#[derive(Debug, Clone, PartialEq)]
struct Sent {
    id: u64,
    wrt: usize,
    planned: Planned,
}

/// The executive's logic: the latest belief, the controller of the running episode and what it
/// waits for.
#[derive(Debug)]
pub struct Selector<'m, M: WrtModels + CommandWriter> {
    models: &'m M,
    grid: Arc<Grid>,
    prune_below: f64,
    settings: SelectorSettings,
    /// The settings of the running (or last) episode: [`Selector::settings`] with what its
    /// goal asked for.
    episode: SelectorSettings,
    controller: Option<Robust<'m, M>>,
    phase: Phase,
    latest: Option<(u64, Belief)>,
    latest_summary: Option<BeliefSummary>,
    /// The `command_id` of the belief the running episode stands on.
    standing_on: u64,
    sent: Option<Sent>,
    next_id: u64,
    last_status: Option<ExecutionStatus>,
    limits: Limits,
    session: session::Session,
}

impl<'m, M: WrtModels + CommandWriter> Selector<'m, M> {
    /// A selector on `models` tabulated over `grid` (beliefs on another grid are refused),
    /// pruning below `prune_below`, numbering its commands from `first_id` on (choose it so that
    /// a restarted selector does not reuse ids, e.g. from the clock).
    pub fn new(
        models: &'m M,
        grid: Arc<Grid>,
        prune_below: f64,
        settings: SelectorSettings,
        first_id: u64,
    ) -> Self {
        Selector {
            models,
            grid,
            prune_below,
            episode: settings.clone(),
            settings,
            controller: None,
            phase: Phase::Idle,
            latest: None,
            latest_summary: None,
            standing_on: 0,
            sent: None,
            next_id: first_id.max(1),
            last_status: None,
            limits: Limits::default(),
            session: session::Session::default(),
        }
    }

    /// The same selector accepting messages within `limits` (default: [`Limits::default`]).
    pub fn with_limits(mut self, limits: Limits) -> Self {
        self.limits = limits;
        self
    }

    /// Whether an episode is running.
    pub fn running(&self) -> bool {
        self.phase != Phase::Idle
    }

    /// Whether a belief was received (an episode can start).
    pub fn has_belief(&self) -> bool {
        self.latest.is_some()
    }

    /// What the running episode waits for.
    pub fn awaiting(&self) -> Awaiting {
        match self.phase {
            Phase::Idle => Awaiting::Nothing,
            Phase::AwaitContact { id } | Phase::Canceling { id } => Awaiting::Contact(id),
            Phase::AwaitBelief { id, .. } => Awaiting::Belief(id),
        }
    }

    /// The node's settings, which an episode's goal may override ([`goal::episode_settings`]).
    pub fn settings(&self) -> &SelectorSettings {
        &self.settings
    }

    /// What the latest belief said of itself; `None` before any.
    pub fn belief_summary(&self) -> Option<&BeliefSummary> {
        self.latest_summary.as_ref()
    }

    /// The last status published (the final one once an episode is over).
    pub fn last_status(&self) -> Option<&ExecutionStatus> {
        self.last_status.as_ref()
    }

    /// Starts an episode with the node's settings on the latest belief and makes its first
    /// decision.
    ///
    /// # Errors
    /// [`Rejected`] when an episode is running or no belief was received yet; nothing changes.
    pub fn start(&mut self, stamp: Time) -> Result<Vec<Action>, Rejected> {
        self.start_with(self.settings.clone(), stamp)
    }

    /// [`Selector::start`] with `settings` for this episode only (an action goal's; the frame
    /// stays the node's).
    ///
    /// # Errors
    /// As [`Selector::start`].
    pub fn start_with(
        &mut self,
        settings: SelectorSettings,
        stamp: Time,
    ) -> Result<Vec<Action>, Rejected> {
        if self.running() {
            let id = self.sent.as_ref().map_or(0, |s| s.id);
            return Err(Rejected(format!(
                "an episode is running (waiting on command {id}); not started"
            )));
        }
        let Some((standing_on, b)) = self.latest.clone() else {
            return Err(Rejected(
                "no belief received on /wrt/belief yet; not started".into(),
            ));
        };
        self.episode = SelectorSettings {
            frame_id: self.settings.frame_id.clone(),
            ..settings
        };
        self.controller = Some(Robust::with_mode(
            self.models,
            self.episode.controller,
            self.episode.mode,
        ));
        self.standing_on = standing_on;
        self.sent = None;
        self.session.started_once = true;
        Ok(self.decide(&b, stamp))
    }

    /// Takes a belief: remembers it and, when it is the one the episode waits for, lets the
    /// controller judge it and decide again. With [`Selector::with_autostart`], the first
    /// belief also starts the first episode.
    ///
    /// # Errors
    /// [`Rejected`] for a message [`wire::check_belief`] refuses (a frame id over the limit,
    /// more cells than the grid, mismatched lengths, a NaN summary), a belief on another grid
    /// (names the field), with NaN, negative or unsorted masses, or cells outside the grid; the
    /// latest belief and the episode stay as they were. A running
    /// episode is aborted by a belief that lost its observations (see the module's Faults).
    pub fn on_belief(&mut self, msg: &BeliefMsg, stamp: Time) -> Result<Vec<Action>, Rejected> {
        let b = self.belief_of(msg)?;
        let id = msg.command_id;
        self.latest = Some((id, b.clone()));
        self.latest_summary = Some(BeliefSummary::of(msg));
        match self.phase {
            // Cannot fail: no episode runs and a belief was just taken.
            Phase::Idle if self.autostarts() => self.start(stamp),
            Phase::Idle => Ok(vec![]),
            Phase::AwaitBelief { id: want } if id == want => {
                self.standing_on = id;
                Ok(self.judge(&b, stamp))
            }
            Phase::AwaitContact { id: want } | Phase::AwaitBelief { id: want }
                if id != self.standing_on && id != want =>
            {
                Ok(self.end(
                    ABORTED,
                    false,
                    format!(
                        "the belief_estimator's belief now includes command {id}, not {} \
                         (the episode's) nor {want} (awaited): it restarted or got a new prior; \
                         episode aborted",
                        self.standing_on
                    ),
                    stamp,
                ))
            }
            _ => Ok(vec![]),
        }
    }

    /// Takes the arm's answer to a command.
    ///
    /// # Errors
    /// [`Rejected`] for a message [`wire::check_contact`] refuses (sizes, a name twice,
    /// mismatched lengths, a NaN, an outcome out of range; the estimator refuses the same, so
    /// the two agree on what was observed), or an answer to a command this episode is not
    /// waiting for; nothing changes.
    pub fn on_contact(
        &mut self,
        msg: &ContactObservation,
        stamp: Time,
    ) -> Result<Vec<Action>, Rejected> {
        let id = msg.command_id;
        let reject = crate::wire::command_rejecter(CONTACT_OBSERVATION, id, "ignored");
        wire::check_contact(msg, &self.limits).map_err(|e| reject(e.to_string()))?;
        let (Phase::AwaitContact { id: want } | Phase::Canceling { id: want }) = self.phase else {
            return Err(reject("not waiting for a contact observation".into()));
        };
        if id != want {
            return Err(reject(format!("waiting for command {want}")));
        }
        if matches!(self.phase, Phase::Canceling { .. }) {
            return Ok(self.end_canceled(format!("canceled while command {id} ran"), stamp));
        }
        match msg.outcome {
            ContactObservation::OUTCOME_INFEASIBLE => {
                return Ok(self.end(
                    Ending::Infeasible.name(),
                    false,
                    format!("the arm found command {id} infeasible and did not run it"),
                    stamp,
                ));
            }
            ContactObservation::OUTCOME_FAILED => {
                return Ok(self.end(
                    Ending::Knocked.name(),
                    false,
                    format!(
                        "the arm reports that command {id} made an unsensed contact: the \
                         object was knocked"
                    ),
                    stamp,
                ));
            }
            ContactObservation::OUTCOME_CONTACT | ContactObservation::OUTCOME_COMPLETED => {}
            other => unreachable!("wire::check_contact refused outcome {other}"),
        }
        self.phase = Phase::AwaitBelief { id };
        // The estimator's update may have overtaken the arm's answer.
        match self.latest.clone() {
            Some((bid, b)) if bid == id => {
                self.standing_on = id;
                Ok(self.judge(&b, stamp))
            }
            _ => Ok(vec![]),
        }
    }

    /// Stops the running episode as aborted because of `why` (a timeout, a shutdown); one being
    /// canceled ends as canceled. Nothing without a running episode.
    pub fn abort(&mut self, why: &str, stamp: Time) -> Vec<Action> {
        match self.phase {
            Phase::Idle => vec![],
            Phase::Canceling { id } => {
                self.end_canceled(format!("canceled while command {id} ran ({why})"), stamp)
            }
            _ => self.end(ABORTED, false, format!("{why}; episode aborted"), stamp),
        }
    }

    /// Cancels the running episode: no further command is sent. It ends as [`CANCELED`], with
    /// [`Action::GoHome`] first, at once when no command runs; otherwise when the running
    /// command's answer arrives (or its contact timeout expires), since the arm cannot be sent
    /// home mid-motion. Nothing without a running episode, or when one is being canceled.
    pub fn cancel(&mut self, stamp: Time) -> Vec<Action> {
        match self.phase {
            Phase::Idle | Phase::Canceling { .. } => vec![],
            Phase::AwaitContact { id } => {
                self.phase = Phase::Canceling { id };
                vec![]
            }
            Phase::AwaitBelief { id } => {
                self.end_canceled(format!("canceled after command {id}"), stamp)
            }
        }
    }

    /// Whether the running episode is being canceled (its end waits for the running command).
    pub fn canceling(&self) -> bool {
        matches!(self.phase, Phase::Canceling { .. })
    }

    fn end_canceled(&mut self, detail: String, stamp: Time) -> Vec<Action> {
        let mut actions = vec![Action::GoHome];
        actions.extend(self.end(
            CANCELED,
            false,
            format!("{detail}; no further command, the arm is sent home"),
            stamp,
        ));
        actions
    }

    /// The core belief a message describes, on the models' grid.
    fn belief_of(&self, msg: &BeliefMsg) -> Result<Belief, Rejected> {
        let reject = |why: String| {
            Rejected(refused(
                BELIEF,
                &format!("command {}", msg.command_id),
                format!("{why}; ignored"),
            ))
        };
        wire::check_belief(msg, self.grid.len(), &self.limits)
            .map_err(|e| reject(e.to_string()))?;
        let want = grid_msg(&self.grid);
        let g = &msg.grid;
        let counts = [
            ("grid.x_count", g.x_count, want.x_count),
            ("grid.y_count", g.y_count, want.y_count),
            ("grid.theta_count", g.theta_count, want.theta_count),
        ];
        for (field, got, w) in counts {
            if got != w {
                return Err(reject(format!(
                    "{field} is {got}, the models' grid has {w}"
                )));
            }
        }
        let reals = [
            ("grid.origin.x", g.origin.x, want.origin.x),
            ("grid.origin.y", g.origin.y, want.origin.y),
            ("grid.origin.theta", g.origin.theta, want.origin.theta),
            ("grid.x_step", g.x_step, want.x_step),
            ("grid.y_step", g.y_step, want.y_step),
            ("grid.theta_step", g.theta_step, want.theta_step),
        ];
        for (field, got, w) in reals {
            if (got - w).abs().partial_cmp(&1e-9) != Some(std::cmp::Ordering::Less) {
                return Err(reject(format!(
                    "{field} is {got}, the models' grid has {w}"
                )));
            }
        }
        Belief::from_masses(
            self.grid.clone(),
            msg.cell_indices.clone(),
            msg.probabilities.clone(),
            msg.failed_probability,
            self.prune_below,
        )
        .map_err(|e| {
            reject(format!(
                "cell_indices / probabilities / failed_probability: {e}"
            ))
        })
    }

    /// The controller's verdict on the updated belief, then the next decision if any.
    fn judge(&mut self, b: &Belief, stamp: Time) -> Vec<Action> {
        let Some(ctl) = self.controller.as_mut() else {
            return vec![];
        };
        let id = self.sent.as_ref().map_or(0, |s| s.id);
        match ctl.observed(b) {
            Ok(Conclusion::Continue) => self.decide(b, stamp),
            Ok(Conclusion::GoalReached) => {
                let p = self.sent.as_ref().map_or(0.0, |s| {
                    wrt::policy::goal_probability(
                        b,
                        &self.models.placed(s.wrt, &s.planned.placed_at),
                    )
                });
                self.end(
                    Ending::Success.name(),
                    true,
                    format!(
                        "goal condition holds after command {id}: P(G) = {p:.4} > 1 - delta = {:.4}",
                        1.0 - self.episode.controller.selection.delta.get()
                    ),
                    stamp,
                )
            }
            Err(e) => self.end(ABORTED, false, format!("controller: {e}"), stamp),
        }
    }

    /// The controller's next decision on `b`, as a status and a command, or the end.
    fn decide(&mut self, b: &Belief, stamp: Time) -> Vec<Action> {
        let Some(ctl) = self.controller.as_mut() else {
            return vec![];
        };
        let planned = match ctl.next(b) {
            Ok(Next::Execute(p)) => p,
            Ok(Next::Done(ending)) => {
                let why = match (ending, b.most_likely_pose()) {
                    (_, None) => "all the belief's mass is on the knocked state".to_owned(),
                    (Ending::Infeasible, Some(e)) => format!(
                        "no usable trajectory is feasible at w* = ({:.4}, {:.4}, {:.4})",
                        e.x, e.y, e.theta
                    ),
                    _ if ctl.attempts() >= self.episode.controller.max_attempts => format!(
                        "{} attempts made, the goal condition does not hold",
                        ctl.attempts()
                    ),
                    _ => "the selection rule chose nothing".to_owned(),
                };
                return self.end(ending.name(), false, why, stamp);
            }
            Err(e) => return self.end(ABORTED, false, format!("controller: {e}"), stamp),
        };
        let wrt = planned.wrt;
        let e = planned.placed_at;
        let trajectory = match self.models.joint_path(wrt, &e) {
            Ok(t) => t,
            Err(why) => return self.end(Ending::Infeasible.name(), false, why, stamp),
        };
        let id = self.next_id;
        self.next_id += 1;
        let header = header(stamp, &self.settings.frame_id);
        let name = self.models.wrt_name(wrt).to_owned();
        let command = TrajectoryCommand {
            header: header.clone(),
            command_id: id,
            wrt_name: name.clone(),
            estimated_pose: pose2d(&e),
            trajectory,
            guarded: true,
            close_hand: self.models.close_hand(wrt),
        };
        let detail = match planned.chosen_for {
            Role::Goal => format!(
                "goal: P(G) = {:.4} at w* = ({:.4}, {:.4}, {:.4})",
                planned.goal_probability, e.x, e.y, e.theta
            ),
            Role::Information => format!(
                "information: {} = {:.4} nats, FP = {:.4}, at w* = ({:.4}, {:.4}, {:.4})",
                match self.episode.mode {
                    Mode::GoalDirected => "GIG",
                    _ => "IG",
                },
                planned.info_gain.unwrap_or(0.0),
                planned.failure_probability,
                e.x,
                e.y,
                e.theta
            ),
        };
        let status = ExecutionStatus {
            header,
            mode: mode(&planned),
            wrt_name: name,
            command_id: id,
            information_gain: planned.info_gain.unwrap_or(0.0),
            failure_probability: planned.failure_probability,
            attempt: u32::try_from(ctl.attempts()).unwrap_or(u32::MAX),
            done: false,
            success: false,
            ending: String::new(),
            detail,
        };
        self.sent = Some(Sent { id, wrt, planned });
        self.phase = Phase::AwaitContact { id };
        self.last_status = Some(status.clone());
        vec![Action::Status(status), Action::Command(command)]
    }

    /// The final status of the episode.
    fn end(&mut self, ending: &str, success: bool, detail: String, stamp: Time) -> Vec<Action> {
        let attempts = self.controller.as_ref().map_or(0, |c| c.attempts());
        let (mode, wrt_name, command_id, ig, fp) = match &self.sent {
            Some(s) => (
                mode(&s.planned),
                self.models.wrt_name(s.wrt).to_owned(),
                s.id,
                s.planned.info_gain.unwrap_or(0.0),
                s.planned.failure_probability,
            ),
            None => (ExecutionStatus::MODE_GOAL, String::new(), 0, 0.0, 0.0),
        };
        let status = ExecutionStatus {
            header: header(stamp, &self.settings.frame_id),
            mode,
            wrt_name,
            command_id,
            information_gain: ig,
            failure_probability: fp,
            attempt: u32::try_from(attempts).unwrap_or(u32::MAX),
            done: true,
            success,
            ending: ending.to_owned(),
            detail,
        };
        self.phase = Phase::Idle;
        self.controller = None;
        self.last_status = Some(status.clone());
        vec![Action::Status(status)]
    }
}

/// The status's mode: why the decision was made (a goal trajectory chosen for what its contacts
/// tell is an information action).
fn mode(planned: &Planned) -> u8 {
    match planned.chosen_for {
        Role::Goal => ExecutionStatus::MODE_GOAL,
        Role::Information => ExecutionStatus::MODE_INFORMATION,
    }
}

#[cfg(test)]
mod tests;
