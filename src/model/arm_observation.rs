//! What the arm observes: `<phi, c>` of the paper, expressed where it is invariant to the
//! relative transform: the tool position where the motion stopped, in the frame of the estimate
//! the trajectory was placed at (the forward kinematics of the reported joint angles), the hand's
//! final proximal angles (after closing, or the preshape), and which sensors touched (on the stop
//! and after closing). Values are quantised ([`ObservationSpec`]) so that states that stop at the
//! same place share a nominal observation.

use crate::belief::Observation;
use crate::robot::{ArmConfig, Finger, Robot, SensorId};
use crate::sim::{Execution, MotionEnd};
use crate::world::Pose2;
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
        MotionEnd::Contact(readings) => readings.as_slice(),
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
/// The true world of the library ([`ArmTrueWorld`](super::ArmTrueWorld)) and a node reading a real arm's report both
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
