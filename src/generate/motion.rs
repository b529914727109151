//! Step (4) of Section 3.7: collision-checked joint motions and an RRT-Connect planner.
//!
//! # The collision check and its sampling bound
//! A joint motion `a -> b` (straight in joint space) is accepted when every configuration on it
//! keeps the arm and hand at least `margin / 2` from the table and the object, and every
//! configuration it was sampled at at least `margin`. This is guaranteed, not sampled by luck:
//! for each arm joint `i`, [`Clearance`] bounds by `R_i` the distance from joint `i`'s axis to
//! any point of the bodies it moves (the sum of the link offsets down the chain plus the body's
//! offset and bounding radius, valid in every configuration), so along the motion no point moves
//! further than `M = sum_i |b_i - a_i| R_i` in total. From a sample at clearance `d >= margin`
//! the check advances by `(d - margin / 2) / M` of the motion (conservative advancement): big
//! steps in free space, at least `margin / (2 M)` near obstacles. Self-collision is not checked.

use crate::robot::{ARM_DOF, ArmConfig, HandConfig, Robot};
use crate::world::WorldBody;
use crate::{Error, Result};
use nalgebra::Isometry3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A robot body the arm moves, placed cheaply: on an arm link, or rigid with the tool frame
/// (the hand is held in one configuration).
#[derive(Debug, Clone, Copy)]
enum Mount {
    /// Fixed `offset` from the child frame of arm joint `joint` (index 0..7).
    Arm {
        joint: usize,
        offset: Isometry3<f64>,
    },
    /// Fixed `offset` from the tool frame.
    Tool { offset: Isometry3<f64> },
}

/// Distance queries of the arm and hand, in one hand configuration, against the world's bodies.
#[derive(Clone)]
pub struct Clearance {
    robot: Robot,
    hand: HandConfig,
    /// `(body index, where it is mounted)` for every body some arm joint moves.
    moving: Vec<(usize, Mount)>,
    /// Per arm joint: the fixed transform from the previous arm joint's child frame (or the base)
    /// to this joint's parent frame, and the joint itself.
    chain: Vec<(Isometry3<f64>, usize)>,
    /// `(pose, shape, world-frame bounding box)` of each world body.
    world: Vec<(Isometry3<f64>, SharedShape, Aabb)>,
    /// Bounding sphere `(centre in the body frame, radius)` of every robot body.
    spheres: Vec<(nalgebra::Point3<f64>, f64)>,
    radii: [f64; ARM_DOF],
    margin: f64,
}

impl std::fmt::Debug for Clearance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Clearance")
            .field("hand", &self.hand)
            .field("moving", &self.moving.len())
            .field("world", &self.world.len())
            .field("radii", &self.radii)
            .field("margin", &self.margin)
            .finish()
    }
}

impl Clearance {
    /// A checker for `robot` with its hand held at `hand`, against `world`.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming `collision_margin`
    /// when `margin` is not positive and finite, naming the hand field when `hand` is not finite,
    /// or naming the world body whose shape parry cannot measure distances to.
    pub fn new(robot: &Robot, hand: HandConfig, world: &[WorldBody], margin: f64) -> Result<Self> {
        if !(margin.is_finite() && margin > 0.0) {
            return Err(Error::invalid_config(
                "collision_margin",
                format!("must be a positive number of metres, got {margin}"),
            ));
        }
        hand.validate()?;
        let tree = robot.tree();
        let arm_joints: Vec<usize> = robot
            .arm_joint_names()
            .iter()
            .map(|n| {
                tree.joint_index(n)
                    .expect("the robot model checked its arm joints")
            })
            .collect();
        let tool_path = tree.path_to(robot.tool_link());
        let mut chain = Vec::with_capacity(ARM_DOF);
        let mut pending = Isometry3::identity();
        for &j in &tool_path {
            if arm_joints.contains(&j) {
                chain.push((pending, j));
                pending = Isometry3::identity();
            } else {
                pending *= tree.joints[j].transform(0.0);
            }
        }
        let hand_in_tool: Vec<(usize, Isometry3<f64>)> = robot.hand_body_poses(&hand);
        let mut radii = [0.0; ARM_DOF];
        let mut moving = Vec::new();
        let mut spheres = Vec::with_capacity(robot.bodies().len());
        for (b, body) in robot.bodies().iter().enumerate() {
            let path = tree.path_to(body.link);
            let sphere = body.shape.compute_local_bounding_sphere();
            spheres.push((*sphere.center(), sphere.radius()));
            let reach_in_link = body.local.translation.vector.norm()
                + sphere.center().coords.norm()
                + sphere.radius();
            let mut last_arm = None;
            for (i, &j) in arm_joints.iter().enumerate() {
                let Some(at) = path.iter().position(|&p| p == j) else {
                    continue;
                };
                last_arm = Some((i, at));
                // Joint j's axis passes through its child frame's origin; each later joint
                // origin is one offset further, whatever the joint angles.
                let reach: f64 = path[at + 1..]
                    .iter()
                    .map(|&k| tree.joints[k].origin.translation.vector.norm())
                    .sum();
                radii[i] = f64::max(radii[i], reach + reach_in_link);
            }
            let Some((i, at)) = last_arm else {
                continue;
            };
            let mount = match hand_in_tool.iter().find(|(h, _)| *h == b) {
                Some(&(_, offset)) => Mount::Tool { offset },
                None => {
                    // An arm body: only fixed joints lie between its link and arm joint i.
                    let offset = path[at + 1..].iter().fold(Isometry3::identity(), |t, &k| {
                        t * tree.joints[k].transform(0.0)
                    }) * body.local;
                    Mount::Arm { joint: i, offset }
                }
            };
            moving.push((b, mount));
        }
        let probe = SharedShape::ball(0.01);
        for w in world {
            let id = Isometry3::identity();
            if query::distance(&id, probe.as_ref(), &w.isometry, w.shape.as_ref()).is_err() {
                return Err(Error::invalid_config(
                    format!("world body {:?}", w.name),
                    "parry cannot compute distances to its collision shape",
                ));
            }
        }
        let world = world
            .iter()
            .map(|w| {
                (
                    w.isometry,
                    w.shape.clone(),
                    w.shape.compute_aabb(&w.isometry),
                )
            })
            .collect();
        Ok(Clearance {
            robot: robot.clone(),
            hand,
            moving,
            chain,
            world,
            spheres,
            radii,
            margin,
        })
    }

    /// The bound `R_i` of every arm joint (see the module documentation), metres.
    pub fn radii(&self) -> [f64; ARM_DOF] {
        self.radii
    }

    /// The clearance demanded at every sample, metres.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The smallest distance from any moving body at `q` to the world, metres (0 when touching
    /// or intersecting).
    pub fn distance(&self, q: &ArmConfig) -> f64 {
        let tree = self.robot.tree();
        let mut frames = [Isometry3::identity(); ARM_DOF];
        let mut at = Isometry3::identity();
        for (i, (pre, j)) in self.chain.iter().enumerate() {
            at = at * pre * tree.joints[*j].transform(q[i]);
            frames[i] = at;
        }
        let tool = self.robot.tool_pose(q);
        self.min_distance(self.moving.iter().map(|&(b, mount)| match mount {
            Mount::Arm { joint, offset } => (b, frames[joint] * offset),
            Mount::Tool { offset } => (b, tool * offset),
        }))
    }

    /// The smallest distance from the hand alone, its tool frame at `tool` (base frame), to the
    /// world: the check of a hand frame before any inverse kinematics.
    pub fn hand_distance(&self, tool: &Isometry3<f64>) -> f64 {
        self.min_distance(self.moving.iter().filter_map(|&(b, mount)| match mount {
            Mount::Tool { offset } => Some((b, tool * offset)),
            Mount::Arm { .. } => None,
        }))
    }

    fn min_distance(&self, placed: impl Iterator<Item = (usize, Isometry3<f64>)>) -> f64 {
        let bodies = self.robot.bodies();
        let mut best = f64::INFINITY;
        for (b, pose) in placed {
            let (centre, radius) = self.spheres[b];
            let centre = pose * centre;
            for (iso, shape, aabb) in &self.world {
                // The bounding sphere's gap to the box bounds the true distance from below.
                let outside = (aabb.mins - centre)
                    .sup(&(centre - aabb.maxs))
                    .sup(&nalgebra::Vector3::zeros());
                if outside.norm() - radius >= best {
                    continue;
                }
                // Checked supported in `new`; an unsupported answer counts as a collision.
                let d = query::distance(&pose, bodies[b].shape.as_ref(), iso, shape.as_ref())
                    .unwrap_or(0.0);
                best = best.min(d);
            }
        }
        best
    }

    /// Whether `q` keeps the margin.
    pub fn is_free(&self, q: &ArmConfig) -> bool {
        self.distance(q) >= self.margin
    }

    /// Whether the straight joint motion `a -> b` is collision-free, by the bound of the module
    /// documentation.
    ///
    /// # Performance
    /// One forward kinematics and `bodies x world` distance queries per sample; the number of
    /// samples is about `M / d` in free space and at most `2 M / margin + 1`.
    pub fn motion_free(&self, a: &ArmConfig, b: &ArmConfig) -> bool {
        let delta = b - a;
        let sweep: f64 = (0..ARM_DOF).map(|i| delta[i].abs() * self.radii[i]).sum();
        let mut s = 0.0;
        loop {
            let q = a + delta * s;
            let d = self.distance(&q);
            if d < self.margin {
                return false;
            }
            if s >= 1.0 || sweep == 0.0 {
                return true;
            }
            s = f64::min(1.0, s + (d - self.margin / 2.0) / sweep);
        }
    }

    /// Whether the motion through `path`, segment by segment, is collision-free.
    pub fn path_free(&self, path: &[ArmConfig]) -> bool {
        path.windows(2).all(|w| self.motion_free(&w[0], &w[1]))
    }
}

/// Parameters of [`rrt_connect`] and its shortcutting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RrtConfig {
    /// Seed of the planner's random stream (each candidate draws from its own stream of it).
    pub seed: u64,
    /// Largest joint-space step (Euclidean norm) of one extension, radians.
    pub step: f64,
    /// Extensions tried before giving up.
    pub max_iterations: usize,
    /// Random shortcut attempts on a found path.
    pub shortcut_iterations: usize,
}

impl Default for RrtConfig {
    fn default() -> Self {
        RrtConfig {
            seed: 7,
            step: 0.2,
            max_iterations: 2000,
            shortcut_iterations: 50,
        }
    }
}

impl RrtConfig {
    /// Checks the values; `origin` names the file in errors.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming `rrt.step` (not a
    /// positive angle below pi) or `rrt.max_iterations` (zero).
    pub fn validate(&self, origin: &str) -> Result<()> {
        if !(self.step.is_finite() && self.step > 0.0 && self.step < std::f64::consts::PI) {
            return Err(Error::invalid_config(
                format!("{origin}: rrt.step"),
                format!(
                    "must be a positive angle below pi radians, got {}",
                    self.step
                ),
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::invalid_config(
                format!("{origin}: rrt.max_iterations"),
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

struct Tree {
    nodes: Vec<ArmConfig>,
    parents: Vec<usize>,
}

impl Tree {
    fn new(root: ArmConfig) -> Tree {
        Tree {
            nodes: vec![root],
            parents: vec![0],
        }
    }

    fn nearest(&self, q: &ArmConfig) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (k, n) in self.nodes.iter().enumerate() {
            let d = (n - q).norm_squared();
            if d < best.0 {
                best = (d, k);
            }
        }
        best.1
    }

    fn push(&mut self, q: ArmConfig, parent: usize) -> usize {
        self.nodes.push(q);
        self.parents.push(parent);
        self.nodes.len() - 1
    }

    /// Root to `k`.
    fn path(&self, mut k: usize) -> Vec<ArmConfig> {
        let mut out = vec![self.nodes[k]];
        while k != 0 {
            k = self.parents[k];
            out.push(self.nodes[k]);
        }
        out.reverse();
        out
    }
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

fn extend(
    tree: &mut Tree,
    target: &ArmConfig,
    step: f64,
    free: &impl Fn(&ArmConfig, &ArmConfig) -> bool,
) -> Extend {
    let near = tree.nearest(target);
    let from = tree.nodes[near];
    let gap = target - from;
    let (to, reached) = if gap.norm() <= step {
        (*target, true)
    } else {
        (from + gap * (step / gap.norm()), false)
    };
    if !free(&from, &to) {
        return Extend::Trapped;
    }
    let k = tree.push(to, near);
    if reached {
        Extend::Reached(k)
    } else {
        Extend::Advanced(k)
    }
}

/// RRT-Connect (Kuffner and LaValle 2000) in joint space from `start` to `goal`, then random
/// shortcutting; deterministic for a given `config.seed` and `stream`.
///
/// # Arguments
/// * `limits`: `(lower, upper)` joint limits samples are drawn in.
/// * `free(a, b)`: whether the straight joint motion `a -> b` is collision-free (e.g.
///   [`Clearance::motion_free`]); `start` and `goal` are assumed free.
/// * `stream`: which of the seed's random streams to draw from, so that parallel plans do not
///   depend on each other's order.
///
/// # Returns
/// The joint path from `start` to `goal` (both included), each segment accepted by `free`, or
/// `None` when `config.max_iterations` extensions found none.
pub fn rrt_connect(
    start: &ArmConfig,
    goal: &ArmConfig,
    limits: &(ArmConfig, ArmConfig),
    free: impl Fn(&ArmConfig, &ArmConfig) -> bool,
    config: &RrtConfig,
    stream: u64,
) -> Option<Vec<ArmConfig>> {
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    rng.set_stream(stream);
    if free(start, goal) {
        return Some(vec![*start, *goal]);
    }
    let (lower, upper) = limits;
    let mut a = Tree::new(*start);
    let mut b = Tree::new(*goal);
    let mut a_is_start = true;
    for _ in 0..config.max_iterations {
        let sample =
            ArmConfig::from_fn(|i, _| lower[i] + (upper[i] - lower[i]) * rng.random::<f64>());
        if let Extend::Advanced(k) | Extend::Reached(k) =
            extend(&mut a, &sample, config.step, &free)
        {
            let target = a.nodes[k];
            loop {
                match extend(&mut b, &target, config.step, &free) {
                    Extend::Advanced(_) => continue,
                    Extend::Trapped => break,
                    Extend::Reached(m) => {
                        let (from_a, mut from_b) = (a.path(k), b.path(m));
                        from_b.reverse();
                        let mut path = from_a;
                        path.extend(from_b.into_iter().skip(1));
                        if !a_is_start {
                            path.reverse();
                        }
                        return Some(shortcut(path, &free, config.shortcut_iterations, &mut rng));
                    }
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    None
}

/// Random shortcutting: replace the stretch between two random via-points by a direct motion
/// when that is free.
fn shortcut(
    mut path: Vec<ArmConfig>,
    free: &impl Fn(&ArmConfig, &ArmConfig) -> bool,
    iterations: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<ArmConfig> {
    for _ in 0..iterations {
        if path.len() <= 2 {
            break;
        }
        let i = rng.random_range(0..path.len() - 2);
        let j = rng.random_range(i + 2..path.len());
        if free(&path[i], &path[j]) {
            path.drain(i + 1..j);
        }
    }
    path
}
