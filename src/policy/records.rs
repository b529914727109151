//! What an episode leaves behind: each decision, what followed it, and why the episode ended.

use super::{Executed, Role};
use crate::belief::Belief;
use crate::world::Pose2;
use serde::{Deserialize, Serialize};

/// Why an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ending {
    /// The final grasp satisfies the goal in the true world.
    Success,
    /// The last grasp was believed good but misses the goal in the true world (or an open-loop
    /// grasp missed it).
    WrongGrasp,
    /// An unsensed contact knocked the object.
    Knocked,
    /// No trajectory was feasible at the most likely pose.
    Infeasible,
    /// The attempt budget ran out, nothing could be chosen, or a guarded script met a touch
    /// where it expected none.
    GaveUp,
    /// A reading had zero likelihood under the belief (the model did not cover what happened).
    ImpossibleObservation,
}

impl Ending {
    /// The name used in CSV files and statuses (`success`, `gave-up`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Ending::Success => "success",
            Ending::WrongGrasp => "wrong-grasp",
            Ending::Knocked => "knocked",
            Ending::Infeasible => "infeasible",
            Ending::GaveUp => "gave-up",
            Ending::ImpossibleObservation => "impossible-observation",
        }
    }
}

/// A decision before it is executed: what to run, where, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// Index of the trajectory to execute.
    pub wrt: usize,
    /// Why it was chosen: to reach the goal, or to gain information. Not the trajectory's own
    /// role: with `goals_inform` a goal trajectory can be chosen for what its contacts tell
    /// ([`Choice::Information`](super::Choice::Information)), and then it is an information
    /// action.
    pub chosen_for: Role,
    /// The estimate `w*(b)` it is placed at.
    pub placed_at: Pose2,
    /// Its goal probability under the belief it was chosen on.
    pub goal_probability: f64,
    /// Its failure probability under that belief.
    pub failure_probability: f64,
    /// The mass of that belief where its model has no prediction
    /// ([`uncovered_probability`](super::uncovered_probability): relative transforms beyond its
    /// table); the update reads it uninformatively and counts it neither good nor knocked.
    pub uncovered_probability: f64,
    /// Its information gain, nats, when the rule computed it.
    pub info_gain: Option<f64>,
    /// The information gain of every trajectory the rule scored, by trajectory index.
    pub info_gains: Vec<(usize, f64)>,
    /// Wall time of the decision (selection, not execution), seconds.
    pub decide_seconds: f64,
}

/// One decision and what followed.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// What was decided, on the belief before executing.
    pub planned: Planned,
    /// What the true world did.
    pub executed: Executed,
    /// Entropy after the update, nats.
    pub entropy_after: f64,
    /// Cells with mass after the update.
    pub support_after: usize,
}

/// A whole episode of one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The decisions, in order.
    pub decisions: Vec<Decision>,
    /// How it ended.
    pub ending: Ending,
    /// The belief at the end.
    pub belief: Belief,
}

impl Episode {
    /// Trajectories executed.
    pub fn executions(&self) -> usize {
        self.decisions.len()
    }

    /// Trajectories executed because they were chosen for information (whatever their own role).
    pub fn information_actions(&self) -> usize {
        self.decisions
            .iter()
            .filter(|d| d.planned.chosen_for == Role::Information)
            .count()
    }
}
