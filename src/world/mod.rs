//! The world the robot acts in: the pose of an object resting on a table.

pub mod pose;

pub use pose::Pose2;
