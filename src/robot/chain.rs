//! The WAM's serial chain from the base to the tool frame: fast forward kinematics, the
//! geometric Jacobian, and inverse kinematics by damped least squares.

use super::tree::{JointKind, Tree};
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Matrix6, SMatrix, SVector, Unit, UnitQuaternion, Vector3, Vector6};

/// The seven arm joint angles, radians, base (J1) first.
pub type ArmConfig = SVector<f64, 7>;

/// Number of arm joints.
pub const ARM_DOF: usize = 7;

/// Inverse-kinematics tolerance on the tool position, metres.
pub const IK_POSITION_TOLERANCE: f64 = 1e-6;
/// Inverse-kinematics tolerance on the tool orientation (rotation angle), radians.
pub const IK_ROTATION_TOLERANCE: f64 = 1e-6;

const MAX_ITERATIONS: usize = 300;
/// Below this error the iteration stops: far under the tolerances, near round-off.
const CONVERGED: f64 = 1e-12;
/// Largest joint change of one iteration, radians: keeps the linearisation honest.
const MAX_STEP: f64 = 0.2;
/// Levenberg-Marquardt damping floor (Sugihara 2011): keeps `J^T J + W` invertible at
/// singularities while costing only a linear convergence factor of about 1e-3.
const DAMPING_FLOOR: f64 = 1e-3;
/// A descent that has not cut its best error by this fraction for [`STALL_ITERATIONS`]
/// iterations is stuck (a local minimum against the limits, or an unreachable target).
const STALL_PROGRESS: f64 = 1e-3;
const STALL_ITERATIONS: usize = 12;
/// Gain of the null-space pull towards the seed.
const SEED_GAIN: f64 = 0.1;
/// Distance from a limit inside which the null-space term pushes the joint back, radians.
const LIMIT_MARGIN: f64 = 0.15;
const LIMIT_GAIN: f64 = 0.5;
/// The null-space term is switched off below this task error so it cannot bias the fix point.
const NULL_SPACE_OFF: f64 = 1e-5;

/// The arm chain resolved from the tree: everything fixed folded into per-joint origins.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmChain {
    pub(crate) joints: [usize; ARM_DOF],
    /// Base frame to the first joint's frame at zero (fixed joints folded in).
    origins: [Isometry3<f64>; ARM_DOF],
    axes: [Unit<Vector3<f64>>; ARM_DOF],
    /// Last joint's child frame to the tool frame.
    tool: Isometry3<f64>,
    pub(crate) lower: ArmConfig,
    pub(crate) upper: ArmConfig,
    /// Upper bound on the distance from joint 1's axis point to the tool origin, metres.
    reach: f64,
    /// Fixed, spread-out starting points tried when the seeded solve fails.
    restarts: Vec<ArmConfig>,
}

impl ArmChain {
    /// Resolves the chain from the root to `tool_link` through the named arm joints.
    pub(crate) fn new(
        tree: &Tree,
        joint_names: &[&str; ARM_DOF],
        tool_link: usize,
        origin: &str,
    ) -> Result<ArmChain> {
        let bad = |reason: String| Error::invalid_model(origin, reason);
        let path = tree.path_to(tool_link);
        let mut joints = [0; ARM_DOF];
        let mut origins = [Isometry3::identity(); ARM_DOF];
        let mut axes = [Vector3::z_axis(); ARM_DOF];
        let mut lower = ArmConfig::zeros();
        let mut upper = ArmConfig::zeros();
        let mut pending = Isometry3::identity();
        let mut next = 0;
        for &j in &path {
            let joint = &tree.joints[j];
            if joint.kind == JointKind::Fixed {
                pending *= joint.origin;
                continue;
            }
            if next == ARM_DOF || joint.name != joint_names[next] {
                return Err(bad(format!(
                    "joint `{}` moves on the path from the root to link `{}` but is not arm joint `{}`",
                    joint.name,
                    tree.links[tool_link].name,
                    joint_names.get(next).copied().unwrap_or("(none left)")
                )));
            }
            let (lo, hi) = match joint.kind {
                JointKind::Revolute { lower, upper } => (lower, upper),
                JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
                _ => {
                    return Err(bad(format!(
                        "arm joint `{}` must be revolute or continuous",
                        joint.name
                    )));
                }
            };
            if joint.mimic.is_some() {
                return Err(bad(format!(
                    "arm joint `{}` must not be a mimic joint",
                    joint.name
                )));
            }
            joints[next] = j;
            origins[next] = pending * joint.origin;
            axes[next] = joint.axis;
            lower[next] = lo;
            upper[next] = hi;
            pending = Isometry3::identity();
            next += 1;
        }
        if next != ARM_DOF {
            return Err(bad(format!(
                "arm joint `{}` is not on the path from the root to link `{}`",
                joint_names[next], tree.links[tool_link].name
            )));
        }
        let reach = origins[1..]
            .iter()
            .map(|o| o.translation.vector.norm())
            .sum::<f64>()
            + pending.translation.vector.norm();
        Ok(ArmChain {
            joints,
            origins,
            axes,
            tool: pending,
            lower,
            upper,
            reach,
            restarts: restart_seeds(&lower, &upper),
        })
    }

    /// The tool frame in the base frame.
    pub fn tool_pose(&self, q: &ArmConfig) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for i in 0..ARM_DOF {
            t = t * self.origins[i] * UnitQuaternion::from_axis_angle(&self.axes[i], q[i]);
        }
        t * self.tool
    }

    /// The tool frame and the geometric Jacobian (rows: linear then angular velocity of the
    /// tool frame origin, in the base frame).
    pub fn tool_pose_and_jacobian(&self, q: &ArmConfig) -> (Isometry3<f64>, SMatrix<f64, 6, 7>) {
        let mut t = Isometry3::identity();
        let mut axes = [Vector3::zeros(); ARM_DOF];
        let mut points = [Vector3::zeros(); ARM_DOF];
        for i in 0..ARM_DOF {
            t *= self.origins[i];
            axes[i] = t.rotation * self.axes[i].into_inner();
            points[i] = t.translation.vector;
            t *= UnitQuaternion::from_axis_angle(&self.axes[i], q[i]);
        }
        let tool = t * self.tool;
        let p = tool.translation.vector;
        let mut jac = SMatrix::<f64, 6, 7>::zeros();
        for i in 0..ARM_DOF {
            let lin = axes[i].cross(&(p - points[i]));
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(&axes[i]);
        }
        (tool, jac)
    }

    /// `q` clamped into the joint limits.
    pub fn clamp(&self, q: &ArmConfig) -> ArmConfig {
        q.zip_zip_map(&self.lower, &self.upper, |v, lo, hi| v.clamp(lo, hi))
    }

    /// Damped-least-squares IK; see [`super::Robot::ik`].
    pub(crate) fn ik(
        &self,
        target: &Isometry3<f64>,
        seed: &ArmConfig,
        names: &[String; ARM_DOF],
    ) -> Result<ArmConfig> {
        check_target(target)?;
        for (i, v) in seed.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::invalid_config(
                    format!("ik seed `{}`", names[i]),
                    format!("{v} is not finite"),
                ));
            }
        }
        let seed = self.clamp(seed);
        let shoulder = self.origins[0].translation.vector;
        let distance = (target.translation.vector - shoulder).norm();
        if distance > self.reach {
            return Err(Error::unreachable(format!(
                "tool pose {:?} is {distance:.3} m from the shoulder, beyond the arm's reach of {:.3} m",
                target.translation.vector.as_slice(),
                self.reach
            )));
        }
        let (mut q, mut pos_err, mut rot_err) = self.solve_from(target, &seed);
        for restart in &self.restarts {
            if pos_err < IK_POSITION_TOLERANCE && rot_err < IK_ROTATION_TOLERANCE {
                break;
            }
            let (r, p, o) = self.solve_from(target, restart);
            if p + o < pos_err + rot_err {
                (q, pos_err, rot_err) = (r, p, o);
            }
        }
        if pos_err < IK_POSITION_TOLERANCE && rot_err < IK_ROTATION_TOLERANCE {
            Ok(q)
        } else {
            Err(Error::unreachable(format!(
                "tool pose {:?}: best joint solution misses by {pos_err:.3e} m and {rot_err:.3e} rad \
                 (tolerance {IK_POSITION_TOLERANCE:e} m, {IK_ROTATION_TOLERANCE:e} rad)",
                target.translation.vector.as_slice()
            )))
        }
    }

    /// One damped-least-squares descent from `seed` (already in the limits): the final
    /// configuration with its position and rotation errors.
    fn solve_from(&self, target: &Isometry3<f64>, seed: &ArmConfig) -> (ArmConfig, f64, f64) {
        let seed = *seed;
        let mut q = seed;
        let (mut best, mut since_best) = (f64::INFINITY, 0);
        for _ in 0..MAX_ITERATIONS {
            let (pose, jac) = self.tool_pose_and_jacobian(&q);
            let err = pose_error(target, &pose);
            let norm = err.norm();
            if norm < CONVERGED {
                break;
            }
            if norm < best * (1.0 - STALL_PROGRESS) {
                (best, since_best) = (norm, 0);
            } else {
                since_best += 1;
                if since_best > STALL_ITERATIONS {
                    break;
                }
            }
            let jt = jac.transpose();
            // Levenberg-Marquardt (Sugihara): damping grows with the squared error, so far from
            // the target steps are short and safe, near it they become Gauss-Newton.
            let damping = 0.5 * norm * norm + DAMPING_FLOOR * norm.min(1.0);
            let lhs = jt * jac + SMatrix::<f64, 7, 7>::identity() * damping;
            let Some(chol) = lhs.cholesky() else { break };
            let mut dq = chol.solve(&(jt * err));
            if norm > NULL_SPACE_OFF {
                dq += self.null_space_step(&q, &seed, &jac);
            }
            let largest = dq.amax();
            if largest > MAX_STEP {
                dq *= MAX_STEP / largest;
            }
            let next = self.clamp(&(q + dq));
            if (next - q).amax() < 1e-15 {
                break;
            }
            q = next;
        }
        let err = pose_error(target, &self.tool_pose(&q));
        (
            q,
            err.fixed_rows::<3>(0).norm(),
            err.fixed_rows::<3>(3).norm(),
        )
    }

    /// The projection into the Jacobian's null space of a step that pulls towards the seed and
    /// pushes away from joints close to their limits.
    fn null_space_step(
        &self,
        q: &ArmConfig,
        seed: &ArmConfig,
        jac: &SMatrix<f64, 6, 7>,
    ) -> ArmConfig {
        let mut z = (seed - q) * SEED_GAIN;
        for i in 0..ARM_DOF {
            let below = q[i] - self.lower[i];
            let above = self.upper[i] - q[i];
            if below < LIMIT_MARGIN {
                z[i] += LIMIT_GAIN * (LIMIT_MARGIN - below);
            }
            if above < LIMIT_MARGIN {
                z[i] -= LIMIT_GAIN * (LIMIT_MARGIN - above);
            }
        }
        let jjt = jac * jac.transpose() + Matrix6::identity() * 1e-9;
        match jjt.cholesky() {
            Some(chol) => z - jac.transpose() * chol.solve(&(jac * z)),
            None => ArmConfig::zeros(),
        }
    }
}

/// The 6-D error taking `current` to `target`: position difference and rotation vector, both
/// in the base frame.
pub fn pose_error(target: &Isometry3<f64>, current: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

fn check_target(target: &Isometry3<f64>) -> Result<()> {
    let t = target.translation.vector;
    let r = target.rotation.coords;
    if t.iter().chain(r.iter()).all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid_config(
            "ik target",
            format!("pose {:?} / {:?} is not finite", t.as_slice(), r.as_slice()),
        ))
    }
}

/// Number of fixed restart seeds.
const RESTARTS: usize = 24;

/// Spread-out in-limit configurations from a fixed-seed stream: deterministic, so the same
/// target and seed always give the same answer.
fn restart_seeds(lower: &ArmConfig, upper: &ArmConfig) -> Vec<ArmConfig> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5EED_0A4A);
    (0..RESTARTS)
        .map(|_| {
            ArmConfig::from_fn(|i, _| {
                // a continuous joint has no limits: restart it within one turn.
                let lo = lower[i].max(-std::f64::consts::PI);
                let hi = upper[i].min(std::f64::consts::PI);
                lo + (hi - lo) * (0.1 + 0.8 * rng.random::<f64>())
            })
        })
        .collect()
}
