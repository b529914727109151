//! The estimate as a tf2 frame, for RViz and Foxglove (see [`crate::tf`]).

use wrt::policy::WrtModels;
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::tf2_msgs::TFMessage;

use super::{ContactReader, Estimator};
use crate::tf::{OBJECT_ESTIMATE_FRAME, planar_frame};

impl<M: WrtModels + ContactReader> Estimator<M> {
    /// `/tf`: the most likely pose `w*(b)` (the centre of the most probable cell, `/wrt/belief`'s
    /// `most_likely_pose`, where the executive places its trajectories) as the frame
    /// [`OBJECT_ESTIMATE_FRAME`] in `frame_id`, stamped `stamp`; `None` before a prior and when
    /// all the mass is on the knocked state.
    pub fn object_frame(&self, stamp: Time, frame_id: &str) -> Option<TFMessage> {
        let w = self.belief()?.most_likely_pose()?;
        Some(TFMessage {
            transforms: vec![planar_frame(frame_id, OBJECT_ESTIMATE_FRAME, stamp, &w)],
        })
    }
}
