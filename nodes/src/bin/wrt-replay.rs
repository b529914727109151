//! `wrt-replay`: feeds a recorded bag's estimator inputs through the estimator again and checks
//! every recorded `/wrt/belief` (see `wrt_nodes::replay`). Also run as `wrt replay`.
//!
//! ```text
//! wrt-replay BAG [--params-file config/belief_estimator.yaml] [-p name:=value]...
//!                [--render DIR] [--ros-args [-r from:=to] [-r __node:=name] [-p ...] [--params-file ...]]
//! ```
//!
//! Exit status: 0 when every recorded belief is reproduced, 1 at the first mismatch, 2 when the
//! bag or the parameters cannot be used.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Parser;
use wrt::policy::WrtModels;
use wrt::render::belief::{BeliefPicture, belief_png};
use wrt_nodes::ErrorKind;
use wrt_nodes::estimator::node::{
    BELIEF, CONTACT_OBSERVATION, INITIAL_ESTIMATE, TRAJECTORY_COMMAND,
};
use wrt_nodes::estimator::{
    self, Backend, ContactReader, Estimator, OutputSettings, max_pending_commands, output_settings,
};
use wrt_nodes::replay::{Recorded, Recording, Replay, StepKind, TABLE_HEADER, Topics, row};
use wrt_nodes::ros::{NodeSetup, args};

/// Replays a rosbag2 bag of the belief_estimator's topics through the same estimator code and
/// checks that every recorded /wrt/belief is reproduced: the same most likely cell, the same
/// cells, probabilities within 1e-12. Prints one row per recorded input; exits 0 when all
/// match, 1 at the first mismatch, 2 when the bag or the parameters cannot be used.
///
/// The bag does not store the estimator's parameters: give them as to the node, with
/// --params-file and -p (or inside --ros-args, where -r remaps and __node apply too).
/// Beliefs are paired with the replay's by order.
#[derive(Parser, Debug)]
#[command(name = "wrt-replay", version)]
struct Cli {
    /// The bag folder (or its .mcap file).
    bag: PathBuf,
    /// A params file of the belief_estimator (e.g. config/belief_estimator.yaml); later files win.
    #[arg(long = "params-file", value_name = "FILE")]
    params_file: Vec<PathBuf>,
    /// A parameter of the belief_estimator, name:=value (e.g. model:=probe); wins over the files.
    #[arg(short = 'p', long = "param", value_name = "NAME:=VALUE")]
    param: Vec<String>,
    /// Also draw each replayed belief that was compared with a recorded one, as
    /// DIR/belief_NNN.png (NNN counts the recorded beliefs from 001); the folder is created.
    #[arg(long, value_name = "DIR")]
    render: Option<PathBuf>,
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            // The crate's errors already print their source; name each cause once.
            let mut text = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !text.contains(&c) {
                    text = format!("{text}: {c}");
                }
            }
            eprintln!("wrt-replay: error: {text}");
            ExitCode::from(2)
        }
    }
}

/// The command line: `--ros-args` blocks as the node reads them, the rest through clap; the
/// plain `--params-file` and `-p` join the ROS arguments.
fn setup() -> anyhow::Result<(Cli, NodeSetup)> {
    let argv = std::env::args_os()
        .skip(1)
        .map(|a| {
            a.into_string()
                .map_err(|a| anyhow::anyhow!("argument {a:?} is not UTF-8"))
        })
        .collect::<anyhow::Result<Vec<String>>>()?;
    let mut line = args::parse(argv).context("command line")?;
    let cli = match Cli::try_parse_from(
        std::iter::once("wrt-replay".to_owned()).chain(line.user.clone()),
    ) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let mut plain = vec!["--ros-args".to_owned()];
    for f in &cli.params_file {
        plain.push("--params-file".into());
        plain.push(f.display().to_string());
    }
    for p in &cli.param {
        plain.push("-p".into());
        plain.push(p.clone());
    }
    let plain = args::parse(plain).context("command line")?;
    line.ros.params_files.extend(plain.ros.params_files);
    line.ros.params.extend(plain.ros.params);
    line.user.clear();
    let setup = NodeSetup::new(
        wrt_nodes::estimator::node::NODE_NAME,
        estimator::params_table(),
        &line,
    )
    .context("belief_estimator parameters")?;
    Ok((cli, setup))
}

fn run() -> anyhow::Result<bool> {
    let (cli, setup) = setup()?;
    let names = &setup.names;
    let topics = Topics {
        initial_estimate: names.resolve(INITIAL_ESTIMATE)?,
        trajectory_command: names.resolve(TRAJECTORY_COMMAND)?,
        contact_observation: names.resolve(CONTACT_OBSERVATION)?,
        belief: names.resolve(BELIEF)?,
    };
    let p = &setup.params;
    let model = p.str("model")?;
    let scenario = p.str("probe_scenario")?;
    let backend = Backend::from_params(p, &|m| eprintln!("{m}"))?;
    let settings = output_settings(p)?;
    let max_commands = max_pending_commands(p)?;
    let limits = wrt_nodes::ros::params::input_limits(p)?;
    let recording = Recording::read(&cli.bag, &topics).map_err(|e| {
        let hint = (e.kind() == ErrorKind::Mcap).then_some(
            " (a bag whose recorder was killed is repaired by `bag_recorder --reindex BAG`)",
        );
        anyhow::anyhow!("{e}{}", hint.unwrap_or(""))
    })?;
    describe(&recording, model, scenario);
    match backend {
        Backend::Probe {
            models,
            grid,
            prune_below,
        } => replay(
            Estimator::new(models, grid, prune_below, max_commands).with_limits(limits),
            settings,
            &recording,
            cli.render.as_deref(),
        ),
        Backend::Arm {
            models,
            grid,
            prune_below,
        } => replay(
            Estimator::new(*models, grid, prune_below, max_commands).with_limits(limits),
            settings,
            &recording,
            cli.render.as_deref(),
        ),
    }
}

fn describe(recording: &Recording, model: &str, scenario: &str) {
    let count =
        |pick: fn(&Recorded) -> bool| recording.events.iter().filter(|e| pick(&e.message)).count();
    println!(
        "{}: {} initial estimates, {} commands, {} contacts, {} beliefs; model {model} ({scenario})",
        recording.path.display(),
        count(|m| matches!(m, Recorded::Estimate(_))),
        count(|m| matches!(m, Recorded::Command(_))),
        count(|m| matches!(m, Recorded::Contact(_))),
        count(|m| matches!(m, Recorded::Belief(_))),
    );
}

/// Prints the table (and draws the beliefs into `render`); returns whether every recorded
/// belief was reproduced.
fn replay<M: WrtModels + ContactReader>(
    est: Estimator<M>,
    settings: OutputSettings,
    recording: &Recording,
    render: Option<&Path>,
) -> anyhow::Result<bool> {
    if let Some(dir) = render {
        std::fs::create_dir_all(dir).with_context(|| format!("--render {}", dir.display()))?;
    }
    let start = recording.events.first().map_or(0, |e| e.log_time);
    println!("{TABLE_HEADER}");
    let mut replay = Replay::new(est, settings, recording);
    while let Some(step) = replay.next_step() {
        println!("{}", row(&step, start));
        if let (Some(dir), Some(_), Some(b)) = (render, step.max_dp, replay.estimator().belief()) {
            let n = replay.compared();
            let what = match step.command_id {
                Some(id) => format!("{} for command {id}", step.kind.name()),
                None => step.kind.name().to_owned(),
            };
            let picture = BeliefPicture {
                title: format!(
                    "belief {n} (step {}, {what}): entropy {:.3} nats",
                    step.index,
                    b.entropy()
                ),
                ..BeliefPicture::default()
            };
            let path = dir.join(format!("belief_{n:03}.png"));
            belief_png(&path, b, &picture)
                .with_context(|| format!("--render {}", path.display()))?;
        }
        if let wrt_nodes::replay::Verdict::Mismatch(what) = &step.verdict {
            let which = match (step.kind, step.command_id) {
                (StepKind::End, _) => "the end of the bag".to_owned(),
                (kind, Some(id)) => format!("{} for command {id}", kind.name()),
                (kind, None) => kind.name().to_owned(),
            };
            eprintln!(
                "wrt-replay: mismatch at step {} ({which}): {what}",
                step.index
            );
            return Ok(false);
        }
    }
    println!(
        "all {} recorded beliefs reproduced (largest |dp| {:.3e})",
        replay.compared(),
        replay.max_dp()
    );
    Ok(true)
}
