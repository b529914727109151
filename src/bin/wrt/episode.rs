//! `wrt episode`: one trial of `wrt experiment`, step by step, as a table and as the picture
//! sequence of the paper's Figure 2 (one picture per executed trajectory).

use anyhow::{Context, bail};
use std::path::PathBuf;
use wrt::belief::Observation;
use wrt::experiment;
use wrt::policy::ControllerKind;
use wrt::policy::{replay, updates_belief};
use wrt::render::belief::BeliefPicture;
use wrt::render::episode::{StepPicture, contact_picture, step_png};

#[derive(clap::Args)]
pub struct Args {
    /// The object (`box`, `pitcher`); its library is the shipped config/wrts/<object>.toml.
    #[arg(long)]
    object: String,
    /// The uncertainty level, 1-based: 1..4 are the paper's (1 cm/3 deg ... 5 cm/30 deg).
    #[arg(long)]
    level: usize,
    /// The controller.
    #[arg(long, default_value = "robust-ig", value_parser = crate::controller_kind)]
    controller: ControllerKind,
    /// Master seed, as for `wrt experiment --seed` (default: the config's).
    #[arg(long)]
    seed: Option<u64>,
    /// Which trial of that seed and level (0 is the first trial `wrt experiment` runs).
    #[arg(long, default_value_t = 0)]
    trial: usize,
    /// Where the pictures go (step-01.png, step-02.png, ...).
    #[arg(long, default_value = "episode-out")]
    out: PathBuf,
    /// Side of one belief panel, pixels.
    #[arg(long, default_value_t = 440)]
    panel: u32,
    /// The experiment parameters (default: the shipped config/experiment.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// The table parameters (default: the shipped config/tables.toml).
    #[arg(long)]
    tables: Option<PathBuf>,
    /// Where cached tables live (default: $XDG_CACHE_HOME/wrt, else ~/.cache/wrt).
    #[arg(long)]
    cache: Option<PathBuf>,
}

/// Names of the ten touched flags of an arm observation, by bit.
const SENSORS: [&str; 10] = [
    "F1-prox", "F1-dist", "F1-tip", "F2-prox", "F2-dist", "F2-tip", "F3-prox", "F3-dist", "F3-tip",
    "palm",
];

/// The reading: which sensors touched, and where the tool stopped in the estimate's frame.
fn reading(o: &Observation) -> String {
    let touched: Vec<&str> = (0..SENSORS.len())
        .filter(|b| o.touched() & (1 << b) != 0)
        .map(|b| SENSORS[b])
        .collect();
    let v = o.values();
    let at = if v.len() >= 3 {
        // Rounding leaves "-0.000" for tiny negatives; the sign says nothing there.
        let m = |x: f64| format!("{x:+.3}").replace("-0.000", "+0.000");
        format!("tool ({},{},{})", m(v[0]), m(v[1]), m(v[2]))
    } else {
        String::new()
    };
    let touched = if touched.is_empty() {
        "no contact".to_string()
    } else {
        touched.join("+")
    };
    format!("{touched} {at}")
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let mut cfg = crate::experiment::load_config(args.config.as_deref())?;
    if let Some(s) = args.seed {
        cfg.seed = s;
    }
    if args.level == 0 || args.level > cfg.levels.len() {
        bail!(
            "--level: {} is not a level of the config: 1..={} ({})",
            args.level,
            cfg.levels.len(),
            cfg.levels
                .iter()
                .map(|l| l.label())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    // Before the tables are loaded or built: a bad folder fails at once.
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let cache = crate::tables::cache_dir(args.cache.as_ref());
    let wrt::experiment::Prepared { setup, mut params } = crate::experiment::prepare(
        &args.object,
        args.config.as_deref(),
        &cfg,
        args.tables.as_deref(),
        &cache,
    )?;
    params.controllers = vec![args.controller];
    params.trials = args.trial + 1;
    let level = args.level - 1;
    let trial = experiment::run_episode(&&setup, &params, level, args.controller, args.trial)?;
    let steps = replay(
        &setup.models,
        &trial.prior,
        &trial.episode,
        updates_belief(args.controller),
    )?;

    let t = trial.true_pose;
    let wrts = setup.models.wrts();
    println!(
        "{} at level {} ({}), {} controller, seed {}, trial {}",
        args.object,
        args.level,
        cfg.levels[level].label(),
        args.controller.name(),
        cfg.seed,
        args.trial
    );
    println!(
        "true pose (hidden): x {:.3} m, y {:.3} m, theta {:.1} deg{}; prior: H {:.3} nats over {} cells",
        t.x,
        t.y,
        t.theta.to_degrees(),
        if trial.on_grid {
            ""
        } else {
            " (off the belief grid: the belief cannot hold it)"
        },
        trial.prior.entropy(),
        trial.prior.cells().len()
    );
    println!(
        "{:>4} {:<11} {:<20} {:>22} {:<44} {:>7} {:>9} {:>8} {:>8} {:>6}",
        "step",
        "mode",
        "WRT",
        "placed at (m, m, deg)",
        "reading",
        "P(goal)",
        "best goal",
        "H before",
        "H after",
        "cells"
    );
    let defaults = StepPicture::default();
    let picture = StepPicture {
        panel: args.panel,
        true_pose: Some(t),
        // Balls keep their size relative to the panel.
        balls: BeliefPicture {
            max_radius: (defaults.balls.max_radius * f64::from(args.panel)
                / f64::from(defaults.panel))
            .max(2.0),
            ..defaults.balls.clone()
        },
        ..defaults
    };
    let mut written = Vec::new();
    for (i, s) in steps.iter().enumerate() {
        let d = &s.decision;
        let p = d.planned.placed_at;
        let mode = format!("{:?}", d.planned.chosen_for).to_lowercase();
        let wrt = &wrts[d.planned.wrt];
        let best_goal = s
            .goal_probabilities
            .iter()
            .map(|g| g.1)
            .max_by(f64::total_cmp)
            .map_or("-".to_string(), |g| format!("{g:.3}"));
        println!(
            "{:>4} {:<11} {:<20} {:>22} {:<44} {:>7.3} {:>9} {:>8.3} {:>8.3} {:>6}",
            i + 1,
            mode,
            wrt.name,
            format!("({:.3}, {:.3}, {:.1})", p.x, p.y, p.theta.to_degrees()),
            reading(&d.executed.observation),
            d.planned.goal_probability,
            best_goal,
            s.prior.entropy(),
            s.posterior.entropy(),
            s.posterior.cells().len()
        );
        let (contact, _) = contact_picture(
            setup.models.simulator(),
            &setup.scene,
            wrt,
            &p,
            &t,
            picture.contact_size(),
        )?;
        let path = args.out.join(format!("step-{:02}.png", i + 1));
        let opts = StepPicture {
            title: format!(
                "{} step {}: {} ({mode}) placed at w* = ({:.3}, {:.3}, {:.1} deg); read {}",
                args.object,
                i + 1,
                wrt.name,
                p.x,
                p.y,
                p.theta.to_degrees(),
                reading(&d.executed.observation)
            ),
            ..picture.clone()
        };
        step_png(&path, s, Some(&contact), &opts)?;
        written.push(path);
    }
    println!(
        "outcome: {:?} after {} trajectories",
        trial.episode.ending,
        trial.episode.executions()
    );
    for p in &written {
        println!("wrote {}", p.display());
    }
    Ok(())
}
