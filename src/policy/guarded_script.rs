//! Controller 3 of the paper's experiment (Section 4): a hand-generated, fixed script of guarded
//! moves ("move -x 20 cm or until touch, back off 1 cm, ..., close fingers").
//!
//! The script is a list of Cartesian moves of the hand relative to where it is, in the frame of
//! the object estimate the script is placed at, run from a pre-grasp pose: the goal WRT's first
//! via-point (its approach pose) placed at the initial most likely pose. It reads no belief and
//! makes no decision; the touches only stop the moves, and where they stop them is what corrects
//! the pose error. Success is judged by the goal WRT's own predicate in the true world.
//!
//! Scripts are written per object in the `[guarded_script.<object>]` tables of
//! `config/experiment.toml`; see [`ScriptConfig`].

use super::{Ending, Episode, Role, WrtModels};
use crate::belief::Belief;
use crate::world::Pose2;
use crate::{Error, Result};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Longest move or back-off a script may ask for, metres: the WAM reaches about a metre, so a
/// longer one is almost surely in centimetres or millimetres.
pub const MAX_MOVE: f64 = 1.0;

/// One step of a script as written in config: exactly one of `move`, `back_off`, `close`.
///
/// ```toml
/// steps = [
///   { move = [0.0, 0.07, 0.0], until_touch = true },   # +y 7 cm or until touch
///   { back_off = 0.0065 },                              # back off 0.65 cm
///   { close = true },                                   # close the fingers
/// ]
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptStepConfig {
    /// Hand translation `[dx, dy, dz]` in the estimate's object frame, metres.
    #[serde(rename = "move", default, skip_serializing_if = "Option::is_none")]
    pub move_by: Option<[f64; 3]>,
    /// With `move`: whether a touch is expected to end the move (default `false`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until_touch: Option<bool>,
    /// Distance to move back against the previous move's direction, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_off: Option<f64>,
    /// `true`: close the fingers where the hand is (must be the last step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub close: Option<bool>,
}

/// A script as written in config: its steps, in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptConfig {
    /// The steps.
    pub steps: Vec<ScriptStepConfig>,
}

/// One validated step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScriptStep {
    /// A guarded straight-line move of the hand by `by` (estimate frame, metres). A sensed touch
    /// always stops it; with `until_touch` the script goes on from there, without it the touch
    /// was not expected and the script is abandoned.
    Move {
        /// Translation in the estimate's object frame, metres.
        by: Vector3<f64>,
        /// Whether a touch is an expected end of the move.
        until_touch: bool,
    },
    /// A guarded move of this many metres back along the previous move's direction; a touch on
    /// the way abandons the script.
    BackOff(f64),
    /// Close the fingers where the hand is, then score the grasp.
    Close,
}

/// A validated guarded script: moves and back-offs, ending with [`ScriptStep::Close`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ScriptConfig", into = "ScriptConfig")]
pub struct GuardedScript {
    steps: Vec<ScriptStep>,
}

impl GuardedScript {
    /// Checks a script config; `origin` names it in errors (e.g.
    /// `config/experiment.toml: guarded_script.pitcher`).
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming `origin`, the step
    /// and the field when: a step has none or more than one of `move`, `back_off`, `close`;
    /// `until_touch` is given without `move`; a value is not finite; a move or back-off is longer
    /// than [`MAX_MOVE`] (units are metres, REP 103); a back-off is not positive or does not
    /// follow a non-zero move; `close` is not `true`, not last, or missing.
    pub fn new(config: &ScriptConfig, origin: &str) -> Result<GuardedScript> {
        let mut steps = Vec::with_capacity(config.steps.len());
        let mut moved = false;
        for (i, s) in config.steps.iter().enumerate() {
            let at = |field: &str| format!("{origin}: steps[{i}].{field}");
            let given = [s.move_by.is_some(), s.back_off.is_some(), s.close.is_some()];
            if given.iter().filter(|g| **g).count() != 1 {
                return Err(Error::invalid_config(
                    format!("{origin}: steps[{i}]"),
                    "needs exactly one of `move`, `back_off`, `close`",
                ));
            }
            if s.until_touch.is_some() && s.move_by.is_none() {
                return Err(Error::invalid_config(
                    at("until_touch"),
                    "only a `move` step can end on a touch",
                ));
            }
            let step = match (s.move_by, s.back_off, s.close) {
                (Some(m), ..) => {
                    let by = Vector3::from(m);
                    check_length(&at("move"), by.norm(), &m)?;
                    moved = by.norm() > 0.0;
                    ScriptStep::Move {
                        by,
                        until_touch: s.until_touch.unwrap_or(false),
                    }
                }
                (_, Some(d), _) => {
                    check_length(&at("back_off"), d, &[d])?;
                    if d <= 0.0 {
                        return Err(Error::invalid_config(
                            at("back_off"),
                            format!("must be positive, got {d}"),
                        ));
                    }
                    if !moved {
                        return Err(Error::invalid_config(
                            at("back_off"),
                            "must follow a non-zero `move` (it backs off along that move)",
                        ));
                    }
                    ScriptStep::BackOff(d)
                }
                (.., Some(c)) => {
                    if !c {
                        return Err(Error::invalid_config(
                            at("close"),
                            "must be `true` (leave the step out not to close)",
                        ));
                    }
                    if i + 1 != config.steps.len() {
                        return Err(Error::invalid_config(
                            at("close"),
                            "must be the last step: the script ends with the grasp",
                        ));
                    }
                    ScriptStep::Close
                }
                (None, None, None) => unreachable!("exactly one field is given (checked above)"),
            };
            steps.push(step);
        }
        if steps.last() != Some(&ScriptStep::Close) {
            return Err(Error::invalid_config(
                format!("{origin}: steps"),
                "a script must end with `{ close = true }`",
            ));
        }
        Ok(GuardedScript { steps })
    }

    /// The steps, in order; the last is [`ScriptStep::Close`].
    pub fn steps(&self) -> &[ScriptStep] {
        &self.steps
    }

    /// The translation of each step in the estimate frame, metres: a move's `by`, a back-off's
    /// distance against the previous move, zero for the close.
    pub fn displacements(&self) -> Vec<Vector3<f64>> {
        let mut last = Vector3::zeros();
        self.steps
            .iter()
            .map(|s| match *s {
                ScriptStep::Move { by, .. } => {
                    if by.norm() > 0.0 {
                        last = by.normalize();
                    }
                    by
                }
                ScriptStep::BackOff(d) => -last * d,
                ScriptStep::Close => Vector3::zeros(),
            })
            .collect()
    }

    /// Whether a touch that stops step `k` lets the script go on.
    pub fn touch_expected(&self, k: usize) -> bool {
        matches!(
            self.steps.get(k),
            Some(ScriptStep::Move {
                until_touch: true,
                ..
            })
        )
    }
}

impl TryFrom<ScriptConfig> for GuardedScript {
    type Error = Error;

    fn try_from(config: ScriptConfig) -> Result<GuardedScript> {
        GuardedScript::new(&config, "guarded_script")
    }
}

impl From<GuardedScript> for ScriptConfig {
    fn from(script: GuardedScript) -> ScriptConfig {
        let steps = script
            .steps
            .iter()
            .map(|s| match *s {
                ScriptStep::Move { by, until_touch } => ScriptStepConfig {
                    move_by: Some(by.into()),
                    until_touch: Some(until_touch),
                    ..ScriptStepConfig::default()
                },
                ScriptStep::BackOff(d) => ScriptStepConfig {
                    back_off: Some(d),
                    ..ScriptStepConfig::default()
                },
                ScriptStep::Close => ScriptStepConfig {
                    close: Some(true),
                    ..ScriptStepConfig::default()
                },
            })
            .collect();
        ScriptConfig { steps }
    }
}

fn check_length(field: &str, length: f64, values: &[f64]) -> Result<()> {
    if !values.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid_config(
            field,
            format!("must be finite, got {values:?}"),
        ));
    }
    if length > MAX_MOVE {
        return Err(Error::invalid_config(
            field,
            format!(
                "{length} m is longer than {MAX_MOVE} m: distances are metres (REP 103); was \
                 this given in centimetres or millimetres?"
            ),
        ));
    }
    Ok(())
}

/// How a script run ended in the true world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScriptEnd {
    /// The fingers closed; whether the grasp satisfies the goal predicate.
    Closed {
        /// The goal WRT's predicate on the final grasp, in the true world.
        goal: bool,
    },
    /// An unsensed contact (in the move of step `step`, or while closing) knocked the object.
    /// `step` is `None` for the move from home to the pre-grasp pose.
    Knocked {
        /// Index of the step, `None` for the approach from home.
        step: Option<usize>,
    },
    /// The arm cannot follow the straight-line move of step `step` (inverse kinematics failed
    /// or would flip branch); `None` for the approach from home.
    Infeasible {
        /// Index of the step, `None` for the approach from home.
        step: Option<usize>,
    },
    /// A touch stopped a move that expected none (a back-off, a move without `until_touch`, or
    /// the approach from home); the script was abandoned there.
    UnexpectedTouch {
        /// Index of the step, `None` for the approach from home.
        step: Option<usize>,
    },
}

impl ScriptEnd {
    /// The episode ending: success, wrong grasp, knocked, infeasible, or gave up (an
    /// unexpected touch).
    pub fn ending(self) -> Ending {
        match self {
            ScriptEnd::Closed { goal: true } => Ending::Success,
            ScriptEnd::Closed { goal: false } => Ending::WrongGrasp,
            ScriptEnd::Knocked { .. } => Ending::Knocked,
            ScriptEnd::Infeasible { .. } => Ending::Infeasible,
            ScriptEnd::UnexpectedTouch { .. } => Ending::GaveUp,
        }
    }
}

/// What running a script in the true world gave.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptRun {
    /// How it ended.
    pub end: ScriptEnd,
    /// Indices of the steps a touch stopped, in order.
    pub touched: Vec<usize>,
    /// Tool pose in the true object's frame where the hand ended (after closing, if it closed):
    /// position, metres.
    pub final_position: Vector3<f64>,
}

/// A world that can run a guarded script: the simulated arm, or a real one.
pub trait ScriptWorld {
    /// Runs `script` from the pre-grasp pose of goal WRT `goal` placed at `e`, scored by that
    /// WRT's goal predicate.
    ///
    /// # Errors
    /// By default [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig): the world
    /// cannot run scripts (the point robot). Implementations: whatever stops the world from
    /// executing.
    fn execute_script(
        &mut self,
        script: &GuardedScript,
        goal: usize,
        e: &Pose2,
    ) -> Result<ScriptRun> {
        let _ = (script, goal, e);
        Err(Error::invalid_config(
            "controllers",
            "this world cannot run a guarded script",
        ))
    }
}

/// Runs `script` once from the pre-grasp pose of the nominal goal WRT placed at `e` (the
/// initial most likely pose), without updating `b`.
///
/// # Returns
/// An [`Episode`] with no decisions (the script makes none), the ending of
/// [`ScriptEnd::ending`] and the belief as given.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) when the models have no goal
/// WRT or the world cannot run scripts; errors of the world.
pub fn run_guarded_script(
    models: &impl WrtModels,
    world: &mut impl ScriptWorld,
    script: &GuardedScript,
    b: Belief,
    e: &Pose2,
) -> Result<Episode> {
    let Some(goal) = models.roles().iter().position(|r| *r == Role::Goal) else {
        return Err(Error::invalid_config(
            "guarded_script",
            "the script is scored by a goal WRT and the library has none",
        ));
    };
    let run = world.execute_script(script, goal, e)?;
    Ok(Episode {
        decisions: vec![],
        ending: run.end.ending(),
        belief: b,
    })
}
