//! The simulated arm as the true world of a trial: the object at its hidden pose, seeded noise on
//! what the arm reports.

use super::ArmModels;
use super::arm_observation::{ObservationSpec, Stop, observation_from_stop};
use super::arm_outcome::outcome;
use crate::Result;
use crate::policy::{Executed, TrueWorld};
use crate::sim::{Environment, SensorNoise, Trajectory};
use crate::world::{Pose2, Scene};

/// The simulated arm as the true world of a trial: the object at its hidden pose, seeded noise on
/// what the arm reports.
pub struct ArmTrueWorld<'a> {
    models: &'a ArmModels,
    scene: &'a Scene,
    env: Environment,
    true_pose: Pose2,
    spec: ObservationSpec,
    noise: SensorNoise,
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
        noise: SensorNoise,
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

    /// The models the world executes with (their simulator and WRTs).
    pub fn models(&self) -> &'a ArmModels {
        self.models
    }

    /// The world the object sits in at its true pose.
    pub fn environment(&self) -> &Environment {
        &self.env
    }

    /// The object's hidden true pose.
    pub fn true_pose(&self) -> Pose2 {
        self.true_pose
    }

    /// The height of the table top, metres.
    pub fn table_height(&self) -> f64 {
        self.scene.table().height()
    }
}

impl TrueWorld for ArmTrueWorld<'_> {
    fn execute(&mut self, wrt: usize, e: &Pose2) -> Result<Executed> {
        let w = &self.models.wrts()[wrt];
        let height = self.scene.table().height();
        let sim = self.models.simulator();
        let exec = sim.execute(&Trajectory::from_wrt(w, e, height)?, &self.env)?;
        let reported = self.noise.apply(&exec, &mut self.rng)?;
        Ok(Executed {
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
}
