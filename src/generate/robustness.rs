//! Kinematic robustness of a WRT (Section 3.7, step 5 in part): over how much of the
//! uncertainty region its placement `tau(e)` can be executed at all.

use crate::belief::{CellIndex, Grid};
use crate::robot::{ArmConfig, Robot};
use crate::world::Pose2;
use crate::wrt::Wrt;
use crate::{Error, Result};
use rayon::prelude::*;

/// The cell centres of `grid`, the poses a belief over it can take.
pub fn region_poses(grid: &Grid) -> Vec<Pose2> {
    (0..grid.len())
        .map(|c| grid.center(c as CellIndex))
        .collect()
}

/// The fraction of the poses `e` in `region` for which `tau(e)` has an inverse-kinematics path
/// from `home` ([`Wrt::joint_path`], no branch flip larger than `max_joint_step`).
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming `region` when it is
/// empty or holds a non-finite pose, or naming `max_joint_step` when it is not a positive angle.
///
/// # Performance
/// One IK path per pose, in parallel (rayon); the result does not depend on the thread count.
pub fn feasible_fraction(
    wrt: &Wrt,
    robot: &Robot,
    region: &[Pose2],
    table_height: f64,
    home: &ArmConfig,
    max_joint_step: f64,
) -> Result<f64> {
    if region.is_empty() {
        return Err(Error::invalid_config("region", "has no pose"));
    }
    if let Some(bad) = region.iter().find(|e| !e.is_finite()) {
        return Err(Error::invalid_config(
            "region",
            format!("holds a non-finite pose {bad:?}"),
        ));
    }
    if !(max_joint_step.is_finite() && max_joint_step > 0.0) {
        return Err(Error::invalid_config(
            "max_joint_step",
            format!("must be a positive angle, got {max_joint_step}"),
        ));
    }
    let feasible = region
        .par_iter()
        .filter(|e| {
            wrt.joint_path(robot, e, table_height, home, max_joint_step)
                .is_ok()
        })
        .count();
    Ok(feasible as f64 / region.len() as f64)
}
