//! `guardedExecute` and `traceBack`: the simulator proper.

use super::closing::{self, CONTACT_DISTANCE, FingerBody, FingerTouch};
use super::environment::Environment;
use super::links::{ArmBody, ArmWalker, Stuck, Walk};
use super::reading::SensorReading;
use super::sweep::{self, HandBody, Hit, Segment};
use super::trajectory::Trajectory;
use crate::error::{Error, Result};
use crate::robot::{ArmConfig, Finger, FingerStop, HandConfig, Robot, SensorId, Surface};
use nalgebra::{Isometry3, Point3, Unit, Vector3};
use parry3d_f64::bounding_volume::BoundingSphere;
use parry3d_f64::query::contact;
use serde::{Deserialize, Serialize};

/// The simulator's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// Contact force at which a guarded move stops, newtons: the force every sensor that
    /// stopped a move reports.
    pub guard_force: f64,
    /// Force at which a closing finger stalls on contact, newtons.
    pub closing_force: f64,
    /// Largest tool travel between two arm inverse-kinematics samples, metres.
    pub max_tool_step: f64,
    /// Largest tool rotation between two arm inverse-kinematics samples, radians.
    pub max_rotation_step: f64,
    /// Largest change of any arm joint between two samples, radians; a bigger one is a branch
    /// flip the arm cannot follow (the move is infeasible).
    pub max_joint_step: f64,
    /// Resolution of arm-link contacts, metres: an arm link closer than this to an obstacle
    /// touches it (see [`super::links`] for the bound).
    pub arm_tolerance: f64,
}

impl Default for SimConfig {
    /// 2 N guard (a light touch that does not move a 1 kg object), 5 N closing stall, arm
    /// samples every 5 cm or 0.25 rad of tool motion (refined near obstacles), 0.5 rad
    /// branch-flip bound, 0.1 mm arm resolution.
    fn default() -> Self {
        SimConfig {
            guard_force: 2.0,
            closing_force: 5.0,
            max_tool_step: 0.05,
            max_rotation_step: 0.25,
            max_joint_step: 0.5,
            arm_tolerance: 1e-4,
        }
    }
}

impl SimConfig {
    /// Checks that every value is finite and positive.
    ///
    /// # Errors
    /// `InvalidConfig` naming the field.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("guard_force", self.guard_force),
            ("closing_force", self.closing_force),
            ("max_tool_step", self.max_tool_step),
            ("max_rotation_step", self.max_rotation_step),
            ("max_joint_step", self.max_joint_step),
            ("arm_tolerance", self.arm_tolerance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid_config(
                    format!("sim.{field}"),
                    format!("{v} is not a finite, positive value"),
                ));
            }
        }
        Ok(())
    }
}

/// When an unsensed contact happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// During a guarded move between via-points.
    Move,
    /// While the fingers closed after the last via-point.
    Closing,
}

/// How an execution ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum MotionEnd {
    /// A sensed surface touched first and the guarded move stopped there: the readings of
    /// every sensor in contact (the observation).
    Contact(Vec<SensorReading>),
    /// Every via-point was reached without contact (and, for a grasp, the fingers closed
    /// with sensed contacts only; see [`Execution::closing`]).
    Completed,
    /// An unsensed surface touched first: the object was knocked (or the arm hit something).
    Failed {
        /// The link of the element that touched.
        link: String,
        /// The collision element that touched.
        element: String,
        /// The obstacle it touched.
        touched: String,
        /// During the move or while closing.
        phase: Phase,
    },
    /// The arm cannot follow the path to via-point `via_point` (inverse kinematics failed or
    /// would flip branch); the motion stopped before the unreachable part.
    Infeasible {
        /// Index of the via-point the failing segment leads to.
        via_point: usize,
        /// What the inverse kinematics said.
        reason: String,
    },
}

/// The fingers' closing after the last via-point of a grasp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FingerClosing {
    /// Why each finger (F1, F2, F3) stopped: its contact angle, or its limit.
    pub stops: [FingerStop; 3],
    /// The sensed contacts at the final finger angles (at [`SimConfig::closing_force`]).
    pub readings: Vec<SensorReading>,
}

/// The result of one guarded execution: `(phi, c)` of the paper plus where and how it ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Execution {
    /// How it ended; for a contact, the sensor readings.
    pub outcome: MotionEnd,
    /// Arm joint angles where the motion stopped (phi).
    pub joints: ArmConfig,
    /// Hand configuration at the end (the preshape, or the closed fingers).
    pub hand: HandConfig,
    /// Tool frame where the motion stopped, robot base frame.
    pub tool_pose: Isometry3<f64>,
    /// Index of the via-point the motion was heading for when it stopped (the last one if it
    /// completed).
    pub segment: usize,
    /// Length of the tool origin's path from the start to the stop, metres.
    pub travelled: f64,
    /// For a grasp trajectory that reached its last via-point: the closing.
    pub closing: Option<FingerClosing>,
    /// The tool frames actually passed: the start, every via-point reached, and the stop.
    pub path: Vec<Isometry3<f64>>,
    /// The arm configuration the execution started from.
    pub start: ArmConfig,
    /// The preshape the hand held while moving.
    pub preshape: HandConfig,
}

/// The guarded-move simulator: a robot model with its collision bodies prepared for sweeps.
///
/// # Motion model
/// Between via-points the tool frame follows a straight Cartesian path: position linear,
/// orientation at constant angular rate (slerp). The paper interpolates joint coordinates;
/// Cartesian paths are used here because then the hand moves as one rigid body with constant
/// linear and angular velocity, so (a) its contacts are exact times of impact (parry shape
/// casts, no sampling) and (b) the hand's motion relative to the object depends only on the
/// via-points in the object frame: moving the object by `w` and the trajectory with it gives
/// the same observation. That invariance to the relative transform `e^-1 w` is what the
/// off-line observation tables rely on; with joint interpolation it would hold only
/// approximately. The fingers keep their preshape while moving. The arm links follow inverse
/// kinematics along the path (each sample seeded by the previous one) and are checked for
/// contact by sampling with a proven bound (see [`super::links`]); any arm-link contact is a
/// failure.
///
/// # Contacts
/// The earliest time of impact over all hand bodies, arm bodies and obstacles decides. Hits
/// within [`sweep::TIE_DISTANCE`] of travel of the first count as simultaneous. If any of
/// them is on a sensed surface the guard stops the move: [`MotionEnd::Contact`] with a reading
/// per sensed hit (an unsensed element touching at the same instant, e.g. the back of a
/// finger next to its pad, is not reported). Otherwise the motion does not stop and knocks
/// the object: [`MotionEnd::Failed`]. Touching the table with a pad is a contact like any other.
/// Hand-arm and finger-finger self-contacts are not modelled.
///
/// # Closing
/// After the last via-point of a grasp (`close = true`, no contact on the way) each finger
/// closes from its preshape towards its upper limit until its first contact, found by
/// conservative advancement to within [`closing::CONTACT_DISTANCE`] (see [`super::closing`]).
/// A finger whose first contact is unsensed (its back or side body) makes the execution
/// [`MotionEnd::Failed`] with [`Phase::Closing`].
///
/// # Example
/// ```
/// use nalgebra::{Isometry3, Vector3};
/// use parry3d_f64::shape::SharedShape;
/// use wrt::robot::{HandConfig, home};
/// use wrt::sim::{Environment, MotionEnd, Simulator, Trajectory};
/// use wrt::world::{BodyKind, WorldBody};
///
/// let sim = Simulator::wam_bh8();
/// let table = WorldBody {
///     name: "table".into(),
///     kind: BodyKind::Table,
///     isometry: Isometry3::translation(0.6, 0.0, -0.37),
///     shape: SharedShape::cuboid(0.4, 0.6, 0.02),
/// };
/// let env = Environment::new(vec![table])?;
/// // 5 cm straight down from the ready pose: nothing there.
/// let down = Isometry3::translation(0.0, 0.0, -0.05) * sim.robot().tool_pose(&home());
/// let t = Trajectory::new(vec![down], HandConfig::OPEN, false)?;
/// let run = sim.execute(&t, &env)?;
/// assert_eq!(run.outcome, MotionEnd::Completed);
/// assert!((run.travelled - 0.05).abs() < 1e-9);
/// # Ok::<(), wrt::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Simulator {
    robot: Robot,
    config: SimConfig,
    home: ArmConfig,
    arm_bodies: Vec<ArmBody>,
    fingers: [Vec<FingerBody>; 3],
    /// Bounding sphere (in the body frame) of every robot body.
    spheres: Vec<BoundingSphere>,
}

impl Simulator {
    /// The simulator for the shipped WAM + BH8 with [`SimConfig::default`], starting from
    /// [`crate::robot::HOME`].
    pub fn wam_bh8() -> Simulator {
        Simulator::new(Robot::wam_bh8(), SimConfig::default())
            .expect("the default configuration is valid (tested)")
    }

    /// A simulator for `robot`.
    ///
    /// The arm bodies are the collision elements that move with an arm joint and are not on
    /// the hand (the base housing is fixed and never checked).
    ///
    /// # Errors
    /// `InvalidConfig` as [`SimConfig::validate`].
    pub fn new(robot: Robot, config: SimConfig) -> Result<Simulator> {
        config.validate()?;
        let tree = robot.tree();
        let first_moving = tree.joints[robot.arm().joints[0]].child;
        let palm = robot.palm_link();
        let spheres: Vec<BoundingSphere> = robot
            .bodies()
            .iter()
            .map(|b| b.shape.compute_local_bounding_sphere())
            .collect();
        let arm_bodies = robot
            .bodies()
            .iter()
            .enumerate()
            .filter(|(_, b)| {
                tree.is_descendant(b.link, first_moving) && !tree.is_descendant(b.link, palm)
            })
            .map(|(k, b)| ArmBody {
                body: k,
                link: b.link,
                sphere: spheres[k],
            })
            .collect();
        let fingers = Finger::ALL.map(|f| closing::finger_bodies(&robot, f, &spheres));
        Ok(Simulator {
            home: crate::robot::home(),
            robot,
            config,
            arm_bodies,
            fingers,
            spheres,
        })
    }

    /// The robot model.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The parameters.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The configuration executions start from and trace back to.
    pub fn home(&self) -> &ArmConfig {
        &self.home
    }

    /// `guardedExecute` from the home configuration: see [`Simulator::execute_from`].
    ///
    /// # Errors
    /// As [`Simulator::execute_from`].
    pub fn execute(&self, trajectory: &Trajectory, env: &Environment) -> Result<Execution> {
        self.execute_from(trajectory, env, &self.home)
    }

    /// `guardedExecute(trajectory, world)`: follows the via-points from `start` as guarded
    /// moves, stopping at the first contact, and closes the fingers at the end of a grasp.
    ///
    /// # Returns
    /// The [`Execution`]: its outcome (sensed contact with readings, completed, failed on an
    /// unsensed contact, or infeasible) and where the arm and hand ended.
    ///
    /// # Errors
    /// `InvalidTrajectory` for a malformed trajectory, `InvalidConfig` if `start` is not
    /// finite or parry cannot handle an obstacle's shape. An unreachable via-point is not an
    /// error but [`MotionEnd::Infeasible`].
    ///
    /// # Performance
    /// Per segment: one shape cast per hand body and nearby obstacle, and one IK solve per
    /// [`SimConfig::max_tool_step`] of travel (see `benches/sim.rs`).
    pub fn execute_from(
        &self,
        trajectory: &Trajectory,
        env: &Environment,
        start: &ArmConfig,
    ) -> Result<Execution> {
        trajectory.validate()?;
        check_start(&self.robot, start)?;
        let preshape = *trajectory.preshape();
        let hand = self.hand_bodies(&preshape);
        let mut walker = self.walker(env, preshape);
        let bodies = self.robot.bodies();
        let mut hits = Vec::new();
        let mut tool = self.robot.tool_pose(start);
        let mut sample = walker.sample(0.0, *start)?;
        let mut path = vec![tool];
        let mut travelled = 0.0;
        let ended = |outcome, joints, tool_pose, segment, travelled, path| Execution {
            outcome,
            joints,
            hand: preshape,
            tool_pose,
            segment,
            travelled,
            closing: None,
            path,
            start: *start,
            preshape,
        };
        // a stop between via-points adds the stop to the path passed.
        let stop = |outcome, joints, tool_pose, segment, travelled, mut path: Vec<_>| {
            path.push(tool_pose);
            ended(outcome, joints, tool_pose, segment, travelled, path)
        };
        for (k, target) in trajectory.via_points().iter().enumerate() {
            let seg = Segment::new(&tool, target);
            sweep::first_hits(bodies, &hand, env, &seg, 1.0, &mut hits)?;
            let t_hand = hits.first().map_or(1.0, |h| h.t);
            match walker.walk(&seg, &sample, t_hand) {
                Err(Stuck::Error(e)) => return Err(e),
                Err(Stuck::Infeasible(reason)) => {
                    // the controller checks a segment before moving, so the arm stays at its
                    // start; only the part up to the hand's first contact is checked.
                    return Ok(stop(
                        MotionEnd::Infeasible {
                            via_point: k,
                            reason,
                        },
                        sample.q,
                        tool,
                        k,
                        travelled,
                        path,
                    ));
                }
                Ok(Walk::Touched(at, hit)) => {
                    let body = &bodies[self.arm_bodies[hit.arm_body].body];
                    return Ok(stop(
                        MotionEnd::Failed {
                            link: body.link_name.clone(),
                            element: body.name.clone(),
                            touched: env.parts()[hit.obstacle].name.clone(),
                            phase: Phase::Move,
                        },
                        at.q,
                        seg.at(at.t),
                        k,
                        travelled + at.t * seg.length(),
                        path,
                    ));
                }
                Ok(Walk::Reached(q)) => {
                    if !hits.is_empty() {
                        let outcome = self.classify_move(&hits, &hand, env, &preshape);
                        return Ok(stop(
                            outcome,
                            q,
                            seg.at(t_hand),
                            k,
                            travelled + t_hand * seg.length(),
                            path,
                        ));
                    }
                    travelled += seg.length();
                    tool = *target;
                    path.push(tool);
                    sample = walker.sample(0.0, q)?;
                }
            }
        }
        let segment = trajectory.via_points().len() - 1;
        let mut run = ended(
            MotionEnd::Completed,
            sample.q,
            tool,
            segment,
            travelled,
            path,
        );
        if trajectory.closes() {
            self.close(&mut run, env)?;
        }
        Ok(run)
    }

    /// `traceBack`: retraces `execution`'s path from its stop back to its start (opening the
    /// fingers first, back along their closing sweep, which is free by construction).
    ///
    /// # Returns
    /// The arm configuration reached at the path's start.
    ///
    /// # Errors
    /// `TraceBackBlocked` naming the element and obstacle if retracing would make a new
    /// contact (contacts at the stop itself, which the retrace leaves, do not count);
    /// `Unreachable` if the arm cannot follow the retrace; `InvalidConfig` as
    /// [`Simulator::execute_from`].
    pub fn trace_back(&self, execution: &Execution, env: &Environment) -> Result<ArmConfig> {
        check_start(&self.robot, &execution.joints)?;
        let preshape = execution.preshape;
        preshape.validate()?;
        let hand = self.hand_bodies(&preshape);
        let mut walker = self.walker(env, preshape);
        let bodies = self.robot.bodies();
        let mut hits = Vec::new();
        let mut sample = walker.sample(0.0, execution.joints)?;
        for (k, pair) in execution.path.windows(2).enumerate().rev() {
            let seg = Segment::new(&pair[1], &pair[0]);
            sweep::first_hits(bodies, &hand, env, &seg, 1.0, &mut hits)?;
            if let Some(h) = hits.first() {
                let body = &bodies[hand[h.hand].body];
                return Err(Error::trace_back_blocked(format!(
                    "collision `{}` would touch `{}` on the way back from path point {} to {k}",
                    body.name,
                    env.parts()[h.obstacle].name,
                    k + 1
                )));
            }
            match walker.walk(&seg, &sample, 1.0) {
                Err(Stuck::Error(e)) => return Err(e),
                Err(Stuck::Infeasible(reason)) => {
                    return Err(Error::unreachable(format!(
                        "trace back from path point {} to {k}: {reason}",
                        k + 1
                    )));
                }
                Ok(Walk::Touched(_, hit)) => {
                    let body = &bodies[self.arm_bodies[hit.arm_body].body];
                    return Err(Error::trace_back_blocked(format!(
                        "arm collision `{}` (link `{}`) would touch `{}` on the way back from \
                         path point {} to {k}",
                        body.name,
                        body.link_name,
                        env.parts()[hit.obstacle].name,
                        k + 1
                    )));
                }
                Ok(Walk::Reached(q)) => sample = walker.sample(0.0, q)?,
            }
        }
        Ok(sample.q)
    }

    fn walker<'a>(&'a self, env: &'a Environment, preshape: HandConfig) -> ArmWalker<'a> {
        ArmWalker::new(
            &self.robot,
            &self.arm_bodies,
            env,
            &preshape,
            self.config.max_tool_step,
            self.config.max_rotation_step,
            self.config.max_joint_step,
            self.config.arm_tolerance,
        )
    }

    fn hand_bodies(&self, preshape: &HandConfig) -> Vec<HandBody> {
        self.robot
            .hand_body_poses(preshape)
            .into_iter()
            .map(|(body, local)| HandBody {
                body,
                local,
                sphere: self.spheres[body].transform_by(&local),
            })
            .collect()
    }

    fn classify_move(
        &self,
        hits: &[Hit],
        hand: &[HandBody],
        env: &Environment,
        preshape: &HandConfig,
    ) -> MotionEnd {
        let bodies = self.robot.bodies();
        let readings: Vec<SensorReading> = hits
            .iter()
            .filter_map(|h| {
                let body = &bodies[hand[h.hand].body];
                let Surface::Sensed(sensor) = body.surface else {
                    return None;
                };
                Some(self.reading(
                    sensor,
                    &body.name,
                    &env.parts()[h.obstacle].name,
                    h.point,
                    h.normal,
                    self.config.guard_force,
                    preshape,
                ))
            })
            .collect();
        if !readings.is_empty() {
            return MotionEnd::Contact(readings);
        }
        let h = &hits[0];
        let body = &bodies[hand[h.hand].body];
        MotionEnd::Failed {
            link: body.link_name.clone(),
            element: body.name.clone(),
            touched: env.parts()[h.obstacle].name.clone(),
            phase: Phase::Move,
        }
    }

    /// A reading of `force` at `point` with `normal` (tool frame); fingertips add the torque
    /// about their distal axis at hand configuration `hand`.
    #[allow(clippy::too_many_arguments)]
    fn reading(
        &self,
        sensor: SensorId,
        element: &str,
        touched: &str,
        point: Point3<f64>,
        normal: Unit<Vector3<f64>>,
        force: f64,
        hand: &HandConfig,
    ) -> SensorReading {
        let torque = match sensor {
            SensorId::Fingertip(f) => {
                let distal = self
                    .robot
                    .finger_link_poses(f, hand.spread, hand.proximal[f.index()])
                    .distal;
                let axis = distal.rotation * Vector3::y();
                let lever = point - Point3::from(distal.translation.vector);
                Some(lever.cross(&(-normal.into_inner() * force)).dot(&axis))
            }
            _ => None,
        };
        SensorReading {
            sensor,
            element: element.to_string(),
            touched: touched.to_string(),
            point,
            normal,
            force,
            torque,
        }
    }

    /// Closes the fingers at the end of a completed grasp trajectory, updating `run`.
    fn close(&self, run: &mut Execution, env: &Environment) -> Result<()> {
        let tool = run.tool_pose;
        let spread = run.preshape.spread;
        let mut touches: [Vec<FingerTouch>; 3] = Default::default();
        let mut failure = None;
        let closing = self.robot.hand().close(&run.preshape, |f, from, to| {
            let k = f.index();
            match closing::sweep_finger(
                &self.robot,
                &self.fingers[k],
                env,
                &tool,
                f,
                spread,
                (from, to),
            ) {
                Ok(Some((angle, touching))) => {
                    touches[k] = touching;
                    Some(angle)
                }
                Ok(None) => None,
                Err(e) => {
                    failure.get_or_insert(e);
                    None
                }
            }
        })?;
        if let Some(e) = failure {
            return Err(e);
        }
        run.hand = closing.config;
        let bodies = self.robot.bodies();
        let mut readings = Vec::new();
        for f in Finger::ALL {
            let k = f.index();
            let links = self
                .robot
                .finger_link_poses(f, spread, closing.config.proximal[k]);
            let mut sensed = false;
            for t in &touches[k] {
                let fb = &self.fingers[k][t.finger_body];
                let body = &bodies[fb.body];
                let Surface::Sensed(sensor) = body.surface else {
                    continue;
                };
                sensed = true;
                let in_tool = closing::body_in_tool(bodies, fb, &links);
                let o = &env.parts()[t.obstacle];
                let (point, normal) = contact(
                    &(tool * in_tool),
                    body.shape.as_ref(),
                    &o.isometry,
                    o.shape.as_ref(),
                    10.0 * CONTACT_DISTANCE,
                )
                .ok()
                .flatten()
                .map(|c| {
                    (
                        tool.inverse_transform_point(&c.point1),
                        tool.inverse_transform_unit_vector(&c.normal1),
                    )
                })
                // parry always finds the touch it just measured; should it not, report the
                // body's centre and its inner-face normal (link x), what a pad would feel.
                .unwrap_or_else(|| {
                    (
                        in_tool * fb.sphere.center,
                        in_tool.rotation * Vector3::x_axis(),
                    )
                });
                readings.push(self.reading(
                    sensor,
                    &body.name,
                    &o.name,
                    point,
                    normal,
                    self.config.closing_force,
                    &closing.config,
                ));
            }
            if !sensed
                && run.outcome == MotionEnd::Completed
                && let Some(t) = touches[k].first()
            {
                let body = &bodies[self.fingers[k][t.finger_body].body];
                run.outcome = MotionEnd::Failed {
                    link: body.link_name.clone(),
                    element: body.name.clone(),
                    touched: env.parts()[t.obstacle].name.clone(),
                    phase: Phase::Closing,
                };
            }
        }
        run.closing = Some(FingerClosing {
            stops: closing.stops,
            readings,
        });
        Ok(())
    }
}

fn check_start(robot: &Robot, q: &ArmConfig) -> Result<()> {
    for (i, v) in q.iter().enumerate() {
        if !v.is_finite() {
            return Err(Error::invalid_config(
                format!("start joint `{}`", robot.arm_joint_names()[i]),
                format!("{v} is not finite"),
            ));
        }
    }
    Ok(())
}
