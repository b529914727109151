//! What the hand's sensors report about a contact, and the force model behind it.

use crate::robot::SensorId;
use nalgebra::{Point3, Unit, Vector3};
use serde::{Deserialize, Serialize};

/// One sensor's reading of one contact.
///
/// # Force model
/// The simulator is geometric: bodies are rigid and a motion stops at the first touch. The
/// force a sensor reports is therefore the force at which the controller stops: the guard's
/// threshold ([`super::SimConfig::guard_force`]) for a guarded move, the finger's stall force
/// ([`super::SimConfig::closing_force`]) for closing. It acts on the hand along `-normal`
/// (the touched body pushes back). A fingertip also reports the torque this force exerts
/// about its distal joint axis (`torque`, signed about the axis' +y, the flexion direction):
/// force times lever arm, as the BH8's strain gauge would.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorReading {
    /// The sensor that felt the contact.
    pub sensor: SensorId,
    /// The URDF collision element that touched (`f1_tip`, `f2_prox_pad`, ...).
    pub element: String,
    /// The obstacle touched (`table`, the object's name).
    pub touched: String,
    /// Contact point on the hand, in the tool frame, metres.
    pub point: Point3<f64>,
    /// Contact normal in the tool frame, pointing from the hand into the touched body.
    pub normal: Unit<Vector3<f64>>,
    /// Magnitude of the contact force, newtons.
    pub force: f64,
    /// Fingertip torque about the distal joint axis, newton-metres (fingertips only).
    pub torque: Option<f64>,
}
