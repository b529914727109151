//! What `sim_arm` tells RViz and Foxglove: the URDF it simulates on `/robot_description` and
//! its link frames on `/tf` and `/tf_static`, as `robot_state_publisher` would from the joint
//! states it streams (see [`crate::tf`]).

use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::std_msgs::String as StringMsg;
use wrt_msgs::tf2_msgs::TFMessage;

use super::{Sample, SimArm};
use crate::tf::{LinkFrames, TRUE_POSE_FRAME, planar_frame};

impl SimArm {
    /// `/robot_description`: the URDF text the simulated robot was read from (the shipped
    /// `assets/urdf/wam7_bh8.urdf`, built into the binary, which [`Simulator::wam_bh8`]
    /// loads).
    ///
    /// [`Simulator::wam_bh8`]: wrt::sim::Simulator::wam_bh8
    pub fn robot_description(&self) -> StringMsg {
        StringMsg {
            data: wrt::shipped::WAM_BH8_URDF.to_owned(),
        }
    }

    /// The link frames of the simulated robot's tree.
    pub fn link_frames(&self) -> LinkFrames {
        LinkFrames::new(self.sim.robot().tree())
    }

    /// `/tf` for sample `s` stamped `stamp` (the stamp of its joint states): the frames of the
    /// moving joints' links and, with `true_pose`, the hidden true pose as
    /// [`TRUE_POSE_FRAME`] under the settings' `frame_id`.
    pub fn tf_message(
        &self,
        frames: &LinkFrames,
        s: &Sample,
        stamp: Time,
        true_pose: bool,
    ) -> TFMessage {
        let values = self.sim.robot().joint_values(&s.arm, &s.hand);
        let mut m = frames.moving_frames(&values, stamp.clone());
        if true_pose {
            m.transforms.push(planar_frame(
                &self.settings.frame_id,
                TRUE_POSE_FRAME,
                stamp,
                &self.true_pose,
            ));
        }
        m
    }
}
