//! Automatic information grasps (Section 3.7): candidate world-relative trajectories generated
//! from the object model.
//!
//! The paper's procedure, step by step:
//! 1. [`face_pairs`]: pairs of nearly parallel faces whose mean distance fits the hand opening;
//! 2. [`grasp_points`]: evenly spaced target grasp points on each pair;
//! 3. [`hand_frames`]: hand frames putting the fingertips on those points, the fingers roughly
//!    parallel to the faces, at 8 evenly spaced approach angles;
//! 4. a collision-free trajectory to each frame for the nominal object placement: a joint move
//!    from home to a pre-grasp pose some centimetres back along the approach (where that move
//!    collides: through one via-point straight above the pre-grasp, else an [`rrt_connect`]
//!    plan), then a straight approach to the grasp frame. [`Clearance`] states the collision
//!    check's bound; the path finally checked is the one an execution follows, the inverse
//!    kinematics of the WRT's via-points ([`Wrt::joint_path`]).
//!
//! 5. [`generate`] runs them all and scores the survivors by kinematic robustness
//!    ([`feasible_fraction`]); [`score::score`] scores a survivor by information gain and
//!    failure probability from its table, simulated with the guarded-move simulator.
//!
//! # Example
//! ```no_run
//! use wrt::robot::Robot;
//! use wrt::world::{Object, Scene};
//! use wrt::generate::{GenerateConfig, generate};
//!
//! let shipped = Scene::load("config/scene.toml".as_ref())?;
//! let scene = Scene::new(*shipped.table(), Object::load("box")?, shipped.pose())?;
//! let config = GenerateConfig::load("config/generate.toml".as_ref())?;
//! let generated = generate(&scene, &Robot::wam_bh8(), &config)?;
//! for c in &generated.candidates {
//!     println!("{} robustness {:.2}", c.wrt.name, c.robustness);
//! }
//! # Ok::<(), wrt::Error>(())
//! ```

pub mod hand;
pub mod motion;
pub mod pairs;
pub mod robustness;
pub mod score;

pub use hand::{HandFrame, HandGeometry, hand_frames, preshape};
pub use motion::{Clearance, RrtConfig, rrt_connect};
pub use pairs::{FacePair, GraspPoint, face_pairs, grasp_points};
pub use robustness::{feasible_fraction, region_poses};

use crate::belief::{AxisConfig, Grid, GridAxes};
use crate::policy::Role;
use crate::robot::{ArmConfig, HandConfig, Robot, home};
use crate::world::{Pose2, Scene};
use crate::wrt::{ViaPoint, Wrt};
use crate::{Error, Result};
use nalgebra::{Isometry3, Translation3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The parameters of [`generate`], as written in `config/generate.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateConfig {
    /// How far from exactly opposite two face normals may be, radians.
    pub max_angle: f64,
    /// The smallest proximal angle a grasp opens the fingers to, radians; the hand's opening
    /// is the fingertip separation there ([`HandGeometry::opening`]). Pi/4 keeps the proximal
    /// links within 45 degrees of the approach, "roughly parallel to the grasp surfaces".
    pub min_proximal: f64,
    /// How far outside each face the preshape holds the fingertips, metres.
    pub clearance: f64,
    /// Distance between neighbouring grasp points, metres.
    pub spacing: f64,
    /// Smallest distance of a grasp point from a face's edge, metres.
    pub edge_margin: f64,
    /// Number of evenly spaced approach angles about a pair's axis.
    pub approach_angles: usize,
    /// How far back along the approach the pre-grasp pose is, metres.
    pub pregrasp_distance: f64,
    /// Spacing of the inverse-kinematics samples along the straight approach, metres.
    pub approach_step: f64,
    /// Clearance every checked configuration keeps from table and object, metres.
    pub collision_margin: f64,
    /// Largest joint change between consecutive via-points before it counts as a branch flip.
    pub max_joint_step: f64,
    /// When the direct joint move home -> pre-grasp collides, the height above the pre-grasp of
    /// the one via-point tried before planning, metres.
    pub lift: f64,
    /// The planner for home -> pre-grasp when the direct and the lifted moves collide.
    pub rrt: RrtConfig,
    /// The uncertainty region of the kinematic robustness score.
    pub region: GridAxes,
    /// Where the values came from, for error messages.
    #[serde(skip, default = "default_origin")]
    pub origin: String,
}

fn default_origin() -> String {
    "generate config".into()
}

impl Default for GenerateConfig {
    /// The values of the shipped `config/generate.toml`.
    fn default() -> Self {
        GenerateConfig {
            max_angle: 0.1,
            min_proximal: std::f64::consts::FRAC_PI_4,
            clearance: 0.015,
            spacing: 0.04,
            edge_margin: 0.01,
            approach_angles: 8,
            pregrasp_distance: 0.08,
            approach_step: 0.01,
            collision_margin: 0.005,
            max_joint_step: 0.5,
            lift: 0.15,
            rrt: RrtConfig::default(),
            region: GridAxes {
                x: AxisConfig {
                    resolution: 0.01,
                    half_extent: 0.03,
                },
                y: AxisConfig {
                    resolution: 0.01,
                    half_extent: 0.03,
                },
                theta: AxisConfig {
                    resolution: 0.1,
                    half_extent: 0.3,
                },
            },
            origin: default_origin(),
        }
    }
}

impl GenerateConfig {
    /// Reads and validates a config file.
    ///
    /// # Errors
    /// `Io` or `Parse` (unknown fields included) naming the file; `InvalidConfig` naming the file
    /// and the field (see [`GenerateConfig::validate`]).
    pub fn load(path: &Path) -> Result<GenerateConfig> {
        let source = crate::shipped::locate(path);
        GenerateConfig::parse(&source.read()?, &source.origin())
    }

    /// Parses and validates config text; `origin` names it in errors.
    ///
    /// # Errors
    /// As [`GenerateConfig::load`].
    pub fn parse(text: &str, origin: &str) -> Result<GenerateConfig> {
        let mut config: GenerateConfig = crate::config::parse_toml(text, origin)?;
        config.origin = origin.into();
        config.validate()?;
        Ok(config)
    }

    /// Checks every value: finite, positive lengths in metres, angles in radians, at least one
    /// approach angle, a valid planner and region.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the origin and field.
    pub fn validate(&self) -> Result<()> {
        let at = |field: &str| format!("{}: {field}", self.origin);
        let lengths = [
            ("clearance", self.clearance, 0.1),
            ("spacing", self.spacing, 1.0),
            ("pregrasp_distance", self.pregrasp_distance, 0.5),
            ("approach_step", self.approach_step, 0.5),
            ("collision_margin", self.collision_margin, 0.1),
            ("lift", self.lift, 1.0),
        ];
        for (field, v, most) in lengths {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid_config(
                    at(field),
                    format!("must be a positive number of metres, got {v}"),
                ));
            }
            if v > most {
                return Err(Error::invalid_config(
                    at(field),
                    format!(
                        "{v} m is more than {most} m: lengths are metres (REP 103); was it given \
                         in millimetres?"
                    ),
                ));
            }
        }
        if !(self.edge_margin.is_finite() && (0.0..=0.1).contains(&self.edge_margin)) {
            return Err(Error::invalid_config(
                at("edge_margin"),
                format!("must be between 0 and 0.1 m, got {}", self.edge_margin),
            ));
        }
        let angles = [
            ("max_angle", self.max_angle, std::f64::consts::FRAC_PI_2),
            (
                "min_proximal",
                self.min_proximal,
                std::f64::consts::FRAC_PI_2,
            ),
            ("max_joint_step", self.max_joint_step, std::f64::consts::PI),
        ];
        for (field, v, most) in angles {
            if !(v.is_finite() && v > 0.0 && v < most) {
                return Err(Error::invalid_config(
                    at(field),
                    format!(
                        "must be a positive angle below {most:.4} rad, got {v} (angles are \
                         radians, REP 103)"
                    ),
                ));
            }
        }
        if !(1..=64).contains(&self.approach_angles) {
            return Err(Error::invalid_config(
                at("approach_angles"),
                format!("must be between 1 and 64, got {}", self.approach_angles),
            ));
        }
        self.rrt.validate(&self.origin)?;
        self.region_grid(Pose2::IDENTITY).map_err(|e| {
            Error::invalid_config(at("region"), format!("is not a valid grid: {e}"))
        })?;
        Ok(())
    }

    /// The uncertainty region as a grid around `nominal`.
    ///
    /// # Errors
    /// As [`Grid::new`].
    pub fn region_grid(&self, nominal: Pose2) -> Result<Grid> {
        Grid::new(&self.region.around(nominal))
    }
}

/// One generated information grasp.
#[derive(Debug, Clone)]
pub struct GeneratedGrasp {
    /// The trajectory: role information, via-points in the object frame (free-space tool poses,
    /// pre-grasp, grasp), the preshape, `close = true`.
    pub wrt: Wrt,
    /// Index of the pair in [`Generated::pairs`].
    pub pair: usize,
    /// The grasp point.
    pub point: GraspPoint,
    /// The approach angle's index (0 = the most downward).
    pub azimuth: usize,
    /// The joint path an execution at the nominal pose follows, checked collision-free: home,
    /// then the IK solution of every via-point ([`Wrt::joint_path`]).
    pub joint_path: Vec<ArmConfig>,
    /// How home -> pre-grasp was found.
    pub route: Route,
    /// Kinematic robustness: the fraction of the region where `tau(e)` is feasible.
    pub robustness: f64,
}

/// How the free-space part, home -> pre-grasp, was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Route {
    /// The straight joint move was free.
    Direct,
    /// Through one via-point `lift` metres straight above the pre-grasp.
    Lifted,
    /// Planned by [`rrt_connect`] and shortcut.
    Planned,
}

/// Why hand frames were dropped, and how many.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GenerateReport {
    /// Grasp points over all pairs.
    pub grasp_points: usize,
    /// Grasp points left out because the faces there are further apart than the hand opens (or
    /// closer than it closes).
    pub outside_opening: usize,
    /// Hand frames built (approaches from below not counted).
    pub frames: usize,
    /// Approaches dropped for coming from below the table.
    pub from_below: usize,
    /// Frames whose hand touches the table or object at the pre-grasp or the grasp.
    pub hand_collision: usize,
    /// Frames with no inverse-kinematics solution for the pre-grasp or along the approach.
    pub unreachable: usize,
    /// Frames whose straight approach collides.
    pub approach_collision: usize,
    /// Surviving frames reached through the lifted via-point (the direct move collided).
    pub lifted: usize,
    /// Frames handed to RRT-Connect (the direct and the lifted moves collided), found or not.
    pub planned: usize,
    /// Frames the planner found no path for.
    pub plan_failed: usize,
    /// Frames whose via-points, solved by inverse kinematics as an execution would
    /// ([`Wrt::joint_path`]), drift off the plan into a branch flip or a collision.
    pub replay_failed: usize,
}

/// The output of [`generate`].
#[derive(Debug, Clone)]
pub struct Generated {
    /// The graspable face pairs, largest overlap first.
    pub pairs: Vec<FacePair>,
    /// The surviving candidates, most robust first (ties by name).
    pub candidates: Vec<GeneratedGrasp>,
    /// Counts of what was dropped and why.
    pub report: GenerateReport,
}

impl Generated {
    /// The candidates as a WRT library for `object` (a name [`Object::load`](crate::world::Object::load) knows), most
    /// robust first; `toml::to_string` writes it in the format [`Library::load`] reads.
    ///
    /// [`Library::load`]: crate::wrt::Library::load
    pub fn to_library(&self, object: &str) -> crate::wrt::Library {
        crate::wrt::Library {
            object: object.into(),
            wrts: self.candidates.iter().map(|c| c.wrt.clone()).collect(),
        }
    }
}

/// Why one frame did not become a candidate.
enum Dropped {
    HandCollision,
    Unreachable,
    ApproachCollision,
    PlanFailed,
    ReplayFailed,
}

/// One hand frame to plan.
struct Task {
    pair: usize,
    faces: (usize, usize),
    point: GraspPoint,
    index: usize,
    frame: HandFrame,
    preshape: HandConfig,
}

/// Runs steps (1)-(4) of Section 3.7 for the object of `scene` on its table at its nominal pose,
/// and scores the survivors by kinematic robustness over `config.region` around that pose.
///
/// # Errors
/// `InvalidConfig` for bad parameters (naming `config.origin` and the field) or a home posture
/// that already touches the world; `NoCandidate` naming the object when it has no graspable
/// face pair or every frame was dropped (with the counts); `InvalidModel` for a hand without
/// box-shaped distal pads.
///
/// # Performance
/// The frames are planned in parallel (rayon); see `benches/generate.rs`.
pub fn generate(scene: &Scene, robot: &Robot, config: &GenerateConfig) -> Result<Generated> {
    config.validate()?;
    let (object, table, nominal) = (scene.object(), scene.table(), scene.pose());
    let at = |field: &str| format!("{}: {field}", config.origin);
    let geometry = HandGeometry::new(robot)?;
    let opening = geometry.opening(config.min_proximal);
    let max_pair = opening - 2.0 * config.clearance;
    if max_pair <= 0.0 {
        return Err(Error::invalid_config(
            at("clearance"),
            format!(
                "twice {} m leaves nothing of the hand's {opening:.4} m opening at min_proximal",
                config.clearance
            ),
        ));
    }
    let pairs = face_pairs(object, max_pair, config.max_angle).map_err(|e| match e.kind() {
        crate::ErrorKind::InvalidConfig => Error::invalid_config(at("max_angle"), e),
        _ => Error::no_candidate(
            object.name(),
            format!(
                "{e} (max_opening {max_pair:.4} m = the fingertip separation at min_proximal = \
                 {} rad less twice clearance = {} m, from {})",
                config.min_proximal, config.clearance, config.origin
            ),
        ),
    })?;
    let world = scene.bodies();
    let object_pose = scene.object_isometry();

    let mut report = GenerateReport::default();
    let mut tasks = Vec::new();
    for (p, pair) in pairs.iter().enumerate() {
        let points = grasp_points(pair, config.spacing, config.edge_margin)
            .map_err(|e| Error::invalid_config(at("spacing"), e))?;
        report.grasp_points += points.len();
        for (index, point) in points.into_iter().enumerate() {
            // On faces that are not exactly parallel a point near an edge may be too wide
            // even though the pair's mean distance fits.
            let contact = geometry.proximal_for(point.separation, 0.0, "grasp separation");
            let open = geometry.proximal_for(
                point.separation + 2.0 * config.clearance,
                config.min_proximal,
                "preshape separation",
            );
            let (Ok(contact), Ok(open)) = (contact, open) else {
                report.outside_opening += 1;
                continue;
            };
            let (frames, below) = hand_frames(
                pair,
                &point,
                config.approach_angles,
                geometry.depth(contact),
            );
            report.from_below += below;
            report.frames += frames.len();
            tasks.extend(frames.into_iter().map(|frame| Task {
                pair: p,
                faces: (pair.first, pair.second),
                point,
                index,
                frame,
                preshape: preshape(open),
            }));
        }
    }

    let home = home();
    let home_check = Clearance::new(robot, preshape(0.0), &world, config.collision_margin)?;
    if !home_check.is_free(&home) {
        return Err(Error::invalid_config(
            at("collision_margin"),
            format!(
                "the robot's home posture is within collision_margin of the table or the object at the scene's nominal pose \
                 (distance {:.4} m)",
                home_check.distance(&home)
            ),
        ));
    }
    let outcomes: Vec<std::result::Result<GeneratedGrasp, Dropped>> = tasks
        .par_iter()
        .enumerate()
        .map(|(k, t)| {
            let at = Placement {
                world: &world,
                object_pose: &object_pose,
                nominal,
                table_height: table.height(),
                home: &home,
            };
            plan(t, k as u64, robot, &at, config)
        })
        .collect::<Result<_>>()?;

    let mut candidates = Vec::new();
    for o in outcomes {
        match o {
            Ok(c) => {
                report.lifted += usize::from(c.route == Route::Lifted);
                report.planned += usize::from(c.route == Route::Planned);
                candidates.push(c);
            }
            Err(Dropped::HandCollision) => report.hand_collision += 1,
            Err(Dropped::Unreachable) => report.unreachable += 1,
            Err(Dropped::ApproachCollision) => report.approach_collision += 1,
            Err(Dropped::ReplayFailed) => report.replay_failed += 1,
            Err(Dropped::PlanFailed) => {
                report.planned += 1;
                report.plan_failed += 1;
            }
        }
    }
    if candidates.is_empty() {
        return Err(Error::no_candidate(
            object.name(),
            format!(
                "all {} hand frames on {} face pair(s) were dropped: {report:?}",
                report.frames,
                pairs.len()
            ),
        ));
    }
    let region = region_poses(&config.region_grid(nominal)?);
    for c in &mut candidates {
        c.robustness = feasible_fraction(
            &c.wrt,
            robot,
            &region,
            table.height(),
            &home,
            config.max_joint_step,
        )?;
    }
    candidates.sort_by(|a, b| {
        b.robustness
            .total_cmp(&a.robustness)
            .then_with(|| a.wrt.name.cmp(&b.wrt.name))
    });
    Ok(Generated {
        pairs,
        candidates,
        report,
    })
}

/// The nominal placement a frame is planned for.
#[derive(Clone, Copy)]
struct Placement<'a> {
    world: &'a [crate::world::WorldBody],
    object_pose: &'a Isometry3<f64>,
    nominal: Pose2,
    table_height: f64,
    home: &'a ArmConfig,
}

/// Step (4) for one frame: the checks and the plan, or why it was dropped.
fn plan(
    task: &Task,
    stream: u64,
    robot: &Robot,
    at: &Placement,
    config: &GenerateConfig,
) -> Result<std::result::Result<GeneratedGrasp, Dropped>> {
    let Placement {
        world,
        object_pose,
        nominal,
        table_height,
        home,
    } = *at;
    let nominal = &nominal;
    let check = Clearance::new(robot, task.preshape, world, config.collision_margin)?;
    let grasp = task.frame.grasp;
    let pregrasp = grasp * Translation3::new(0.0, 0.0, -config.pregrasp_distance);
    let (grasp_base, pre_base) = (object_pose * grasp, object_pose * pregrasp);
    if check.hand_distance(&pre_base) < config.collision_margin
        || check.hand_distance(&grasp_base) < config.collision_margin
    {
        return Ok(Err(Dropped::HandCollision));
    }
    let Ok(q_pre) = robot.ik(&pre_base, home) else {
        return Ok(Err(Dropped::Unreachable));
    };
    let steps = (config.pregrasp_distance / config.approach_step)
        .ceil()
        .max(1.0) as usize;
    let approach: Vec<Isometry3<f64>> = (1..=steps)
        .map(|k| pre_base.lerp_slerp(&grasp_base, k as f64 / steps as f64))
        .collect();
    let Ok(approach_q) = robot.ik_path(&approach, &q_pre, config.max_joint_step) else {
        return Ok(Err(Dropped::Unreachable));
    };
    let mut approach_path = vec![q_pre];
    approach_path.extend(&approach_q);
    if !check.path_free(&approach_path) {
        return Ok(Err(Dropped::ApproachCollision));
    }
    let (route, free_path) = if check.motion_free(home, &q_pre) {
        (Route::Direct, vec![*home, q_pre])
    } else if let Some(path) = lifted(robot, &check, home, &pre_base, &q_pre, config.lift) {
        (Route::Lifted, path)
    } else {
        match rrt_connect(
            home,
            &q_pre,
            &robot.arm_limits(),
            |a, b| check.motion_free(a, b),
            &config.rrt,
            stream,
        ) {
            Some(p) => (Route::Planned, p),
            None => return Ok(Err(Dropped::PlanFailed)),
        }
    };
    let free_path = densify(&free_path, config.max_joint_step / 2.0);
    let to_object = object_pose.inverse();
    let mut via: Vec<ViaPoint> = free_path[1..free_path.len() - 1]
        .iter()
        .map(|q| via_point(&(to_object * robot.tool_pose(q))))
        .collect();
    via.push(via_point(&pregrasp));
    via.push(via_point(&grasp));
    let name = format!(
        "info_pair{}_pt{}_az{}",
        task.pair, task.index, task.frame.azimuth
    );
    let wrt = Wrt {
        description: format!(
            "automatic information grasp: fingertips on faces {} and {} of pair {} at {:?} \
             ({:.3} m apart), approach {} of {}",
            task.faces.0,
            task.faces.1,
            task.pair,
            task.point.cell,
            task.point.separation,
            task.frame.azimuth,
            config.approach_angles
        ),
        name,
        role: Role::Information,
        preshape: task.preshape,
        via,
        close: true,
        goal: None,
    };
    // What executes is the IK of the via-points, not the plan: check that.
    let Ok(replay) = wrt.joint_path(robot, nominal, table_height, home, config.max_joint_step)
    else {
        return Ok(Err(Dropped::ReplayFailed));
    };
    let mut joint_path = vec![*home];
    joint_path.extend(replay);
    if !check.path_free(&joint_path) {
        return Ok(Err(Dropped::ReplayFailed));
    }
    Ok(Ok(GeneratedGrasp {
        wrt,
        pair: task.pair,
        point: task.point,
        azimuth: task.frame.azimuth,
        joint_path,
        route,
        robustness: 0.0,
    }))
}

/// Home -> a via-point `lift` straight above the pre-grasp -> pre-grasp, if both moves are free:
/// the cheap detour that clears the object from above before any planning.
fn lifted(
    robot: &Robot,
    check: &Clearance,
    home: &ArmConfig,
    pre_base: &Isometry3<f64>,
    q_pre: &ArmConfig,
    lift: f64,
) -> Option<Vec<ArmConfig>> {
    let above = Translation3::new(0.0, 0.0, lift) * pre_base;
    let q = robot.ik(&above, q_pre).ok()?;
    (check.motion_free(home, &q) && check.motion_free(&q, q_pre)).then(|| vec![*home, q, *q_pre])
}

/// `path` with joint configurations inserted so that no joint moves more than `step` between
/// neighbours: then the via-points' inverse kinematics, each seeded by the previous solution,
/// stays on the planned branch ([`Robot::ik_path`] refuses larger steps as branch flips).
fn densify(path: &[ArmConfig], step: f64) -> Vec<ArmConfig> {
    let mut out = vec![path[0]];
    for w in path.windows(2) {
        let delta = w[1] - w[0];
        let n = (delta.amax() / step).ceil().max(1.0) as usize;
        out.extend((1..=n).map(|k| w[0] + delta * (k as f64 / n as f64)));
    }
    out
}

/// A pose as a via-point (roll-pitch-yaw about fixed axes, as [`ViaPoint::isometry`] reads it).
fn via_point(pose: &Isometry3<f64>) -> ViaPoint {
    let (r, p, y) = pose.rotation.euler_angles();
    let t = pose.translation.vector;
    ViaPoint {
        position: [t.x, t.y, t.z],
        rpy: [r, p, y],
    }
}
