//! Collision elements and which of them can feel a contact.
//!
//! Every `<collision>` element of the URDF becomes one [`Body`]. Whether a contact on it is
//! felt is read from the element's name, so the URDF stays the one place for the geometry:
//!
//! | element name | surface |
//! |---|---|
//! | `f<n>_prox_pad` | [`SensorId::ProximalPad`] of finger n (inner face of the proximal link) |
//! | `f<n>_dist_pad` | [`SensorId::DistalPad`] of finger n (inner face of the distal link) |
//! | `f<n>_tip` | [`SensorId::Fingertip`] of finger n (the end cap, with the torque reading) |
//! | `palm_pad` | [`SensorId::Palm`] (the optional palm tactile array) |
//! | anything else | [`Surface::Unsensed`] |
//!
//! The shipped model follows the paper ("each finger has contact sensors and an individual
//! force-torque sensor at the finger tips"): the palm has no `palm_pad`, so a palm contact is
//! not felt and knocks the object. The backs and sides of the fingers, the palm housing, the
//! wrist and the arm are unsensed too.

use super::hand::Finger;
use super::tree::{Tree, pose};
use crate::error::{Error, Result};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};

/// A contact sensor of the hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum SensorId {
    /// The tactile pad on the inner face of a finger's proximal link.
    ProximalPad(Finger),
    /// The tactile pad on the inner face of a finger's distal link.
    DistalPad(Finger),
    /// The fingertip, whose strain gauge reads the torque about the distal joint.
    Fingertip(Finger),
    /// The palm tactile array (only if the model has a `palm_pad` element).
    Palm,
}

impl SensorId {
    /// The sensor named by a collision element, or `None` for an unsensed element.
    pub fn from_element_name(name: &str) -> Option<SensorId> {
        if name == "palm_pad" {
            return Some(SensorId::Palm);
        }
        let rest = name.strip_prefix('f')?;
        let (digit, part) = rest.split_at_checked(1)?;
        let finger = match digit {
            "1" => Finger::F1,
            "2" => Finger::F2,
            "3" => Finger::F3,
            _ => return None,
        };
        match part {
            "_prox_pad" => Some(SensorId::ProximalPad(finger)),
            "_dist_pad" => Some(SensorId::DistalPad(finger)),
            "_tip" => Some(SensorId::Fingertip(finger)),
            _ => None,
        }
    }

    /// Whether this sensor also reads a force/torque (only the fingertips do).
    pub fn has_torque_reading(&self) -> bool {
        matches!(self, SensorId::Fingertip(_))
    }
}

/// Whether a contact on a body is felt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Surface {
    /// A contact here stops the motion and is reported by this sensor.
    Sensed(SensorId),
    /// A contact here cannot be felt: the motion goes on and the object is knocked (failure).
    Unsensed,
}

/// One collision element of the robot.
#[derive(Clone)]
pub struct Body {
    /// Index of the link it is attached to (in [`super::Robot::tree`]).
    pub link: usize,
    /// The link's URDF name.
    pub link_name: String,
    /// The element's URDF name (`<link name>#<k>` if the URDF gave none).
    pub name: String,
    /// The shape's pose in the link frame (parry's cylinder axis y already turned onto the
    /// URDF's z).
    pub local: Isometry3<f64>,
    /// The shape, in its own frame.
    pub shape: SharedShape,
    /// Whether a contact on it is felt, and by which sensor.
    pub surface: Surface,
}

impl std::fmt::Debug for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Body")
            .field("link", &self.link_name)
            .field("name", &self.name)
            .field("local", &self.local)
            .field("shape", &self.shape.shape_type())
            .field("surface", &self.surface)
            .finish()
    }
}

/// Reads every collision element of `urdf`; `origin` names the source in errors.
pub(crate) fn bodies_from_urdf(
    urdf: &urdf_rs::Robot,
    tree: &Tree,
    origin: &str,
) -> Result<Vec<Body>> {
    let mut bodies: Vec<Body> = Vec::new();
    for (link, l) in urdf.links.iter().enumerate() {
        for (k, c) in l.collision.iter().enumerate() {
            let name = c.name.clone().unwrap_or_else(|| format!("{}#{k}", l.name));
            let bad = |reason: String| {
                Error::invalid_model(
                    origin,
                    format!("link `{}`, collision `{name}`: {reason}", l.name),
                )
            };
            if bodies.iter().any(|b| b.name == name) {
                return Err(bad("the element name is used twice".into()));
            }
            let placement = pose(&c.origin).ok_or_else(|| bad("origin is not finite".into()))?;
            let (shape, along_y) = shape(&c.geometry).map_err(bad)?;
            // parry's cylinders and capsules run along y, URDF's along z.
            let local = if along_y {
                placement
                    * UnitQuaternion::from_axis_angle(
                        &Vector3::x_axis(),
                        std::f64::consts::FRAC_PI_2,
                    )
            } else {
                placement
            };
            let surface = match SensorId::from_element_name(&name) {
                Some(s) => Surface::Sensed(s),
                None => Surface::Unsensed,
            };
            debug_assert_eq!(tree.links[link].name, l.name);
            bodies.push(Body {
                link,
                link_name: l.name.clone(),
                name,
                local,
                shape,
                surface,
            });
        }
    }
    Ok(bodies)
}

fn shape(g: &urdf_rs::Geometry) -> std::result::Result<(SharedShape, bool), String> {
    let positive = |what: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(format!("{what} {v} is not a positive length"))
        }
    };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            let [x, y, z] = size.0;
            let (x, y, z) = (
                positive("box size x", x)?,
                positive("box size y", y)?,
                positive("box size z", z)?,
            );
            (SharedShape::cuboid(x / 2.0, y / 2.0, z / 2.0), false)
        }
        urdf_rs::Geometry::Cylinder { radius, length } => (
            SharedShape::cylinder(
                positive("cylinder length", *length)? / 2.0,
                positive("cylinder radius", *radius)?,
            ),
            true,
        ),
        urdf_rs::Geometry::Capsule { radius, length } => (
            SharedShape::capsule_y(
                positive("capsule length", *length)? / 2.0,
                positive("capsule radius", *radius)?,
            ),
            true,
        ),
        urdf_rs::Geometry::Sphere { radius } => (
            SharedShape::ball(positive("sphere radius", *radius)?),
            false,
        ),
        urdf_rs::Geometry::Mesh { filename, .. } => {
            return Err(format!(
                "mesh `{filename}`: only primitive shapes (box, cylinder, capsule, sphere) are supported"
            ));
        }
    })
}
