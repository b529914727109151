//! The arm links along a Cartesian segment: inverse kinematics at samples and a clearance test
//! between them.
//!
//! The hand's path is exact (see [`super::sweep`]); the arm's links follow whatever the joint
//! solution does, which is not a rigid motion, so they are checked by sampling with a proven
//! bound. Between consecutive samples a link body moves from pose `P1` to pose `P2`; every
//! point of its bounding sphere (centre `c`, radius `r`) moves at most
//! `D = |P2 c - P1 c| + angle(R2 R1^-1) r`. If the body's clearance from the obstacles is `d1`
//! at the first sample and `d2` at the second, a touch in between needs `d1 + d2 <= D`; so an
//! interval with `d1 + d2 > D` is free. Other intervals are halved (a new inverse-kinematics
//! sample in the middle) until either all halves are free or `D` is below
//! [`super::SimConfig::arm_tolerance`], where the first sample with clearance below the
//! tolerance is the contact. The bound assumes that between samples a link moves no further
//! than the straight screw between its sampled poses, which holds to second order in the
//! sample spacing (at most [`super::SimConfig::max_tool_step`] of tool travel and
//! [`super::SimConfig::max_rotation_step`] of tool rotation, and far finer near obstacles).

use super::environment::Environment;
use super::sweep::Segment;
use crate::error::{Error, Result};
use crate::robot::{ArmConfig, HandConfig, Robot};
use nalgebra::Isometry3;
use parry3d_f64::bounding_volume::BoundingSphere;

/// Beyond this bounding-box lower bound (metres) the exact distance is not computed: the bound
/// is a valid (smaller) clearance, and already proves most intervals free.
const EXACT_WITHIN: f64 = 0.05;
/// Deepest halving of one sampling interval (2^-40 of a segment is far below any tolerance).
const MAX_DEPTH: usize = 40;

/// An arm body (a collision element moved by the arm joints but not on the hand).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ArmBody {
    pub body: usize,
    pub link: usize,
    /// Bounding sphere in the body frame.
    pub sphere: BoundingSphere,
}

/// One inverse-kinematics sample of a segment.
#[derive(Debug, Clone)]
pub(crate) struct Sample {
    pub t: f64,
    pub q: ArmConfig,
    poses: Vec<Isometry3<f64>>,
    /// Clearance of each arm body and the obstacle nearest to it.
    clearance: Vec<(f64, usize)>,
}

/// An arm body touching an obstacle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ArmHit {
    pub arm_body: usize,
    pub obstacle: usize,
}

/// How a segment's arm walk ended.
#[derive(Debug, Clone)]
pub(crate) enum Walk {
    /// Reached the end parameter; the configuration there.
    Reached(ArmConfig),
    /// An arm body touched an obstacle at this sample.
    Touched(Sample, ArmHit),
}

/// Why the arm could not follow the segment.
#[derive(Debug)]
pub(crate) enum Stuck {
    /// IK failed (or flipped branch); the reason.
    Infeasible(String),
    /// A parry query failed.
    Error(Error),
}

/// The arm's kinematics scratch for one execution.
pub(crate) struct ArmWalker<'a> {
    pub robot: &'a Robot,
    pub bodies: &'a [ArmBody],
    pub env: &'a Environment,
    pub max_tool_step: f64,
    pub max_rotation_step: f64,
    pub max_joint_step: f64,
    pub tolerance: f64,
    values: Vec<f64>,
    links: Vec<Isometry3<f64>>,
}

impl<'a> ArmWalker<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &'a Robot,
        bodies: &'a [ArmBody],
        env: &'a Environment,
        hand: &HandConfig,
        max_tool_step: f64,
        max_rotation_step: f64,
        max_joint_step: f64,
        tolerance: f64,
    ) -> Self {
        let values = robot.joint_values(&ArmConfig::zeros(), hand);
        ArmWalker {
            robot,
            bodies,
            env,
            max_tool_step,
            max_rotation_step,
            max_joint_step,
            tolerance,
            values,
            links: vec![Isometry3::identity(); robot.tree().links.len()],
        }
    }

    /// The sample of configuration `q` at parameter `t`: body poses and clearances.
    pub fn sample(&mut self, t: f64, q: ArmConfig) -> Result<Sample> {
        for (i, &j) in self.robot.arm().joints.iter().enumerate() {
            self.values[j] = q[i];
        }
        self.robot
            .tree()
            .link_poses_into(&self.values, &Isometry3::identity(), &mut self.links);
        let all = self.robot.bodies();
        let mut poses = Vec::with_capacity(self.bodies.len());
        let mut clearance = Vec::with_capacity(self.bodies.len());
        for b in self.bodies {
            let body = &all[b.body];
            let pose = self.links[b.link] * body.local;
            let center = pose * b.sphere.center;
            let mut best = (f64::INFINITY, 0);
            for j in 0..self.env.parts().len() {
                let mut d = self.env.sphere_lower_bound(j, &center, b.sphere.radius);
                if d <= EXACT_WITHIN {
                    d = self.env.part_distance(j, body, &pose)?;
                }
                if d < best.0 {
                    best = (d, j);
                }
            }
            poses.push(pose);
            clearance.push(best);
        }
        Ok(Sample {
            t,
            q,
            poses,
            clearance,
        })
    }

    fn solve(&mut self, seg: &Segment, t: f64, seed: &ArmConfig) -> Result<Sample, Stuck> {
        let q = self
            .robot
            .ik(&seg.at(t), seed)
            .map_err(|e| Stuck::Infeasible(format!("at path parameter {t:.4}: {e}")))?;
        let step = q - self.robot.arm().clamp(seed);
        let i = step.iamax();
        if step[i].abs() > self.max_joint_step {
            return Err(Stuck::Infeasible(format!(
                "at path parameter {t:.4}: joint `{}` would jump {:.3} rad between path samples (bound {} rad): a branch flip",
                self.robot.arm_joint_names()[i],
                step[i],
                self.max_joint_step
            )));
        }
        self.sample(t, q).map_err(Stuck::Error)
    }

    /// Follows `seg` from `start` (the sample at `t = 0`) to `t_end`, stopping at the first
    /// arm contact.
    pub fn walk(&mut self, seg: &Segment, start: &Sample, t_end: f64) -> Result<Walk, Stuck> {
        if t_end <= 0.0 {
            return Ok(Walk::Reached(start.q));
        }
        let n = (seg.length() * t_end / self.max_tool_step)
            .max(seg.angle() * t_end / self.max_rotation_step)
            .ceil()
            .max(1.0) as usize;
        let mut left = start.clone();
        for i in 1..=n {
            let t = t_end * i as f64 / n as f64;
            let right = self.solve(seg, t, &left.q)?;
            if let Some(hit) = self.check(seg, &left, &right, 0)? {
                return Ok(Walk::Touched(hit.0, hit.1));
            }
            left = right;
        }
        Ok(Walk::Reached(left.q))
    }

    /// The first contact in `[left, right]`, refining where the clearance bound fails.
    fn check(
        &mut self,
        seg: &Segment,
        left: &Sample,
        right: &Sample,
        depth: usize,
    ) -> Result<Option<(Sample, ArmHit)>, Stuck> {
        let mut worst: Option<(f64, usize)> = None;
        for (k, b) in self.bodies.iter().enumerate() {
            let (p1, p2) = (&left.poses[k], &right.poses[k]);
            let moved = (p2 * b.sphere.center - p1 * b.sphere.center).norm()
                + p2.rotation.angle_to(&p1.rotation) * b.sphere.radius;
            if left.clearance[k].0 + right.clearance[k].0 <= moved {
                worst =
                    Some(worst.map_or((moved, k), |w| if moved > w.0 { (moved, k) } else { w }));
            }
        }
        let Some((moved, _)) = worst else {
            return Ok(None);
        };
        if moved <= self.tolerance || depth >= MAX_DEPTH {
            // Both ends are within `moved` of an obstacle: the contact is at the first end
            // that is within the tolerance.
            for s in [left, right] {
                if let Some(k) =
                    (0..self.bodies.len()).find(|&k| s.clearance[k].0 <= self.tolerance)
                {
                    let hit = ArmHit {
                        arm_body: k,
                        obstacle: s.clearance[k].1,
                    };
                    return Ok(Some((s.clone(), hit)));
                }
            }
            return Ok(None);
        }
        let mid = self.solve(seg, 0.5 * (left.t + right.t), &left.q)?;
        if let Some(hit) = self.check(seg, left, &mid, depth + 1)? {
            return Ok(Some(hit));
        }
        self.check(seg, &mid, right, depth + 1)
    }
}
