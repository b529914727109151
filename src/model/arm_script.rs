//! The guarded script (controller 3) on the simulated arm: each step is one guarded
//! straight-line Cartesian move of the simulator, started where the previous one stopped.
//!
//! # Inverse kinematics
//! A move is a [`Trajectory`] with one via-point run with [`Simulator::execute_from`] from the
//! joint angles the previous move ended at, so the arm follows the straight line with an IK
//! solve every [`SimConfig::max_tool_step`](crate::sim::SimConfig::max_tool_step) of travel
//! (finer near obstacles), each seeded by the previous, and a branch flip larger than
//! `max_joint_step` makes the move infeasible. The hand keeps the goal WRT's orientation and
//! preshape throughout; the script only translates it.

use super::ArmTrueWorld;
use super::arm_outcome::outcome;
use crate::policy::{GuardedScript, Outcome, ScriptEnd, ScriptRun, ScriptStep, ScriptWorld};
use crate::sim::{Environment, MotionEnd, Simulator, Trajectory};
use crate::world::Pose2;
use crate::wrt::Wrt;
use crate::{Error, Result};
use nalgebra::{Isometry3, Translation3};

/// The simulated arm runs guarded scripts.
impl ScriptWorld for ArmTrueWorld<'_> {
    /// Runs the script on the simulator (see [`run_script`]); reporting noise
    /// plays no part, since the script reads no measurement.
    fn execute_script(
        &mut self,
        script: &GuardedScript,
        goal: usize,
        e: &Pose2,
    ) -> Result<ScriptRun> {
        let height = self.table_height();
        run_script(
            self.models().simulator(),
            self.environment(),
            &self.models().wrts()[goal],
            script,
            e,
            height,
            &self.true_pose().to_isometry(height),
        )
    }
}

/// Runs `script` in `env` (the object at `true_object`): from the simulator's home pose to
/// `goal`'s first via-point placed at `e` (the pre-grasp pose), then each step, scoring the
/// final grasp with `goal`'s predicate ([`outcome`]).
///
/// # Behaviour
/// A step's move that ends on a sensed touch goes on to the next step only if the step expects
/// a touch ([`GuardedScript::touch_expected`]); an unsensed contact ends the run as knocked, an
/// unreachable part of a move as infeasible.
///
/// # Errors
/// `InvalidConfig` when `goal` has no via-point or goal predicate; errors of the simulator.
pub fn run_script(
    sim: &Simulator,
    env: &Environment,
    goal: &Wrt,
    script: &GuardedScript,
    e: &Pose2,
    table_height: f64,
    true_object: &Isometry3<f64>,
) -> Result<ScriptRun> {
    let (Some(approach), Some(_)) = (goal.via.first(), &goal.goal) else {
        return Err(Error::invalid_config(
            format!("wrt `{}`", goal.name),
            "a guarded script needs a goal WRT with via-points and a goal predicate",
        ));
    };
    let frame = e.to_isometry(table_height);
    let relative = |tool: &Isometry3<f64>| (true_object.inverse() * tool).translation.vector;
    let pregrasp = Trajectory::new(vec![frame * approach.isometry()], goal.preshape, false)
        .map_err(|err| Error::invalid_config(format!("wrt `{}`", goal.name), err))?;
    let mut exec = sim.execute(&pregrasp, env)?;
    let mut touched = Vec::new();
    let ended = |end, tool: &Isometry3<f64>, touched| ScriptRun {
        end,
        touched,
        final_position: relative(tool),
    };
    if let Some(end) = stopped(&exec.outcome, None, false) {
        return Ok(ended(end, &exec.tool_pose, touched));
    }
    let moves = script.displacements();
    for (k, step) in script.steps().iter().enumerate() {
        let tool = exec.tool_pose;
        let close = *step == ScriptStep::Close;
        let shift = Translation3::from(frame.rotation * moves[k]);
        let target = Isometry3::from_parts(shift * tool.translation, tool.rotation);
        let t = Trajectory::new(vec![target], goal.preshape, close)?;
        exec = sim.execute_from(&t, env, &exec.joints)?;
        if close {
            let end = match outcome(&exec, goal, true_object) {
                _ if matches!(exec.outcome, MotionEnd::Infeasible { .. }) => {
                    ScriptEnd::Infeasible { step: Some(k) }
                }
                Outcome::Failed => ScriptEnd::Knocked { step: Some(k) },
                Outcome::Ended { goal } => ScriptEnd::Closed { goal },
            };
            return Ok(ended(end, &exec.tool_pose, touched));
        }
        if matches!(exec.outcome, MotionEnd::Contact(_)) {
            touched.push(k);
        }
        if let Some(end) = stopped(&exec.outcome, Some(k), script.touch_expected(k)) {
            return Ok(ended(end, &exec.tool_pose, touched));
        }
    }
    unreachable!("a validated script ends with its close step")
}

/// The end of the run if move `step`'s outcome stops the script.
fn stopped(o: &MotionEnd, step: Option<usize>, touch_expected: bool) -> Option<ScriptEnd> {
    match o {
        MotionEnd::Completed => None,
        MotionEnd::Contact(_) if touch_expected => None,
        MotionEnd::Contact(_) => Some(ScriptEnd::UnexpectedTouch { step }),
        MotionEnd::Failed { .. } => Some(ScriptEnd::Knocked { step }),
        MotionEnd::Infeasible { .. } => Some(ScriptEnd::Infeasible { step }),
    }
}
