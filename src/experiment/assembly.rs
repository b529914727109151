//! The simulated arm assembled from the configuration files: the one place where the command
//! line (`wrt experiment`, `wrt episode`, `wrt tables`) and the nodes (`belief_estimator` with
//! `model: arm`, `sim_arm`) turn `config/` into a scene, a WRT library, off-line tables, models
//! and an experiment setup, so they cannot place or grid anything differently.
//!
//! The nominal object pose is stated once, in `config/scene.toml`: the tables are simulated at
//! it, the belief grid is centred on it and the vision estimate every trial starts from is it.

use super::{ArmSetup, ExperimentParams, Level};
use crate::belief::{Grid, GridAxes};
use crate::model::ArmModels;
use crate::model::tables::{self, Loaded, TablesConfig};
use crate::policy::{
    ControllerKind, ControllerParams, GuardedScript, LookaheadParams, ScriptConfig,
};
use crate::sim::{SensorNoise, Simulator};
use crate::world::{Object, Pose2, Scene, SceneConfig};
use crate::wrt::Library;
use crate::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// `config/experiment.toml`: the paper's comparison and the belief every trial starts from.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Master seed of the true-pose draws and the sensor noise.
    pub seed: u64,
    /// Trials per controller and level.
    pub trials: usize,
    /// The controllers compared, in the order reported.
    pub controllers: Vec<ControllerKind>,
    /// The uncertainty levels.
    pub levels: Vec<Level>,
    /// Cells below this probability are pruned after each update.
    pub prune_below: f64,
    /// The belief grid's axes; it is centred on the scene's nominal object pose.
    pub grid: GridAxes,
    /// The belief-based controllers' parameters.
    pub controller: ControllerParams,
    /// Noise on what the simulated arm reports.
    pub noise: SensorNoise,
    /// Controller 3's script per object name.
    #[serde(default)]
    pub guarded_script: BTreeMap<String, ScriptConfig>,
    /// The lookahead controller's search (a `[lookahead]` table; needed only when it runs).
    #[serde(default)]
    pub lookahead: Option<LookaheadParams>,
}

impl ExperimentConfig {
    /// Reads `path` (a `config/...` path is found as [`crate::shipped::locate`] says).
    ///
    /// # Errors
    /// [`ErrorKind::Io`](crate::ErrorKind::Io) or [`ErrorKind::Parse`](crate::ErrorKind::Parse)
    /// naming the file.
    pub fn load(path: &Path) -> Result<ExperimentConfig> {
        crate::config::load_toml(path)
    }

    /// The shipped `config/experiment.toml` as built into the binary, whatever `WRT_CONFIG_DIR`
    /// or the working directory hold: what the `wrt_selector` node's parameters default to.
    ///
    /// # Errors
    /// [`ErrorKind::Parse`](crate::ErrorKind::Parse) if the built-in file does not parse (a
    /// test keeps it parsing).
    pub fn built_in() -> Result<ExperimentConfig> {
        let name = crate::shipped::EXPERIMENT;
        let text = crate::shipped::config_text(name).unwrap_or_default();
        crate::config::parse_toml(text, &format!("{name} (built in)"))
    }

    /// A small run: 10 trials at the two smallest levels (`--quick`).
    pub fn quick(mut self) -> ExperimentConfig {
        self.trials = 10;
        self.levels.truncate(2);
        self
    }
}

/// Which files the arm is assembled from. Each `config/...` path is found as
/// [`crate::shipped::locate`] says: `$WRT_CONFIG_DIR`, the working directory, else the copy built
/// into the binary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArmFiles {
    /// The object (a shipped name); its WRT library is `<wrts_dir>/<object>.toml` unless
    /// [`ArmFiles::library`] names another file.
    pub object: String,
    /// The scene (`config/scene.toml`): its table and nominal object pose; its object is
    /// replaced by [`ArmFiles::object`].
    pub scene: PathBuf,
    /// The tables' parameters (`config/tables.toml`).
    pub tables: PathBuf,
    /// The experiment (`config/experiment.toml`).
    pub experiment: PathBuf,
    /// The folder of the WRT libraries (`config/wrts`).
    pub wrts_dir: PathBuf,
    /// A WRT library file instead of `<wrts_dir>/<object>.toml`.
    pub library: Option<PathBuf>,
}

impl ArmFiles {
    /// The shipped files for `object`.
    pub fn shipped(object: &str) -> ArmFiles {
        ArmFiles {
            object: object.to_owned(),
            scene: crate::shipped::SCENE.into(),
            tables: crate::shipped::TABLES.into(),
            experiment: crate::shipped::EXPERIMENT.into(),
            wrts_dir: crate::shipped::WRTS_DIR.into(),
            library: None,
        }
    }

    /// The WRT library file.
    pub fn library_path(&self) -> PathBuf {
        self.library
            .clone()
            .unwrap_or_else(|| crate::shipped::wrt_library_path(&self.wrts_dir, &self.object))
    }

    /// A digest of every file's contents (scene, tables, experiment, WRT library) and of the
    /// object's name: what a shard records so that a merge refuses shards run on other files.
    ///
    /// # Errors
    /// [`ErrorKind::Io`](crate::ErrorKind::Io) naming a file that cannot be read.
    pub fn digest(&self) -> Result<String> {
        let mut key = crate::model::cache::CacheKey::new("wrt-experiment-files");
        key.add("object", self.object.as_bytes());
        for (label, path) in [
            ("scene", &self.scene),
            ("tables", &self.tables),
            ("experiment", &self.experiment),
            ("library", &self.library_path()),
        ] {
            key.add(label, crate::shipped::locate(path).read()?.as_bytes());
        }
        Ok(key.hex())
    }

    /// Reads and checks every file.
    ///
    /// # Errors
    /// [`ErrorKind::Io`](crate::ErrorKind::Io) or [`ErrorKind::Parse`](crate::ErrorKind::Parse)
    /// naming the file; [`ErrorKind::UnknownObject`](crate::ErrorKind::UnknownObject);
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the file and the
    /// field for a bad value (the nominal pose off the table, a bad grid, `prune_below` outside
    /// [0, 1), bad noise or tables parameters, a library for another object).
    pub fn load(&self) -> Result<ArmParts> {
        let origin = |p: &Path| crate::shipped::locate(p).origin();
        let in_file = |p: &Path| {
            let o = origin(p);
            move |e: Error| match e.kind() {
                crate::ErrorKind::InvalidConfig => Error::invalid_config(o.clone(), e),
                _ => e,
            }
        };
        let scene_cfg: SceneConfig = crate::config::load_toml(&self.scene)?;
        let scene = scene_cfg
            .with_object(Object::load(&self.object)?)
            .map_err(in_file(&self.scene))?;
        let tables: TablesConfig = crate::config::load_toml(&self.tables)?;
        tables.validate().map_err(in_file(&self.tables))?;
        let experiment = ExperimentConfig::load(&self.experiment)?;
        let experiment_origin = origin(&self.experiment);
        let grid = Grid::new(&experiment.grid.around(scene.pose()))
            .map_err(|e| Error::invalid_config(format!("{experiment_origin}: grid"), e))?;
        experiment
            .noise
            .validate()
            .map_err(in_file(&self.experiment))?;
        let prune = experiment.prune_below;
        if !(prune.is_finite() && (0.0..1.0).contains(&prune)) {
            return Err(Error::invalid_config(
                format!("{experiment_origin}: prune_below"),
                format!("{prune} is not in [0, 1)"),
            ));
        }
        let library_path = self.library_path();
        let source = crate::shipped::locate(&library_path);
        let library_origin = source.origin();
        let library = Library::parse(&source.read()?, &library_origin)?;
        if library.object != self.object {
            return Err(Error::invalid_config(
                format!("{library_origin}: object"),
                format!(
                    "the library is for {:?}, the arm is set up for {:?}",
                    library.object, self.object
                ),
            ));
        }
        Ok(ArmParts {
            scene,
            library,
            library_origin,
            tables,
            experiment,
            experiment_origin,
            grid: Arc::new(grid),
        })
    }
}

/// An object's experiment on the simulated arm, ready to run.
pub struct Prepared {
    /// The models, the scene, the grid, the estimate and the noise.
    pub setup: ArmSetup,
    /// The levels, controllers, trials, seed and script.
    pub params: ExperimentParams,
}

/// The arm's configuration, read and checked: everything but the off-line tables.
#[derive(Debug, Clone)]
pub struct ArmParts {
    /// The table and the object at the scene's nominal pose.
    pub scene: Scene,
    /// The object's WRT library.
    pub library: Library,
    /// The name errors and reports give the library's file.
    pub library_origin: String,
    /// The off-line tables' parameters.
    pub tables: TablesConfig,
    /// The experiment's parameters.
    pub experiment: ExperimentConfig,
    /// The name errors give the experiment's file.
    pub experiment_origin: String,
    /// The belief grid, centred on the nominal pose.
    pub grid: Arc<Grid>,
}

impl ArmParts {
    /// The nominal object pose: where the tables are simulated, the belief grid's centre and
    /// the vision estimate of every trial.
    pub fn nominal(&self) -> Pose2 {
        self.scene.pose()
    }

    /// The off-line tables of every WRT, from `cache_dir` when cached, otherwise built with the
    /// simulator and stored (see [`tables::load_or_build`]).
    ///
    /// # Errors
    /// As [`tables::load_or_build`].
    pub fn load_tables(
        &self,
        cache_dir: &Path,
        progress: &(dyn Fn(usize, u64) + Sync),
    ) -> Result<Vec<Loaded>> {
        tables::load_or_build(
            &Simulator::wam_bh8(),
            &self.scene,
            &self.library,
            &self.tables,
            cache_dir,
            progress,
        )
    }

    /// The models of the library from its tables (one per WRT, in order, as
    /// [`ArmParts::load_tables`] gives them).
    ///
    /// # Errors
    /// As [`ArmModels::new`].
    pub fn models(&self, tables: Vec<Loaded>) -> Result<ArmModels> {
        ArmModels::new(
            Simulator::wam_bh8(),
            self.library.wrts.clone(),
            tables.into_iter().map(|l| l.table).collect(),
            self.grid.clone(),
            self.scene.table().height(),
            self.tables.sensor.clone(),
        )
    }

    /// The experiment setup on `models` (which [`ArmParts::models`] made from these parts).
    pub fn setup(&self, models: ArmModels) -> ArmSetup {
        ArmSetup {
            models,
            scene: self.scene.clone(),
            grid: self.grid.clone(),
            estimate: self.nominal(),
            prune_below: self.experiment.prune_below,
            spec: self.tables.observation,
            noise: self.experiment.noise,
        }
    }

    /// The experiment ready to run: the tables loaded or built ([`ArmParts::load_tables`]), the
    /// models, the setup and the parameters.
    ///
    /// # Errors
    /// As [`ArmParts::load_tables`], [`ArmParts::models`] and [`ArmParts::params`].
    pub fn prepare(
        &self,
        cache_dir: &Path,
        progress: &(dyn Fn(usize, u64) + Sync),
    ) -> Result<Prepared> {
        // A bad script is refused before minutes of table building, not after.
        let params = self.params()?;
        let models = self.models(self.load_tables(cache_dir, progress)?)?;
        Ok(Prepared {
            params,
            setup: self.setup(models),
        })
    }

    /// The experiment's parameters for this object, its guarded script included.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the script's table
    /// and step for a bad script.
    pub fn params(&self) -> Result<ExperimentParams> {
        let cfg = &self.experiment;
        let object = &self.library.object;
        let guarded_script = cfg
            .guarded_script
            .get(object)
            .map(|s| {
                GuardedScript::new(
                    s,
                    &format!("{}: guarded_script.{object}", self.experiment_origin),
                )
            })
            .transpose()?;
        Ok(ExperimentParams {
            levels: cfg.levels.clone(),
            controllers: cfg.controllers.clone(),
            trials: cfg.trials,
            seed: cfg.seed,
            controller: cfg.controller,
            guarded_script,
            lookahead: cfg.lookahead,
        })
    }
}
