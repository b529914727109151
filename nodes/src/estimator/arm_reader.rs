//! How the estimator reads the simulated (or a real) WAM + BH8's contact reports.

use wrt::belief::{Observation, SensorModel};
use wrt::model::{self, ArmModels, ObservationSpec, SENSOR_ELEMENTS, Stop};
use wrt::policy::Role;
use wrt::policy::WrtModels;
use wrt::robot::{ArmConfig, SensorId};
use wrt::world::Pose2;
use wrt_msgs::msg::ContactObservation;

use super::ContactReader;

/// The arm's models with the quanta their tables were built with: a `ContactObservation`
/// becomes the observation the tables predict through the library's
/// [`model::observation_from_stop`], the function the simulated true world observes with.
///
/// # Reading a report
/// - `joint_names` / `joint_positions`: each of the seven WAM joints (URDF names, any order)
///   exactly once, nothing else; the forward kinematics of these angles is the stop's tool pose,
///   expressed in the frame of the command's estimated pose.
/// - `sensor_names` / `touched`: collision element names of the hand's sensors
///   ([`SENSOR_ELEMENTS`]); a sensor not listed did not touch.
/// - `finger_angles`: spread, then the F1, F2, F3 proximal angles (4 values); empty means the
///   hand held the WRT's preshape.
pub struct ArmReader {
    models: ArmModels,
    spec: ObservationSpec,
}

impl ArmReader {
    /// A reader of `models`' reports, quantised by `spec` (the tables' observation quanta).
    pub fn new(models: ArmModels, spec: ObservationSpec) -> ArmReader {
        ArmReader { models, spec }
    }

    /// The models.
    pub fn models(&self) -> &ArmModels {
        &self.models
    }

    /// The observation quanta.
    pub fn spec(&self) -> &ObservationSpec {
        &self.spec
    }

    /// The stop `msg` reports for trajectory `wrt` (lengths and finiteness already checked).
    ///
    /// # Errors
    /// A message naming the unknown, repeated or missing joint, the unknown sensor, or the
    /// wrong number of finger angles.
    pub fn stop(&self, wrt: usize, msg: &ContactObservation) -> Result<Stop, String> {
        let names = self.models.simulator().robot().arm_joint_names();
        let mut joints = ArmConfig::zeros();
        let mut seen = [false; wrt::robot::ARM_DOF];
        for (name, &v) in msg.joint_names.iter().zip(&msg.joint_positions) {
            let i = names.iter().position(|n| n == name).ok_or_else(|| {
                format!(
                    "joint_names has {name:?}, which is not a WAM joint (expected {})",
                    names.join(", ")
                )
            })?;
            if std::mem::replace(&mut seen[i], true) {
                return Err(format!("joint_names has {name:?} twice"));
            }
            joints[i] = v;
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(format!("joint_names has no {:?}", names[i]));
        }
        let mut touched = 0;
        for (name, &t) in msg.sensor_names.iter().zip(&msg.touched) {
            let sensor = SensorId::from_element_name(name).ok_or_else(|| {
                format!(
                    "sensor_names has {name:?}, which is not a hand sensor (expected one of {})",
                    SENSOR_ELEMENTS.join(", ")
                )
            })?;
            if t {
                touched |= 1 << model::sensor_bit(sensor);
            }
        }
        let proximal = match msg.finger_angles.as_slice() {
            [_spread, f1, f2, f3] => [*f1, *f2, *f3],
            [] => self.models.wrts()[wrt].preshape.proximal,
            other => {
                return Err(format!(
                    "finger_angles has {} values; expected spread, F1, F2, F3 (4) or none",
                    other.len()
                ));
            }
        };
        Ok(Stop {
            joints,
            proximal,
            touched,
        })
    }
}

impl WrtModels for ArmReader {
    type Placed<'a> = <ArmModels as WrtModels>::Placed<'a>;

    fn roles(&self) -> &[Role] {
        self.models.roles()
    }

    fn placed(&self, wrt: usize, e: &Pose2) -> Self::Placed<'_> {
        self.models.placed(wrt, e)
    }

    fn place_ahead(&self, wrt: usize, e: &Pose2, cells: &[wrt::belief::CellIndex]) {
        self.models.place_ahead(wrt, e, cells)
    }

    fn feasible(&self, wrt: usize, e: &Pose2) -> bool {
        self.models.feasible(wrt, e)
    }

    fn sensor(&self) -> &SensorModel {
        self.models.sensor()
    }
}

/// A command's WRT name is a trajectory name of the library.
impl ContactReader for ArmReader {
    fn wrt_index(&self, name: &str) -> Option<usize> {
        self.models.wrts().iter().position(|w| w.name == name)
    }

    fn arm_joints(&self) -> Vec<&str> {
        let names = self.models.simulator().robot().arm_joint_names();
        names.iter().map(String::as_str).collect()
    }

    fn preshape_joints(&self) -> &'static [&'static str] {
        &crate::sim_arm::HAND_COMMAND_JOINTS
    }

    fn sensors(&self) -> Vec<&str> {
        SENSOR_ELEMENTS.to_vec()
    }

    fn observation(
        &self,
        wrt: usize,
        estimate: &Pose2,
        msg: &ContactObservation,
    ) -> Result<Observation, String> {
        let stop = self.stop(wrt, msg)?;
        model::observation_from_stop(
            &self.spec,
            self.models.simulator().robot(),
            &stop,
            estimate,
            self.models.table_height(),
        )
        .map_err(|e| e.to_string())
    }
}
