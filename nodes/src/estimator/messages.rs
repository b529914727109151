//! Conversions between the estimator's state and ROS messages.

use nalgebra::Matrix3;
use wrt::belief::{Belief, GaussianPrior, ObservationFn};
use wrt::policy::WrtModels;
use wrt::policy::{Role, goal_probability};
use wrt::world::Pose2;
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::geometry_msgs::{
    Point, Pose, Pose2D, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion, Vector3,
};
use wrt_msgs::msg::Belief as BeliefMsg;
use wrt_msgs::std_msgs::{ColorRGBA, Header};
use wrt_msgs::visualization_msgs::{Marker, MarkerArray};

use super::{ContactReader, Estimator};
use crate::convert::{grid_msg, header, pose2d, quaternion_yaw, yaw_quaternion};
use crate::wire::Rejected;

/// Rows (and columns) of x, y and yaw in a ROS 6 x 6 pose covariance (x, y, z, roll, pitch, yaw).
const XY_YAW: [usize; 3] = [0, 1, 5];

/// The prior a vision estimate describes: mean (x, y, yaw of the pose), standard deviations the
/// square roots of the covariance's x, y and yaw variances (the core's prior has independent
/// axes, so the off-diagonal terms only take part in the positive-definiteness check).
///
/// # Errors
/// [`Rejected`] naming the field: a non-finite position or orientation, a zero quaternion, a
/// non-finite covariance entry, or an (x, y, yaw) block that is not symmetric positive definite.
///
/// # Example
/// ```
/// use wrt_msgs::geometry_msgs::PoseWithCovarianceStamped;
/// let mut m = PoseWithCovarianceStamped::default();
/// m.pose.pose.position.x = 0.6;
/// m.pose.covariance[0] = 0.03f64.powi(2);
/// m.pose.covariance[7] = 0.03f64.powi(2);
/// m.pose.covariance[35] = 0.1f64.powi(2);
/// let p = wrt_nodes::estimator::prior_from_estimate(&m).unwrap();
/// assert!((p.std[0] - 0.03).abs() < 1e-15 && p.mean.x == 0.6);
/// m.pose.covariance[35] = 0.0;
/// assert!(wrt_nodes::estimator::prior_from_estimate(&m).is_err());
/// ```
pub fn prior_from_estimate(msg: &PoseWithCovarianceStamped) -> Result<GaussianPrior, Rejected> {
    let reject =
        |why: String| Rejected(format!("initial estimate refused: {why}; belief unchanged"));
    let p = &msg.pose.pose.position;
    let q = &msg.pose.pose.orientation;
    if ![p.x, p.y, p.z].iter().all(|v| v.is_finite()) {
        return Err(reject(format!(
            "pose.position ({}, {}, {}) is not finite",
            p.x, p.y, p.z
        )));
    }
    let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    if !(norm.is_finite() && norm > 1e-9) {
        return Err(reject(format!(
            "pose.orientation ({}, {}, {}, {}) is not a rotation",
            q.x, q.y, q.z, q.w
        )));
    }
    let yaw = quaternion_yaw(q);
    let c = &msg.pose.covariance;
    if let Some((i, v)) = c.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(reject(format!("pose.covariance[{i}] is {v}")));
    }
    let m = Matrix3::from_fn(|r, k| c[XY_YAW[r] * 6 + XY_YAW[k]]);
    for r in 0..3 {
        for k in 0..r {
            let (a, b) = (m[(r, k)], m[(k, r)]);
            if (a - b).abs() > 1e-12 * a.abs().max(b.abs()).max(1e-12) {
                return Err(reject(format!(
                    "pose.covariance is not symmetric: [{}] = {a} but [{}] = {b}",
                    XY_YAW[r] * 6 + XY_YAW[k],
                    XY_YAW[k] * 6 + XY_YAW[r]
                )));
            }
        }
    }
    if m.cholesky().is_none() {
        return Err(reject(format!(
            "the (x, y, yaw) block of pose.covariance is not positive definite: {:?}",
            [m[(0, 0)], m[(1, 1)], m[(2, 2)]]
        )));
    }
    Ok(GaussianPrior {
        mean: Pose2::new(p.x, p.y, yaw),
        std: [m[(0, 0)].sqrt(), m[(1, 1)].sqrt(), m[(2, 2)].sqrt()],
    })
}

/// How the outputs are drawn; read from the node's parameters before each publish.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    /// The frame of the grid, the pose estimate and the markers.
    pub frame_id: String,
    /// Most marker spheres (the most probable cells).
    pub max_markers: usize,
    /// Diameter of the sphere of the most probable cell (m); a cell's sphere has the volume of
    /// that one times its probability ratio.
    pub marker_diameter: f64,
    /// Height per radian of theta at which a cell's sphere is drawn, so a 3-D view shows the
    /// theta axis (m/rad; 0 draws every sphere on the table).
    pub marker_theta_height: f64,
}

/// The three messages the estimator publishes after a change.
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    /// `/wrt/belief`.
    pub belief: BeliefMsg,
    /// `/wrt/pose_estimate`; `None` when all the mass is on the knocked state.
    pub pose: Option<PoseWithCovarianceStamped>,
    /// `/wrt/belief_markers`.
    pub markers: MarkerArray,
}

impl<M: WrtModels + ContactReader> Estimator<M> {
    /// `P_b(G)` of the first goal WRT placed at the most likely pose (0 without a goal WRT or
    /// when all mass is on the knocked state): what the executive's goal test reads.
    pub fn goal_probability(&self, b: &Belief) -> f64 {
        let goal = self.models.roles().iter().position(|r| *r == Role::Goal);
        match (goal, b.most_likely_pose()) {
            (Some(g), Some(e)) => {
                let placed = self.models.placed(g, &e);
                // Groups every cell at once, in parallel, where the models integrate over cells.
                placed.prepare(b.cells());
                goal_probability(b, &placed)
            }
            _ => 0.0,
        }
    }

    /// The messages describing the current belief, stamped `stamp`, or `None` before a prior:
    /// [`Estimator::belief_message`], then [`Estimator::pose_and_markers`].
    pub fn outputs(&self, stamp: Time, settings: &OutputSettings) -> Option<Outputs> {
        let belief = self.belief_message(stamp.clone(), &settings.frame_id)?;
        let (pose, markers) = self.pose_and_markers(stamp, settings)?;
        Some(Outputs {
            belief,
            pose,
            markers,
        })
    }

    /// `/wrt/belief` for the current belief, or `None` before a prior: what the executive waits
    /// for, so the node builds and publishes it before the pose estimate and the markers.
    pub fn belief_message(&self, stamp: Time, frame_id: &str) -> Option<BeliefMsg> {
        let b = self.belief.as_ref()?;
        let g = b.grid();
        let (ml_pose, ml_p) = match b.most_likely() {
            Some(c) => (pose2d(&g.center(c)), b.prob(c)),
            None => (Pose2D::default(), 0.0),
        };
        Some(BeliefMsg {
            header: header(stamp, frame_id),
            command_id: self.last_command,
            grid: grid_msg(g),
            most_likely_pose: ml_pose,
            most_likely_probability: ml_p,
            entropy: b.entropy(),
            goal_probability: self.goal_probability(b),
            failed_probability: b.failed(),
            cell_indices: b.cells().to_vec(),
            probabilities: b.masses().to_vec(),
        })
    }

    /// `/wrt/pose_estimate` (`None` when all the mass is on the knocked state) and
    /// `/wrt/belief_markers` for the current belief, or `None` before a prior.
    pub fn pose_and_markers(
        &self,
        stamp: Time,
        settings: &OutputSettings,
    ) -> Option<(Option<PoseWithCovarianceStamped>, MarkerArray)> {
        let b = self.belief.as_ref()?;
        let header = header(stamp, &settings.frame_id);
        let pose = b.moments().ok().map(|m| {
            let mut covariance = [0.0; 36];
            for r in 0..3 {
                for k in 0..3 {
                    covariance[XY_YAW[r] * 6 + XY_YAW[k]] = m.covariance[(r, k)];
                }
            }
            PoseWithCovarianceStamped {
                header: header.clone(),
                pose: PoseWithCovariance {
                    pose: Pose {
                        position: Point {
                            x: m.mean.x,
                            y: m.mean.y,
                            z: 0.0,
                        },
                        orientation: yaw_quaternion(m.mean.theta),
                    },
                    covariance,
                },
            }
        });
        Some((pose, markers(b, &header, settings)))
    }
}

/// The indices of the `k` most probable cells of `mass`, most probable first (ties to the lower
/// index): a partial selection, then a sort of those `k` only, so a belief of many cells costs
/// `O(n + k log k)`, not a sort of every cell.
fn most_probable(mass: &[f64], k: usize) -> Vec<usize> {
    let by_mass = |&i: &usize, &j: &usize| mass[j].total_cmp(&mass[i]).then(i.cmp(&j));
    let mut order: Vec<usize> = (0..mass.len()).collect();
    if k < order.len() {
        if k > 0 {
            order.select_nth_unstable_by(k - 1, by_mass);
        }
        order.truncate(k);
    }
    order.sort_unstable_by(by_mass);
    order
}

/// A DELETEALL marker (so spheres of cells that lost their mass vanish) then one sphere per cell,
/// most probable first, at most `max_markers`.
fn markers(b: &Belief, header: &Header, s: &OutputSettings) -> MarkerArray {
    let mass = b.masses();
    let order = most_probable(mass, s.max_markers);
    let top = order.first().map_or(1.0, |&i| mass[i]);
    let mut out = vec![Marker {
        header: header.clone(),
        ns: "belief".into(),
        action: Marker::DELETEALL,
        ..Marker::default()
    }];
    for (id, &i) in order.iter().enumerate() {
        let p = b.grid().center(b.cells()[i]);
        let ratio = mass[i] / top;
        let d = s.marker_diameter * ratio.cbrt();
        out.push(Marker {
            header: header.clone(),
            ns: "belief".into(),
            id: id as i32,
            r#type: Marker::SPHERE,
            action: Marker::ADD,
            pose: Pose {
                position: Point {
                    x: p.x,
                    y: p.y,
                    z: p.theta * s.marker_theta_height,
                },
                orientation: Quaternion::default(),
            },
            scale: Vector3 { x: d, y: d, z: d },
            color: ColorRGBA {
                r: 1.0,
                g: (1.0 - ratio) as f32,
                b: 0.0,
                a: (0.3 + 0.7 * ratio) as f32,
            },
            ..Marker::default()
        });
    }
    MarkerArray { markers: out }
}

#[cfg(test)]
mod tests {
    use super::most_probable;

    /// The partial selection must give exactly what a full sort gave, ties included.
    #[test]
    fn most_probable_cells_are_those_of_a_full_sort() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mass: Vec<f64> = (0..2000)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                // few distinct values, so that many cells tie
                (state % 37) as f64 * 0.01
            })
            .collect();
        let mut sorted: Vec<usize> = (0..mass.len()).collect();
        sorted.sort_by(|&i, &j| mass[j].total_cmp(&mass[i]).then(i.cmp(&j)));
        for k in [0, 1, 2, 36, 500, 1999, 2000, 5000] {
            assert_eq!(
                most_probable(&mass, k),
                sorted[..k.min(mass.len())],
                "k = {k}"
            );
        }
        assert!(most_probable(&[], 3).is_empty());
    }
}
