//! `wrt experiment`: the paper's comparison of controllers at four uncertainty levels on the
//! simulated arm, as a table, CSV files and a Figure 4 style bar chart.

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use wrt::experiment::{
    self, ArmFiles, ExperimentConfig, ExperimentParams, Prepared, ReportHeader, Shard, TrialRecord,
};
use wrt::policy::ControllerKind;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    merge: Option<Merge>,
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
    /// Run only shard K of N of the trials (trial indices t with t % N == K - 1) and write its
    /// CSVs and manifest to --out as <object>-shard-K-of-N*; `wrt experiment merge` joins them.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    shard: Option<Shard>,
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
    #[arg(long, conflicts_with_all = ["object", "quick", "shard"])]
    bench: bool,
}

#[derive(clap::Subcommand)]
enum Merge {
    /// Merge the shards that `wrt experiment --shard K/N` wrote into the CSVs, table and chart
    /// of one unsharded run (refusing shards that do not fit together).
    Merge(MergeArgs),
}

#[derive(clap::Args)]
struct MergeArgs {
    /// Folders holding the shards' files (each may hold any number of shards).
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Where the merged CSV files and the chart go.
    #[arg(long, default_value = "experiment-out")]
    out: PathBuf,
}

fn parse_shard(s: &str) -> Result<Shard, String> {
    s.parse().map_err(|e: wrt::Error| e.to_string())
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
    prepare_files(&arm_files(object, experiment, tables_config), cfg, cache)
}

/// The files `object`'s arm is assembled from: the shipped ones but for `experiment` and
/// `tables_config` when given.
fn arm_files(object: &str, experiment: Option<&Path>, tables_config: Option<&Path>) -> ArmFiles {
    ArmFiles {
        experiment: crate::shipped::path_or(experiment, wrt::shipped::EXPERIMENT).into(),
        tables: crate::shipped::path_or(tables_config, wrt::shipped::TABLES).into(),
        ..ArmFiles::shipped(object)
    }
}

/// [`prepare`] from `files`.
fn prepare_files(
    files: &ArmFiles,
    cfg: &ExperimentConfig,
    cache: &Path,
) -> anyhow::Result<Prepared> {
    let mut parts = files.load()?;
    parts.experiment = cfg.clone();
    parts
        .prepare(cache, &|_, _| {})
        .with_context(|| format!("the tables of {}", parts.library_origin))
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    if let Some(Merge::Merge(m)) = &args.merge {
        return merge(m);
    }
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
    let files = arm_files(object, experiment, tables);
    let Prepared { setup, params } = prepare_files(&files, &cfg, &cache)?;
    let shard = args.shard.unwrap_or(Shard::WHOLE);
    let per_cell = (0..params.trials).filter(|&t| shard.contains(t)).count();
    let total = (params.levels.len() * params.controllers.len() * per_cell) as u64;
    let bar = ProgressBar::new(total).with_style(
        ProgressStyle::with_template("trials [{bar:40}] {pos}/{len} {per_sec} eta {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let start = std::time::Instant::now();
    let records = experiment::run_shard(&&setup, &params, shard, &|n| bar.set_position(n))?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let ran = format!(
        "ran {} trials in {seconds:.1} s ({:.0} trials/s)",
        records.len(),
        records.len() as f64 / seconds
    );
    if args.shard.is_some() {
        let written = experiment::write_shard(
            &args.out,
            object,
            &params,
            &files.digest()?,
            shard,
            &records,
        )?;
        println!(
            "{object}: shard {shard} of {} trials per cell, seed {}: {ran}",
            params.trials, params.seed
        );
        print!("{}", experiment::report_decision_times(&records));
        println!(
            "wrote {}, {}, {}",
            written.trials_csv.display(),
            written.decisions_csv.display(),
            written.manifest.display()
        );
        return Ok(());
    }
    let header = ReportHeader {
        object,
        trials: params.trials,
        seed: params.seed,
        levels: &params.levels,
        controllers: &params.controllers,
    };
    write_outputs(&args.out, &header, &records)?;
    println!("{ran}");
    Ok(())
}

/// `wrt experiment merge DIR...`: the shards' records, written and reported as one run.
fn merge(args: &MergeArgs) -> anyhow::Result<()> {
    let m = experiment::merge_shards(&args.dirs)?;
    let header = ReportHeader {
        object: &m.object,
        trials: m.trials,
        seed: m.seed,
        levels: &m.levels,
        controllers: &m.controllers,
    };
    write_outputs(&args.out, &header, &m.records)?;
    println!("merged {} shards of {} trials", m.shards, m.records.len());
    Ok(())
}

/// The trial and decision CSVs and the chart of a run in `out`, then its report on stdout:
/// the table (the same bytes for the same records), the decision times and the files written.
fn write_outputs(
    out: &Path,
    header: &ReportHeader<'_>,
    records: &[TrialRecord],
) -> anyhow::Result<()> {
    let object = header.object;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let trials_csv = out.join(format!("{object}-trials.csv"));
    let decisions_csv = out.join(format!("{object}-decisions.csv"));
    let chart = out.join(format!("{object}-success.png"));
    experiment::write_trials_csv(&trials_csv, records)?;
    experiment::write_decisions_csv(&decisions_csv, records)?;
    experiment::bar_chart_png(
        &chart,
        &format!("{object}: success rate by controller"),
        header.levels,
        &experiment::summarise(records),
    )?;
    print!("{}", experiment::report_table(header, records));
    print!("{}", experiment::report_decision_times(records));
    println!(
        "wrote {}, {}, {}",
        trials_csv.display(),
        decisions_csv.display(),
        chart.display()
    );
    Ok(())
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
    // Every belief-based controller's decision times, over both objects.
    let mut by_controller: Vec<(ControllerKind, Vec<f64>)> = cfg
        .controllers
        .iter()
        .filter(|c| wrt::policy::updates_belief(**c))
        .map(|&c| (c, Vec::new()))
        .collect();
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
        decide.extend(experiment::sorted_decision_seconds(
            &records,
            ControllerKind::RobustIg,
        ));
        for (c, seconds) in &mut by_controller {
            seconds.extend(experiment::sorted_decision_seconds(&records, *c));
        }
    }
    decide.sort_by(f64::total_cmp);
    let ms = |p: f64| experiment::nearest_rank(&decide, p).map_or(f64::NAN, |s| s * 1e3);
    let decisions: serde_json::Map<String, serde_json::Value> = by_controller
        .iter_mut()
        .map(|(c, seconds)| {
            seconds.sort_by(f64::total_cmp);
            let at = |p: f64| experiment::nearest_rank(seconds, p).map_or(f64::NAN, |s| s * 1e3);
            let summary = serde_json::json!({
                "decisions": seconds.len(),
                "median_ms": at(0.5),
                "p99_ms": at(0.99),
            });
            (c.name().to_owned(), summary)
        })
        .collect();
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
        "decision_times": decisions,
        "open_loop_trials_per_second": base_rate,
        "open_loop_over_full_rate": base_rate / rate,
        "per_object": per_object,
    });
    println!("{report}");
    Ok(())
}
