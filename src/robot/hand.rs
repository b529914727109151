//! The Barrett Hand BH8-280: three fingers, the spread of F1 and F2, proximal and coupled distal
//! links, and closing until contact.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// One of the three fingers.
///
/// F1 and F2 turn about the palm normal by the spread angle (in opposite senses); F3 is fixed
/// and opposes F1 and F2 at spread zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Finger {
    /// Finger 1, spread about the palm normal.
    F1,
    /// Finger 2, spread about the palm normal, mirroring F1.
    F2,
    /// Finger 3, fixed to the palm.
    F3,
}

impl Finger {
    /// The three fingers in order.
    pub const ALL: [Finger; 3] = [Finger::F1, Finger::F2, Finger::F3];

    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// 1, 2 or 3, as in the driver's joint names (`bhand/finger_1/...`).
    pub fn number(self) -> usize {
        self.index() + 1
    }
}

/// The hand's commanded degrees of freedom: the spread and one proximal angle per finger.
///
/// Each distal angle is derived from its proximal angle by the hand's coupling
/// ([`Hand::distal_angle`]); the hand has no independent distal motor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandConfig {
    /// Spread of F1 and F2 about the palm normal, radians (0 to pi).
    pub spread: f64,
    /// Proximal (flexion) angle of F1, F2, F3, radians: 0 flat open, pi/2 along the approach
    /// axis, 140 degrees folded over the palm.
    pub proximal: [f64; 3],
}

impl HandConfig {
    /// Fingers fully open (flat, radial in the palm plane), F1 and F2 side by side opposite F3.
    pub const OPEN: HandConfig = HandConfig {
        spread: 0.0,
        proximal: [0.0; 3],
    };

    /// Checks that every angle is finite.
    ///
    /// # Errors
    /// `InvalidConfig` naming the first non-finite field.
    pub fn validate(&self) -> Result<()> {
        if !self.spread.is_finite() {
            return Err(Error::invalid_config(
                "hand.spread",
                format!("{} is not finite", self.spread),
            ));
        }
        for f in Finger::ALL {
            let v = self.proximal[f.index()];
            if !v.is_finite() {
                return Err(Error::invalid_config(
                    format!("hand.proximal[{}]", f.index()),
                    format!("{v} is not finite"),
                ));
            }
        }
        Ok(())
    }
}

/// Why a finger stopped closing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FingerStop {
    /// Stopped by contact at this proximal angle (radians).
    Contact(f64),
    /// Reached its upper proximal limit without contact.
    Limit,
}

/// The outcome of [`Hand::close`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Closing {
    /// The hand configuration after closing.
    pub config: HandConfig,
    /// Why each finger (F1, F2, F3) stopped.
    pub stops: [FingerStop; 3],
}

/// The hand's joints and their coupling, resolved from the URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    pub(crate) spread_joint: usize,
    pub(crate) proximal_joints: [usize; 3],
    pub(crate) distal_joints: [usize; 3],
    pub(crate) proximal_links: [usize; 3],
    pub(crate) distal_links: [usize; 3],
    pub(crate) spread_limits: (f64, f64),
    pub(crate) proximal_limits: [(f64, f64); 3],
    /// `(multiplier, offset)` of each distal joint's mimic of its proximal joint.
    pub(crate) coupling: [(f64, f64); 3],
}

impl Hand {
    /// The distal angle of `finger` when its proximal angle is `proximal`: the URDF mimic
    /// coupling `multiplier * proximal + offset` (about a third of it plus about 42 degrees).
    pub fn distal_angle(&self, finger: Finger, proximal: f64) -> f64 {
        let (m, o) = self.coupling[finger.index()];
        m * proximal + o
    }

    /// The `(multiplier, offset)` coupling of `finger`'s distal joint to its proximal joint.
    pub fn coupling(&self, finger: Finger) -> (f64, f64) {
        self.coupling[finger.index()]
    }

    /// The `(lower, upper)` limits of the spread, radians.
    pub fn spread_limits(&self) -> (f64, f64) {
        self.spread_limits
    }

    /// The `(lower, upper)` limits of `finger`'s proximal angle, radians.
    pub fn proximal_limits(&self, finger: Finger) -> (f64, f64) {
        self.proximal_limits[finger.index()]
    }

    /// Index (in [`super::Robot::tree`]) of `finger`'s proximal link (the `med_link`).
    pub fn proximal_link(&self, finger: Finger) -> usize {
        self.proximal_links[finger.index()]
    }

    /// Index (in [`super::Robot::tree`]) of `finger`'s distal link.
    pub fn distal_link(&self, finger: Finger) -> usize {
        self.distal_links[finger.index()]
    }

    /// Closes every finger from `start` until it is stopped by contact or reaches its limit.
    ///
    /// The spread does not move. The fingers close independently (the BH8 has one motor per
    /// finger), so each one is asked about separately.
    ///
    /// # Arguments
    /// * `start`: the configuration closing starts from.
    /// * `first_contact(finger, from, to)`: the smallest proximal angle in `[from, to]` at which
    ///   `finger` touches something while sweeping closed (the simulator answers this with
    ///   [`super::Robot::finger_link_poses`] and shape casts), or `None` when the sweep is free.
    ///
    /// # Errors
    /// `InvalidConfig` if `start` is not finite or the oracle answers an angle outside
    /// `[from, to]` or not finite.
    pub fn close(
        &self,
        start: &HandConfig,
        mut first_contact: impl FnMut(Finger, f64, f64) -> Option<f64>,
    ) -> Result<Closing> {
        start.validate()?;
        let mut config = *start;
        let mut stops = [FingerStop::Limit; 3];
        for f in Finger::ALL {
            let (lower, upper) = self.proximal_limits[f.index()];
            let from = start.proximal[f.index()].clamp(lower, upper);
            match first_contact(f, from, upper) {
                Some(a) if a.is_finite() && (from..=upper).contains(&a) => {
                    config.proximal[f.index()] = a;
                    stops[f.index()] = FingerStop::Contact(a);
                }
                Some(a) => {
                    return Err(Error::invalid_config(
                        format!("first contact of {f:?}"),
                        format!("{a} is not in the swept interval [{from}, {upper}]"),
                    ));
                }
                None => config.proximal[f.index()] = upper,
            }
        }
        Ok(Closing { config, stops })
    }
}
