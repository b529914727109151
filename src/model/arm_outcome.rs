//! The arm's result function `R_tau(e, w)`: how a simulated execution ends, judged by the WRT's
//! goal predicate in the true world.

use crate::policy::Outcome;
use crate::sim::{Execution, MotionEnd};
use crate::wrt::Wrt;
use nalgebra::Isometry3;

/// `R_tau(e, w)` with the goal predicate applied: `Failed` on an unsensed contact; otherwise the
/// goal holds when the trajectory ran to its end and closed and the WRT's predicate
/// ([`Wrt::goal_holds`]) holds on the final tool pose relative to the true object and the
/// elements touching after closing.
pub fn outcome(exec: &Execution, wrt: &Wrt, true_object: &Isometry3<f64>) -> Outcome {
    match &exec.outcome {
        MotionEnd::Failed { .. } => Outcome::Failed,
        MotionEnd::Contact(_) | MotionEnd::Infeasible { .. } => Outcome::Ended { goal: false },
        MotionEnd::Completed => {
            let Some(closing) = &exec.closing else {
                return Outcome::Ended { goal: false };
            };
            let relative = true_object.inverse() * exec.tool_pose;
            Outcome::Ended {
                goal: wrt.goal_holds(&relative, |element| {
                    closing.readings.iter().any(|r| r.element == element)
                }),
            }
        }
    }
}
