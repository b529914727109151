//! Seeded sensor noise on what an execution reports, never on what happened.

use super::execute::{Execution, MotionEnd};
use crate::error::{Error, Result};
use nalgebra::{Unit, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Zero-mean Gaussian noise on reported joint angles and sensor readings.
///
/// Applying it ([`SensorNoise::apply`]) changes only the values an [`Execution`] reports: the
/// outcome kind, which sensors fired, the segment and the travelled length stay as simulated,
/// so the geometric outcome is the same with and without noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorNoise {
    /// Standard deviation on every reported arm and hand joint angle, radians.
    pub joint_sigma: f64,
    /// Standard deviation on reported forces (and torques, scaled by their lever arm), newtons.
    pub force_sigma: f64,
    /// Standard deviation on each coordinate of reported contact points, metres.
    pub point_sigma: f64,
    /// Standard deviation of the angle by which reported contact normals are tilted, radians.
    pub normal_sigma: f64,
    /// Seed of the ChaCha8 stream ([`SensorNoise::rng`]).
    pub seed: u64,
}

impl SensorNoise {
    /// No noise at all.
    pub const NONE: SensorNoise = SensorNoise {
        joint_sigma: 0.0,
        force_sigma: 0.0,
        point_sigma: 0.0,
        normal_sigma: 0.0,
        seed: 0,
    };

    /// Checks that every sigma is finite and not negative.
    ///
    /// # Errors
    /// `InvalidConfig` naming the field.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("joint_sigma", self.joint_sigma),
            ("force_sigma", self.force_sigma),
            ("point_sigma", self.point_sigma),
            ("normal_sigma", self.normal_sigma),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid_config(
                    format!("sensor_noise.{field}"),
                    format!("{v} is not a finite, non-negative standard deviation"),
                ));
            }
        }
        Ok(())
    }

    /// The seeded random stream: the same seed gives the same noise on every machine.
    pub fn rng(&self) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(self.seed)
    }

    /// `execution` with noisy reported values, drawing from `rng`.
    ///
    /// Forces are clamped at zero (a contact sensor does not read a pull).
    ///
    /// # Errors
    /// As [`SensorNoise::validate`].
    pub fn apply<R: rand::Rng + ?Sized>(
        &self,
        execution: &Execution,
        rng: &mut R,
    ) -> Result<Execution> {
        self.validate()?;
        // a zero sigma draws nothing, so the noise-free case is exactly the identity.
        let mut gauss = |sigma: f64| -> f64 {
            if sigma == 0.0 {
                return 0.0;
            }
            let z: f64 = StandardNormal.sample(rng);
            sigma * z
        };
        let mut out = execution.clone();
        for q in out.joints.iter_mut() {
            *q += gauss(self.joint_sigma);
        }
        out.hand.spread += gauss(self.joint_sigma);
        for p in out.hand.proximal.iter_mut() {
            *p += gauss(self.joint_sigma);
        }
        let readings = match &mut out.outcome {
            MotionEnd::Contact(r) => Some(r),
            _ => None,
        }
        .into_iter()
        .flat_map(|r| r.iter_mut())
        .chain(out.closing.iter_mut().flat_map(|c| c.readings.iter_mut()));
        for r in readings {
            let f = r.force;
            r.force = (f + gauss(self.force_sigma)).max(0.0);
            if let Some(t) = r.torque.as_mut() {
                // the same relative error as the force it comes from.
                let scale = if f > 0.0 { r.force / f } else { 1.0 };
                *t *= scale;
            }
            for c in r.point.coords.iter_mut() {
                *c += gauss(self.point_sigma);
            }
            if self.normal_sigma == 0.0 {
                continue;
            }
            let tilt = Vector3::new(
                gauss(self.normal_sigma),
                gauss(self.normal_sigma),
                gauss(self.normal_sigma),
            );
            let tilted = r.normal.into_inner() + tilt - r.normal.into_inner() * r.normal.dot(&tilt);
            r.normal = Unit::try_new(tilted, 1e-12).unwrap_or(r.normal);
        }
        Ok(out)
    }
}
