//! The table set of a WRT library: one relative table per trajectory, built with the simulator
//! and cached on disk under a key of everything that affects it.

use super::RelativeTable;
use super::arm::{self, MODEL_VERSION, ObservationSpec, SENSORS};
use super::cache::{self, CacheKey, Miss};
use crate::belief::{AxisConfig, Grid, GridConfig, SensorModel};
use crate::sim::Simulator;
use crate::world::{Object, Pose2, Scene};
use crate::wrt::{Wrt, WrtLibrary};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The grid of relative transforms `e^-1 w` the tables cover, centred on the identity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelativeGridConfig {
    /// Along the estimate's x, metres.
    pub x: AxisConfig,
    /// Along the estimate's y, metres.
    pub y: AxisConfig,
    /// Heading difference, radians.
    pub theta: AxisConfig,
}

impl RelativeGridConfig {
    /// The grid.
    ///
    /// # Errors
    /// As [`Grid::new`], naming `relative.*`.
    pub fn grid(&self) -> Result<Grid> {
        Grid::new(&GridConfig {
            nominal: Pose2::IDENTITY,
            x: self.x,
            y: self.y,
            theta: self.theta,
        })
        .map_err(|e| Error::invalid_config("relative", e))
    }
}

/// `config/tables.toml`: what the off-line tables are computed on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TablesConfig {
    /// The reference placement the tables are simulated at (the nominal object pose).
    pub reference: Pose2,
    /// The relative transforms covered.
    pub relative: RelativeGridConfig,
    /// How executions become observations.
    pub observation: ObservationSpec,
    /// The observation model `N(Omega, Sigma)` and the sensor error rate; it must cover the
    /// simulator's noise.
    pub sensor: SensorModel,
}

impl TablesConfig {
    /// Checks every part, including that the sensor model reads arm observations (six values,
    /// [`SENSORS`] touched flags).
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the field.
    pub fn validate(&self) -> Result<()> {
        self.relative.grid()?;
        self.observation.validate()?;
        self.sensor.validate()?;
        if self.sensor.sigma.len() != 6 {
            return Err(Error::invalid_config(
                "sensor.sigma",
                format!(
                    "an arm observation has 6 values (tool x, y, z in metres, then F1, F2, F3 angles in radians), got {}",
                    self.sensor.sigma.len()
                ),
            ));
        }
        if self.sensor.sensors != SENSORS {
            return Err(Error::invalid_config(
                "sensor.sensors",
                format!(
                    "an arm observation has {SENSORS} touched flags, got {}",
                    self.sensor.sensors
                ),
            ));
        }
        Ok(())
    }
}

/// The cache key of one trajectory's table: the robot model, the simulator's parameters and
/// model version, the object's geometry, the table height, the trajectory, the reference
/// placement, the relative grid and the observation spec.
///
/// # Errors
/// Encoding errors only.
pub fn table_key(
    sim: &Simulator,
    scene: &Scene,
    wrt: &Wrt,
    cfg: &TablesConfig,
) -> Result<CacheKey> {
    let mut key = CacheKey::new("wrt-relative-table");
    key.add("model version", &MODEL_VERSION.to_le_bytes())
        .add("robot urdf", &sim.robot().urdf_digest());
    key.add_value("sim config", sim.config())?;
    add_object(&mut key, scene.object())?;
    key.add("table height", &scene.table().height().to_le_bytes());
    key.add_value("wrt", wrt)?;
    key.add_value("reference", &cfg.reference)?;
    key.add_value("relative grid", &cfg.relative)?;
    key.add_value("observation", &cfg.observation)?;
    Ok(key)
}

fn add_object(key: &mut CacheKey, object: &Object) -> Result<()> {
    let mesh = object.mesh();
    let vertices: Vec<[f64; 3]> = mesh.vertices().iter().map(|p| [p.x, p.y, p.z]).collect();
    key.add("object name", object.name().as_bytes());
    key.add_value("object vertices", &vertices)?;
    key.add_value("object triangles", &mesh.triangles())?;
    for (iso, shape) in object.collision_parts() {
        let aabb = shape.compute_local_aabb();
        key.add_value("collision part", &(iso, [aabb.mins, aabb.maxs]))?;
    }
    Ok(())
}

/// One trajectory's table and how it was obtained.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The table.
    pub table: RelativeTable,
    /// Why it was rebuilt, `None` when it came from the cache.
    pub rebuilt: Option<Miss>,
    /// Wall time to load or build it.
    pub seconds: f64,
    /// The cache file.
    pub path: PathBuf,
}

/// The tables of every trajectory of `library`, from `cache_dir` when the cached files match,
/// otherwise built with the simulator and stored.
///
/// # Arguments
/// * `progress`: called with the trajectory index and the number of its cells done.
///
/// # Errors
/// Bad configuration; errors of the simulator, of the cache files' folder.
pub fn load_or_build(
    sim: &Simulator,
    scene: &Scene,
    library: &WrtLibrary,
    cfg: &TablesConfig,
    cache_dir: &Path,
    progress: &(dyn Fn(usize, u64) + Sync),
) -> Result<Vec<Loaded>> {
    cfg.validate()?;
    library
        .wrts
        .iter()
        .enumerate()
        .map(|(i, wrt)| {
            let key = table_key(sim, scene, wrt, cfg)?;
            let path = cache_dir.join(format!(
                "{}-{}-{}.table",
                library.object,
                wrt.name,
                &key.hex()[..16]
            ));
            let start = Instant::now();
            let (table, rebuilt) = cache::load_or_build(&path, &key, || {
                arm::build_table(
                    sim,
                    scene,
                    wrt,
                    &cfg.reference,
                    &cfg.observation,
                    cfg.relative.grid()?,
                    &|n| progress(i, n),
                )
            })?;
            Ok(Loaded {
                table,
                rebuilt,
                seconds: Duration::as_secs_f64(&start.elapsed()),
                path,
            })
        })
        .collect()
}
