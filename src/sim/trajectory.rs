//! The simulator's input: a world-relative trajectory placed in the robot frame.

use crate::error::{Error, Result};
use crate::robot::HandConfig;
use crate::world::Pose2;
use crate::wrt::Wrt;
use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

/// A grasp (or probe) trajectory: tool-frame via-points in the robot base frame, the finger
/// preshape held during the motion, and whether to close the hand after the last via-point.
///
/// The paper's world-relative trajectories are hand paths in the object frame; place one at a
/// believed object pose with [`Trajectory::placed`].
///
/// # Example
/// ```
/// use nalgebra::Isometry3;
/// use wrt::robot::HandConfig;
/// use wrt::sim::Trajectory;
///
/// let down = Isometry3::rotation(nalgebra::Vector3::x() * std::f64::consts::PI);
/// let t = Trajectory::new(
///     vec![Isometry3::translation(0.55, 0.0, -0.1) * down],
///     HandConfig::OPEN,
///     false,
/// )?;
/// assert_eq!(t.via_points().len(), 1);
/// # Ok::<(), wrt::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    via_points: Vec<Isometry3<f64>>,
    preshape: HandConfig,
    close: bool,
}

impl Trajectory {
    /// A validated trajectory.
    ///
    /// # Arguments
    /// * `via_points`: tool frames (`bhand/tool_link`) in the robot base frame, visited in
    ///   order after the start configuration.
    /// * `preshape`: the hand configuration held during every move.
    /// * `close`: whether to close the fingers once the last via-point is reached (a grasp).
    ///
    /// # Errors
    /// `InvalidTrajectory` if there are no via-points or a via-point is not finite (naming its
    /// index); `InvalidConfig` if the preshape is not finite.
    pub fn new(via_points: Vec<Isometry3<f64>>, preshape: HandConfig, close: bool) -> Result<Self> {
        let t = Trajectory {
            via_points,
            preshape,
            close,
        };
        t.validate()?;
        Ok(t)
    }

    /// Checks the invariants of [`Trajectory::new`] (for values built by deserialisation).
    ///
    /// # Errors
    /// As [`Trajectory::new`].
    pub fn validate(&self) -> Result<()> {
        if self.via_points.is_empty() {
            return Err(Error::invalid_trajectory(
                "via_points",
                "a trajectory needs at least one via-point",
            ));
        }
        for (k, v) in self.via_points.iter().enumerate() {
            let t = v.translation.vector;
            let r = v.rotation.coords;
            if !t.iter().chain(r.iter()).all(|x| x.is_finite()) {
                return Err(Error::invalid_trajectory(
                    format!("via_points[{k}]"),
                    format!(
                        "pose translation {:?} / rotation {:?} is not finite",
                        t.as_slice(),
                        r.as_slice()
                    ),
                ));
            }
        }
        self.preshape.validate()
    }

    /// This trajectory with every via-point mapped by `frame * via_point`: an object-frame hand
    /// path placed at the object frame `frame` (e.g. `Pose2::to_isometry(table_height)` of
    /// the most likely pose).
    ///
    /// # Errors
    /// `InvalidTrajectory` if `frame` is not finite.
    pub fn placed(&self, frame: &Isometry3<f64>) -> Result<Trajectory> {
        let t = Trajectory {
            via_points: self.via_points.iter().map(|v| frame * v).collect(),
            preshape: self.preshape,
            close: self.close,
        };
        t.validate().map_err(|e| {
            Error::invalid_trajectory("placed frame", format!("{frame:?} gives {e}"))
        })?;
        Ok(t)
    }

    /// `tau(e)` of a library trajectory as a simulator input: `wrt`'s via-points placed at the
    /// object pose `e` on a table whose top is at `table_height`, with its preshape and
    /// closing.
    ///
    /// # Errors
    /// As [`Trajectory::new`] (a WRT without via-points, a non-finite `e` or height).
    pub fn from_wrt(wrt: &Wrt, e: &Pose2, table_height: f64) -> Result<Trajectory> {
        Trajectory::new(wrt.place(e, table_height), wrt.preshape, wrt.close)
            .map_err(|err| Error::invalid_trajectory(format!("wrt `{}`", wrt.name), err))
    }

    /// The via-points, tool frames in the robot base frame.
    pub fn via_points(&self) -> &[Isometry3<f64>] {
        &self.via_points
    }

    /// The hand configuration held during the motion.
    pub fn preshape(&self) -> &HandConfig {
        &self.preshape
    }

    /// Whether the hand closes after the last via-point.
    pub fn closes(&self) -> bool {
        self.close
    }
}
