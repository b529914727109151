//! Conversions between the estimator's state and ROS messages.

use std::cmp::Reverse;

use nalgebra::Matrix3;
use wrt::belief::{Belief, GaussianPrior, ObservationFn};
use wrt::policy::WrtModels;
use wrt::policy::{Role, goal_probability};
use wrt::world::Pose2;
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::geometry_msgs::{
    Point, Pose, Pose2D, PoseWithCovariance, PoseWithCovarianceStamped, Vector3,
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
    /// that one times its probability ratio, its diameter rounded up to a
    /// [`MARKER_SIZE_STEPS`]th of this.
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
    /// `P_b(G)` of the first goal WRT placed at `most_likely`, the centre of `b`'s most likely
    /// cell (0 without a goal WRT or when all mass is on the knocked state, `None`): what the
    /// executive's goal test reads.
    pub fn goal_probability(&self, b: &Belief, most_likely: Option<Pose2>) -> f64 {
        let goal = self.models.roles().iter().position(|r| *r == Role::Goal);
        match (goal, most_likely) {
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
        let ml = b.most_likely();
        let ml_centre = ml.map(|c| g.center(c));
        Some(BeliefMsg {
            header: header(stamp, frame_id),
            command_id: self.last_command,
            grid: grid_msg(g),
            most_likely_pose: ml_centre.as_ref().map_or_else(Pose2D::default, pose2d),
            most_likely_probability: ml.map_or(0.0, |c| b.prob(c)),
            entropy: b.entropy(),
            goal_probability: self.goal_probability(b, ml_centre),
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
/// index), in `O(n + k log k)` rather than a sort of every cell:
/// - a threshold from a sample of every [`SAMPLE_STRIDE`]th mass, a little below where the
///   `k`-th should fall;
/// - the cells at or above it (all of them when fewer than `k` are);
/// - a partial selection of the `k` best of those, and a sort of those `k` only.
///
/// All on the masses' order keys, integers compared in registers.
fn most_probable(mass: &[f64], k: usize) -> Vec<usize> {
    // `f64::total_cmp`'s order as an integer.
    let key = |m: f64| {
        let b = m.to_bits() as i64;
        b ^ ((((b >> 63) as u64) >> 1) as i64)
    };
    let k = k.min(mass.len());
    if k == 0 {
        return Vec::new();
    }
    let above = |t: i64| -> Vec<(Reverse<i64>, usize)> {
        mass.iter()
            .enumerate()
            .map(|(i, &m)| (Reverse(key(m)), i))
            .filter(|&(Reverse(km), _)| km >= t)
            .collect()
    };
    let mut chosen = match sampled_threshold(mass, k, key) {
        Some(t) => above(t),
        None => Vec::new(),
    };
    if chosen.len() < k {
        // No sample, or an unlucky one: every cell is a candidate.
        chosen = above(i64::MIN);
    }
    if chosen.len() > k {
        chosen.select_nth_unstable(k - 1);
        chosen.truncate(k);
    }
    chosen.sort_unstable();
    chosen.into_iter().map(|(_, i)| i).collect()
}

/// Every this many masses, one goes into [`most_probable`]'s sample.
const SAMPLE_STRIDE: usize = 8;

/// A key that about `k` plus a margin of the masses reach, from the keys of every
/// [`SAMPLE_STRIDE`]th mass; `None` when the sample is too small to save anything.
fn sampled_threshold(mass: &[f64], k: usize, key: impl Fn(f64) -> i64) -> Option<i64> {
    let mut sample: Vec<i64> = mass
        .iter()
        .step_by(SAMPLE_STRIDE)
        .map(|&m| key(m))
        .collect();
    // The sample's count above the k-th has a spread of about its square root: two of those and
    // a few more put the threshold below the k-th in nearly every belief.
    let expected = k as f64 / SAMPLE_STRIDE as f64;
    let rank = (expected + 2.0 * expected.sqrt() + 4.0).ceil() as usize;
    if rank * 2 > sample.len() {
        return None;
    }
    let n = sample.len();
    Some(*sample.select_nth_unstable(n - rank).1)
}

/// Sizes a sphere can take: its diameter is rounded up to the next of this many equal steps of
/// `marker_diameter`, so that the spheres of one size go out as one list.
pub const MARKER_SIZE_STEPS: usize = 10;

/// A DELETEALL marker (so spheres of cells that lost their mass vanish), then the `max_markers`
/// most probable cells as `SPHERE_LIST`s, one per sphere size, the largest first, each list's
/// spheres most probable first with a colour each. A cell's sphere has the volume of the most
/// probable cell's times its probability ratio, its diameter rounded up to the next of
/// [`MARKER_SIZE_STEPS`] steps. A list is one object to RViz and a point and a colour per sphere
/// on the wire, where a marker per sphere was a header, two strings and some thirty fields (500
/// of them took 113 µs to encode, a third of the probe's update; the lists take 9 µs).
fn markers(b: &Belief, header: &Header, s: &OutputSettings) -> MarkerArray {
    let mass = b.masses();
    let order = most_probable(mass, s.max_markers);
    let top = order.first().map_or(1.0, |&i| mass[i]);
    let steps = MARKER_SIZE_STEPS as f64;
    let mut out = vec![Marker {
        header: header.clone(),
        ns: "belief".into(),
        action: Marker::DELETEALL,
        ..Marker::default()
    }];
    // The cells come most probable first, so each one's size step is at most the one before's.
    let mut step = MARKER_SIZE_STEPS;
    for &i in &order {
        let ratio = mass[i] / top;
        // Diameter `step / steps` of the largest holds a volume ratio up to its cube.
        while step > 1 && ratio <= ((step - 1) as f64 / steps).powi(3) {
            step -= 1;
        }
        if out.len() == 1 || out[out.len() - 1].id != step as i32 {
            let d = s.marker_diameter * step as f64 / steps;
            out.push(Marker {
                header: header.clone(),
                ns: "belief".into(),
                id: step as i32,
                r#type: Marker::SPHERE_LIST,
                action: Marker::ADD,
                scale: Vector3 { x: d, y: d, z: d },
                color: ColorRGBA {
                    r: 1.0,
                    g: 1.0,
                    b: 1.0,
                    a: 1.0,
                },
                ..Marker::default()
            });
        }
        let list = out.last_mut().expect("a list was pushed above");
        let p = b.grid().center(b.cells()[i]);
        list.points.push(Point {
            x: p.x,
            y: p.y,
            z: p.theta * s.marker_theta_height,
        });
        list.colors.push(ColorRGBA {
            r: 1.0,
            g: (1.0 - ratio) as f32,
            b: 0.0,
            a: (0.3 + 0.7 * ratio) as f32,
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

    /// A sample that holds only the largest masses puts the threshold above the `k`-th: every
    /// cell must then be a candidate, not only the few above it.
    #[test]
    fn most_probable_cells_survive_a_sample_of_only_the_largest() {
        let mass: Vec<f64> = (0..4000)
            .map(|i| {
                if i % super::SAMPLE_STRIDE == 0 {
                    1.0 + i as f64
                } else {
                    0.5 / (1.0 + i as f64)
                }
            })
            .collect();
        let mut sorted: Vec<usize> = (0..mass.len()).collect();
        sorted.sort_by(|&i, &j| mass[j].total_cmp(&mass[i]).then(i.cmp(&j)));
        for k in [1, 100, 499, 500, 501, 1000] {
            assert_eq!(most_probable(&mass, k), sorted[..k], "k = {k}");
        }
    }
}
