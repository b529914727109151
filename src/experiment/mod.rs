//! The paper's experiment (Section 4): every controller at every uncertainty level, many seeded
//! trials each, in parallel, reproducible bit for bit.
//!
//! A trial draws the true pose from the Gaussian around the estimate, starts every controller
//! from the same prior (that Gaussian on the belief grid) and the same true pose, and scores
//! success in the true world. No draw is rejected: a true pose off the belief grid is a trial
//! like any other, run in the true world, which can hold the object anywhere on the table, and
//! scored as it ends; its record says so ([`TrialRecord::on_grid`]), because the belief, whose
//! prior mass is on the grid, cannot represent it. Trials are paired: trial `i` of
//! one level has the same true pose for every controller, which makes the comparison sharper.

mod assembly;
mod chart;
mod output;
mod report;
mod setups;
mod shard;
mod stats;

pub use assembly::{ArmFiles, ArmParts, ExperimentConfig, Prepared};
pub use chart::bar_chart_png;
pub use output::{write_decisions_csv, write_trials_csv};
pub use report::{ReportHeader, report_decision_times, report_table};
pub use setups::ArmSetup;
pub use shard::{
    MANIFEST_FORMAT, Merged, Shard, ShardFiles, ShardManifest, merge_shards, write_shard,
};
pub use stats::{
    DecisionTimes, Summary, decision_times, nearest_rank, sorted_decision_seconds, summarise,
    wilson_interval,
};

use crate::belief::{Belief, GaussianPrior, Grid};
use crate::policy::{
    ControllerKind, ControllerParams, Ending, Episode, GuardedScript, LookaheadParams, Mode, Next,
    Robust, ScriptWorld, TrueWorld, WrtModels, run_guarded_script, run_open_loop, run_robust_from,
};
use crate::world::Pose2;
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// An uncertainty level: standard deviations of the vision estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Level {
    /// Standard deviation in x and y, metres.
    pub std_xy: f64,
    /// Standard deviation in theta, radians.
    pub std_theta: f64,
}

impl Level {
    /// The normal distributions of the x (and y) and theta errors; `index` names the level in
    /// errors.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming a standard deviation
    /// that is not positive and finite.
    fn normals(&self, index: usize) -> Result<[Normal<f64>; 2]> {
        let normal = |field: &str, v: f64| {
            Normal::new(0.0, v)
                .ok()
                .filter(|_| v > 0.0 && v.is_finite())
                .ok_or_else(|| {
                    Error::invalid_config(
                        format!("level {index}: {field}"),
                        format!("must be positive and finite, got {v}"),
                    )
                })
        };
        Ok([
            normal("std_xy", self.std_xy)?,
            normal("std_theta", self.std_theta)?,
        ])
    }

    /// The paper's four levels: 1 cm and 3 degrees, 3 cm and 9, 5 cm and 15, 5 cm and 30.
    pub fn paper() -> [Level; 4] {
        [(0.01, 3.0), (0.03, 9.0), (0.05, 15.0), (0.05, 30.0)].map(|(xy, th): (f64, f64)| Level {
            std_xy: xy,
            std_theta: th.to_radians(),
        })
    }

    /// A short label, e.g. `3cm/9deg`.
    pub fn label(&self) -> String {
        format!(
            "{:.0}cm/{:.0}deg",
            self.std_xy * 100.0,
            self.std_theta.to_degrees()
        )
    }
}

/// What an experiment runs on: the models, the grid, the estimate, and a simulated true world.
pub trait Setup: Sync {
    /// The off-line models of the trajectories.
    type Models: WrtModels + Sync;
    /// The true world of one trial (which may refuse scripts: see [`Setup::supports`]).
    type World: TrueWorld + ScriptWorld;

    /// The models.
    fn models(&self) -> &Self::Models;
    /// The belief grid.
    fn grid(&self) -> &Arc<Grid>;
    /// The vision estimate every trial starts from (the prior's mean).
    fn estimate(&self) -> Pose2;
    /// Cells below this probability are pruned after each update.
    fn prune_below(&self) -> f64;
    /// A true world with the object at `true_pose`, its sensor noise seeded with `seed`.
    ///
    /// # Errors
    /// Whatever stops the world from being built.
    fn world(&self, true_pose: Pose2, seed: u64) -> Result<Self::World>;
    /// Whether the setup can run `controller` (the guarded script needs world support).
    fn supports(&self, controller: ControllerKind) -> bool {
        controller != ControllerKind::GuardedScript
    }
}

/// The parameters of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentParams {
    /// Uncertainty levels.
    pub levels: Vec<Level>,
    /// Controllers to compare.
    pub controllers: Vec<ControllerKind>,
    /// Trials per (controller, level).
    pub trials: usize,
    /// Master seed.
    pub seed: u64,
    /// Parameters of the belief-based controllers.
    pub controller: ControllerParams,
    /// The script of the guarded-script controller (needed only when it runs).
    #[serde(default)]
    pub guarded_script: Option<GuardedScript>,
    /// The search of the lookahead controller (needed only when it runs).
    #[serde(default)]
    pub lookahead: Option<LookaheadParams>,
}

/// One trial's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Controller.
    pub controller: ControllerKind,
    /// Index of the uncertainty level.
    pub level: usize,
    /// Trial index within the level.
    pub trial: usize,
    /// The sampled true pose.
    pub true_x: f64,
    /// The sampled true pose.
    pub true_y: f64,
    /// The sampled true pose.
    pub true_theta: f64,
    /// Whether the true pose lies on the belief grid; off it, the belief cannot represent the
    /// truth (the trial still runs and counts).
    pub on_grid: bool,
    /// Whether the final grasp satisfies the goal in the true world with no unsensed contact.
    pub success: bool,
    /// How the episode ended (the failure cause when it failed).
    pub ending: Ending,
    /// Trajectories executed.
    pub executions: usize,
    /// Trajectories executed because they were chosen for information (a goal trajectory run
    /// for its contacts included).
    pub information_actions: usize,
    /// Entropy of the final belief, nats.
    pub final_entropy: f64,
    /// Wall time of each decision, seconds (not part of the deterministic trial CSV).
    #[serde(skip)]
    pub decide_seconds: Vec<f64>,
    /// The belief mass beyond the executed trajectory's table at each decision
    /// ([`Planned::uncovered_probability`](crate::policy::Planned::uncovered_probability)); not
    /// in the trial CSV, the run summary reports it.
    #[serde(skip)]
    pub uncovered: Vec<f64>,
}

/// Seed of one stream, mixed from the master seed and its coordinates (SplitMix64 steps, so that
/// neighbouring coordinates give unrelated streams).
fn stream_seed(seed: u64, parts: &[u64]) -> u64 {
    let mut z = seed;
    for &p in parts {
        z = z.wrapping_add(p).wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
    }
    z
}

/// Draws the true pose of trial `trial` at `level`: one draw from the Gaussian around
/// `estimate`, wherever it falls (a pose off the belief grid is kept: see the module's docs).
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a level whose standard
/// deviations are not positive and finite.
pub fn sample_true_pose(
    estimate: &Pose2,
    level: &Level,
    seed: u64,
    level_index: usize,
    trial: usize,
) -> Result<Pose2> {
    let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(seed, &[level_index as u64, trial as u64]));
    let [nxy, nt] = level.normals(level_index)?;
    Ok(Pose2::new(
        estimate.x + nxy.sample(&mut rng),
        estimate.y + nxy.sample(&mut rng),
        estimate.theta + nt.sample(&mut rng),
    ))
}

/// Runs every (controller, level, trial) of `params` on `setup`, in parallel; records come back
/// in (level, controller, trial) order whatever the thread count, so the output is reproducible.
///
/// # Arguments
/// * `progress`: called with the number of trials done, from any thread.
///
/// # Performance
/// The robust controllers' opening decision, on the widest belief of a trial, is made once per
/// level and shared by its trials, which all open on the same prior; each record is still the
/// one [`run_trial`] gives, and the opening's measured time counts for every trial.
///
/// # Errors
/// The first error (in record order) of a world or a controller; bad parameters.
pub fn run(
    setup: &impl Setup,
    params: &ExperimentParams,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<TrialRecord>> {
    run_shard(setup, params, Shard::WHOLE, progress)
}

/// [`run`], for the trials of `shard` only: each record is the one [`run`] gives for its
/// (level, controller, trial), so the records of shards `1/n` to `n/n`, merged in (level,
/// controller, trial) order, are [`run`]'s.
///
/// # Errors
/// As [`run`]; [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for more shards
/// than trials (a shard would hold none).
pub fn run_shard(
    setup: &impl Setup,
    params: &ExperimentParams,
    shard: Shard,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<TrialRecord>> {
    if params.trials == 0 {
        return Err(Error::invalid_config("trials", "must be at least 1"));
    }
    if shard.count() > params.trials {
        return Err(Error::invalid_config(
            "shard",
            format!(
                "{shard}: more shards than the {} trials per cell, so some would run none",
                params.trials
            ),
        ));
    }
    if params.controller.max_attempts == 0 {
        return Err(Error::invalid_config(
            "controller.max_attempts",
            "must be at least 1",
        ));
    }
    if let Some(c) = params.controllers.iter().find(|c| !setup.supports(**c)) {
        return Err(Error::invalid_config(
            "controllers",
            format!("this setup cannot run the {c:?} controller"),
        ));
    }
    if params.guarded_script.is_none()
        && params.controllers.contains(&ControllerKind::GuardedScript)
    {
        return Err(Error::invalid_config(
            "guarded_script",
            "the guarded-script controller is listed but no script is given for this object",
        ));
    }
    if params.controllers.contains(&ControllerKind::Lookahead) {
        mode(params, ControllerKind::Lookahead)?;
    }
    let mut jobs = Vec::new();
    for l in 0..params.levels.len() {
        for &c in &params.controllers {
            for t in (0..params.trials).filter(|&t| shard.contains(t)) {
                jobs.push((l, c, t));
            }
        }
    }
    for (i, level) in params.levels.iter().enumerate() {
        level.normals(i)?;
    }
    let openings = openings(setup, params)?;
    let done = AtomicU64::new(0);
    jobs.into_par_iter()
        .map(|(l, c, t)| {
            let opening = openings.iter().find(|o| o.0 == (l, c)).map(|o| &o.1);
            let r = run_episode_from(setup, params, l, c, t, opening).map(|e| record(l, c, t, e));
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            r
        })
        .collect()
}

/// One trial's episode and what it started from.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// The sampled true pose.
    pub true_pose: Pose2,
    /// Whether the true pose lies on the belief grid.
    pub on_grid: bool,
    /// The prior every controller of the trial starts from.
    pub prior: Belief,
    /// What the controller did.
    pub episode: Episode,
}

/// The opening decision of the robust controllers at each level, made once on the level's prior:
/// every trial of a level starts from that same prior, so [`Robust::next`] would decide the same
/// in each. Its measured time counts for every trial that opens with it.
///
/// [`Robust::next`]: crate::policy::Robust::next
fn openings(
    setup: &impl Setup,
    params: &ExperimentParams,
) -> Result<Vec<((usize, ControllerKind), Next)>> {
    let keys: Vec<(usize, ControllerKind)> = (0..params.levels.len())
        .flat_map(|l| {
            params
                .controllers
                .iter()
                .filter(|&&c| mode(params, c).is_ok())
                .map(move |&c| (l, c))
        })
        .collect();
    keys.into_par_iter()
        .map(|(l, c)| {
            let prior = prior(setup, &params.levels[l])?;
            let mut robust = Robust::with_mode(setup.models(), params.controller, mode(params, c)?);
            Ok(((l, c), robust.next(&prior)?))
        })
        .collect()
}

/// How the belief-based controller `controller` chooses.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a controller that is not
/// belief-based, or the lookahead controller without (or with bad) search parameters.
fn mode(params: &ExperimentParams, controller: ControllerKind) -> Result<Mode> {
    match controller {
        ControllerKind::Robust => Ok(Mode::Nominal),
        ControllerKind::RobustIg => Ok(Mode::Information),
        ControllerKind::GoalDirected => Ok(Mode::GoalDirected),
        ControllerKind::Lookahead => {
            let la = params.lookahead.ok_or_else(|| {
                Error::invalid_config(
                    "lookahead",
                    "the lookahead controller is listed but no [lookahead] search is configured",
                )
            })?;
            la.validate("lookahead")?;
            Ok(Mode::Lookahead(la))
        }
        other => Err(Error::invalid_config(
            "controllers",
            format!("{} does not keep a belief", other.name()),
        )),
    }
}

/// The prior every controller of a trial at `level` starts from: the Gaussian around the
/// estimate, on the setup's grid, pruned as its updates are.
///
/// # Errors
/// [`Belief::gaussian`]'s, for a level whose standard deviations are not positive and finite.
pub fn prior(setup: &impl Setup, level: &Level) -> Result<Belief> {
    Belief::gaussian(
        setup.grid().clone(),
        &GaussianPrior {
            mean: setup.estimate(),
            std: [level.std_xy, level.std_xy, level.std_theta],
        },
        setup.prune_below(),
    )
}

/// One trial, scored: the record [`run`] gives for it (but for the decisions' times).
///
/// # Errors
/// As [`run`].
pub fn run_trial(
    setup: &impl Setup,
    params: &ExperimentParams,
    level_index: usize,
    controller: ControllerKind,
    trial: usize,
) -> Result<TrialRecord> {
    let t = run_episode(setup, params, level_index, controller, trial)?;
    Ok(record(level_index, controller, trial, t))
}

/// The record of trial `trial` of level `level_index`, run with `controller`.
fn record(level_index: usize, controller: ControllerKind, trial: usize, t: Trial) -> TrialRecord {
    let Trial {
        true_pose,
        on_grid,
        episode,
        ..
    } = t;
    TrialRecord {
        controller,
        level: level_index,
        trial,
        true_x: true_pose.x,
        true_y: true_pose.y,
        true_theta: true_pose.theta,
        on_grid,
        success: episode.ending == Ending::Success,
        ending: episode.ending,
        executions: episode.executions(),
        information_actions: episode.information_actions(),
        final_entropy: episode.belief.entropy(),
        decide_seconds: episode
            .decisions
            .iter()
            .map(|d| d.planned.decide_seconds)
            .collect(),
        uncovered: episode
            .decisions
            .iter()
            .map(|d| d.planned.uncovered_probability)
            .collect(),
    }
}

/// One trial, with its whole episode: what [`run_trial`] scores, and what `wrt episode` draws.
/// Trial `trial` of level `level_index` with master seed `params.seed` draws the same true pose
/// and the same sensor noise as in [`run`].
///
/// # Errors
/// As [`run`]; [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a level index
/// past `params.levels`.
pub fn run_episode(
    setup: &impl Setup,
    params: &ExperimentParams,
    level_index: usize,
    controller: ControllerKind,
    trial: usize,
) -> Result<Trial> {
    run_episode_from(setup, params, level_index, controller, trial, None)
}

/// [`run_episode`]; `opening`, when given, is the robust controller's first decision, made
/// already on the level's prior.
fn run_episode_from(
    setup: &impl Setup,
    params: &ExperimentParams,
    level_index: usize,
    controller: ControllerKind,
    trial: usize,
    opening: Option<&Next>,
) -> Result<Trial> {
    let Some(level) = params.levels.get(level_index) else {
        return Err(Error::invalid_config(
            "level",
            format!(
                "index {level_index} is past the {} levels",
                params.levels.len()
            ),
        ));
    };
    let estimate = setup.estimate();
    let true_pose = sample_true_pose(&estimate, level, params.seed, level_index, trial)?;
    let on_grid = setup.grid().locate(&true_pose).is_some();
    let prior = prior(setup, level)?;
    let noise_seed = stream_seed(
        params.seed,
        &[level_index as u64, trial as u64, controller as u64 + 1],
    );
    let mut world = setup.world(true_pose, noise_seed)?;
    let models = setup.models();
    // The controllers consume the prior; the trial keeps it for pictures and replays.
    let kept_prior = prior.clone();
    let episode: Episode = match controller {
        ControllerKind::PerfectInfo => run_open_loop(models, &mut world, prior, &true_pose)?,
        ControllerKind::OpenLoop => {
            let e = prior.most_likely_pose().unwrap_or(estimate);
            run_open_loop(models, &mut world, prior, &e)?
        }
        ControllerKind::GuardedScript => {
            let script = params.guarded_script.as_ref().ok_or_else(|| {
                Error::invalid_config(
                    "guarded_script",
                    "no script for the guarded-script controller",
                )
            })?;
            let e = prior.most_likely_pose().unwrap_or(estimate);
            run_guarded_script(models, &mut world, script, prior, &e)?
        }
        ControllerKind::Robust
        | ControllerKind::RobustIg
        | ControllerKind::Lookahead
        | ControllerKind::GoalDirected => {
            let mode = mode(params, controller)?;
            run_robust_from(models, &mut world, prior, &params.controller, mode, opening)?
        }
    };
    Ok(Trial {
        true_pose,
        on_grid,
        prior: kept_prior,
        episode,
    })
}
