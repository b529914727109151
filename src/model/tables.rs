//! The table set of a WRT library: one relative table per trajectory, built with the simulator
//! and cached on disk under a key of everything that affects it.

use super::RelativeTable;
use super::cache::{self, CacheKey, Miss};
use super::{MODEL_VERSION, ObservationSpec, SENSORS, build_table};
use crate::belief::{Grid, GridAxes, SensorModel};
use crate::sim::Simulator;
use crate::world::{Object, Pose2, Scene};
use crate::wrt::{Library, Wrt};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// `config/tables.toml`: what the off-line tables are computed on. They are simulated with the
/// trajectories placed at the nominal object pose of the scene they are built for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TablesConfig {
    /// The relative transforms `e^-1 w` covered, a grid centred on the identity.
    pub relative: GridAxes,
    /// How executions become observations.
    pub observation: ObservationSpec,
    /// The observation model `N(Omega, Sigma)` and the sensor error rate; it must cover the
    /// simulator's noise.
    pub sensor: SensorModel,
}

impl TablesConfig {
    /// The grid of relative transforms.
    ///
    /// # Errors
    /// As [`Grid::new`], naming `relative.*`.
    pub fn relative_grid(&self) -> Result<Grid> {
        Grid::new(&self.relative.around(Pose2::IDENTITY))
            .map_err(|e| Error::invalid_config("relative", e))
    }

    /// Checks every part, including that the sensor model reads arm observations (six values,
    /// [`SENSORS`] touched flags).
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the field.
    pub fn validate(&self) -> Result<()> {
        self.relative_grid()?;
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
/// placement (the scene's nominal object pose), the relative grid and the observation spec.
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
    key.add_value("reference", &scene.pose())?;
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
    library: &Library,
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
                build_table(
                    sim,
                    scene,
                    wrt,
                    &scene.pose(),
                    &cfg.observation,
                    cfg.relative_grid()?,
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
