//! World-relative trajectories (Section 3.2): hand paths defined in the object's frame.
//!
//! A [`Wrt`] is a named sequence of tool poses in the object's frame, with the hand's preshape
//! and whether the fingers close at the end. `tau(e)` places it in the robot frame for an
//! estimated object pose `e` ([`Wrt::place`]); inverse kinematics with redundancy resolution turns
//! the placed poses into joint via-points ([`Wrt::joint_path`]). Every execution starts from the
//! fixed home pose in the robot frame.
//!
//! WRT libraries are TOML files in `config/wrts/`, one per object: see [`Library`]. Units are
//! REP 103, metres and radians; values that only make sense in millimetres or degrees are refused
//! with an error that says so.

use crate::policy::Role;
use crate::robot::{ArmConfig, HandConfig, Robot};
use crate::world::Pose2;
use crate::{Error, Result};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::path::Path;

/// Positions further than this from the object's origin are refused: the WAM reaches about a
/// metre, so a larger number is almost surely millimetres.
pub const MAX_OFFSET: f64 = 2.0;

/// A tool pose in the object's frame: position in metres and roll-pitch-yaw in radians (fixed
/// axes x, y, z, as in URDF).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViaPoint {
    /// Tool position in the object's frame, metres.
    pub position: [f64; 3],
    /// Tool orientation in the object's frame, roll-pitch-yaw radians.
    pub rpy: [f64; 3],
}

impl ViaPoint {
    /// The pose as a rigid transform.
    pub fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.position;
        let [r, p, yw] = self.rpy;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, p, yw),
        )
    }
}

/// The goal predicate of a goal WRT, evaluated on the result of an execution: the grasp
/// satisfies the task when the tool ends within the tolerances of the intended grasp relative to
/// the true object, every listed sensor touches, and nothing failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Largest distance of the final tool position from the intended one, metres.
    pub position_tolerance: f64,
    /// Largest angle between the final and the intended tool orientation, radians.
    pub angle_tolerance: f64,
    /// Collision elements (URDF names, e.g. `f1_dist_pad`) that must be in contact after closing.
    #[serde(default)]
    pub contacts: Vec<String>,
}

/// A world-relative trajectory, as written in a WRT library.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wrt {
    /// Name, unique in its library.
    pub name: String,
    /// Goal (ends in the intended grasp) or information (meant to localise).
    pub role: Role,
    /// What the trajectory does, for people.
    #[serde(default)]
    pub description: String,
    /// Hand configuration during the approach.
    pub preshape: HandConfig,
    /// Tool poses in the object's frame, visited in order after the home pose.
    pub via: Vec<ViaPoint>,
    /// Whether the fingers close after the last via-point.
    pub close: bool,
    /// The goal predicate; required for goal WRTs, refused for information ones.
    #[serde(default)]
    pub goal: Option<GoalSpec>,
}

/// The WRTs of one object, as read from `config/wrts/<object>.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Library {
    /// The object the trajectories are defined on (a name `world::Object::load` knows).
    pub object: String,
    /// The trajectories.
    #[serde(rename = "wrt")]
    pub wrts: Vec<Wrt>,
}

impl Library {
    /// Reads and validates a library file.
    ///
    /// # Errors
    /// [`ErrorKind::Io`](crate::ErrorKind::Io) or [`ErrorKind::Parse`](crate::ErrorKind::Parse)
    /// (unknown fields included) naming the file; [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig)
    /// naming the file, the trajectory and the field for bad values (see [`Library::validate`]).
    pub fn load(path: &Path) -> Result<Library> {
        let source = crate::shipped::locate(path);
        Library::parse(&source.read()?, &source.origin())
    }

    /// Parses and validates library text; `origin` names it in errors.
    ///
    /// # Errors
    /// As [`Library::load`].
    pub fn parse(text: &str, origin: &str) -> Result<Library> {
        let lib: Library = crate::config::parse_toml(text, origin)?;
        lib.validate(origin)?;
        Ok(lib)
    }

    /// Checks every trajectory: a unique non-empty name, at least one via-point, finite values
    /// in REP 103 units (positions within [`MAX_OFFSET`] metres, angles within one turn), a
    /// valid preshape, and a goal predicate exactly on goal WRTs.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming `origin`, the
    /// trajectory and the field.
    pub fn validate(&self, origin: &str) -> Result<()> {
        if self.wrts.is_empty() {
            return Err(Error::invalid_config(
                format!("{origin}: wrt"),
                "the library has no trajectory",
            ));
        }
        for (i, w) in self.wrts.iter().enumerate() {
            let at = |field: &str| format!("{origin}: wrt {:?}: {field}", w.name);
            if w.name.trim().is_empty() {
                return Err(Error::invalid_config(
                    format!("{origin}: wrt[{i}].name"),
                    "must not be empty",
                ));
            }
            if self.wrts[..i].iter().any(|o| o.name == w.name) {
                return Err(Error::invalid_config(at("name"), "is used twice"));
            }
            if w.via.is_empty() {
                return Err(Error::invalid_config(
                    at("via"),
                    "needs at least one via-point",
                ));
            }
            for (k, v) in w.via.iter().enumerate() {
                check_position(&at(&format!("via[{k}].position")), &v.position)?;
                check_angles(&at(&format!("via[{k}].rpy")), &v.rpy)?;
            }
            check_angles(&at("preshape.spread"), &[w.preshape.spread])?;
            check_angles(&at("preshape.proximal"), &w.preshape.proximal)?;
            w.preshape
                .validate()
                .map_err(|e| Error::invalid_config(at("preshape"), e))?;
            match (&w.role, &w.goal) {
                (Role::Goal, None) => {
                    return Err(Error::invalid_config(
                        at("goal"),
                        "a goal WRT needs a goal predicate",
                    ));
                }
                (Role::Information, Some(_)) => {
                    return Err(Error::invalid_config(
                        at("goal"),
                        "an information WRT has no goal predicate (make its role \"goal\")",
                    ));
                }
                (_, Some(g)) => {
                    for (field, v) in [
                        ("goal.position_tolerance", g.position_tolerance),
                        ("goal.angle_tolerance", g.angle_tolerance),
                    ] {
                        if !(v.is_finite() && v > 0.0) {
                            return Err(Error::invalid_config(
                                at(field),
                                format!("must be positive and finite, got {v}"),
                            ));
                        }
                    }
                    check_position(&at("goal.position_tolerance"), &[g.position_tolerance])?;
                    check_angles(&at("goal.angle_tolerance"), &[g.angle_tolerance])?;
                }
                (Role::Information, None) => {}
            }
        }
        Ok(())
    }

    /// The trajectory called `name`.
    pub fn get(&self, name: &str) -> Option<&Wrt> {
        self.wrts.iter().find(|w| w.name == name)
    }

    /// The goal trajectories, in file order.
    pub fn goals(&self) -> impl Iterator<Item = &Wrt> {
        self.wrts.iter().filter(|w| w.role == Role::Goal)
    }
}

fn check_position(field: &str, v: &[f64]) -> Result<()> {
    for x in v {
        if !x.is_finite() {
            return Err(Error::invalid_config(
                field,
                format!("must be finite, got {x}"),
            ));
        }
        if x.abs() > MAX_OFFSET {
            return Err(Error::invalid_config(
                field,
                format!(
                    "{x} is more than {MAX_OFFSET} m from the object: positions are metres \
                     (REP 103); was this given in millimetres?"
                ),
            ));
        }
    }
    Ok(())
}

fn check_angles(field: &str, v: &[f64]) -> Result<()> {
    for a in v {
        if !a.is_finite() {
            return Err(Error::invalid_config(
                field,
                format!("must be finite, got {a}"),
            ));
        }
        if a.abs() > TAU {
            return Err(Error::invalid_config(
                field,
                format!(
                    "{a} is more than a full turn: angles are radians (REP 103); was this given in degrees?"
                ),
            ));
        }
    }
    Ok(())
}

impl Wrt {
    /// The goal predicate `G` of a goal WRT on the result of a completed, closed execution:
    /// `relative` is the final tool pose in the true object's frame, `touching` says whether a
    /// collision element (a URDF name) is in contact after closing. The grasp holds when the tool
    /// lies within the tolerances of the last via-point and every listed element touches. An
    /// information WRT (no predicate) never satisfies it.
    pub fn goal_holds(&self, relative: &Isometry3<f64>, touching: impl Fn(&str) -> bool) -> bool {
        let (Some(goal), Some(last)) = (&self.goal, self.via.last()) else {
            return false;
        };
        let intended = last.isometry();
        let position = (relative.translation.vector - intended.translation.vector).norm();
        let angle = relative.rotation.angle_to(&intended.rotation);
        position <= goal.position_tolerance
            && angle <= goal.angle_tolerance
            && goal.contacts.iter().all(|c| touching(c))
    }

    /// `tau(e)`: the tool poses in the robot frame for the object estimated at `e`, resting on a
    /// table whose top is at `table_height`.
    pub fn place(&self, e: &Pose2, table_height: f64) -> Vec<Isometry3<f64>> {
        let object = e.to_isometry(table_height);
        self.via.iter().map(|v| object * v.isometry()).collect()
    }

    /// The joint via-points of `tau(e)`, each IK solve seeded by the previous one, starting from
    /// `home`.
    ///
    /// # Errors
    /// [`ErrorKind::Unreachable`](crate::ErrorKind::Unreachable) naming the via-point when a pose
    /// has no solution within tolerance or would need a branch flip larger than `max_joint_step`.
    pub fn joint_path(
        &self,
        robot: &Robot,
        e: &Pose2,
        table_height: f64,
        home: &ArmConfig,
        max_joint_step: f64,
    ) -> Result<Vec<ArmConfig>> {
        robot.ik_path(&self.place(e, table_height), home, max_joint_step)
    }
}
