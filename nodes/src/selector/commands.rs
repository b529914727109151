//! How a backend writes a decision as a `TrajectoryCommand`: the WRT's name, `tau(e)` as joint
//! via-points, whether the hand closes at the end.

use wrt::probe::models::ProbeModels;
use wrt::world::Pose2;
use wrt_msgs::builtin_interfaces::Duration;
use wrt_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};

use crate::estimator::{ArmReader, PROBE_TRAVEL_JOINT};

/// What a backend adds to a decision to make it a command for the arm.
pub trait CommandWriter {
    /// The name of trajectory `wrt` in the WRT library (what commands and statuses carry).
    fn wrt_name(&self, wrt: usize) -> &str;

    /// `tau(e)`: the joint via-points of trajectory `wrt` placed at estimate `e`.
    ///
    /// # Errors
    /// A message naming the trajectory and why it has no joint path at `e` (an unreachable
    /// via-point).
    fn joint_path(&self, wrt: usize, e: &Pose2) -> std::result::Result<JointTrajectory, String>;

    /// Whether the hand closes at the end of trajectory `wrt` (a grasp).
    fn close_hand(&self, wrt: usize) -> bool;
}

/// The point robot's one "joint" is the distance travelled along the probe: its path is 0 then
/// the probe's length (one second apart, only the order matters); it has no hand.
impl CommandWriter for ProbeModels {
    fn wrt_name(&self, wrt: usize) -> &str {
        &self.probes()[wrt].name
    }

    fn joint_path(&self, wrt: usize, _e: &Pose2) -> std::result::Result<JointTrajectory, String> {
        let length = self.probes()[wrt].length;
        let point = |sec: i32, at: f64| JointTrajectoryPoint {
            positions: vec![at],
            time_from_start: Duration { sec, nanosec: 0 },
            ..JointTrajectoryPoint::default()
        };
        Ok(JointTrajectory {
            joint_names: vec![PROBE_TRAVEL_JOINT.into()],
            points: vec![point(0, 0.0), point(1, length)],
            ..JointTrajectory::default()
        })
    }

    fn close_hand(&self, _wrt: usize) -> bool {
        false
    }
}

/// The arm's path is the seven WAM joints at each via-point of `tau(e)`, by inverse kinematics
/// from home, exactly as `sim_arm` and a real WAM adapter read it (see
/// [`crate::sim_arm::trajectory_command`]).
impl CommandWriter for ArmReader {
    fn wrt_name(&self, wrt: usize) -> &str {
        &self.models().wrts()[wrt].name
    }

    fn joint_path(&self, wrt: usize, e: &Pose2) -> std::result::Result<JointTrajectory, String> {
        let m = self.models();
        let w = &m.wrts()[wrt];
        crate::sim_arm::trajectory_command(m.simulator(), w, e, m.table_height(), 0)
            .map(|c| c.trajectory)
            .map_err(|err| {
                format!(
                    "WRT {} has no joint path at ({:.4}, {:.4}, {:.4}): {err}",
                    w.name, e.x, e.y, e.theta
                )
            })
    }

    fn close_hand(&self, wrt: usize) -> bool {
        self.models().wrts()[wrt].close
    }
}
