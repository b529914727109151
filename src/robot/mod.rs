//! The robot: a 7-DOF Barrett WAM carrying a BH8-280 Barrett Hand.
//!
//! [`Robot`] is read from a URDF (the project's own `assets/urdf/wam7_bh8.urdf`, embedded by
//! [`Robot::wam_bh8`]) and offers forward kinematics of every link, inverse kinematics of the
//! tool frame, the hand's coupled fingers, and the collision elements the guarded-move
//! simulator sweeps, each marked sensed or unsensed.
//!
//! # Frames (REP 103: metres, radians)
//! * **Base frame** `wam/base_link`: the project's world frame. DH frame 0 of the WAM: origin at
//!   the shoulder centre (J1 and J2 axes meet), z up along J1, x forward towards the table. The
//!   base housing hangs below it to z = -0.35 m.
//! * **Link frames** of the arm: the link after joint i carries DH frame i-1 turned by `q_i`
//!   about its z axis (Spong DH table of Barrett's manual), so every arm joint turns about z.
//!   `wam/wrist_palm_link` is DH frame 7, the wrist flange.
//! * **Tool frame** `bhand/tool_link`: the palm centre on the palm surface, 0.08 m out from
//!   the flange; z out of the palm (the approach direction); x from F3 towards F1/F2.
//! * **Fingers**: F1 and F2 spread about axes at y = +/-0.025 m; each flexion axis lies
//!   0.05 m outwards from its knuckle, so at spread 0 F3 flexes at x = -0.05 m and F1/F2 at
//!   x = +0.05 m (about 0.08 m between the inner faces when the fingers stand upright).
//! * **Finger link frames**: z along the finger, x the normal of its inner (sensed) face,
//!   flexion about +y. Proximal angle 0 is the flat, fully open hand (fingers radial in the
//!   palm plane, inner faces along the approach axis), 90 degrees stands a finger along the
//!   approach axis, 140 degrees folds it over the palm.
//!
//! # Joint names
//! As the Barrett ROS driver publishes them on `/wam/joint_states` and `/bhand/joint_states`:
//! [`ARM_JOINT_NAMES`] for the arm; `bhand/finger_1/prox_joint` (the spread; F2's
//! `bhand/finger_2/prox_joint` mimics it), `bhand/finger_<n>/med_joint` (the proximal link)
//! and `bhand/finger_<n>/dist_joint` (the distal link, a mimic of `med_joint`).
//!
//! # Sensing
//! See [`body`]: the inner pads of every finger link and the fingertips are sensed, the palm is
//! not (as in the paper's hand); a contact on anything unsensed knocks the object.

pub mod body;
pub mod chain;
pub mod hand;
pub mod tree;

pub use body::{Body, SensorId, Surface};
pub use chain::{ARM_DOF, ArmChain, ArmConfig, IK_POSITION_TOLERANCE, IK_ROTATION_TOLERANCE};
pub use hand::{Closing, Finger, FingerStop, Hand, HandConfig};
pub use tree::{Joint, JointKind, Link, Mimic, Tree};

use crate::error::{Error, ErrorKind, Result};
use nalgebra::Isometry3;
use std::path::Path;
use std::sync::OnceLock;

/// The arm joints, base first, in the Barrett driver's names.
pub const ARM_JOINT_NAMES: [&str; ARM_DOF] = [
    "wam/base_yaw_joint",
    "wam/shoulder_pitch_joint",
    "wam/shoulder_yaw_joint",
    "wam/elbow_pitch_joint",
    "wam/wrist_yaw_joint",
    "wam/wrist_pitch_joint",
    "wam/palm_yaw_joint",
];

/// The hand's base link, bolted to the wrist flange.
pub const PALM_LINK: &str = "bhand/palm_link";
/// The tool frame's link: palm centre on the palm surface, z the approach direction.
pub const TOOL_LINK: &str = "bhand/tool_link";
/// The spread joint (F1's; F2's mirrors it).
pub const SPREAD_JOINT: &str = "bhand/finger_1/prox_joint";
/// The proximal-link joints of F1, F2, F3.
pub const PROXIMAL_JOINTS: [&str; 3] = [
    "bhand/finger_1/med_joint",
    "bhand/finger_2/med_joint",
    "bhand/finger_3/med_joint",
];
/// The distal-link joints of F1, F2, F3 (mimics of the proximal ones).
pub const DISTAL_JOINTS: [&str; 3] = [
    "bhand/finger_1/dist_joint",
    "bhand/finger_2/dist_joint",
    "bhand/finger_3/dist_joint",
];

/// The preferred "ready" posture: the tool frame about 0.56 m in front of the shoulder and
/// 0.075 m above it, palm facing down (tool z within 0.1 degree of -base z), elbow up and bent,
/// every joint well inside its limits and away from the singularities at J4 = 0 and J6 = 0.
pub const HOME: [f64; ARM_DOF] = [0.0, 0.6, 0.0, 1.9, 0.0, 0.64, 0.0];

/// The [`HOME`] posture as an [`ArmConfig`].
pub fn home() -> ArmConfig {
    ArmConfig::from(HOME)
}

/// The project's robot model, embedded at compile time.
const WAM_BH8_URDF: &str = crate::shipped::WAM_BH8_URDF;

/// Poses of one finger's two links in the tool frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerLinkPoses {
    /// The proximal link (`med_link`) frame.
    pub proximal: Isometry3<f64>,
    /// The distal link frame.
    pub distal: Isometry3<f64>,
}

/// A WAM arm with a Barrett Hand, read from a URDF.
///
/// # Example
/// ```
/// use nalgebra::Isometry3;
/// use wrt::robot::{HandConfig, Robot, home};
///
/// let robot = Robot::wam_bh8();
/// // 5 cm lower than the ready pose, palm still facing down.
/// let target = Isometry3::translation(0.0, 0.0, -0.05) * robot.tool_pose(&home());
/// let q = robot.ik(&target, &home())?;
/// assert!(robot.within_limits(&q));
/// assert!((robot.tool_pose(&q).translation.vector - target.translation.vector).norm() < 1e-6);
/// // every collision element placed in the base frame, ready for parry queries.
/// let placed = robot.body_poses(&q, &HandConfig::OPEN);
/// assert_eq!(placed.len(), robot.bodies().len());
/// # Ok::<(), wrt::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Robot {
    name: String,
    tree: Tree,
    bodies: Vec<Body>,
    arm: ArmChain,
    arm_names: [String; ARM_DOF],
    hand: Hand,
    tool_link: usize,
    palm_link: usize,
    hand_bodies: Vec<usize>,
    finger_bodies: [Vec<usize>; 3],
    /// Joints from the palm link down to each finger's distal link.
    finger_paths: [Vec<usize>; 3],
    /// The palm link frame in the tool frame.
    palm_in_tool: Isometry3<f64>,
    /// SHA-256 of the URDF text the model was read from: what off-line tables are keyed on.
    urdf_digest: [u8; 32],
}

impl Robot {
    /// The project's WAM + BH8-280 model (`assets/urdf/wam7_bh8.urdf`, embedded).
    ///
    /// Parsed once per process and cloned (shapes are shared, so a clone is cheap).
    ///
    /// # Panics
    /// Only if the embedded asset is broken, which the test suite rules out.
    pub fn wam_bh8() -> Robot {
        static WAM: OnceLock<Robot> = OnceLock::new();
        WAM.get_or_init(|| {
            Robot::from_urdf_named(WAM_BH8_URDF, "assets/urdf/wam7_bh8.urdf")
                .expect("the embedded WAM URDF is valid (tested)")
        })
        .clone()
    }

    /// Reads a robot from URDF text.
    ///
    /// # Errors
    /// `Parse` if urdf-rs cannot read the XML (including unknown joint types); `InvalidModel`
    /// if the kinematic tree is broken (missing link, cycle, two roots, unsupported joint
    /// type, bad mimic) or lacks the WAM/BH8 joints and links named in this module.
    pub fn from_urdf_str(urdf: &str) -> Result<Robot> {
        Robot::from_urdf_named(urdf, "<urdf string>")
    }

    /// Reads a robot from a URDF file.
    ///
    /// # Errors
    /// `Io` if the file cannot be read, else as [`Robot::from_urdf_str`], naming the file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Robot> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path.display(), e))?;
        Robot::from_urdf_named(&text, &path.display().to_string())
    }

    fn from_urdf_named(text: &str, origin: &str) -> Result<Robot> {
        let urdf = urdf_rs::read_from_string(text).map_err(|e| Error::parse(origin, e))?;
        let tree = Tree::from_urdf(&urdf, origin)?;
        let bodies = body::bodies_from_urdf(&urdf, &tree, origin)?;
        let bad = |reason: String| Error::invalid_model(origin, reason);
        let link = |name: &str| {
            tree.link_index(name)
                .ok_or_else(|| bad(format!("link `{name}` is missing")))
        };
        let joint = |name: &str| {
            tree.joint_index(name)
                .ok_or_else(|| bad(format!("joint `{name}` is missing")))
        };
        let tool_link = link(TOOL_LINK)?;
        let palm_link = link(PALM_LINK)?;
        let arm = ArmChain::new(&tree, &ARM_JOINT_NAMES, tool_link, origin)?;
        let arm_names = ARM_JOINT_NAMES.map(String::from);

        let tool_path = tree.path_to(tool_link);
        let palm_depth = tree.path_to(palm_link).len();
        if !tree.is_descendant(tool_link, palm_link) {
            return Err(bad(format!(
                "link `{TOOL_LINK}` is not on the hand `{PALM_LINK}`"
            )));
        }
        let palm_to_tool = tool_path[palm_depth..]
            .iter()
            .fold(Isometry3::identity(), |t, &j| t * tree.joints[j].origin);
        let palm_in_tool = palm_to_tool.inverse();

        let spread_joint = joint(SPREAD_JOINT)?;
        let spread_limits = revolute_limits(&tree, spread_joint, origin)?;
        let mut proximal_joints = [0; 3];
        let mut distal_joints = [0; 3];
        let mut proximal_links = [0; 3];
        let mut distal_links = [0; 3];
        let mut proximal_limits = [(0.0, 0.0); 3];
        let mut coupling = [(0.0, 0.0); 3];
        let mut finger_paths: [Vec<usize>; 3] = Default::default();
        let mut finger_bodies: [Vec<usize>; 3] = Default::default();
        for f in Finger::ALL {
            let k = f.index();
            let pj = joint(PROXIMAL_JOINTS[k])?;
            let dj = joint(DISTAL_JOINTS[k])?;
            proximal_limits[k] = revolute_limits(&tree, pj, origin)?;
            revolute_limits(&tree, dj, origin)?;
            if tree.joints[pj].mimic.is_some() {
                return Err(bad(format!(
                    "joint `{}` must not be a mimic",
                    PROXIMAL_JOINTS[k]
                )));
            }
            coupling[k] = match tree.joints[dj].mimic {
                Some(m) if m.joint == pj => (m.multiplier, m.offset),
                _ => {
                    return Err(bad(format!(
                        "joint `{}` must mimic `{}` (the distal coupling)",
                        DISTAL_JOINTS[k], PROXIMAL_JOINTS[k]
                    )));
                }
            };
            proximal_joints[k] = pj;
            distal_joints[k] = dj;
            proximal_links[k] = tree.joints[pj].child;
            distal_links[k] = tree.joints[dj].child;
            let path = tree.path_to(distal_links[k]);
            if !tree.is_descendant(distal_links[k], palm_link) {
                return Err(bad(format!(
                    "finger {} is not on `{PALM_LINK}`",
                    f.number()
                )));
            }
            let path = path[palm_depth..].to_vec();
            for &j in &path {
                let jt = &tree.joints[j];
                let allowed = jt.kind == JointKind::Fixed
                    || j == pj
                    || j == dj
                    || (f != Finger::F3 && j == spread_joint)
                    || (f == Finger::F2 && jt.mimic.is_some_and(|m| m.joint == spread_joint));
                if !allowed {
                    return Err(bad(format!(
                        "joint `{}` on finger {} is neither its spread, proximal nor distal joint",
                        jt.name,
                        f.number()
                    )));
                }
            }
            if f != Finger::F3
                && !path.iter().any(|&j| {
                    j == spread_joint
                        || tree.joints[j]
                            .mimic
                            .is_some_and(|m| m.joint == spread_joint)
                })
            {
                return Err(bad(format!(
                    "finger {} does not move with the spread joint `{SPREAD_JOINT}`",
                    f.number()
                )));
            }
            finger_paths[k] = path;
            finger_bodies[k] = (0..bodies.len())
                .filter(|&b| {
                    bodies[b].link == proximal_links[k] || bodies[b].link == distal_links[k]
                })
                .collect();
        }
        for b in &bodies {
            let Surface::Sensed(sensor) = b.surface else {
                continue;
            };
            let expected = match sensor {
                SensorId::ProximalPad(f) => proximal_links[f.index()],
                SensorId::DistalPad(f) | SensorId::Fingertip(f) => distal_links[f.index()],
                SensorId::Palm => palm_link,
            };
            if b.link != expected {
                return Err(bad(format!(
                    "collision `{}` names sensor {sensor:?} but is on link `{}`, not `{}`",
                    b.name, b.link_name, tree.links[expected].name
                )));
            }
        }
        let hand_bodies = (0..bodies.len())
            .filter(|&b| tree.is_descendant(bodies[b].link, palm_link))
            .collect();
        Ok(Robot {
            name: urdf.name.clone(),
            tree,
            bodies,
            arm,
            arm_names,
            hand: Hand {
                spread_joint,
                proximal_joints,
                distal_joints,
                proximal_links,
                distal_links,
                spread_limits,
                proximal_limits,
                coupling,
            },
            tool_link,
            palm_link,
            hand_bodies,
            finger_bodies,
            finger_paths,
            palm_in_tool,
            urdf_digest: sha2::Digest::finalize(sha2::Digest::chain_update(
                <sha2::Sha256 as sha2::Digest>::new(),
                text.as_bytes(),
            ))
            .into(),
        })
    }

    /// SHA-256 of the URDF text this model was read from, so that whatever is computed from the
    /// model (the off-line tables) can be keyed on it.
    pub fn urdf_digest(&self) -> [u8; 32] {
        self.urdf_digest
    }

    /// The URDF robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The kinematic tree: links, joints (names, kinds, limits, mimics).
    pub fn tree(&self) -> &Tree {
        &self.tree
    }

    /// The arm chain (fast tool-frame kinematics).
    pub fn arm(&self) -> &ArmChain {
        &self.arm
    }

    /// The hand's joints, limits and coupling.
    pub fn hand(&self) -> &Hand {
        &self.hand
    }

    /// The arm joint names, base first.
    pub fn arm_joint_names(&self) -> &[String; ARM_DOF] {
        &self.arm_names
    }

    /// The arm joint limits `(lower, upper)`, radians.
    pub fn arm_limits(&self) -> (ArmConfig, ArmConfig) {
        (self.arm.lower, self.arm.upper)
    }

    /// Whether every arm joint of `q` is within its limits.
    pub fn within_limits(&self, q: &ArmConfig) -> bool {
        (0..ARM_DOF).all(|i| q[i] >= self.arm.lower[i] && q[i] <= self.arm.upper[i])
    }

    /// Index of the tool link in [`Robot::tree`].
    pub fn tool_link(&self) -> usize {
        self.tool_link
    }

    /// Index of the palm (hand base) link in [`Robot::tree`].
    pub fn palm_link(&self) -> usize {
        self.palm_link
    }

    /// The value of every joint (indexed as [`Tree::joints`]) for an arm and hand
    /// configuration, the mimic joints (F2 spread, distal links) derived from their leaders.
    pub fn joint_values(&self, arm: &ArmConfig, hand: &HandConfig) -> Vec<f64> {
        let mut values = vec![0.0; self.tree.joints.len()];
        for (i, &j) in self.arm.joints.iter().enumerate() {
            values[j] = arm[i];
        }
        values[self.hand.spread_joint] = hand.spread;
        for f in Finger::ALL {
            values[self.hand.proximal_joints[f.index()]] = hand.proximal[f.index()];
        }
        self.tree.apply_mimics(&mut values);
        values
    }

    /// Every link frame in the base frame (indexed as [`Tree::links`]).
    ///
    /// Configurations outside the limits are computed as given (geometry, not control).
    pub fn link_poses(&self, arm: &ArmConfig, hand: &HandConfig) -> Vec<Isometry3<f64>> {
        let values = self.joint_values(arm, hand);
        let mut out = vec![Isometry3::identity(); self.tree.links.len()];
        self.tree
            .link_poses_into(&values, &Isometry3::identity(), &mut out);
        out
    }

    /// The pose of the link named `name` in the base frame.
    ///
    /// # Errors
    /// `InvalidConfig` if no link has that name.
    pub fn link_pose(
        &self,
        name: &str,
        arm: &ArmConfig,
        hand: &HandConfig,
    ) -> Result<Isometry3<f64>> {
        let l = self
            .tree
            .link_index(name)
            .ok_or_else(|| Error::invalid_config("link", format!("no link named `{name}`")))?;
        Ok(self.link_poses(arm, hand)[l])
    }

    /// The tool frame in the base frame.
    ///
    /// # Performance
    /// Seven joint transforms, no allocation (see `benches/robot.rs`).
    pub fn tool_pose(&self, arm: &ArmConfig) -> Isometry3<f64> {
        self.arm.tool_pose(arm)
    }

    /// Every collision element; [`Robot::body_poses`] places them.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The pose in the base frame of every body of [`Robot::bodies`], in the same order.
    pub fn body_poses(&self, arm: &ArmConfig, hand: &HandConfig) -> Vec<Isometry3<f64>> {
        let links = self.link_poses(arm, hand);
        self.bodies
            .iter()
            .map(|b| links[b.link] * b.local)
            .collect()
    }

    /// Indices (into [`Robot::bodies`]) of the bodies on the hand: palm and fingers.
    pub fn hand_bodies(&self) -> &[usize] {
        &self.hand_bodies
    }

    /// The hand's bodies placed in the tool frame for `hand`: `(body index, pose)`.
    ///
    /// The simulator moves this rigid set along straight Cartesian paths of the tool frame.
    pub fn hand_body_poses(&self, hand: &HandConfig) -> Vec<(usize, Isometry3<f64>)> {
        let values = self.joint_values(&nalgebra::zero(), hand);
        let mut links = vec![Isometry3::identity(); self.tree.links.len()];
        self.tree
            .link_poses_into(&values, &Isometry3::identity(), &mut links);
        let tool_inv = links[self.tool_link].inverse();
        self.hand_bodies
            .iter()
            .map(|&b| {
                (
                    b,
                    tool_inv * links[self.bodies[b].link] * self.bodies[b].local,
                )
            })
            .collect()
    }

    /// Indices (into [`Robot::bodies`]) of the bodies on `finger`'s proximal and distal links.
    pub fn finger_bodies(&self, finger: Finger) -> &[usize] {
        &self.finger_bodies[finger.index()]
    }

    /// `finger`'s link frames in the tool frame at spread `spread` and proximal angle
    /// `proximal` (the distal angle follows the coupling). F3 ignores `spread`.
    ///
    /// The simulator sweeps a finger closed by varying `proximal`.
    pub fn finger_link_poses(&self, finger: Finger, spread: f64, proximal: f64) -> FingerLinkPoses {
        let k = finger.index();
        let hand = HandConfig {
            spread,
            proximal: [proximal; 3],
        };
        let mut t = self.palm_in_tool;
        let mut poses = FingerLinkPoses {
            proximal: t,
            distal: t,
        };
        for &j in &self.finger_paths[k] {
            let joint = &self.tree.joints[j];
            t *= joint.transform(self.hand_joint_value(j, &hand));
            if joint.child == self.hand.proximal_links[k] {
                poses.proximal = t;
            }
        }
        poses.distal = t;
        poses
    }

    /// `finger`'s bodies in the tool frame at `spread` and `proximal`: `(body index, pose)`.
    pub fn finger_body_poses(
        &self,
        finger: Finger,
        spread: f64,
        proximal: f64,
    ) -> Vec<(usize, Isometry3<f64>)> {
        let links = self.finger_link_poses(finger, spread, proximal);
        self.finger_bodies[finger.index()]
            .iter()
            .map(|&b| {
                let body = &self.bodies[b];
                let link = if body.link == self.hand.distal_links[finger.index()] {
                    links.distal
                } else {
                    links.proximal
                };
                (b, link * body.local)
            })
            .collect()
    }

    fn hand_joint_value(&self, j: usize, hand: &HandConfig) -> f64 {
        let direct = |j: usize| {
            if j == self.hand.spread_joint {
                hand.spread
            } else if let Some(k) = self.hand.proximal_joints.iter().position(|&p| p == j) {
                hand.proximal[k]
            } else {
                0.0
            }
        };
        match self.tree.joints[j].mimic {
            Some(m) => m.multiplier * direct(m.joint) + m.offset,
            None => direct(j),
        }
    }

    /// Inverse kinematics of the tool frame.
    ///
    /// Levenberg-Marquardt damped least squares on the 6-D pose error, with a null-space term
    /// that pulls the redundant 7th degree of freedom towards `seed` (so consecutive via-points
    /// stay on one branch) and pushes joints away from their limits; every iterate is clamped
    /// into the limits. The null-space term is dropped near convergence so it cannot bias the
    /// solution, which then converges to about 1e-12.
    ///
    /// If the descent from `seed` stalls (a local minimum against the limits), it is retried
    /// from 24 fixed, spread-out configurations and the first that converges is returned. Such
    /// a solution may lie on another branch than `seed`: [`Robot::ik_path`] rejects it as a
    /// branch flip. Over the whole joint space about 1 reachable pose in 1000 is still missed
    /// from [`HOME`]; from a seed within 0.1 rad of a solution none was missed in 5000.
    ///
    /// # Arguments
    /// * `target`: the tool frame wanted, in the base frame.
    /// * `seed`: the starting configuration, usually the previous via-point's (clamped into the
    ///   limits first).
    ///
    /// # Returns
    /// A configuration within the limits whose tool frame is within
    /// [`IK_POSITION_TOLERANCE`] and [`IK_ROTATION_TOLERANCE`] of `target`.
    ///
    /// # Errors
    /// `Unreachable` if no such configuration was found from `seed`; `InvalidConfig` if
    /// `target` or `seed` is not finite.
    ///
    /// # Performance
    /// No allocation; a few tens of 7x7 Cholesky solves (see `benches/robot.rs`).
    pub fn ik(&self, target: &Isometry3<f64>, seed: &ArmConfig) -> Result<ArmConfig> {
        self.arm.ik(target, seed, &self.arm_names)
    }

    /// Inverse kinematics of a sequence of via-points, each seeded by the previous solution.
    ///
    /// # Arguments
    /// * `targets`: tool frames in order.
    /// * `seed`: the configuration before the first via-point.
    /// * `max_joint_step`: the largest change of any joint between consecutive via-points,
    ///   radians; a bigger change means the solver jumped to another branch (e.g. the elbow
    ///   flipped), which a guarded move between the two could not follow.
    ///
    /// # Errors
    /// `Unreachable` naming the via-point index (and the joint, for a branch flip);
    /// `InvalidConfig` if `max_joint_step` is not positive or an input is not finite.
    pub fn ik_path(
        &self,
        targets: &[Isometry3<f64>],
        seed: &ArmConfig,
        max_joint_step: f64,
    ) -> Result<Vec<ArmConfig>> {
        if !(max_joint_step.is_finite() && max_joint_step > 0.0) {
            return Err(Error::invalid_config(
                "ik_path max_joint_step",
                format!("{max_joint_step} is not a positive angle"),
            ));
        }
        let mut prev = *seed;
        let mut out = Vec::with_capacity(targets.len());
        for (k, target) in targets.iter().enumerate() {
            let q = self.ik(target, &prev).map_err(|e| match e.kind() {
                ErrorKind::Unreachable => Error::unreachable(format!("via-point {k}: {e}")),
                _ => e,
            })?;
            let step = q - self.arm.clamp(&prev);
            let i = step.iamax();
            if step[i].abs() > max_joint_step {
                return Err(Error::unreachable(format!(
                    "via-point {k}: joint `{}` would move {:.3} rad from the previous via-point \
                     (bound {max_joint_step} rad): a branch flip",
                    self.arm_names[i], step[i]
                )));
            }
            out.push(q);
            prev = q;
        }
        Ok(out)
    }
}

fn revolute_limits(tree: &Tree, j: usize, origin: &str) -> Result<(f64, f64)> {
    match tree.joints[j].kind {
        JointKind::Revolute { lower, upper } => Ok((lower, upper)),
        _ => Err(Error::invalid_model(
            origin,
            format!("joint `{}` must be revolute", tree.joints[j].name),
        )),
    }
}
