//! The seams between a controller and everything else: the off-line models it decides with
//! ([`WrtModels`]) and the world that executes what it decides ([`TrueWorld`]).
//!
//! A controller only sees the belief, the models and the readings the world returns; the true
//! world decides what really happened. The same loop therefore runs against the simulator, a
//! replayed log or a real arm.

use super::{Outcome, ResultFn, Role};
use crate::Result;
use crate::belief::{CellIndex, Observation, ObservationFn, SensorModel, Transition};
use crate::world::Pose2;

/// What executing a trajectory in the true world gave.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed {
    /// The reading `<phi, c>` the robot reports.
    pub observation: Observation,
    /// What really happened: knocked, or ended with the goal holding or not. A controller
    /// ([`Robust`](super::Robust)) never reads this; the harness that runs it against the world
    /// ([`run_robust`](super::run_robust), the experiment) ends and scores trials with it.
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

/// The off-line models of a set of WRTs: read-only, so that trials and the search's branches
/// can share them across threads.
pub trait WrtModels: Sync {
    /// A trajectory placed at an estimate: `Omega_tau(., e)` and `R_tau(e, .)`.
    type Placed<'a>: ObservationFn + ResultFn + Sync
    where
        Self: 'a;

    /// The trajectories' roles, in index order.
    fn roles(&self) -> &[Role];

    /// Trajectory `wrt` placed at `e`.
    fn placed(&self, wrt: usize, e: &Pose2) -> Self::Placed<'_>;

    /// Places trajectory `wrt` at `e` ahead of its use, for the belief cells `cells`, where the
    /// models keep their latest placements; the default keeps none and does nothing. The
    /// estimator calls it when a command arrives, while the arm moves, so that the update with
    /// the command's reading finds the placement made.
    fn place_ahead(&self, _wrt: usize, _e: &Pose2, _cells: &[CellIndex]) {}

    /// `F_tau(e)`: whether trajectory `wrt` is kinematically feasible at `e`.
    fn feasible(&self, wrt: usize, e: &Pose2) -> bool;

    /// The observation noise model.
    fn sensor(&self) -> &SensorModel;

    /// The transition model of every trajectory.
    fn transition(&self) -> &Transition {
        &Transition::IDENTITY
    }
}
