//! The `sim_arm` node: the simulated WAM + BH8 with the object at a hidden true pose, behind the
//! topic interface a real WAM driver's adapter would offer.
//!
//! [`SimArm`] is the logic, free of DDS: it takes decoded commands and service calls and returns
//! what to publish, so it is unit-tested directly; [`node::run`] wires it to topics and services.
//!
//! # What it does with a command
//! A `TrajectoryCommand`'s joint via-points (`trajectory.points`, the seven WAM joints by name,
//! optionally the four hand joints `bhand/finger_1/prox_joint` (spread) and
//! `bhand/finger_{1,2,3}/med_joint` as the preshape) become tool frames by forward kinematics and
//! run in the guarded-move simulator from the home posture against the table and the object at
//! its true pose, the hand closing at the end when `close_hand` is set. Without hand joints the
//! preshape is that of the WRT named `wrt_name` in the object's library. What the arm reports
//! carries the configured sensor noise (seeded). The motion is then played back: joint states and
//! the tool pose at `joint_state_rate_hz`, moving at `joint_speed` in joint space through the
//! via-points reached, then the hand closing; at the end the `ContactObservation` answers the
//! command. The arm stays where it stopped: the next command (or `go_home`) first plays the way
//! back to home.
//!
//! The simulator has guarded moves only: a command with `guarded: false` runs guarded too.
//!
//! # A knocked object
//! An unsensed contact knocks the object over (outcome failed). The geometric simulator cannot
//! say where it went, so the world is then reported as knocked: every later command is answered
//! at once, without moving, with outcome failed and a `/rosout` warning, until a reset.
//!
//! # The vision stand-in
//! On start and after each reset the node publishes the vision estimate (`/wrt/initial_estimate`,
//! transient local): the configured estimate with the covariance of the uncertainty level, the
//! distribution the true pose is sampled from. A full episode needs no other publisher.

pub mod node;
mod tf;

use std::time::Duration;

use rand_chacha::ChaCha8Rng;
use wrt::experiment::{ArmParts, Level, sample_true_pose};
use wrt::model::{SENSOR_ELEMENTS, sensor_bit};
use wrt::robot::{ARM_DOF, ArmConfig, HandConfig, PROXIMAL_JOINTS, Robot, SPREAD_JOINT, home};
use wrt::sim::{Environment, Execution, MotionEnd, SensorNoise, Simulator, Trajectory};
use wrt::world::{Pose2, Scene};
use wrt::wrt::Library;
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion,
};
use wrt_msgs::msg::{ContactObservation, TrajectoryCommand};
use wrt_msgs::sensor_msgs::JointState;
use wrt_msgs::std_msgs::Header;

use crate::convert::{header, pose2d, yaw_quaternion};
use crate::topics::TRAJECTORY_COMMAND;
use crate::wire::{Limits, Rejected};

/// Where the hidden true pose comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Truth {
    /// This pose.
    Given(Pose2),
    /// Drawn by the experiment's [`sample_true_pose`] around the estimate at the level, with
    /// this seed; trial 0 at start, each reset draws the next trial: the true poses of
    /// `wrt experiment --seed SEED` at that level, trial by trial.
    Sampled {
        /// The master seed.
        seed: u64,
    },
}

/// The settings of a [`SimArm`].
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Where the true pose comes from.
    pub truth: Truth,
    /// The vision estimate (the mean of the published initial estimate and of the sampling).
    pub estimate: Pose2,
    /// The uncertainty level: the estimate's standard deviations.
    pub level: Level,
    /// The index of the level (1 to 4 for the paper's), part of the sampling stream.
    pub level_index: usize,
    /// Noise on what the arm reports; its seed starts the noise stream.
    pub noise: SensorNoise,
    /// Joint speed of the played-back motion, rad/s.
    pub joint_speed: f64,
    /// Rate of the joint states while moving, Hz.
    pub rate_hz: f64,
    /// The frame of the poses and observations (the robot base).
    pub frame_id: String,
}

/// One played-back sample: the arm and hand where they are now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Arm joint angles.
    pub arm: ArmConfig,
    /// Hand joint angles.
    pub hand: HandConfig,
}

/// The messages of one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct StateMessages {
    /// `/wam/joint_states`: the seven WAM joints.
    pub wam: JointState,
    /// `/bhand/joint_states`: every hand joint of the URDF (spread, proximal and distal).
    pub bhand: JointState,
    /// `/wam/pose`: the tool frame in the base frame.
    pub pose: PoseStamped,
}

/// One step of a motion being played back: publish the sample's joint states and pose and,
/// after the last, the answer; then wait one period.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaybackStep {
    /// Where the arm and hand are now.
    pub sample: Sample,
    /// Whether this is the motion's last sample (the arm is idle after it).
    pub last: bool,
    /// With the last sample: the answer to the command (none for a return to home).
    pub answer: Option<ContactObservation>,
}

/// A motion being played back.
#[derive(Debug, Clone)]
struct Playback {
    samples: Vec<Sample>,
    next: usize,
    answer: Option<ContactObservation>,
}

/// The simulated arm's state.
pub struct SimArm {
    sim: Simulator,
    scene: Scene,
    library: Library,
    settings: Settings,
    true_pose: Pose2,
    env: Environment,
    trial: usize,
    rng: ChaCha8Rng,
    knocked: Option<u64>,
    at: Sample,
    /// The samples from home to where the arm stopped, for the way back.
    away: Vec<Sample>,
    playback: Option<Playback>,
    limits: Limits,
}

impl std::fmt::Debug for SimArm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimArm")
            .field("object", &self.library.object)
            .field("trial", &self.trial)
            .field("knocked", &self.knocked)
            .finish_non_exhaustive()
    }
}

/// The hand joints a command may carry as the preshape: spread, then F1, F2, F3 proximal.
pub const HAND_COMMAND_JOINTS: [&str; 4] = [
    SPREAD_JOINT,
    PROXIMAL_JOINTS[0],
    PROXIMAL_JOINTS[1],
    PROXIMAL_JOINTS[2],
];

impl SimArm {
    /// The arm of `world` with `settings`, the true pose drawn or given, the arm at home.
    ///
    /// # Errors
    /// [`Rejected`] naming the setting: a true pose off the table, bad noise, a
    /// non-positive speed or rate.
    pub fn new(world: ArmParts, settings: Settings) -> Result<SimArm, Rejected> {
        if !(settings.joint_speed.is_finite() && settings.joint_speed > 0.0) {
            return Err(Rejected(format!(
                "joint_speed {} is not a positive speed (rad/s)",
                settings.joint_speed
            )));
        }
        if !(settings.rate_hz.is_finite() && settings.rate_hz > 0.0) {
            return Err(Rejected(format!(
                "joint_state_rate_hz {} is not a positive rate",
                settings.rate_hz
            )));
        }
        if !settings.estimate.is_finite() {
            return Err(Rejected(format!(
                "the estimate {:?} is not finite",
                settings.estimate
            )));
        }
        settings
            .noise
            .validate()
            .map_err(|e| Rejected(e.to_string()))?;
        let mut arm = SimArm {
            sim: Simulator::wam_bh8(),
            env: Environment::new(vec![]).map_err(|e| Rejected(e.to_string()))?,
            scene: world.scene,
            library: world.library,
            rng: settings.noise.rng(),
            true_pose: settings.estimate,
            settings,
            trial: 0,
            knocked: None,
            at: Sample {
                arm: home(),
                hand: HandConfig::OPEN,
            },
            away: Vec::new(),
            playback: None,
            limits: Limits::default(),
        };
        arm.place(0)?;
        Ok(arm)
    }

    /// The same arm accepting commands within `limits` (default: [`Limits::default`]).
    pub fn with_limits(mut self, limits: Limits) -> Self {
        self.limits = limits;
        self
    }

    /// Puts the object at the true pose of trial `trial`.
    fn place(&mut self, trial: usize) -> Result<(), Rejected> {
        let s = &self.settings;
        let pose = match s.truth {
            Truth::Given(p) => p,
            Truth::Sampled { seed } => {
                // The experiment counts levels from 0: the same seed, level and trial give the
                // true pose of the same trial of `wrt experiment`.
                let level = s.level_index.saturating_sub(1);
                sample_true_pose(&s.estimate, &s.level, seed, level, trial)
                    .map_err(|e| Rejected(format!("sampling the true pose: {e}")))?
            }
        };
        if !pose.is_finite() {
            return Err(Rejected(format!("the true pose {pose:?} is not finite")));
        }
        let mut scene = self.scene.clone();
        scene
            .set_pose(pose)
            .map_err(|e| Rejected(format!("true pose {pose:?}: {e}")))?;
        self.env = Environment::from_scene_at(&scene, &pose)
            .map_err(|e| Rejected(format!("true pose {pose:?}: {e}")))?;
        self.scene = scene;
        self.true_pose = pose;
        self.trial = trial;
        Ok(())
    }

    /// The hidden true pose (for tests and logs; only `/tf` carries it, with the debug parameter
    /// `debug_true_pose_frame` on).
    pub fn true_pose(&self) -> Pose2 {
        self.true_pose
    }

    /// The command that knocked the object, if one did since the last reset.
    pub fn knocked(&self) -> Option<u64> {
        self.knocked
    }

    /// Whether a motion is being played back.
    pub fn moving(&self) -> bool {
        self.playback.is_some()
    }

    /// The command whose motion is being played back (its answer not sent yet), if any; a
    /// motion without one is a way home.
    pub fn running_command(&self) -> Option<u64> {
        self.playback
            .as_ref()
            .and_then(|p| p.answer.as_ref())
            .map(|a| a.command_id)
    }

    /// The trial number: 0 at start, one more at each reset.
    pub fn trial(&self) -> usize {
        self.trial
    }

    /// Where the arm and hand are.
    pub fn at(&self) -> Sample {
        self.at
    }

    /// The time between two played-back samples.
    pub fn period(&self) -> Duration {
        Duration::from_secs_f64(1.0 / self.settings.rate_hz)
    }

    /// The simulator.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The object's WRT library.
    pub fn library(&self) -> &Library {
        &self.library
    }

    /// The height of the table top, metres.
    pub fn table_height(&self) -> f64 {
        self.scene.table().height()
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Runs `msg` in the simulator and starts playing its motion back (see the module's
    /// documentation); the answer comes with the last [`PlaybackStep`].
    ///
    /// # Returns
    /// A warning for `/rosout` when the object was knocked before: the command is then answered
    /// as failed without running.
    ///
    /// # Errors
    /// [`Rejected`], state unchanged (the motion being played goes on), for a message
    /// [`wire::check_command`](crate::wire::check_command) refuses (sizes over the limits, a
    /// joint named twice, a point whose positions do not match the names, a NaN or infinite
    /// value), a command while moving, no via-points, an unknown or missing joint name, a joint
    /// beyond its limits, an unknown WRT without hand joints, a simulator error.
    pub fn on_command(
        &mut self,
        msg: &TrajectoryCommand,
        stamp: Time,
    ) -> Result<Option<String>, Rejected> {
        let id = msg.command_id;
        let reject = crate::wire::command_rejecter(TRAJECTORY_COMMAND, id, "ignored");
        crate::wire::check_command(msg, &self.limits).map_err(|e| reject(e.to_string()))?;
        if self.moving() {
            return Err(reject(
                "the arm is still moving (wait for the answer of the previous command)".into(),
            ));
        }
        let (points, hand) = self.read_points(msg).map_err(reject)?;
        let preshape = match hand {
            Some(h) => h,
            None => {
                self.library
                    .get(&msg.wrt_name)
                    .ok_or_else(|| {
                        reject(format!(
                            "no hand joints and no WRT {:?} in the {} library to take the \
                             preshape from",
                            msg.wrt_name, self.library.object
                        ))
                    })?
                    .preshape
            }
        };
        let back = self.way_home();
        if let Some(by) = self.knocked {
            let answer = self.report_knocked(id, stamp);
            self.away.clear();
            self.playback = Some(Playback {
                samples: back,
                next: 0,
                answer: Some(answer),
            });
            return Ok(Some(format!(
                "trajectory command {id}: the object was knocked by command {by}; answered as                  failed without moving (call /sim_arm/reset for a new trial)"
            )));
        }
        let robot = self.sim.robot();
        let via = points.iter().map(|q| robot.tool_pose(q)).collect();
        let trajectory =
            Trajectory::new(via, preshape, msg.close_hand).map_err(|e| reject(e.to_string()))?;
        let exec = self
            .sim
            .execute(&trajectory, &self.env)
            .map_err(|e| reject(format!("simulator: {e}")))?;
        let reported = self
            .settings
            .noise
            .apply(&exec, &mut self.rng)
            .map_err(|e| reject(e.to_string()))?;
        if matches!(exec.outcome, MotionEnd::Failed { .. }) {
            self.knocked = Some(id);
        }
        let answer =
            contact_observation(robot, id, &reported, header(stamp, &self.settings.frame_id));
        let out = self.timeline(&points, &exec, &reported);
        let mut samples = back;
        samples.extend(out.iter().copied());
        self.away = out;
        self.playback = Some(Playback {
            samples,
            next: 0,
            answer: Some(answer),
        });
        Ok(None)
    }

    /// The arm joints of every point (and the hand joints of the first, if given).
    fn read_points(
        &self,
        msg: &TrajectoryCommand,
    ) -> Result<(Vec<ArmConfig>, Option<HandConfig>), String> {
        let t = &msg.trajectory;
        if t.points.is_empty() {
            return Err("trajectory.points is empty".into());
        }
        let robot = self.sim.robot();
        let arm_names = robot.arm_joint_names();
        let mut arm_at = [usize::MAX; ARM_DOF];
        let mut hand_at = [usize::MAX; 4];
        for (k, name) in t.joint_names.iter().enumerate() {
            let slot = if let Some(i) = arm_names.iter().position(|n| n == name) {
                &mut arm_at[i]
            } else if let Some(i) = HAND_COMMAND_JOINTS.iter().position(|n| n == name) {
                &mut hand_at[i]
            } else {
                return Err(format!(
                    "trajectory.joint_names[{k}] {name:?} is not a WAM joint ({}) nor a hand \
                     preshape joint ({})",
                    arm_names.join(", "),
                    HAND_COMMAND_JOINTS.join(", ")
                ));
            };
            // No name comes twice: wire::check_command refused that.
            *slot = k;
        }
        if let Some(i) = arm_at.iter().position(|&k| k == usize::MAX) {
            return Err(format!("trajectory.joint_names has no {:?}", arm_names[i]));
        }
        let hand_given = hand_at.iter().filter(|&&k| k != usize::MAX).count();
        if hand_given != 0 && hand_given != 4 {
            return Err(format!(
                "trajectory.joint_names has {hand_given} of the 4 hand preshape joints ({}): \
                 give all or none",
                HAND_COMMAND_JOINTS.join(", ")
            ));
        }
        let (lower, upper) = robot.arm_limits();
        let mut points = Vec::with_capacity(t.points.len());
        // Every point has one finite position per joint name: wire::check_command said so.
        for (p, point) in t.points.iter().enumerate() {
            let q = ArmConfig::from_fn(|i, _| point.positions[arm_at[i]]);
            if let Some(i) = (0..ARM_DOF).find(|&i| q[i] < lower[i] || q[i] > upper[i]) {
                return Err(format!(
                    "trajectory.points[{p}]: {} = {} is outside its limits [{}, {}]",
                    arm_names[i], q[i], lower[i], upper[i]
                ));
            }
            points.push(q);
        }
        let hand = (hand_given == 4).then(|| {
            let first = &t.points[0].positions;
            HandConfig {
                spread: first[hand_at[0]],
                proximal: [first[hand_at[1]], first[hand_at[2]], first[hand_at[3]]],
            }
        });
        if let Some(h) = &hand {
            h.validate().map_err(|e| e.to_string())?;
        }
        Ok((points, hand))
    }

    /// The answer to a command after the object was knocked: failed, nothing moved.
    fn report_knocked(&self, id: u64, stamp: Time) -> ContactObservation {
        let robot = self.sim.robot();
        ContactObservation {
            header: header(stamp, &self.settings.frame_id),
            command_id: id,
            outcome: ContactObservation::OUTCOME_FAILED,
            waypoint_index: 0,
            joint_names: robot.arm_joint_names().to_vec(),
            joint_positions: home().iter().copied().collect(),
            sensor_names: SENSOR_ELEMENTS.iter().map(|s| s.to_string()).collect(),
            touched: vec![false; SENSOR_ELEMENTS.len()],
            forces: vec![0.0; SENSOR_ELEMENTS.len()],
            finger_angles: hand_angles(&HandConfig::OPEN),
        }
    }

    /// The samples of the way back to home from where the arm is (none at home).
    fn way_home(&self) -> Vec<Sample> {
        let mut back: Vec<Sample> = self.away.iter().rev().copied().collect();
        if let Some(first) = back.first_mut() {
            // the way back starts where the arm is, which may carry the reported noise.
            *first = self.at;
        }
        if let Some(last) = back.last_mut() {
            last.arm = home();
        }
        back
    }

    /// The samples of an execution: from home through the via-points reached to the stop, then
    /// the hand closing; the stop and the final hand are what the arm reports.
    fn timeline(
        &self,
        points: &[ArmConfig],
        exec: &Execution,
        reported: &Execution,
    ) -> Vec<Sample> {
        let reached = exec.segment.min(points.len());
        let reached = if matches!(exec.outcome, MotionEnd::Completed) {
            points.len()
        } else {
            reached
        };
        let mut keys = vec![Sample {
            arm: exec.start,
            hand: exec.preshape,
        }];
        keys.extend(points[..reached].iter().map(|&arm| Sample {
            arm,
            hand: exec.preshape,
        }));
        let stop = Sample {
            arm: reported.joints,
            hand: exec.preshape,
        };
        keys.push(stop);
        if exec.closing.is_some() {
            keys.push(Sample {
                hand: reported.hand,
                ..stop
            });
        } else if let Some(last) = keys.last_mut() {
            // the hand reads its preshape with the reporting noise.
            last.hand = reported.hand;
        }
        self.interpolate(&keys)
    }

    /// Samples along `keys` at the rate, no joint faster than the joint speed; every key is a
    /// sample.
    fn interpolate(&self, keys: &[Sample]) -> Vec<Sample> {
        let step = self.settings.joint_speed / self.settings.rate_hz;
        let mut out = vec![keys[0]];
        for pair in keys.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let arm_d = (b.arm - a.arm).amax();
            let hand_d = (0..3)
                .map(|i| (b.hand.proximal[i] - a.hand.proximal[i]).abs())
                .fold((b.hand.spread - a.hand.spread).abs(), f64::max);
            let n = ((arm_d.max(hand_d) / step).ceil() as usize).max(1);
            for k in 1..=n {
                let s = k as f64 / n as f64;
                let lerp = |x: f64, y: f64| x + (y - x) * s;
                out.push(Sample {
                    arm: a.arm + (b.arm - a.arm) * s,
                    hand: HandConfig {
                        spread: lerp(a.hand.spread, b.hand.spread),
                        proximal: [0, 1, 2].map(|i| lerp(a.hand.proximal[i], b.hand.proximal[i])),
                    },
                });
            }
        }
        out
    }

    /// The next step of the motion being played back, `None` when nothing moves. After the
    /// last step the arm is idle: a command or service call handled then is not refused.
    pub fn next_step(&mut self) -> Option<PlaybackStep> {
        let p = self.playback.as_mut()?;
        let sample = p.samples.get(p.next).copied().unwrap_or(self.at);
        p.next += 1;
        self.at = sample;
        let last = p.next >= p.samples.len();
        let answer = if last { p.answer.take() } else { None };
        if last {
            self.playback = None;
        }
        Some(PlaybackStep {
            sample,
            last,
            answer,
        })
    }

    /// Starts the way back to home (`/wam/go_home`).
    ///
    /// # Returns
    /// What the service replies: whether the arm is going home (also when it is on its way
    /// home already), and why not (a command's motion is being played).
    pub fn go_home(&mut self) -> (bool, String) {
        // only a way home plays without an answer to send.
        if self.playback.as_ref().is_some_and(|p| p.answer.is_none()) {
            // a retried call (its first reply was slow) finds the arm on its way home already.
            return (true, "going home".into());
        }
        if self.moving() {
            return (
                false,
                "refused: the arm is moving; call again when the motion is over".into(),
            );
        }
        let back = self.way_home();
        if back.is_empty() {
            return (true, "already at home".into());
        }
        self.away.clear();
        self.playback = Some(Playback {
            samples: back,
            next: 0,
            answer: None,
        });
        (true, "going home".into())
    }

    /// A new trial (`/sim_arm/reset`): the true pose of the next trial of the sampling stream,
    /// or the given one of `truth`; the object stands again, the arm and hand are at home, the
    /// noise stream restarts from its seed plus the trial number.
    ///
    /// # Errors
    /// [`Rejected`], state unchanged, while moving or for a true pose off the table (a drawn one may lie
    /// off the belief grid, as in the experiment).
    pub fn reset(&mut self, truth: Option<Truth>) -> Result<String, Rejected> {
        if self.moving() {
            return Err(Rejected(
                "reset refused: the arm is moving; call again when the motion is over".into(),
            ));
        }
        let before = (self.settings.truth, self.true_pose, self.trial);
        if let Some(t) = truth {
            self.settings.truth = t;
        }
        if let Err(e) = self.place(self.trial + 1) {
            self.settings.truth = before.0;
            self.true_pose = before.1;
            self.trial = before.2;
            return Err(e);
        }
        let noise = SensorNoise {
            seed: self.settings.noise.seed.wrapping_add(self.trial as u64),
            ..self.settings.noise
        };
        self.rng = noise.rng();
        self.knocked = None;
        self.away.clear();
        self.at = Sample {
            arm: home(),
            hand: HandConfig::OPEN,
        };
        Ok(match self.settings.truth {
            Truth::Given(_) => {
                format!("trial {}: the object is back at the given pose", self.trial)
            }
            Truth::Sampled { seed } => format!(
                "trial {}: a new true pose drawn (seed {seed}, level {})",
                self.trial, self.settings.level_index
            ),
        })
    }

    /// The vision stand-in's estimate: the configured estimate with the level's variances on x,
    /// y and yaw (and none on z, roll, pitch).
    pub fn initial_estimate(&self, stamp: Time) -> PoseWithCovarianceStamped {
        let e = &self.settings.estimate;
        let l = &self.settings.level;
        let mut covariance = [0.0; 36];
        covariance[0] = l.std_xy * l.std_xy;
        covariance[7] = l.std_xy * l.std_xy;
        covariance[35] = l.std_theta * l.std_theta;
        PoseWithCovarianceStamped {
            header: header(stamp, &self.settings.frame_id),
            pose: PoseWithCovariance {
                pose: Pose {
                    position: Point {
                        x: e.x,
                        y: e.y,
                        z: 0.0,
                    },
                    orientation: yaw_quaternion(e.theta),
                },
                covariance,
            },
        }
    }

    /// The joint states and tool pose of `s`.
    pub fn state_messages(&self, s: &Sample, stamp: Time) -> StateMessages {
        let robot = self.sim.robot();
        let wam = JointState {
            header: header(stamp.clone(), ""),
            name: robot.arm_joint_names().to_vec(),
            position: s.arm.iter().copied().collect(),
            ..JointState::default()
        };
        let values = robot.joint_values(&s.arm, &s.hand);
        let tree = robot.tree();
        let (name, position) = tree
            .joints
            .iter()
            .zip(values)
            .filter(|(j, _)| j.name.starts_with("bhand/") && j.kind.limits().is_some())
            .map(|(j, v)| (j.name.clone(), v))
            .unzip();
        let bhand = JointState {
            header: header(stamp.clone(), ""),
            name,
            position,
            ..JointState::default()
        };
        let tool = robot.tool_pose(&s.arm);
        let t = tool.translation.vector;
        let q = tool.rotation;
        let pose = PoseStamped {
            header: header(stamp, &self.settings.frame_id),
            pose: Pose {
                position: Point {
                    x: t.x,
                    y: t.y,
                    z: t.z,
                },
                orientation: Quaternion {
                    x: q.i,
                    y: q.j,
                    z: q.k,
                    w: q.w,
                },
            },
        };
        StateMessages { wam, bhand, pose }
    }
}

/// The command an executive sends for `wrt` placed at `e` (on a table at `table_height`): its
/// joint via-points from home by `sim`'s inverse kinematics, each solve seeded by the previous
/// via-point, the seven WAM joints by name, guarded, closing when the WRT closes.
///
/// # Errors
/// [`ErrorKind::Unreachable`](wrt::ErrorKind::Unreachable) naming the via-point the arm cannot
/// reach.
pub fn trajectory_command(
    sim: &Simulator,
    wrt: &wrt::wrt::Wrt,
    e: &Pose2,
    table_height: f64,
    command_id: u64,
) -> wrt::Result<TrajectoryCommand> {
    let robot = sim.robot();
    // Via-points are far apart (the simulator walks between them in small steps), so a joint
    // may turn far between two; only a jump beyond half a turn is taken for a branch flip.
    let path = wrt.joint_path(robot, e, table_height, sim.home(), std::f64::consts::PI)?;
    Ok(TrajectoryCommand {
        command_id,
        wrt_name: wrt.name.clone(),
        estimated_pose: pose2d(e),
        trajectory: wrt_msgs::trajectory_msgs::JointTrajectory {
            joint_names: robot.arm_joint_names().to_vec(),
            points: path
                .iter()
                .map(|q| wrt_msgs::trajectory_msgs::JointTrajectoryPoint {
                    positions: q.iter().copied().collect(),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        },
        guarded: true,
        close_hand: wrt.close,
        ..Default::default()
    })
}

/// What an executive and sim_arm would send for `wrt` placed at `e` with the object of `scene`
/// truly at `truth`: the command ([`trajectory_command`], id `command_id`) and the contact of its
/// noise-free execution ([`contact_observation`]); `None` when the path cannot be placed, is not
/// feasible, or its motion fails. For benchmarks that feed the belief_estimator without DDS or a
/// running sim_arm.
///
/// # Errors
/// The simulator's errors; [`ErrorKind::Unreachable`](wrt::ErrorKind::Unreachable) for a via-point
/// the arm cannot reach.
pub fn simulated_exchange(
    sim: &Simulator,
    scene: &Scene,
    wrt: &wrt::wrt::Wrt,
    e: &Pose2,
    truth: &Pose2,
    command_id: u64,
) -> wrt::Result<Option<(TrajectoryCommand, ContactObservation)>> {
    let height = scene.table().height();
    let Ok(t) = Trajectory::from_wrt(wrt, e, height) else {
        return Ok(None);
    };
    let exec = sim.execute(&t, &Environment::from_scene_at(scene, truth)?)?;
    if matches!(
        exec.outcome,
        MotionEnd::Infeasible { .. } | MotionEnd::Failed { .. }
    ) {
        return Ok(None);
    }
    let command = trajectory_command(sim, wrt, e, height, command_id)?;
    let contact = contact_observation(sim.robot(), command_id, &exec, Header::default());
    Ok(Some((command, contact)))
}

/// Spread, then the F1, F2, F3 proximal angles: `finger_angles` of a `ContactObservation`.
pub fn hand_angles(h: &HandConfig) -> Vec<f64> {
    vec![h.spread, h.proximal[0], h.proximal[1], h.proximal[2]]
}

/// The `ContactObservation` of an execution as the arm reports it (`exec` with its noise): the
/// outcome, the via-point it was heading to, the seven WAM joints at the stop, every hand sensor
/// ([`SENSOR_ELEMENTS`]) with whether it touched (on the stop or after closing) and the largest
/// force it read, and the hand's angles at the end.
pub fn contact_observation(
    robot: &Robot,
    command_id: u64,
    exec: &Execution,
    header: Header,
) -> ContactObservation {
    let mut forces = vec![0.0f64; SENSOR_ELEMENTS.len()];
    let mut touched = vec![false; SENSOR_ELEMENTS.len()];
    let stop = match &exec.outcome {
        MotionEnd::Contact(r) => r.as_slice(),
        _ => &[],
    };
    let closing = exec.closing.as_ref().map_or(&[][..], |c| &c.readings[..]);
    for r in stop.iter().chain(closing) {
        let b = sensor_bit(r.sensor) as usize;
        touched[b] = true;
        forces[b] = forces[b].max(r.force);
    }
    ContactObservation {
        header,
        command_id,
        outcome: match exec.outcome {
            MotionEnd::Contact(_) => ContactObservation::OUTCOME_CONTACT,
            MotionEnd::Completed => ContactObservation::OUTCOME_COMPLETED,
            MotionEnd::Failed { .. } => ContactObservation::OUTCOME_FAILED,
            MotionEnd::Infeasible { .. } => ContactObservation::OUTCOME_INFEASIBLE,
        },
        waypoint_index: u32::try_from(exec.segment).unwrap_or(u32::MAX),
        joint_names: robot.arm_joint_names().to_vec(),
        joint_positions: exec.joints.iter().copied().collect(),
        sensor_names: SENSOR_ELEMENTS.iter().map(|s| s.to_string()).collect(),
        touched,
        forces,
        finger_angles: hand_angles(&exec.hand),
    }
}

#[cfg(test)]
mod tests;
