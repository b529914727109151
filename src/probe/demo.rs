//! A scripted episode of the method on the point robot: the belief-update demo of `wrt demo`.
//!
//! The loop is the paper's Section 3.6 controller: place every probe at the most likely state,
//! run the goal probe if the belief is in its pre-image, otherwise the information probe with the
//! best `IG - c * FP`; simulate the true reading (with seeded noise), update the belief, repeat.

use super::{Probe, ProbeRun, ProbeWorld};
use crate::belief::{
    Belief, GaussianLikelihood, GaussianPrior, Grid, GridConfig, Observation, SensorModel,
    Transition,
};
use crate::policy::{
    Candidate, Choice, FailuresOf, Role, SelectionParams, TabulatedResultFn, select,
};
use crate::world::Pose2;
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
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

/// One executed trajectory of a demo episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The probe executed.
    pub probe: String,
    /// Whether it was chosen as a goal or an information trajectory.
    pub role: Role,
    /// The estimate it was placed at, `w*(b)`.
    pub placed_at: Pose2,
    /// Information gain of each information probe at this step (nats), when computed.
    pub info_gains: Vec<(String, f64)>,
    /// Goal probability of the chosen probe.
    pub goal_probability: f64,
    /// Failure probability of the chosen probe.
    pub failure_probability: f64,
    /// What the probe did in the true world.
    pub run: ProbeRun,
    /// The reading the belief was updated with.
    pub observed: Observation,
    /// Entropy before and after the update, nats.
    pub entropy: (f64, f64),
    /// Cells with mass after the update.
    pub support: usize,
    /// Mass pruned by the update.
    pub pruned_mass: f64,
    /// The most likely pose after the update.
    pub most_likely: Option<Pose2>,
}

/// How a demo episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// A goal probe ran and its goal holds in the true world.
    Success,
    /// A goal probe ran but missed its goal in the true world.
    WrongGoal,
    /// A probe knocked the object.
    Knocked,
    /// No trajectory could be chosen, or the step budget ran out.
    GaveUp,
}

/// A whole demo episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The prior's entropy, nats, and cells with mass.
    pub prior: (f64, usize),
    /// The executed trajectories.
    pub steps: Vec<Step>,
    /// How it ended.
    pub ending: Ending,
}

/// Runs the scenario's episode.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for any bad parameter of the
/// scenario; [`ErrorKind::ImpossibleObservation`](crate::ErrorKind::ImpossibleObservation) when a
/// simulated reading lies outside what the model allows (noise larger than the model's cutoff).
pub fn run(s: &Scenario) -> Result<Episode> {
    let grid = Arc::new(Grid::new(&s.grid)?);
    s.sensor.validate()?;
    if s.probes.is_empty() {
        return Err(Error::invalid_config(
            "probes",
            "at least one probe is needed",
        ));
    }
    for p in &s.probes {
        s.world.validate(p)?;
    }
    let noise = Normal::new(0.0, s.reading_noise)
        .ok()
        .filter(|_| s.reading_noise >= 0.0)
        .ok_or_else(|| {
            Error::invalid_config(
                "reading_noise",
                format!("must be non-negative and finite, got {}", s.reading_noise),
            )
        })?;
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let mut b = Belief::gaussian(grid.clone(), &s.prior, s.prune_below)?;
    let prior = (b.entropy(), b.cells().len());
    let mut steps = Vec::new();
    for _ in 0..s.max_steps {
        let Some(e) = b.most_likely_pose() else { break };
        let tables = s
            .probes
            .iter()
            .map(|p| s.world.tables(p, &grid, &e))
            .collect::<Result<Vec<_>>>()?;
        let candidates: Vec<Candidate<'_>> = s
            .probes
            .iter()
            .zip(&tables)
            .map(|(p, (omega, result))| Candidate {
                role: if p.goal.is_some() {
                    Role::Goal
                } else {
                    Role::Information
                },
                omega,
                result,
            })
            .collect();
        let sel = select(
            &b,
            &candidates,
            &s.sensor,
            &Transition::IDENTITY,
            &s.selection,
        )?;
        let Some(choice) = sel.choice else { break };
        let i = match choice {
            Choice::Goal(i) | Choice::Information(i) => i,
        };
        let probe = &s.probes[i];
        let run = s.world.run(probe, &e, &s.true_pose);
        let nominal = s.world.observation(probe, &run);
        let reading = nominal.values()[0] + noise.sample(&mut rng);
        let observed = Observation::new(nominal.touched(), vec![reading])?;
        let (omega, result): &(_, TabulatedResultFn) = &tables[i];
        let likelihood = GaussianLikelihood::new(omega, &s.sensor, &observed)?;
        let before = b.entropy();
        let report = b.update(&Transition::IDENTITY, &FailuresOf(result), &likelihood)?;
        let info_gains = s
            .probes
            .iter()
            .zip(&sel.scores)
            .filter_map(|(p, sc)| sc.info_gain.map(|g| (p.name.clone(), g)))
            .collect();
        steps.push(Step {
            probe: probe.name.clone(),
            role: candidates[i].role,
            placed_at: e,
            info_gains,
            goal_probability: sel.scores[i].goal_probability,
            failure_probability: sel.scores[i].failure_probability,
            run,
            observed,
            entropy: (before, b.entropy()),
            support: report.support,
            pruned_mass: report.pruned_mass,
            most_likely: b.most_likely_pose(),
        });
        let outcome = s.world.outcome(probe, &run);
        match (outcome, choice) {
            (crate::policy::Outcome::Failed, _) => {
                return Ok(Episode {
                    prior,
                    steps,
                    ending: Ending::Knocked,
                });
            }
            (crate::policy::Outcome::Ended { goal }, Choice::Goal(_)) => {
                let ending = if goal {
                    Ending::Success
                } else {
                    Ending::WrongGoal
                };
                return Ok(Episode {
                    prior,
                    steps,
                    ending,
                });
            }
            _ => {}
        }
    }
    Ok(Episode {
        prior,
        steps,
        ending: Ending::GaveUp,
    })
}
