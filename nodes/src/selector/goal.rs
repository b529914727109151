//! The episode as a ROS 2 action (`wrt_msgs/action/ExecuteGrasp`, served at
//! [`EXECUTE_GRASP`](crate::topics::EXECUTE_GRASP)): what a goal asks for, checked against the
//! node's parameter declarations, and the feedback and result that an episode's statuses give.
//! Pure functions: the node's loop ([`super::node`]) does the DDS part.

use ros2_client::ParameterValue;
use ros2_client::action::GoalEndStatus;
use wrt::belief::Delta;
use wrt_msgs::msg::{ExecuteGraspFeedback, ExecuteGraspGoal, ExecuteGraspResult, ExecutionStatus};

use super::node::controller_mode;
use super::{BeliefSummary, CANCELED, SelectorSettings};
use crate::ros::params::ParamTable;
use crate::wire::Rejected;

/// The settings an episode runs with for `goal`: `node`'s, with each goal field that is not
/// empty or zero in its place. Each value is checked against the node's declaration of the
/// parameter of the same name in `table` (so a goal can ask for nothing the parameter could not
/// be set to); `object` is the object the node's models are for.
///
/// # Errors
/// [`Rejected`] naming the goal field and why: a controller that is not one of the node's, a
/// `max_attempts` or `delta` out of its parameter's range (a NaN included), another object.
pub fn episode_settings(
    goal: &ExecuteGraspGoal,
    node: &SelectorSettings,
    table: &ParamTable,
    object: &str,
) -> Result<SelectorSettings, Rejected> {
    let field = |name: &str, value: ParameterValue| {
        table
            .validate(name, &value, true)
            .map_err(|e| Rejected(format!("goal field {name}: {e}; goal rejected")))
    };
    let mut s = node.clone();
    if !goal.controller.is_empty() {
        field(
            "controller",
            ParameterValue::String(goal.controller.clone()),
        )?;
        s.mode = controller_mode(&goal.controller)
            .map_err(|e| Rejected(format!("goal field controller: {e}; goal rejected")))?;
    }
    if goal.max_attempts != 0 {
        field(
            "max_attempts",
            ParameterValue::Integer(i64::from(goal.max_attempts)),
        )?;
        s.controller.max_attempts = goal.max_attempts as usize;
    }
    if goal.delta != 0.0 {
        field("delta", ParameterValue::Double(goal.delta))?;
        s.controller.selection.delta = Delta::new(goal.delta)
            .map_err(|e| Rejected(format!("goal field delta: {e}; goal rejected")))?;
    }
    if !goal.object.is_empty() && goal.object != object {
        return Err(Rejected(format!(
            "goal field object: {:?}, but this wrt_selector's models are for {object:?}; goal \
             rejected",
            goal.object
        )));
    }
    Ok(s)
}

/// The feedback of one decision: its status.
pub fn feedback(status: &ExecutionStatus) -> ExecuteGraspFeedback {
    ExecuteGraspFeedback {
        status: status.clone(),
    }
}

/// The result of an episode whose final status is `end`, standing on the belief `belief` (the
/// latest the selector took), and how the goal ends: succeeded on success, canceled when
/// canceled, aborted otherwise (the server gave up on it).
pub fn result(
    end: &ExecutionStatus,
    belief: Option<&BeliefSummary>,
) -> (GoalEndStatus, ExecuteGraspResult) {
    let status = if end.success {
        GoalEndStatus::Succeeded
    } else if end.ending == CANCELED {
        GoalEndStatus::Canceled
    } else {
        GoalEndStatus::Aborted
    };
    let mut r = ExecuteGraspResult {
        success: end.success,
        ending: end.ending.clone(),
        detail: end.detail.clone(),
        attempts: end.attempt,
        ..ExecuteGraspResult::default()
    };
    if let Some(b) = belief {
        r.belief_command_id = b.command_id;
        r.most_likely_pose = b.most_likely_pose.clone();
        r.entropy = b.entropy;
        r.goal_probability = b.goal_probability;
        r.failed_probability = b.failed_probability;
    }
    (status, r)
}
