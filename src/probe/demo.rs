//! A scripted episode of the method on the point robot: the belief-update demo of `wrt demo`.
//!
//! The loop is the paper's Section 3.6 controller ([`run_robust`] with information gathering):
//! place every probe at the most likely state, run the goal probe if the belief is in its
//! pre-image, otherwise the information probe with the best `IG - c * FP`; simulate the true
//! reading (with seeded noise), update the belief, repeat.

use super::models::{ProbeModels, ProbeTrueWorld};
use super::{Probe, ProbeWorld};
use crate::Result;
use crate::belief::{Belief, GaussianPrior, Grid, GridConfig, SensorModel};
use crate::policy::SelectionParams;
use crate::policy::{ControllerParams, Episode, run_robust};
use crate::world::Pose2;
use serde::Deserialize;
use std::sync::Arc;

/// A demo scenario, as read from `config/demo.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Seed of the simulated sensor noise.
    pub seed: u64,
    /// The hidden true pose of the box.
    pub true_pose: Pose2,
    /// Standard deviation of the noise added to the simulated distance reading, metres.
    pub reading_noise: f64,
    /// Most trajectories to execute before giving up.
    pub max_steps: usize,
    /// The state grid.
    pub grid: GridConfig,
    /// The prior around the vision estimate.
    pub prior: GaussianPrior,
    /// Cells below this probability are pruned after each update.
    pub prune_below: f64,
    /// The observation model.
    pub sensor: SensorModel,
    /// The selection rule's parameters.
    pub selection: SelectionParams,
    /// The box footprint.
    pub world: ProbeWorld,
    /// The trajectories: probes with a `goal` are goal trajectories, the others information ones.
    pub probes: Vec<Probe>,
}

/// A demo episode and what it started from.
#[derive(Debug, Clone, PartialEq)]
pub struct Demo {
    /// The prior belief.
    pub prior: Belief,
    /// The episode.
    pub episode: Episode,
}

/// Runs the scenario's episode.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for any bad parameter of the
/// scenario.
pub fn run(s: &Scenario) -> Result<Demo> {
    let grid = Arc::new(Grid::new(&s.grid)?);
    let models = ProbeModels::new(s.world, s.probes.clone(), grid.clone(), s.sensor.clone())?;
    let mut world = ProbeTrueWorld::new(&models, s.true_pose, s.reading_noise, s.seed)?;
    let prior = Belief::gaussian(grid, &s.prior, s.prune_below)?;
    let params = ControllerParams {
        selection: s.selection,
        max_attempts: s.max_steps,
    };
    let episode = run_robust(&models, &mut world, prior.clone(), &params, true)?;
    Ok(Demo { prior, episode })
}
