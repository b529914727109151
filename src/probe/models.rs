//! The point robot as off-line models and as a true world, for the generic controllers.

use super::{Probe, ProbeWorld};
use crate::belief::{
    CellIndex, Grid, Observation, ObservationFn, SensorModel, TabulatedObservationFn,
};
use crate::policy::{Executed, TrueWorld, WrtModels};
use crate::policy::{Outcome, ResultFn, Role, TabulatedResultFn};
use crate::world::Pose2;
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::sync::Arc;

/// `Omega` and `R` of one probe placed at one estimate, over the whole grid.
#[derive(Debug, Clone)]
pub struct ProbeTables {
    omega: TabulatedObservationFn,
    result: TabulatedResultFn,
}

impl ObservationFn for ProbeTables {
    fn observations(&self) -> &[Observation] {
        self.omega.observations()
    }

    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.omega.nominal_index(cell)
    }
}

impl ResultFn for ProbeTables {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        self.result.outcome(cell)
    }
}

/// The probes of a scenario as [`WrtModels`]: exact tables computed at each placement.
#[derive(Debug, Clone)]
pub struct ProbeModels {
    world: ProbeWorld,
    probes: Vec<Probe>,
    roles: Vec<Role>,
    grid: Arc<Grid>,
    sensor: SensorModel,
}

impl ProbeModels {
    /// Models of `probes` (goal probes are those with a goal) on `grid`.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a bad probe, world or
    /// sensor model, or no probes.
    pub fn new(
        world: ProbeWorld,
        probes: Vec<Probe>,
        grid: Arc<Grid>,
        sensor: SensorModel,
    ) -> Result<Self> {
        if probes.is_empty() {
            return Err(Error::invalid_config(
                "probes",
                "at least one probe is needed",
            ));
        }
        for p in &probes {
            world.validate(p)?;
        }
        sensor.validate()?;
        let roles = probes
            .iter()
            .map(|p| {
                if p.goal.is_some() {
                    Role::Goal
                } else {
                    Role::Information
                }
            })
            .collect();
        Ok(ProbeModels {
            world,
            probes,
            roles,
            grid,
            sensor,
        })
    }

    /// The probes, in index order.
    pub fn probes(&self) -> &[Probe] {
        &self.probes
    }
}

impl WrtModels for ProbeModels {
    type Placed<'a> = ProbeTables;

    fn roles(&self) -> &[Role] {
        &self.roles
    }

    fn placed(&self, wrt: usize, e: &Pose2) -> ProbeTables {
        let (omega, result) = self
            .world
            .tables(&self.probes[wrt], &self.grid, e)
            .expect("probes were validated when the models were built");
        ProbeTables { omega, result }
    }

    fn feasible(&self, _wrt: usize, _e: &Pose2) -> bool {
        true
    }

    fn sensor(&self) -> &SensorModel {
        &self.sensor
    }
}

/// The point robot's true world: a hidden pose and seeded Gaussian noise on the distance reading.
#[derive(Debug, Clone)]
pub struct ProbeTrueWorld {
    world: ProbeWorld,
    probes: Vec<Probe>,
    true_pose: Pose2,
    noise: Normal<f64>,
    rng: ChaCha8Rng,
}

impl ProbeTrueWorld {
    /// A world where the box truly is at `true_pose`.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a negative or
    /// non-finite `reading_noise`.
    pub fn new(
        models: &ProbeModels,
        true_pose: Pose2,
        reading_noise: f64,
        seed: u64,
    ) -> Result<Self> {
        let noise = Normal::new(0.0, reading_noise)
            .ok()
            .filter(|_| reading_noise >= 0.0)
            .ok_or_else(|| {
                Error::invalid_config(
                    "reading_noise",
                    format!("must be non-negative and finite, got {reading_noise}"),
                )
            })?;
        Ok(ProbeTrueWorld {
            world: models.world,
            probes: models.probes.clone(),
            true_pose,
            noise,
            rng: ChaCha8Rng::seed_from_u64(seed),
        })
    }
}

impl TrueWorld for ProbeTrueWorld {
    fn execute(&mut self, wrt: usize, e: &Pose2) -> Result<Executed> {
        let probe = &self.probes[wrt];
        let run = self.world.run(probe, e, &self.true_pose);
        let nominal = self.world.observation(probe, &run);
        let reading = nominal.values()[0] + self.noise.sample(&mut self.rng);
        Ok(Executed {
            observation: Observation::new(nominal.touched(), vec![reading])?,
            outcome: self.world.outcome(probe, &run),
        })
    }
}

/// The point robot as an experiment setup: the models of a scenario's probes, its grid and
/// estimate, and true worlds with seeded reading noise.
#[derive(Debug, Clone)]
pub struct ProbeSetup {
    /// The models.
    pub models: ProbeModels,
    /// The belief grid.
    pub grid: Arc<Grid>,
    /// The vision estimate.
    pub estimate: Pose2,
    /// Cells below this probability are pruned.
    pub prune_below: f64,
    /// Standard deviation of the simulated reading noise, metres.
    pub reading_noise: f64,
}
