//! Step (3) of Section 3.7: where the fingertips are for a closing angle, and the hand frames
//! that put them on a pair's grasp points from evenly spaced approach directions.

use super::pairs::{FacePair, GraspPoint};
use crate::robot::{Finger, HandConfig, Robot, SensorId, Surface};
use crate::{Error, Result};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use std::f64::consts::TAU;

/// Samples of the proximal range used to find where the fingertips stop closing in.
const RANGE_SAMPLES: usize = 400;

/// Approaches whose direction rises more than this (a unit vector's z) come from below the table.
const LEVEL_TOLERANCE: f64 = 1e-9;

/// The fingertips of a hand with every finger at one proximal angle and the spread at zero (F1
/// and F2 side by side, opposite F3), read from the robot model.
///
/// The fingertip point is the far end of each distal pad's inner face: where a fingertip grasp
/// touches.
#[derive(Debug, Clone)]
pub struct HandGeometry {
    robot: Robot,
    tips: [Point3<f64>; 3],
    lower: f64,
    closed: f64,
}

impl HandGeometry {
    /// Reads the fingertip points from the distal pads of `robot`.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidModel`](crate::ErrorKind::InvalidModel) if a finger has no distal pad
    /// (`f<n>_dist_pad`) or the pad is not a box.
    pub fn new(robot: &Robot) -> Result<HandGeometry> {
        let mut tips = [Point3::origin(); 3];
        for f in Finger::ALL {
            let body = robot
                .bodies()
                .iter()
                .find(|b| b.surface == Surface::Sensed(SensorId::DistalPad(f)))
                .ok_or_else(|| {
                    Error::invalid_model(
                        robot.name(),
                        format!(
                            "finger {} has no distal pad f{}_dist_pad",
                            f.number(),
                            f.number()
                        ),
                    )
                })?;
            let half = body
                .shape
                .as_cuboid()
                .map(|c| c.half_extents)
                .ok_or_else(|| {
                    Error::invalid_model(
                        robot.name(),
                        format!(
                            "collision `{}` must be a box to find the fingertip",
                            body.name
                        ),
                    )
                })?;
            tips[f.index()] = body.local * Point3::new(half.x, 0.0, half.z);
        }
        let (lower, upper) = robot.hand().proximal_limits(Finger::F3);
        let mut geometry = HandGeometry {
            robot: robot.clone(),
            tips,
            lower,
            closed: upper,
        };
        // Past the angle of smallest separation the tips cross or swing back out.
        let mut best = (f64::INFINITY, upper);
        for k in 0..=RANGE_SAMPLES {
            let p = lower + (upper - lower) * k as f64 / RANGE_SAMPLES as f64;
            let s = geometry.separation(p);
            if s < best.0 {
                best = (s, p);
            }
            if s <= 0.0 {
                break;
            }
        }
        geometry.closed = best.1;
        Ok(geometry)
    }

    /// A fingertip point in the tool frame at proximal angle `proximal`, spread zero.
    pub fn tip(&self, finger: Finger, proximal: f64) -> Point3<f64> {
        self.robot.finger_link_poses(finger, 0.0, proximal).distal * self.tips[finger.index()]
    }

    /// Distance along the tool x axis between F3's fingertip and F1's (F2's mirrors it).
    pub fn separation(&self, proximal: f64) -> f64 {
        self.tip(Finger::F1, proximal).x - self.tip(Finger::F3, proximal).x
    }

    /// Height of the fingertips above the palm surface (tool z), mean of F1 and F3.
    pub fn depth(&self, proximal: f64) -> f64 {
        (self.tip(Finger::F1, proximal).z + self.tip(Finger::F3, proximal).z) / 2.0
    }

    /// The hand's opening when the fingers may open no further than `min_proximal`: the
    /// fingertip separation there.
    pub fn opening(&self, min_proximal: f64) -> f64 {
        self.separation(min_proximal.clamp(self.lower, self.closed))
    }

    /// The proximal angle at which the fingertips are `separation` apart, searched between
    /// `min_proximal` and the angle where they come closest.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming `field` when the
    /// separation is outside what the hand spans over that range.
    pub fn proximal_for(&self, separation: f64, min_proximal: f64, field: &str) -> Result<f64> {
        let (mut lo, mut hi) = (min_proximal.clamp(self.lower, self.closed), self.closed);
        let (wide, narrow) = (self.separation(lo), self.separation(hi));
        if !(separation.is_finite() && separation <= wide && separation >= narrow) {
            return Err(Error::invalid_config(
                field,
                format!(
                    "the fingertips span {narrow:.4} to {wide:.4} m with proximal angles \
                     from {lo:.3} rad, not {separation} m"
                ),
            ));
        }
        // Separation falls monotonically on [lo, hi]: the tips close in until they meet.
        for _ in 0..60 {
            let mid = (lo + hi) / 2.0;
            if self.separation(mid) > separation {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok((lo + hi) / 2.0)
    }
}

/// A target hand frame: the tool pose, in the object frame, that puts the fingertips on a grasp
/// point from one approach direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandFrame {
    /// Which of the evenly spaced approach angles about the pair's axis, 0 = most downward.
    pub azimuth: usize,
    /// The approach direction (tool z), in the object frame.
    pub approach: Unit<Vector3<f64>>,
    /// The tool pose in the object frame: x along the pair's axis (F3 on the first face), z the
    /// approach, the fingertips on the grasp point when the fingers have closed to it.
    pub grasp: Isometry3<f64>,
}

/// Step (3): the hand frames for `point` on `pair` at `count` evenly spaced approach angles about
/// the pair's axis, those coming from below the table dropped (an approach may be horizontal).
///
/// # Arguments
/// * `depth`: how far in front of the palm (tool z) the fingertips are when they touch the faces
///   ([`HandGeometry::depth`] at the contact angle).
///
/// # Returns
/// The surviving frames, by azimuth, and how many were dropped as coming from below.
pub fn hand_frames(
    pair: &FacePair,
    point: &GraspPoint,
    count: usize,
    depth: f64,
) -> (Vec<HandFrame>, usize) {
    let x = pair.axis.into_inner();
    // The pair frame's x is the direction across the faces closest to up.
    let down = -(pair.frame.rotation * Vector3::x());
    let side = x.cross(&down);
    let mut frames = Vec::with_capacity(count);
    let mut below = 0;
    for k in 0..count {
        let a = TAU * k as f64 / count as f64;
        let z = Unit::new_normalize(down * a.cos() + side * a.sin());
        if z.z > LEVEL_TOLERANCE {
            below += 1;
            continue;
        }
        let y = z.cross(&x);
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_basis_unchecked(&[
            x,
            y,
            z.into_inner(),
        ]));
        let position = point.centre - z.into_inner() * depth;
        frames.push(HandFrame {
            azimuth: k,
            approach: z,
            grasp: Isometry3::from_parts(Translation3::from(position.coords), rotation),
        });
    }
    (frames, below)
}

/// The preshape for a grasp: spread zero, every finger at `proximal`.
pub fn preshape(proximal: f64) -> HandConfig {
    HandConfig {
        spread: 0.0,
        proximal: [proximal; 3],
    }
}
