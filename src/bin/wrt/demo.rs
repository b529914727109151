//! `wrt demo`: the scripted episode of config/demo.toml, printed step by step.

use anyhow::Context;
use std::path::PathBuf;
use wrt::probe::demo::{self, Scenario};

#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (default: the shipped config/demo.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override the scenario's noise seed.
    #[arg(long)]
    seed: Option<u64>,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let path = crate::shipped::path_or(args.config.as_deref(), wrt::shipped::DEMO);
    let mut s: Scenario = wrt::config::load_toml(path)?;
    let origin = crate::shipped::origin(path);
    if let Some(seed) = args.seed {
        s.seed = seed;
    }
    let demo = demo::run(&s).with_context(|| format!("running {origin}"))?;
    let t = s.true_pose;
    println!(
        "true pose (hidden): x {:.3} m, y {:.3} m, theta {:.1} deg",
        t.x,
        t.y,
        t.theta.to_degrees()
    );
    println!(
        "prior: entropy {:.3} nats over {} cells (entropies in nats)",
        demo.prior.entropy(),
        demo.prior.cells().len()
    );
    println!(
        "{:>4} {:<11} {:<18} {:>24} {:>9} {:>7} {:>18} {:>8} {:>7} {:>10}",
        "step",
        "mode",
        "trajectory",
        "placed at w* (m, m, deg)",
        "P(goal)",
        "FP",
        "reading",
        "H after",
        "cells",
        "w* error"
    );
    for (i, d) in demo.episode.decisions.iter().enumerate() {
        let p = d.planned.placed_at;
        let o = &d.executed.observation;
        let reading = if o.touched() != 0 {
            format!("contact {:.4} m", o.values()[0])
        } else {
            "no contact".to_string()
        };
        // the pose the next decision is placed at is w* after this update
        let next = demo
            .episode
            .decisions
            .get(i + 1)
            .map(|n| n.planned.placed_at);
        let after = next.or_else(|| demo.episode.belief.most_likely_pose());
        let err = after.map_or("-".into(), |m| {
            format!("{:.1} mm", 1000.0 * (m.x - t.x).hypot(m.y - t.y))
        });
        println!(
            "{:>4} {:<11} {:<18} {:>24} {:>9.3} {:>7.3} {:>18} {:>8.3} {:>7} {:>10}",
            i + 1,
            format!("{:?}", d.planned.chosen_for).to_lowercase(),
            s.probes[d.planned.wrt].name,
            format!("({:.3}, {:.3}, {:.1})", p.x, p.y, p.theta.to_degrees()),
            d.planned.goal_probability,
            d.planned.failure_probability,
            reading,
            d.entropy_after,
            d.support_after,
            err
        );
        if !d.planned.info_gains.is_empty() {
            let gains: Vec<String> = d
                .planned
                .info_gains
                .iter()
                .map(|(k, g)| format!("{} {g:.3}", s.probes[*k].name))
                .collect();
            println!("     information gains: {}", gains.join(", "));
        }
    }
    println!(
        "outcome: {:?} after {} trajectories",
        demo.episode.ending,
        demo.episode.decisions.len()
    );
    Ok(())
}
