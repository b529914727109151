//! Planar object poses, SE(2), and their lift to SE(3).
//!
//! A world state `w` of the method is the pose (x, y, theta) of one object resting on a table of
//! known height, in the robot's base frame: metres and radians (REP 103), theta about +z.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// A pose on the table plane: position (x, y) in metres and heading `theta` in radians.
///
/// `theta` is kept in (-pi, pi] by every operation that produces a pose, deserialisation
/// included (`{ x, y, theta }`, no other fields).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "PoseFields")]
pub struct Pose2 {
    /// Position along the robot base's x axis, metres.
    pub x: f64,
    /// Position along the robot base's y axis, metres.
    pub y: f64,
    /// Heading about the base's z axis, radians.
    pub theta: f64,
}

impl Pose2 {
    /// The identity pose.
    pub const IDENTITY: Pose2 = Pose2 {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };

    /// A pose with its heading wrapped into (-pi, pi].
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose2 {
            x,
            y,
            theta: wrap_angle(theta),
        }
    }

    /// The composition `self * other`: `other` expressed in `self`'s frame, mapped to the parent.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            self.theta + other.theta,
        )
    }

    /// The inverse transform, so that `p.compose(&p.inverse())` is the identity.
    pub fn inverse(&self) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            -(c * self.x + s * self.y),
            s * self.x - c * self.y,
            -self.theta,
        )
    }

    /// The relative transform `e^-1 * w` of a true pose `w` seen from an estimate `e` (`self`).
    ///
    /// The outcome of running a world-relative trajectory placed at `e` in world `w` depends on
    /// this alone, as long as the arm stays feasible and nothing else is near.
    pub fn relative(&self, w: &Pose2) -> Pose2 {
        self.inverse().compose(w)
    }

    /// The pose as a rigid transform of SE(3), the object's frame resting at height `z`.
    pub fn to_isometry(&self, z: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x, self.y, z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.theta),
        )
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }
}

/// A pose as written in files, before its heading is wrapped.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseFields {
    x: f64,
    y: f64,
    theta: f64,
}

impl From<PoseFields> for Pose2 {
    fn from(p: PoseFields) -> Pose2 {
        Pose2::new(p.x, p.y, p.theta)
    }
}

/// An angle wrapped into (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    fn close(a: &Pose2, b: &Pose2) -> bool {
        (a.x - b.x).abs() < 1e-12
            && (a.y - b.y).abs() < 1e-12
            && wrap_angle(a.theta - b.theta).abs() < 1e-12
    }

    #[test]
    fn compose_with_inverse_is_identity() {
        let p = Pose2::new(0.3, -0.2, 2.5);
        assert!(close(&p.compose(&p.inverse()), &Pose2::IDENTITY));
        assert!(close(&p.inverse().compose(&p), &Pose2::IDENTITY));
    }

    #[test]
    fn relative_recovers_true_pose() {
        let e = Pose2::new(0.5, 0.1, 0.4);
        let w = Pose2::new(0.52, 0.08, 0.5);
        assert!(close(&e.compose(&e.relative(&w)), &w));
    }

    #[test]
    fn compose_matches_se3_product() {
        let a = Pose2::new(0.3, -0.2, 2.5);
        let b = Pose2::new(-0.1, 0.7, -1.9);
        let lifted = a.to_isometry(0.0) * b.to_isometry(0.0);
        let direct = a.compose(&b).to_isometry(0.0);
        let p = Point3::new(0.1, 0.2, 0.3);
        assert!((lifted * p - direct * p).norm() < 1e-12);
    }

    #[test]
    fn deserialised_heading_is_wrapped() {
        let p: Pose2 = toml::from_str("x = 0.5\ny = -0.1\ntheta = 7.0").unwrap();
        assert!(close(&p, &Pose2::new(0.5, -0.1, 7.0 - TAU)));
        assert!(toml::from_str::<Pose2>("x = 0.5\ny = 0.0\ntheta = 0.0\nz = 1.0").is_err());
    }

    #[test]
    fn wrap_angle_range() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    }
}
