//! The `belief_estimator` node: the belief over object poses, kept from the vision estimate and
//! every contact the arm reports.
//!
//! [`Estimator`] is the logic, free of DDS: it takes decoded messages and returns the messages to
//! publish, so it is unit-tested directly; [`node::run`] wires it to topics.
//!
//! - `/wrt/initial_estimate` (`geometry_msgs/PoseWithCovarianceStamped`, transient local: the
//!   latest estimate, even one published before the node started): a new prior, a Gaussian
//!   with the estimate's x, y, yaw and the standard deviations of the covariance's diagonal; the
//!   (x, y, yaw) block must be symmetric positive definite.
//! - `/wrt/trajectory_command` (`wrt_msgs/TrajectoryCommand`): remembered by id: which WRT, placed
//!   at which estimate `e`.
//! - `/wrt/contact_observation` (`wrt_msgs/ContactObservation`): the reading `<phi, c>` of the
//!   command it answers; the belief becomes `UB(b, tau(e), o)` (Eq. 1 of the paper) through the
//!   core's `policy::observe`, the update the controllers and the replay use.
//!
//! Bad input is a [`Rejected`]: the node logs it as a warning on `/rosout` naming the topic and
//! the field, keeps its belief and its pending commands, and goes on. Each message first passes
//! its check in [`crate::wire`] (sizes within the [`Limits`], no name twice, lengths that agree,
//! finite numbers, the outcome code in range); then the estimator refuses an unknown WRT or
//! command id, joint or sensor names its models do not have, a contact whose joint set is not
//! the arm's (the joints every command's via-points move), a covariance that is not positive
//! definite and a reading impossible under the belief.

mod arm_reader;
mod backend;
mod messages;
pub mod node;
pub mod path;
mod tf;

pub use arm_reader::ArmReader;
pub use backend::{
    Backend, ContactReader, KEPT_PLACEMENTS, MODELS, PROBE_TIP_SENSOR, PROBE_TRAVEL_JOINT,
};
pub use messages::{MARKER_SIZE_STEPS, OutputSettings, Outputs, prior_from_estimate};
pub use node::{max_pending_commands, output_settings, params_table, run};

use std::collections::BTreeMap;
use std::sync::Arc;

use wrt::belief::{Belief, Grid, UpdateReport};
use wrt::policy::{WrtModels, observe};
use wrt::world::Pose2;
use wrt_msgs::geometry_msgs::PoseWithCovarianceStamped;
use wrt_msgs::msg::{ContactObservation, TrajectoryCommand};

use crate::topics::{CONTACT_OBSERVATION, INITIAL_ESTIMATE, TRAJECTORY_COMMAND};
use crate::wire::{self, Limits, Rejected, check_names, refused};

/// What a contact observation did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactOutcome {
    /// The belief was updated.
    Updated(UpdateReport),
    /// The command was infeasible and not run: nothing was observed, the belief is unchanged.
    NotRun,
}

/// A remembered command: which WRT, placed at which estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Command {
    wrt: usize,
    estimate: Pose2,
}

/// The estimator's state: the models, the belief (none before the first initial estimate) and
/// the commands not yet answered.
#[derive(Debug, Clone)]
pub struct Estimator<M> {
    models: M,
    grid: Arc<Grid>,
    prune_below: f64,
    belief: Option<Belief>,
    last_command: u64,
    commands: BTreeMap<u64, Command>,
    max_commands: usize,
    limits: Limits,
}

impl<M: WrtModels + ContactReader> Estimator<M> {
    /// An estimator on `models` tabulated over `grid`, pruning cells below `prune_below`,
    /// remembering at most `max_commands` unanswered commands (the oldest ids are forgotten
    /// first).
    pub fn new(models: M, grid: Arc<Grid>, prune_below: f64, max_commands: usize) -> Self {
        Estimator {
            models,
            grid,
            prune_below,
            belief: None,
            last_command: 0,
            commands: BTreeMap::new(),
            max_commands: max_commands.max(1),
            limits: Limits::default(),
        }
    }

    /// The same estimator accepting messages within `limits` (default: [`Limits::default`]).
    pub fn with_limits(mut self, limits: Limits) -> Self {
        self.limits = limits;
        self
    }

    /// The current belief, if a prior was received.
    pub fn belief(&self) -> Option<&Belief> {
        self.belief.as_ref()
    }

    /// The id of the last command whose observation the belief includes; 0 for a prior.
    pub fn last_command(&self) -> u64 {
        self.last_command
    }

    /// The models.
    pub fn models(&self) -> &M {
        &self.models
    }

    /// The number of remembered, unanswered commands.
    pub fn pending_commands(&self) -> usize {
        self.commands.len()
    }

    /// Starts over from the prior that `msg` describes (see [`prior_from_estimate`]).
    ///
    /// # Errors
    /// [`Rejected`] for a frame id over the limit, a non-finite pose, a zero quaternion, a
    /// covariance that is not finite, symmetric and positive definite on (x, y, yaw), or an
    /// estimate whose prior has no mass on the grid. The belief is unchanged.
    pub fn on_initial_estimate(&mut self, msg: &PoseWithCovarianceStamped) -> Result<(), Rejected> {
        wire::check_estimate(msg, &self.limits).map_err(|e| {
            Rejected(refused(
                INITIAL_ESTIMATE,
                "",
                format!("{e}; belief unchanged"),
            ))
        })?;
        let prior = prior_from_estimate(msg)?;
        let b = Belief::gaussian(self.grid.clone(), &prior, self.prune_below)
            .map_err(|e| Rejected(format!("initial estimate refused: {e}")))?;
        self.belief = Some(b);
        self.last_command = 0;
        Ok(())
    }

    /// Remembers `msg` for the observation that will answer it, and places its trajectory on
    /// the belief now ([`WrtModels::place_ahead`]), while the arm runs it.
    ///
    /// # Errors
    /// [`Rejected`], nothing remembered, for a message [`wire::check_command`] refuses (sizes,
    /// a joint named twice, a non-finite value...), an unknown WRT name, or via-points whose
    /// joints are not the arm's: each of [`ContactReader::arm_joints`] exactly once, plus
    /// optionally [`ContactReader::preshape_joints`]. A command without via-points is
    /// remembered: the estimator only needs its WRT and estimated pose.
    pub fn on_command(&mut self, msg: &TrajectoryCommand) -> Result<(), Rejected> {
        let id = msg.command_id;
        let reject = crate::wire::command_rejecter(TRAJECTORY_COMMAND, id, "ignored");
        wire::check_command(msg, &self.limits).map_err(|e| reject(e.to_string()))?;
        let wrt = self
            .models
            .wrt_index(&msg.wrt_name)
            .ok_or_else(|| reject(format!("unknown WRT {:?}", msg.wrt_name)))?;
        let names = &msg.trajectory.joint_names;
        if !names.is_empty() {
            let arm = self.models.arm_joints();
            let preshape = self.models.preshape_joints();
            let known: Vec<&str> = arm.iter().chain(preshape).copied().collect();
            let moved: Vec<String> = names
                .iter()
                .filter(|n| !preshape.contains(&n.as_str()))
                .cloned()
                .collect();
            check_names("trajectory.joint_names", names, &known, false)
                .and_then(|()| check_names("trajectory.joint_names", &moved, &arm, true))
                .map_err(|e| reject(e.to_string()))?;
        }
        let p = &msg.estimated_pose;
        let estimate = Pose2::new(p.x, p.y, p.theta);
        self.commands.insert(id, Command { wrt, estimate });
        while self.commands.len() > self.max_commands {
            self.commands.pop_first();
        }
        // The reading comes once the arm has run the trajectory: place it now, so that the
        // contact's update does not wait for the placement (models that keep none skip this).
        let cells = self.belief.as_ref().map_or(&[][..], |b| b.cells());
        self.models.place_ahead(wrt, &estimate, cells);
        Ok(())
    }

    /// Updates the belief with the reading `msg` reports for the command it answers.
    ///
    /// # Errors
    /// [`Rejected`], belief and pending commands unchanged, for: a message
    /// [`wire::check_contact`] refuses (sizes, a joint or sensor named twice, mismatched
    /// lengths, a NaN or infinite value, an outcome out of range); an unknown command id; a joint
    /// set that is not the command's arm (each of [`ContactReader::arm_joints`] exactly once); a
    /// sensor the models do not have; no prior yet; a reading the backend cannot read; a
    /// reading impossible under the current belief.
    pub fn on_contact(&mut self, msg: &ContactObservation) -> Result<ContactOutcome, Rejected> {
        let id = msg.command_id;
        let reject = crate::wire::command_rejecter(CONTACT_OBSERVATION, id, "belief unchanged");
        // A malformed message is refused whatever it answers.
        wire::check_contact(msg, &self.limits).map_err(|e| reject(e.to_string()))?;
        // Every command moves the arm's joints (on_command refuses others), so a report from
        // another joint set is refused before the command is looked up: the verdict does not
        // depend on whether the command has arrived yet.
        check_names(
            "joint_names",
            &msg.joint_names,
            &self.models.arm_joints(),
            true,
        )
        .map_err(|e| reject(format!("the joint set is not the arm of command {id}: {e}")))?;
        check_names(
            "sensor_names",
            &msg.sensor_names,
            &self.models.sensors(),
            false,
        )
        .map_err(|e| reject(e.to_string()))?;
        let &Command { wrt, estimate } = self.commands.get(&id).ok_or_else(|| {
            reject(format!(
                "unknown command id {id} ({} pending)",
                self.commands.len()
            ))
        })?;
        if msg.outcome == ContactObservation::OUTCOME_INFEASIBLE {
            self.commands.remove(&id);
            return Ok(ContactOutcome::NotRun);
        }
        let Some(belief) = self.belief.as_mut() else {
            return Err(reject("no initial estimate received yet".into()));
        };
        let observation = self
            .models
            .observation(wrt, &estimate, msg)
            .map_err(reject)?;
        let report = observe(&self.models, wrt, &estimate, &observation, belief)
            .map_err(|e| reject(e.to_string()))?;
        self.commands.remove(&id);
        self.last_command = id;
        Ok(ContactOutcome::Updated(report))
    }
}

#[cfg(test)]
mod tests;
