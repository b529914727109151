//! The point robot as off-line models and as a true world, for the generic controllers.

use super::{Probe, ProbeWorld};
use crate::belief::{
    CellIndex, Grid, Observation, ObservationFn, SensorModel, TabulatedObservationFn,
};
use crate::policy::{Executed, KeptPlacements, TrueWorld, WrtModels};
use crate::policy::{Outcome, ResultFn, Role, TabulatedResultFn};
use crate::world::Pose2;
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::sync::Arc;

/// `Omega` and `R` of one probe placed at one estimate, over the whole grid (shared: a clone is a
/// reference).
#[derive(Debug, Clone)]
pub struct ProbeTables(Arc<(TabulatedObservationFn, TabulatedResultFn)>);

impl ObservationFn for ProbeTables {
    fn observations(&self) -> &[Observation] {
        self.0.0.observations()
    }

    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.0.0.nominal_index(cell)
    }
}

impl ResultFn for ProbeTables {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        self.0.1.outcome(cell)
    }
}

/// How many of the latest placements [`ProbeModels`] keeps.
pub const RECENT_PLACEMENTS: usize = 8;

/// The probes of a scenario as [`WrtModels`]: exact tables computed at each placement.
///
/// # Performance
/// A placement simulates the probe at every cell of the grid (about 3 ms for the demo's 35 301
/// cells), so the latest [`RECENT_PLACEMENTS`] are kept and shared by clones: the same
/// trajectory at the same estimate is placed once for the decision that chose it, the update with
/// its reading and the estimator's outputs. A placement depends on nothing else, so a kept one is
/// the one that would be computed.
#[derive(Debug, Clone)]
pub struct ProbeModels {
    world: ProbeWorld,
    probes: Vec<Probe>,
    roles: Vec<Role>,
    grid: Arc<Grid>,
    sensor: SensorModel,
    recent: Arc<KeptPlacements<ProbeTables>>,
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
            recent: Arc::new(KeptPlacements::new(RECENT_PLACEMENTS)),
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
        self.recent.get_or_insert_with(wrt, e, || {
            ProbeTables(Arc::new(
                self.world
                    .tables(&self.probes[wrt], &self.grid, e)
                    .expect("probes were validated when the models were built"),
            ))
        })
    }

    fn place_ahead(&self, wrt: usize, e: &Pose2, _cells: &[CellIndex]) {
        self.placed(wrt, e);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::{AxisConfig, GridConfig};

    fn models() -> ProbeModels {
        let axis = |resolution, half_extent| AxisConfig {
            resolution,
            half_extent,
        };
        let grid = Grid::new(&GridConfig {
            nominal: Pose2::new(0.6, 0.0, 0.0),
            x: axis(0.01, 0.05),
            y: axis(0.01, 0.05),
            theta: axis(0.1, 0.3),
        })
        .unwrap();
        let probe = Probe {
            name: "push_x".into(),
            start: [-0.2, 0.0],
            direction: [1.0, 0.0],
            length: 0.3,
            goal: None,
        };
        let sensor = SensorModel {
            sigma: vec![0.002],
            sensors: 1,
            error_rate: 0.01,
            cutoff: 5.0,
            failed_likelihood: 0.01,
        };
        let world = ProbeWorld {
            size: [0.06, 0.2],
            quantum: 1e-4,
        };
        ProbeModels::new(world, vec![probe], Arc::new(grid), sensor).unwrap()
    }

    /// A kept placement is the one a fresh computation gives, the same estimate finds it again,
    /// and no more than [`RECENT_PLACEMENTS`] are kept.
    #[test]
    fn kept_placements_are_fresh_ones_and_bounded() {
        let m = models();
        let at = |i: usize| Pose2::new(0.6 + 0.001 * i as f64, 0.0, 0.01 * i as f64);
        let first = m.placed(0, &at(0));
        assert!(Arc::ptr_eq(&first.0, &m.placed(0, &at(0)).0));
        assert!(
            Arc::ptr_eq(&first.0, &m.clone().placed(0, &at(0)).0),
            "clones share them"
        );
        let fresh = m.world.tables(&m.probes[0], &m.grid, &at(0)).unwrap();
        for c in 0..m.grid.len() as CellIndex {
            assert_eq!(first.nominal(c), fresh.0.nominal(c));
            assert_eq!(first.outcome(c), fresh.1.outcome(c));
        }
        for i in 1..=2 * RECENT_PLACEMENTS {
            m.placed(0, &at(i));
        }
        assert_eq!(m.recent.len(), RECENT_PLACEMENTS);
        assert!(
            !Arc::ptr_eq(&first.0, &m.placed(0, &at(0)).0),
            "the oldest went first"
        );
    }
}
