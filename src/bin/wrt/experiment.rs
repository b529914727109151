//! `wrt experiment`: the paper's comparison of controllers at four uncertainty levels on the
//! simulated arm, as a table, CSV files and a Figure 4 style bar chart.

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use wrt::experiment::{self, ArmFiles, ExperimentConfig, ExperimentParams, Prepared};
use wrt::policy::ControllerKind;

#[derive(clap::Args)]
pub struct Args {
    /// The object (`box`, `pitcher`); its library is the shipped config/wrts/<object>.toml.
    #[arg(long, required_unless_present = "bench")]
    object: Option<String>,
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
    /// The table parameters (default: the shipped config/tables.toml).
    #[arg(long)]
    tables_config: Option<PathBuf>,
    /// Benchmark the full run instead (both objects, every controller and level of the config,
    /// its trials; tables loaded or built first, untimed) and print one JSON object.
    #[arg(long, conflicts_with_all = ["object", "quick"])]
    bench: bool,
}

/// The experiment config of `path`, or the shipped `config/experiment.toml`.
pub fn load_config(path: Option<&Path>) -> anyhow::Result<ExperimentConfig> {
    Ok(ExperimentConfig::load(crate::shipped::path_or(
        path,
        wrt::shipped::EXPERIMENT,
    ))?)
}

fn load_args_config(args: &Args) -> anyhow::Result<ExperimentConfig> {
    let mut cfg = load_config(args.config.as_deref())?;
    if args.quick {
        cfg = cfg.quick();
    }
    if let Some(t) = args.trials {
        cfg.trials = t;
    }
    if let Some(s) = args.seed {
        cfg.seed = s;
    }
    Ok(cfg)
}

/// The simulated arm with `object`'s library (config/wrts/<object>.toml), its tables (built or
/// loaded from `cache`), and the experiment's parameters `cfg` (the file `experiment`, as
/// overridden on the command line) for it.
pub fn prepare(
    object: &str,
    experiment: Option<&Path>,
    cfg: &ExperimentConfig,
    tables_config: Option<&Path>,
    cache: &Path,
) -> anyhow::Result<Prepared> {
    let files = ArmFiles {
        experiment: crate::shipped::path_or(experiment, wrt::shipped::EXPERIMENT).into(),
        tables: crate::shipped::path_or(tables_config, wrt::shipped::TABLES).into(),
        ..ArmFiles::shipped(object)
    };
    let mut parts = files.load()?;
    parts.experiment = cfg.clone();
    parts
        .prepare(cache, &|_, _| {})
        .with_context(|| format!("the tables of {}", parts.library_origin))
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let cfg = load_args_config(args)?;
    let cache = crate::tables::cache_dir(args.cache.as_ref());
    let (experiment, tables) = (args.config.as_deref(), args.tables_config.as_deref());
    if args.bench {
        return bench(experiment, &cfg, tables, &cache);
    }
    let object = args
        .object
        .as_deref()
        .expect("clap requires --object without --bench");
    let Prepared { setup, params } = prepare(object, experiment, &cfg, tables, &cache)?;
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
    let trials_csv = args.out.join(format!("{}-trials.csv", object));
    let decisions_csv = args.out.join(format!("{}-decisions.csv", object));
    let chart = args.out.join(format!("{}-success.png", object));
    experiment::write_trials_csv(&trials_csv, &records)?;
    experiment::write_decisions_csv(&decisions_csv, &records)?;
    let summaries = experiment::summarise(&records);
    experiment::bar_chart_png(
        &chart,
        &format!("{}: success rate by controller", object),
        &params.levels,
        &summaries,
    )?;

    println!(
        "{}: {} trials per cell, seed {}, {:.1} s ({:.0} trials/s)",
        object,
        params.trials,
        params.seed,
        seconds,
        records.len() as f64 / seconds
    );
    let cell = |c: ControllerKind, li: usize| {
        summaries
            .iter()
            .find(|s| s.controller == c && s.level == li)
            .expect("every cell ran")
    };
    print!("{:<14}", "controller");
    for l in &params.levels {
        print!(" {:>26}", l.label());
    }
    println!();
    for c in &params.controllers {
        print!("{:<14}", c.name());
        for (li, _) in params.levels.iter().enumerate() {
            let s = cell(*c, li);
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
    // Every controller of a level runs the same true poses: the first one's cells give the counts.
    if let Some(&first) = params.controllers.first() {
        let counts: Vec<String> = params
            .levels
            .iter()
            .enumerate()
            .map(|(li, l)| format!("{} {}", l.label(), cell(first, li).off_grid))
            .collect();
        println!(
            "true poses off the belief grid (run and scored like the others): {} of {} per level",
            counts.join(", "),
            params.trials
        );
    }
    if summaries.iter().any(|s| s.off_grid > 0) {
        for &c in &params.controllers {
            let cells: Vec<String> = (0..params.levels.len())
                .map(|li| {
                    let s = cell(c, li);
                    format!("{}/{}", s.off_grid_successes, s.off_grid)
                })
                .collect();
            println!(
                "{:<14} successes off the grid: {}",
                c.name(),
                cells.join(", ")
            );
        }
    }
    for line in uncovered_summary(&params.controllers, &records) {
        println!("{line}");
    }
    for c in &params.controllers {
        let mut causes: BTreeMap<&str, usize> = BTreeMap::new();
        for r in records.iter().filter(|r| r.controller == *c && !r.success) {
            *causes.entry(r.ending.name()).or_default() += 1;
        }
        let listed: Vec<String> = causes.iter().map(|(k, n)| format!("{k} {n}")).collect();
        if !listed.is_empty() {
            println!("{:<14} failures: {}", c.name(), listed.join(", "));
        }
    }
    let decide = decision_seconds(&records);
    if !decide.is_empty() {
        println!(
            "robust-ig decision time: median {:.3} ms, p99 {:.3} ms over {} decisions",
            quantile(&decide, 0.5) * 1e3,
            quantile(&decide, 0.99) * 1e3,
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

/// Controller 5's decision wall times, sorted.
/// Per controller that updates a belief with its readings (the robust ones): how many of its
/// decisions placed a trajectory where some of the belief's mass lay beyond the trajectory's
/// table, and how much mass that was. The open-loop controllers never update theirs, so what
/// their prior holds beyond the tables changes nothing.
fn uncovered_summary(
    controllers: &[ControllerKind],
    records: &[experiment::TrialRecord],
) -> Vec<String> {
    let mut lines = Vec::new();
    let updating = controllers
        .iter()
        .filter(|c| matches!(c, ControllerKind::Robust | ControllerKind::RobustIg));
    for c in updating {
        let u: Vec<f64> = records
            .iter()
            .filter(|r| r.controller == *c)
            .flat_map(|r| r.uncovered.iter().copied())
            .collect();
        if u.is_empty() {
            continue;
        }
        let touched = u.iter().filter(|&&m| m > 0.0).count();
        let max = u.iter().copied().fold(0.0, f64::max);
        let mean = u.iter().sum::<f64>() / u.len() as f64;
        lines.push(format!(
            "{:<14} mass beyond the tables: {touched} of {} decisions, mean {mean:.2e}, max {max:.2e}",
            c.name(),
            u.len()
        ));
    }
    lines
}

fn decision_seconds(records: &[experiment::TrialRecord]) -> Vec<f64> {
    let mut d: Vec<f64> = records
        .iter()
        .filter(|r| r.controller == ControllerKind::RobustIg)
        .flat_map(|r| r.decide_seconds.iter().copied())
        .collect();
    d.sort_by(f64::total_cmp);
    d
}

/// The `p` quantile of sorted, non-empty `v` (nearest rank).
fn quantile(v: &[f64], p: f64) -> f64 {
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// The objects of the paper's full run.
const BENCH_OBJECTS: [&str; 2] = ["box", "pitcher"];

/// `wrt experiment --bench`: the full run of both objects after their tables are loaded, and
/// as a baseline the open-loop controller alone over the same levels and trials; one JSON line.
fn bench(
    experiment: Option<&Path>,
    cfg: &ExperimentConfig,
    tables_config: Option<&Path>,
    cache: &Path,
) -> anyhow::Result<()> {
    let mut prepared = Vec::new();
    for object in BENCH_OBJECTS {
        prepared.push(prepare(object, experiment, cfg, tables_config, cache)?);
    }
    let (mut trials, mut seconds, mut decide) = (0usize, 0.0, Vec::new());
    let (mut base_trials, mut base_seconds) = (0usize, 0.0);
    let mut per_object = Vec::new();
    for (object, p) in BENCH_OBJECTS.iter().zip(&prepared) {
        let start = std::time::Instant::now();
        let records = experiment::run(&&p.setup, &p.params, &|_| {})?;
        let s = start.elapsed().as_secs_f64();
        let baseline = ExperimentParams {
            controllers: vec![ControllerKind::OpenLoop],
            ..p.params.clone()
        };
        let start = std::time::Instant::now();
        let base = experiment::run(&&p.setup, &baseline, &|_| {})?;
        let b = start.elapsed().as_secs_f64();
        per_object.push(serde_json::json!({
            "object": object,
            "trials": records.len(),
            "seconds": s,
            "trials_per_second": records.len() as f64 / s,
            "open_loop_trials_per_second": base.len() as f64 / b,
        }));
        trials += records.len();
        seconds += s;
        base_trials += base.len();
        base_seconds += b;
        decide.extend(decision_seconds(&records));
    }
    decide.sort_by(f64::total_cmp);
    let ms = |p: f64| {
        if decide.is_empty() {
            f64::NAN
        } else {
            quantile(&decide, p) * 1e3
        }
    };
    let rate = trials as f64 / seconds;
    let base_rate = base_trials as f64 / base_seconds;
    let report = serde_json::json!({
        "objects": BENCH_OBJECTS,
        "controllers": cfg.controllers.iter().map(|c| c.name()).collect::<Vec<_>>(),
        "levels": cfg.levels.len(),
        "trials_per_cell": cfg.trials,
        "threads": rayon::current_num_threads(),
        "trials": trials,
        "seconds": seconds,
        "trials_per_second": rate,
        "robust_ig_decisions": decide.len(),
        "robust_ig_decision_median_ms": ms(0.5),
        "robust_ig_decision_p99_ms": ms(0.99),
        "open_loop_trials_per_second": base_rate,
        "open_loop_over_full_rate": base_rate / rate,
        "per_object": per_object,
    });
    println!("{report}");
    Ok(())
}
