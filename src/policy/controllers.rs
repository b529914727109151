//! The controllers of the paper's experiment (Section 4) and the open-loop baselines among them;
//! the belief-based ones are in [`super::robust`], the guarded script in
//! [`super::guarded_script`].

use super::{
    Decision, Ending, Episode, Outcome, Planned, Role, SelectionParams, TrueWorld, WrtModels,
    failure_probability, goal_probability, uncovered_probability,
};
use crate::belief::Belief;
use crate::world::Pose2;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The controllers of the paper's experiment.
///
/// The declaration order is part of every trial's noise seed (`experiment::run_episode`):
/// reordering the variants changes the experiment's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Best WRT, open loop, perfect information: the nominal goal WRT placed at the true pose.
    PerfectInfo,
    /// Best WRT, open loop, imperfect information: placed once at the initial most likely pose.
    OpenLoop,
    /// The hand-written script of guarded moves.
    GuardedScript,
    /// Robust execution of the nominal goal WRT (Section 3.4).
    Robust,
    /// Robust execution with information gathering (Section 3.6).
    RobustIg,
    /// Beyond the paper: the first action of a receding-horizon search in belief space
    /// ([`super::lookahead`]), re-planned after every observation.
    Lookahead,
    /// Beyond the paper: the selection rule of Section 3.6 with the goal-directed information
    /// gain ([`super::goal_info_gain`]) as its information term.
    GoalDirected,
}

impl ControllerKind {
    /// Every controller, in the paper's order.
    pub const ALL: [ControllerKind; 7] = [
        ControllerKind::PerfectInfo,
        ControllerKind::OpenLoop,
        ControllerKind::GuardedScript,
        ControllerKind::Robust,
        ControllerKind::RobustIg,
        ControllerKind::Lookahead,
        ControllerKind::GoalDirected,
    ];

    /// The name used in config files, CSV files and on the command line (`robust-ig`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::PerfectInfo => "perfect-info",
            ControllerKind::OpenLoop => "open-loop",
            ControllerKind::GuardedScript => "guarded-script",
            ControllerKind::Robust => "robust",
            ControllerKind::RobustIg => "robust-ig",
            ControllerKind::Lookahead => "lookahead",
            ControllerKind::GoalDirected => "goal-directed",
        }
    }
}

/// Parameters shared by the belief-based controllers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// The selection rule (delta and the failure penalty c).
    pub selection: SelectionParams,
    /// Most trajectories to execute before giving up.
    pub max_attempts: usize,
}

impl std::str::FromStr for ControllerKind {
    type Err = Error;

    /// The controller of a [`ControllerKind::name`].
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) listing the names.
    fn from_str(s: &str) -> Result<ControllerKind> {
        ControllerKind::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = ControllerKind::ALL.iter().map(|c| c.name()).collect();
                Error::invalid_config(
                    "controller",
                    format!("{s:?} is not one of {}", names.join(", ")),
                )
            })
    }
}

/// The index of the first goal trajectory: the nominal one of the open-loop and robust controllers.
pub(crate) fn nominal_goal(models: &impl WrtModels) -> Option<usize> {
    models.roles().iter().position(|r| *r == Role::Goal)
}

/// Best WRT open loop: the first goal WRT feasible at `e`, in library order (the intended grasp
/// first, then those that cover the poses where it is infeasible), placed once at `e` (the true
/// pose for perfect information, the initial most likely pose otherwise), no belief update.
///
/// # Errors
/// Errors of the world.
pub fn run_open_loop(
    models: &impl WrtModels,
    world: &mut impl TrueWorld,
    b: Belief,
    e: &Pose2,
) -> Result<Episode> {
    let mut goals = (0..models.roles().len()).filter(|&i| models.roles()[i] == Role::Goal);
    let Some(first) = goals.next() else {
        return Ok(Episode {
            decisions: vec![],
            ending: Ending::GaveUp,
            belief: b,
        });
    };
    let Some(g) = std::iter::once(first)
        .chain(goals)
        .find(|&i| models.feasible(i, e))
    else {
        return Ok(Episode {
            decisions: vec![],
            ending: Ending::Infeasible,
            belief: b,
        });
    };
    let start = Instant::now();
    let placed = models.placed(g, e);
    let (p_goal, fp, uncovered) = (
        goal_probability(&b, &placed),
        failure_probability(&b, &placed),
        uncovered_probability(&b, &placed),
    );
    let decide_seconds = start.elapsed().as_secs_f64();
    let executed = world.execute(g, e)?;
    let ending = match executed.outcome {
        Outcome::Failed => Ending::Knocked,
        Outcome::Ended { goal: true } => Ending::Success,
        Outcome::Ended { goal: false } => Ending::WrongGrasp,
    };
    let entropy_after = b.entropy();
    Ok(Episode {
        decisions: vec![Decision {
            planned: Planned {
                wrt: g,
                chosen_for: Role::Goal,
                placed_at: *e,
                goal_probability: p_goal,
                failure_probability: fp,
                uncovered_probability: uncovered,
                info_gain: None,
                info_gains: vec![],
                decide_seconds,
            },
            executed,
            entropy_after,
            support_after: b.cells().len(),
        }],
        ending,
        belief: b,
    })
}
