//! The models behind the estimator, chosen by the `model` parameter.
//!
//! A backend gives the core's [`WrtModels`](wrt::policy::WrtModels) (the observation and result functions of each WRT
//! placed at an estimate) plus how to read a [`ContactObservation`] as the core's
//! [`Observation`] `<phi, c>`. Two backends: the point robot of `config/demo.toml`
//! (`model: probe`) and the simulated WAM + BH8 with its off-line tables (`model: arm`, see
//! [`ArmReader`]).

use std::path::Path;
use std::sync::Arc;

use wrt::belief::{Grid, Observation};
use wrt::probe::demo::Scenario;
use wrt::probe::models::ProbeModels;
use wrt::world::Pose2;
use wrt_msgs::msg::ContactObservation;

use super::ArmReader;
use crate::arm_config::cache_dir_param;
use crate::ros::params::Params;
use crate::{Error, Result};

/// How a backend reads contact messages.
pub trait ContactReader {
    /// The index of the WRT called `name` in the models, if there is one.
    fn wrt_index(&self, name: &str) -> Option<usize>;

    /// The arm's joints: a report names each exactly once, and so do a command's via-points.
    fn arm_joints(&self) -> Vec<&str>;

    /// The hand joints a command's via-points may carry besides the arm's (the preshape).
    fn preshape_joints(&self) -> &'static [&'static str] {
        &[]
    }

    /// The contact sensors a report may name.
    fn sensors(&self) -> Vec<&str>;

    /// The observation `<phi, c>` that `msg` reports for trajectory `wrt` placed at `estimate`
    /// (the estimated pose of the command `msg` answers).
    ///
    /// The message's lengths and finiteness are already checked when this is called.
    ///
    /// # Errors
    /// A message naming the missing or unknown joint or sensor.
    fn observation(
        &self,
        wrt: usize,
        estimate: &Pose2,
        msg: &ContactObservation,
    ) -> std::result::Result<Observation, String>;
}

/// The name of the point robot's one "joint": the distance it travelled along the probe (m).
pub const PROBE_TRAVEL_JOINT: &str = "probe_travel";
/// The name of the point robot's one contact sensor.
pub const PROBE_TIP_SENSOR: &str = "tip";

/// The point robot reads a contact as: touched flag of sensor [`PROBE_TIP_SENSOR`], and the
/// distance travelled, as the position of joint [`PROBE_TRAVEL_JOINT`]. The WRT name of a
/// command is a probe name of the scenario.
impl ContactReader for ProbeModels {
    fn wrt_index(&self, name: &str) -> Option<usize> {
        self.probes().iter().position(|p| p.name == name)
    }

    fn arm_joints(&self) -> Vec<&str> {
        vec![PROBE_TRAVEL_JOINT]
    }

    fn sensors(&self) -> Vec<&str> {
        vec![PROBE_TIP_SENSOR]
    }

    fn observation(
        &self,
        _wrt: usize,
        _estimate: &Pose2,
        msg: &ContactObservation,
    ) -> std::result::Result<Observation, String> {
        let tip = msg
            .sensor_names
            .iter()
            .position(|s| s == PROBE_TIP_SENSOR)
            .ok_or_else(|| format!("sensor_names has no {PROBE_TIP_SENSOR:?} sensor"))?;
        let travel = msg
            .joint_names
            .iter()
            .position(|j| j == PROBE_TRAVEL_JOINT)
            .ok_or_else(|| format!("joint_names has no {PROBE_TRAVEL_JOINT:?} joint"))?;
        Observation::new(
            u32::from(msg.touched[tip]),
            vec![msg.joint_positions[travel]],
        )
        .map_err(|e| e.to_string())
    }
}

/// The models the estimator can run on.
#[derive(Debug)]
pub enum Backend {
    /// The point robot of a demo scenario (`config/demo.toml`).
    Probe {
        /// Its models.
        models: ProbeModels,
        /// The state grid the models are tabulated on.
        grid: Arc<Grid>,
        /// The pruning threshold of the belief.
        prune_below: f64,
    },
    /// The simulated WAM + BH8: the off-line tables of an object's WRT library.
    Arm {
        /// Its models and how it reads the arm's reports.
        models: Box<ArmReader>,
        /// The belief grid the tables are placed on.
        grid: Arc<Grid>,
        /// The pruning threshold of the belief.
        prune_below: f64,
    },
}

#[cfg(test)]
impl Backend {
    /// The demo scenario as shipped (`config/demo.toml`), for tests of the probe backend.
    pub(crate) fn demo_scenario() -> Scenario {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../config/demo.toml");
        wrt::config::load_toml(Path::new(path)).unwrap()
    }

    /// The probe backend's parts: its models, grid and pruning threshold (a test's setup).
    pub(crate) fn into_probe(self) -> (ProbeModels, Arc<Grid>, f64) {
        let Backend::Probe {
            models,
            grid,
            prune_below,
        } = self
        else {
            unreachable!("a probe scenario gives the probe backend")
        };
        (models, grid, prune_below)
    }
}

impl std::fmt::Debug for ArmReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmReader")
            .field("wrts", &self.models().wrts().len())
            .field("spec", self.spec())
            .finish_non_exhaustive()
    }
}

/// How many placements the arm's models keep in the estimator: the pending commands' trajectories,
/// each placed when its command arrives (an executive may queue a few), and the goal trajectory
/// at the latest most likely poses (the belief message's goal probability). At most about 9 MB
/// each on the experiment's widest prior (112 125 cells).
pub const KEPT_PLACEMENTS: usize = 8;

/// The `model` parameter's allowed values.
pub const MODELS: &[&str] = &["probe", "arm"];

impl Backend {
    /// The backend the node's parameters describe: `model` and, for `probe`,
    /// `probe_scenario`; for `arm`, `object`, `scene`, `tables`, `experiment`, `wrts_dir` and
    /// `tables_cache` (see [`crate::arm_config::files_from_params`]).
    ///
    /// # Arguments
    /// * `log`: progress of a long load (the arm's tables are built when not cached).
    ///
    /// # Errors
    /// As [`Backend::load`] and [`crate::arm_config::load`].
    pub fn from_params(p: &Params, log: &dyn Fn(&str)) -> Result<Backend> {
        match p.str("model")? {
            "arm" => {
                let world = crate::arm_config::load(p)?;
                let models = crate::arm_config::models(
                    &world,
                    &cache_dir_param(p.str("tables_cache")?),
                    log,
                )?;
                Ok(Backend::Arm {
                    models: Box::new(ArmReader::new(
                        models.keeping_placements(KEPT_PLACEMENTS),
                        world.tables.observation,
                    )),
                    grid: world.grid,
                    prune_below: world.experiment.prune_below,
                })
            }
            model => Backend::load(model, Path::new(p.str("probe_scenario")?)),
        }
    }

    /// The backend called `model`, configured from `scenario` (for `probe`: a demo scenario file
    /// such as `config/demo.toml`; its grid, sensor model, box and probes are used, its true pose
    /// and noise are not). The arm needs more files: see [`Backend::from_params`].
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) for an unknown model or `arm`,
    /// [`ErrorKind::Model`](crate::ErrorKind::Model) when the scenario cannot be read or the
    /// core refuses it.
    pub fn load(model: &str, scenario: &Path) -> Result<Backend> {
        match model {
            "probe" => {
                let shown = scenario.display().to_string();
                let s: Scenario = wrt::config::load_toml(scenario)
                    .map_err(|e| Error::model(format!("probe scenario {shown}"), e))?;
                Self::probe(&s).map_err(|e| Error::model(format!("probe scenario {shown}"), e))
            }
            "arm" => Err(Error::parameter(
                "model",
                "arm is configured by several parameters: use Backend::from_params",
            )),
            other => Err(Error::parameter(
                "model",
                format!("{other:?} is not one of {}", MODELS.join(", ")),
            )),
        }
    }

    /// The point-robot backend of a parsed scenario.
    ///
    /// # Errors
    /// The core's errors for a bad grid, sensor model, box or probe.
    pub fn probe(s: &Scenario) -> wrt::Result<Backend> {
        let grid = Arc::new(Grid::new(&s.grid)?);
        let models = ProbeModels::new(s.world, s.probes.clone(), grid.clone(), s.sensor.clone())?;
        Ok(Backend::Probe {
            models,
            grid,
            prune_below: s.prune_below,
        })
    }
}
