//! The arm's off-line models: what a simulated execution of a WRT observes and achieves, as an
//! observation and an outcome, tabulated over relative transforms by the guarded-move simulator.
//!
//! # The observation
//! `<phi, c>` of the paper is expressed where it is invariant to the relative transform: the
//! tool position where the motion stopped, in the frame of the estimate the trajectory was placed
//! at (the forward kinematics of the reported joint angles), the hand's final proximal angles
//! (after closing, or the preshape), and which sensors touched (on the stop and after closing).
//! Values are quantised ([`ObservationSpec`]) so that states that stop at the same place share a
//! nominal observation.
//!
//! # Where the relative-transform assumption fails
//! The table is simulated with the trajectory placed at one reference estimate (the nominal
//! pose). The hand's motion relative to the object is then exact for every placement, but the
//! arm's posture is not: kinematic feasibility is checked on line for each placement by running
//! its path in an empty world (`ArmModels`' `feasible`), and arm-link contacts are modelled only
//! as they occur at the reference placement. The true world (the simulator) models them everywhere.

use super::RelativeTable;
use crate::belief::{Grid, Observation, SensorModel};
use crate::policy::Outcome as Result_;
use crate::policy::Role;
use crate::robot::{ArmConfig, Finger, Robot, SensorId};
use crate::sim::{Environment, Execution, Outcome, Simulator, Trajectory};
use crate::world::{Pose2, Scene};
use crate::wrt::Wrt;
use crate::{Error, Result};
use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

/// Bumped whenever what an execution's observation or outcome means changes: part of the cache
/// key of every table.
pub const MODEL_VERSION: u32 = 1;

/// Number of touched flags in an arm observation: three pads per finger and the palm.
pub const SENSORS: u32 = 10;

/// The touched-flag bit of a sensor: `3 * finger + {proximal pad 0, distal pad 1, tip 2}`, palm 9.
pub fn sensor_bit(sensor: SensorId) -> u32 {
    let f = |f: Finger| 3 * f.index() as u32;
    match sensor {
        SensorId::ProximalPad(x) => f(x),
        SensorId::DistalPad(x) => f(x) + 1,
        SensorId::Fingertip(x) => f(x) + 2,
        SensorId::Palm => 9,
    }
}

/// How executions become observations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationSpec {
    /// Tool positions are rounded to this, metres.
    pub position_quantum: f64,
    /// Finger angles are rounded to this, radians.
    pub angle_quantum: f64,
}

impl ObservationSpec {
    /// Checks both quanta.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the field.
    pub fn validate(&self) -> Result<()> {
        for (f, v) in [
            ("observation.position_quantum", self.position_quantum),
            ("observation.angle_quantum", self.angle_quantum),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid_config(
                    f,
                    format!("must be positive and finite, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// The observation of `exec` for a trajectory placed at `estimate` (the object frame's
    /// isometry), with `tool` the tool pose of the reported joint angles.
    pub fn observe(
        &self,
        exec: &Execution,
        tool: &Isometry3<f64>,
        estimate: &Isometry3<f64>,
    ) -> Observation {
        self.quantised(tool, estimate, &exec.hand.proximal, touched_flags(exec))
            .expect("finite joint angles give finite observations")
    }

    /// The one place where a stop becomes an observation: the tool position in the estimate's
    /// frame and the proximal angles, each rounded to its quantum, and the touched flags.
    fn quantised(
        &self,
        tool: &Isometry3<f64>,
        estimate: &Isometry3<f64>,
        proximal: &[f64; 3],
        touched: u32,
    ) -> Result<Observation> {
        let p = (estimate.inverse() * tool).translation.vector;
        let q = |v: f64, k: f64| (v / k).round() * k;
        let a = self.angle_quantum;
        let values = vec![
            q(p.x, self.position_quantum),
            q(p.y, self.position_quantum),
            q(p.z, self.position_quantum),
            q(proximal[0], a),
            q(proximal[1], a),
            q(proximal[2], a),
        ];
        Observation::new(touched, values)
    }
}

/// The collision element naming each touched-flag bit (see [`sensor_bit`]): what a
/// `ContactObservation` lists in `sensor_names`.
pub const SENSOR_ELEMENTS: [&str; SENSORS as usize] = [
    "f1_prox_pad",
    "f1_dist_pad",
    "f1_tip",
    "f2_prox_pad",
    "f2_dist_pad",
    "f2_tip",
    "f3_prox_pad",
    "f3_dist_pad",
    "f3_tip",
    "palm_pad",
];

/// The touched flags of an execution: a bit ([`sensor_bit`]) for every sensor that read a
/// contact where the move stopped or after the hand closed.
pub fn touched_flags(exec: &Execution) -> u32 {
    let stop = match &exec.outcome {
        Outcome::Contact(readings) => readings.as_slice(),
        _ => &[],
    };
    let closing = exec
        .closing
        .as_ref()
        .map_or(&[][..], |c| c.readings.as_slice());
    stop.iter()
        .chain(closing)
        .fold(0, |t, r| t | 1 << sensor_bit(r.sensor))
}

/// What the arm reports where a motion stopped, the parts an observation is made of: what a
/// `ContactObservation` carries and a real arm's driver can give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Arm joint angles at the stop, radians.
    pub joints: ArmConfig,
    /// Proximal angles of F1, F2, F3 at the end (after closing, or the preshape), radians.
    pub proximal: [f64; 3],
    /// Touched flags ([`touched_flags`]).
    pub touched: u32,
}

impl Stop {
    /// What `exec` reports.
    pub fn of(exec: &Execution) -> Stop {
        Stop {
            joints: exec.joints,
            proximal: exec.hand.proximal,
            touched: touched_flags(exec),
        }
    }
}

/// The observation `<phi, c>` of `stop` for a trajectory placed at estimate `e` on a table whose
/// top is at `table_height`: the tool pose by `robot`'s forward kinematics of the stop's joint
/// angles, expressed in the estimate's frame, quantised by `spec`, with the stop's touched flags.
///
/// The true world of the library ([`ArmTrueWorld`]) and a node reading a real arm's report both
/// go through this function, so they observe alike.
///
/// # Errors
/// [`ErrorKind::NonFiniteObservation`](crate::ErrorKind::NonFiniteObservation) when a joint or
/// finger angle (or `e`) is not finite.
pub fn observation_from_stop(
    spec: &ObservationSpec,
    robot: &Robot,
    stop: &Stop,
    e: &Pose2,
    table_height: f64,
) -> Result<Observation> {
    let tool = robot.tool_pose(&stop.joints);
    spec.quantised(
        &tool,
        &e.to_isometry(table_height),
        &stop.proximal,
        stop.touched,
    )
}

/// `R_tau(e, w)` with the goal predicate applied: `Failed` on an unsensed contact; otherwise the
/// goal holds when the trajectory ran to its end and closed, the final tool pose lies within the
/// WRT's tolerances of its last via-point relative to the true object, and every listed contact
/// element touches after closing.
pub fn outcome(exec: &Execution, wrt: &Wrt, true_object: &Isometry3<f64>) -> Result_ {
    match &exec.outcome {
        Outcome::Failed { .. } => Result_::Failed,
        Outcome::Contact(_) | Outcome::Infeasible { .. } => Result_::Ended { goal: false },
        Outcome::Completed => {
            let (Some(goal), Some(last), Some(closing)) =
                (&wrt.goal, wrt.via.last(), &exec.closing)
            else {
                return Result_::Ended { goal: false };
            };
            let relative = true_object.inverse() * exec.tool_pose;
            let intended = last.isometry();
            let position = (relative.translation.vector - intended.translation.vector).norm();
            let angle = relative.rotation.angle_to(&intended.rotation);
            let contacts = goal
                .contacts
                .iter()
                .all(|c| closing.readings.iter().any(|r| &r.element == c));
            Result_::Ended {
                goal: position <= goal.position_tolerance
                    && angle <= goal.angle_tolerance
                    && contacts,
            }
        }
    }
}

/// Builds the relative table of one WRT: for each relative transform `r` of `grid`, the WRT placed
/// at `reference` runs in the world where the object is at `reference * r`.
///
/// # Errors
/// Errors of the simulator (not outcomes: an unreachable via-point is an outcome).
pub fn build_table(
    sim: &Simulator,
    scene: &Scene,
    wrt: &Wrt,
    reference: &Pose2,
    spec: &ObservationSpec,
    grid: Grid,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RelativeTable> {
    spec.validate()?;
    let height = scene.table().height();
    let placed = Trajectory::from_wrt(wrt, reference, height)?;
    let frame = reference.to_isometry(height);
    RelativeTable::build(
        grid,
        |r| {
            let w = reference.compose(r);
            let exec = sim.execute(&placed, &Environment::from_scene_at(scene, &w)?)?;
            let tool = sim.robot().tool_pose(&exec.joints);
            Ok((
                spec.observe(&exec, &tool, &frame),
                outcome(&exec, wrt, &w.to_isometry(height)),
            ))
        },
        progress,
    )
}

/// The roles of a library's WRTs, in order.
pub fn roles(wrts: &[Wrt]) -> Vec<Role> {
    wrts.iter().map(|w| w.role).collect()
}

/// The sensor model of the arm observation: `sigma` for the three tool coordinates (metres) and
/// the three finger angles (radians).
pub fn sensor_model(
    position_sigma: f64,
    angle_sigma: f64,
    error_rate: f64,
    cutoff: f64,
    failed_likelihood: f64,
) -> SensorModel {
    SensorModel {
        sigma: vec![
            position_sigma,
            position_sigma,
            position_sigma,
            angle_sigma,
            angle_sigma,
            angle_sigma,
        ],
        sensors: SENSORS,
        error_rate,
        cutoff,
        failed_likelihood,
    }
}

/// The arm's models of a WRT library: one relative table per WRT, placed on line at the estimate;
/// feasibility checked on line by inverse kinematics.
pub struct ArmModels {
    sim: Simulator,
    wrts: Vec<Wrt>,
    roles: Vec<Role>,
    tables: Vec<RelativeTable>,
    cells: std::sync::Arc<Grid>,
    table_height: f64,
    sensor: SensorModel,
    empty: Environment,
}

impl ArmModels {
    /// Models from already built tables (one per WRT, in order).
    ///
    /// # Errors
    /// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) when the counts differ;
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a bad sensor model.
    pub fn new(
        sim: Simulator,
        wrts: Vec<Wrt>,
        tables: Vec<RelativeTable>,
        cells: std::sync::Arc<Grid>,
        table_height: f64,
        sensor: SensorModel,
    ) -> Result<ArmModels> {
        if wrts.len() != tables.len() {
            return Err(Error::shape_mismatch(
                "relative tables (one per WRT)",
                wrts.len(),
                tables.len(),
            ));
        }
        sensor.validate()?;
        Ok(ArmModels {
            roles: roles(&wrts),
            sim,
            wrts,
            tables,
            cells,
            table_height,
            sensor,
            empty: Environment::new(vec![])?,
        })
    }

    /// The WRTs, in index order.
    pub fn wrts(&self) -> &[Wrt] {
        &self.wrts
    }

    /// The simulator the tables were built with.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The height of the table top the trajectories are placed on, metres.
    pub fn table_height(&self) -> f64 {
        self.table_height
    }
}

impl crate::policy::controller::WrtModels for ArmModels {
    type Placed<'a> = super::Placed<'a>;

    fn roles(&self) -> &[Role] {
        &self.roles
    }

    fn placed(&self, wrt: usize, e: &Pose2) -> super::Placed<'_> {
        self.tables[wrt].placed(&self.cells, *e)
    }

    /// `F_tau(e)`: whether the arm can follow `tau(e)`'s Cartesian path from home, checked by
    /// running it in an empty world (the same inverse kinematics and branch-flip bound as any
    /// execution; contacts are not feasibility's business).
    fn feasible(&self, wrt: usize, e: &Pose2) -> bool {
        let Ok(t) = Trajectory::from_wrt(&self.wrts[wrt], e, self.table_height) else {
            return false;
        };
        match self.sim.execute(&t, &self.empty) {
            Ok(exec) => !matches!(exec.outcome, Outcome::Infeasible { .. }),
            Err(_) => false,
        }
    }

    fn sensor(&self) -> &SensorModel {
        &self.sensor
    }
}

/// The simulated arm as the true world of a trial: the object at its hidden pose, seeded noise on
/// what the arm reports.
pub struct ArmTrueWorld<'a> {
    models: &'a ArmModels,
    scene: &'a Scene,
    env: Environment,
    true_pose: Pose2,
    spec: ObservationSpec,
    noise: crate::sim::SensorNoise,
    rng: rand_chacha::ChaCha8Rng,
}

impl<'a> ArmTrueWorld<'a> {
    /// The world with the object of `scene` at `true_pose`.
    ///
    /// # Errors
    /// Bad noise parameters or observation quanta; an environment the simulator refuses.
    pub fn new(
        models: &'a ArmModels,
        scene: &'a Scene,
        true_pose: Pose2,
        spec: ObservationSpec,
        noise: crate::sim::SensorNoise,
    ) -> Result<Self> {
        noise.validate()?;
        spec.validate()?;
        Ok(ArmTrueWorld {
            env: Environment::from_scene_at(scene, &true_pose)?,
            models,
            scene,
            true_pose,
            spec,
            rng: noise.rng(),
            noise,
        })
    }
}

impl crate::policy::controller::TrueWorld for ArmTrueWorld<'_> {
    fn execute(&mut self, wrt: usize, e: &Pose2) -> Result<crate::policy::controller::Executed> {
        let w = &self.models.wrts[wrt];
        let height = self.scene.table().height();
        let sim = &self.models.sim;
        let exec = sim.execute(&Trajectory::from_wrt(w, e, height)?, &self.env)?;
        let reported = self.noise.apply(&exec, &mut self.rng)?;
        Ok(crate::policy::controller::Executed {
            observation: observation_from_stop(
                &self.spec,
                sim.robot(),
                &Stop::of(&reported),
                e,
                height,
            )?,
            outcome: outcome(&exec, w, &self.true_pose.to_isometry(height)),
        })
    }

    /// Runs the script on the simulator (see [`super::script::run_script`]); reporting noise
    /// plays no part, since the script reads no measurement.
    fn execute_script(
        &mut self,
        script: &crate::policy::script::GuardedScript,
        goal: usize,
        e: &Pose2,
    ) -> Result<crate::policy::script::ScriptRun> {
        let height = self.scene.table().height();
        super::script::run_script(
            &self.models.sim,
            &self.env,
            &self.models.wrts[goal],
            script,
            e,
            height,
            &self.true_pose.to_isometry(height),
        )
    }
}

/// The simulated arm as an experiment setup: the models of a library, the scene, the belief grid,
/// the vision estimate and the simulator's reporting noise.
pub struct ArmSetup {
    /// The models.
    pub models: ArmModels,
    /// The scene (its object's pose is ignored: each trial places it at its true pose).
    pub scene: Scene,
    /// The belief grid (the models place their tables on it).
    pub grid: std::sync::Arc<Grid>,
    /// The vision estimate.
    pub estimate: Pose2,
    /// Cells below this probability are pruned.
    pub prune_below: f64,
    /// How executions become observations.
    pub spec: ObservationSpec,
    /// Noise on what the arm reports (its seed is replaced per trial).
    pub noise: crate::sim::SensorNoise,
}

impl<'a> crate::experiment::Setup for &'a ArmSetup {
    type Models = ArmModels;
    type World = ArmTrueWorld<'a>;

    fn models(&self) -> &ArmModels {
        &self.models
    }

    fn grid(&self) -> &std::sync::Arc<Grid> {
        &self.grid
    }

    fn estimate(&self) -> Pose2 {
        self.estimate
    }

    fn prune_below(&self) -> f64 {
        self.prune_below
    }

    fn world(&self, true_pose: Pose2, seed: u64) -> Result<ArmTrueWorld<'a>> {
        let setup: &'a ArmSetup = self;
        let noise = crate::sim::SensorNoise {
            seed,
            ..setup.noise
        };
        ArmTrueWorld::new(&setup.models, &setup.scene, true_pose, setup.spec, noise)
    }

    /// Every controller, the guarded script included.
    fn supports(&self, _controller: crate::policy::controller::ControllerKind) -> bool {
        true
    }
}
