//! `wrt experiment`: the paper's comparison of controllers at four uncertainty levels on the
//! simulated arm, as a table, CSV files and a Figure 4 style bar chart.

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use wrt::belief::{Grid, GridConfig};
use wrt::experiment::{self, ExperimentParams, Level};
use wrt::model::arm::{ArmModels, ArmSetup};
use wrt::model::tables;
use wrt::policy::controller::{ControllerKind, ControllerParams};
use wrt::sim::{SensorNoise, Simulator};
use wrt::world::{Object, Pose2, Scene};
use wrt::wrt::WrtLibrary;

const DEFAULT_EXPERIMENT: &str = include_str!("../../../config/experiment.toml");

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    pub seed: u64,
    pub trials: usize,
    pub controllers: Vec<ControllerKind>,
    pub levels: Vec<Level>,
    pub estimate: Pose2,
    pub prune_below: f64,
    pub grid: GridConfig,
    pub controller: ControllerParams,
    pub noise: SensorNoise,
}

/// The experiment config of `path`, or the shipped `config/experiment.toml`.
pub fn load_config(path: Option<&Path>) -> wrt::Result<ExperimentConfig> {
    match path {
        Some(p) => wrt::config::load_toml(p),
        None => wrt::config::parse_toml(DEFAULT_EXPERIMENT, "config/experiment.toml (built in)"),
    }
}

/// The simulated arm with `object`'s library (config/wrts/<object>.toml), its tables (built or
/// loaded from `cache`) and the belief grid, estimate and noise of `cfg`.
pub fn arm_setup(
    object: &str,
    cfg: &ExperimentConfig,
    tables: Option<&Path>,
    cache: Option<&PathBuf>,
) -> anyhow::Result<ArmSetup> {
    let tables_cfg = crate::shipped::tables_config(tables)?;
    let lib_path = PathBuf::from(format!("config/wrts/{object}.toml"));
    let library = WrtLibrary::load(&lib_path)?;
    let scene = Scene::new(
        crate::shipped::table()?,
        Object::load(object)?,
        tables_cfg.reference,
    )?;
    let sim = Simulator::wam_bh8();
    let cache = crate::tables::cache_dir(cache);
    let loaded = tables::load_or_build(&sim, &scene, &library, &tables_cfg, &cache, &|_, _| {})
        .with_context(|| format!("the tables of {}", lib_path.display()))?;
    let grid = Arc::new(Grid::new(&cfg.grid)?);
    let models = ArmModels::new(
        sim,
        library.wrts.clone(),
        loaded.into_iter().map(|l| l.table).collect(),
        grid.clone(),
        scene.table().height(),
        tables_cfg.sensor.clone(),
    )?;
    Ok(ArmSetup {
        models,
        scene,
        grid,
        estimate: cfg.estimate,
        prune_below: cfg.prune_below,
        spec: tables_cfg.observation,
        noise: cfg.noise,
    })
}

#[derive(clap::Args)]
pub struct Args {
    /// The object (`box`, `pitcher`); its library is config/wrts/<object>.toml.
    #[arg(long)]
    object: String,
    /// Trials per controller and level (default: the config's).
    #[arg(long)]
    trials: Option<usize>,
    /// Master seed (default: the config's).
    #[arg(long)]
    seed: Option<u64>,
    /// A small run: 10 trials at the two smallest levels.
    #[arg(long)]
    quick: bool,
    /// The experiment parameters (default: the shipped config/experiment.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Where the CSV files and the chart go.
    #[arg(long, default_value = "experiment-out")]
    out: PathBuf,
    /// Where cached tables live (default: $XDG_CACHE_HOME/wrt, else ~/.cache/wrt).
    #[arg(long)]
    cache: Option<PathBuf>,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let mut cfg = load_config(args.config.as_deref())?;
    if args.quick {
        cfg.trials = 10;
        cfg.levels.truncate(2);
    }
    if let Some(t) = args.trials {
        cfg.trials = t;
    }
    if let Some(s) = args.seed {
        cfg.seed = s;
    }
    let setup = arm_setup(&args.object, &cfg, None, args.cache.as_ref())?;
    let params = ExperimentParams {
        levels: cfg.levels.clone(),
        controllers: cfg.controllers.clone(),
        trials: cfg.trials,
        seed: cfg.seed,
        controller: cfg.controller,
    };
    let total = (params.levels.len() * params.controllers.len() * params.trials) as u64;
    let bar = ProgressBar::new(total).with_style(
        ProgressStyle::with_template("trials [{bar:40}] {pos}/{len} {per_sec} eta {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let start = std::time::Instant::now();
    let records = experiment::run(&&setup, &params, &|n| bar.set_position(n))?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let trials_csv = args.out.join(format!("{}-trials.csv", args.object));
    let decisions_csv = args.out.join(format!("{}-decisions.csv", args.object));
    let chart = args.out.join(format!("{}-success.png", args.object));
    experiment::write_trials_csv(&trials_csv, &records)?;
    experiment::write_decisions_csv(&decisions_csv, &records)?;
    let summaries = experiment::summarise(&records);
    experiment::bar_chart_png(
        &chart,
        &format!("{}: success rate by controller", args.object),
        &params.levels,
        &summaries,
    )?;

    println!(
        "{}: {} trials per cell, seed {}, {:.1} s ({:.0} trials/s)",
        args.object,
        params.trials,
        params.seed,
        seconds,
        records.len() as f64 / seconds
    );
    print!("{:<14}", "controller");
    for l in &params.levels {
        print!(" {:>26}", l.label());
    }
    println!();
    for c in &params.controllers {
        print!("{:<14}", c.name());
        for (li, _) in params.levels.iter().enumerate() {
            let s = summaries
                .iter()
                .find(|s| s.controller == *c && s.level == li)
                .expect("every cell ran");
            print!(
                " {:>5.1}% [{:>4.1}, {:>5.1}] ex {:>4.2}",
                100.0 * s.rate,
                100.0 * s.ci.0,
                100.0 * s.ci.1,
                s.mean_executions
            );
        }
        println!();
    }
    let truncated: u32 = records.iter().map(|r| r.truncated_draws).sum();
    println!(
        "true-pose draws outside the belief grid (redrawn): {truncated} over {} trials",
        records.len()
    );
    let mut decide: Vec<f64> = records
        .iter()
        .filter(|r| r.controller == ControllerKind::RobustIg)
        .flat_map(|r| r.decide_seconds.iter().copied())
        .collect();
    if !decide.is_empty() {
        decide.sort_by(f64::total_cmp);
        let q = |p: f64| decide[((decide.len() - 1) as f64 * p).round() as usize] * 1e3;
        println!(
            "robust-ig decision time: median {:.3} ms, p99 {:.3} ms over {} decisions",
            q(0.5),
            q(0.99),
            decide.len()
        );
    }
    println!(
        "wrote {}, {}, {}",
        trials_csv.display(),
        decisions_csv.display(),
        chart.display()
    );
    Ok(())
}
