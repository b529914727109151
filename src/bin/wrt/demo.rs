//! `wrt demo`: the scripted episode of config/demo.toml, printed step by step.

use anyhow::Context;
use std::path::PathBuf;
use wrt::probe::ProbeRun;

const DEFAULT_SCENARIO: &str = include_str!("../../../config/demo.toml");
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
    let mut s: Scenario = match &args.config {
        Some(path) => wrt::config::load_toml(path)?,
        None => wrt::config::parse_toml(DEFAULT_SCENARIO, "config/demo.toml (built in)")?,
    };
    let origin = args
        .config
        .as_ref()
        .map_or("config/demo.toml".into(), |p| p.display().to_string());
    if let Some(seed) = args.seed {
        s.seed = seed;
    }
    let ep = demo::run(&s).with_context(|| format!("running {origin}"))?;
    let t = s.true_pose;
    println!(
        "true pose (hidden): x {:.3} m, y {:.3} m, theta {:.1} deg",
        t.x,
        t.y,
        t.theta.to_degrees()
    );
    println!(
        "prior: entropy {:.3} nats over {} cells (entropies in nats)",
        ep.prior.0, ep.prior.1
    );
    println!(
        "{:>4} {:<11} {:<18} {:>24} {:>9} {:>7} {:>18} {:>15} {:>7} {:>10}",
        "step",
        "mode",
        "trajectory",
        "placed at w* (m, m, deg)",
        "P(goal)",
        "FP",
        "reading",
        "H before>after",
        "cells",
        "w* error"
    );
    for (i, st) in ep.steps.iter().enumerate() {
        let p = st.placed_at;
        let reading = match st.run {
            ProbeRun::Contact { .. } => format!("contact {:.4} m", st.observed.values()[0]),
            ProbeRun::Completed => "no contact".to_string(),
            ProbeRun::Knocked => "knocked".to_string(),
        };
        let err = st.most_likely.map_or("-".into(), |m| {
            format!("{:.1} mm", 1000.0 * (m.x - t.x).hypot(m.y - t.y))
        });
        println!(
            "{:>4} {:<11} {:<18} {:>24} {:>9.3} {:>7.3} {:>18} {:>15} {:>7} {:>10}",
            i + 1,
            format!("{:?}", st.role).to_lowercase(),
            st.probe,
            format!("({:.3}, {:.3}, {:.1})", p.x, p.y, p.theta.to_degrees()),
            st.goal_probability,
            st.failure_probability,
            reading,
            format!("{:.3}>{:.3}", st.entropy.0, st.entropy.1),
            st.support,
            err
        );
        if !st.info_gains.is_empty() {
            let gains: Vec<String> = st
                .info_gains
                .iter()
                .map(|(n, g)| format!("{n} {g:.3}"))
                .collect();
            println!("     information gains: {}", gains.join(", "));
        }
    }
    println!(
        "outcome: {:?} after {} trajectories",
        ep.ending,
        ep.steps.len()
    );
    Ok(())
}
