//! The experiment's setups: the simulated arm with an object's WRT library, and the point robot
//! of the demo scenario.

use super::Setup;
use crate::Result;
use crate::belief::Grid;
use crate::model::{ArmModels, ArmTrueWorld, ObservationSpec};
use crate::policy::{ControllerKind, ScriptWorld};
use crate::probe::models::{ProbeModels, ProbeSetup, ProbeTrueWorld};
use crate::sim::SensorNoise;
use crate::world::{Pose2, Scene};
use std::sync::Arc;

/// The simulated arm as an experiment setup: the models of a library, the scene, the belief grid,
/// the vision estimate and the simulator's reporting noise.
pub struct ArmSetup {
    /// The models.
    pub models: ArmModels,
    /// The scene (its object's pose is ignored: each trial places it at its true pose).
    pub scene: Scene,
    /// The belief grid (the models place their tables on it).
    pub grid: Arc<Grid>,
    /// The vision estimate.
    pub estimate: Pose2,
    /// Cells below this probability are pruned.
    pub prune_below: f64,
    /// How executions become observations.
    pub spec: ObservationSpec,
    /// Noise on what the arm reports (its seed is replaced per trial).
    pub noise: SensorNoise,
}

impl<'a> Setup for &'a ArmSetup {
    type Models = ArmModels;
    type World = ArmTrueWorld<'a>;

    fn models(&self) -> &ArmModels {
        &self.models
    }

    fn grid(&self) -> &Arc<Grid> {
        &self.grid
    }

    fn estimate(&self) -> Pose2 {
        self.estimate
    }

    fn prune_below(&self) -> f64 {
        self.prune_below
    }

    fn world(&self, true_pose: Pose2, seed: u64) -> Result<ArmTrueWorld<'a>> {
        let setup: &'a ArmSetup = self;
        let noise = SensorNoise {
            seed,
            ..setup.noise
        };
        ArmTrueWorld::new(&setup.models, &setup.scene, true_pose, setup.spec, noise)
    }

    /// Every controller, the guarded script included.
    fn supports(&self, _controller: ControllerKind) -> bool {
        true
    }
}

impl Setup for ProbeSetup {
    type Models = ProbeModels;
    type World = ProbeTrueWorld;

    fn models(&self) -> &ProbeModels {
        &self.models
    }

    fn grid(&self) -> &Arc<Grid> {
        &self.grid
    }

    fn estimate(&self) -> Pose2 {
        self.estimate
    }

    fn prune_below(&self) -> f64 {
        self.prune_below
    }

    fn world(&self, true_pose: Pose2, seed: u64) -> Result<ProbeTrueWorld> {
        ProbeTrueWorld::new(&self.models, true_pose, self.reading_noise, seed)
    }
}

/// The point robot runs no guarded script ([`Setup::supports`] says so first).
impl ScriptWorld for ProbeTrueWorld {}
