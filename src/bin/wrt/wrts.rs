//! `wrt wrts`: the automatic information grasps of an object (Section 3.7), scored.

use anyhow::Context;
use std::path::PathBuf;
use wrt::belief::{AxisConfig, Grid, GridConfig};
use wrt::generate::score::{self, Scores};
use wrt::generate::{self, GenerateConfig};
use wrt::robot::Robot;
use wrt::sim::Simulator;
use wrt::world::Pose2;

#[derive(clap::Args)]
pub struct Args {
    /// The object (`box`, `pitcher`, or a definition file).
    #[arg(long)]
    object: String,
    /// Generation parameters (default: the shipped config/generate.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Write the candidates as a WRT library (TOML) to this file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Half extent of the scoring region in x and y, metres (cells of 1 cm).
    #[arg(long, default_value_t = 0.05)]
    region: f64,
    /// Half extent of the scoring region in theta, radians (cells of 0.1 rad).
    #[arg(long, default_value_t = 0.3)]
    region_theta: f64,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let cfg = GenerateConfig::load(crate::shipped::path_or(
        args.config.as_deref(),
        wrt::shipped::GENERATE,
    ))?;
    let tables = crate::shipped::tables_config(None)?;
    let scene = wrt::world::Scene::shipped(&args.object)?;
    let nominal = scene.pose();
    let robot = Robot::wam_bh8();
    let generated = generate::generate(&scene, &robot, &cfg)
        .with_context(|| format!("generating information grasps for {}", args.object))?;
    let sim = Simulator::wam_bh8();
    let region = Grid::new(&GridConfig {
        nominal: Pose2::IDENTITY,
        x: AxisConfig {
            resolution: 0.01,
            half_extent: args.region,
        },
        y: AxisConfig {
            resolution: 0.01,
            half_extent: args.region,
        },
        theta: AxisConfig {
            resolution: 0.1,
            half_extent: args.region_theta,
        },
    })?;
    println!(
        "{} candidates for {} ({} face pairs); scores over {} poses around ({:.3}, {:.3}, {:.2}); IG in nats",
        generated.candidates.len(),
        args.object,
        generated.pairs.len(),
        region.len(),
        nominal.x,
        nominal.y,
        nominal.theta
    );
    println!(
        "{:<22} {:>7} {:>7} {:>11} {:>9} {:>9} {:>9} {:>7}",
        "wrt", "y (m)", "robust", "IG uniform", "x known", "y known", "FP", "route"
    );
    for c in &generated.candidates {
        let s: Scores = score::score(
            &sim,
            &scene,
            &c.wrt,
            &nominal,
            &tables.observation,
            &tables.sensor,
            &region,
        )?;
        println!(
            "{:<22} {:>7.3} {:>7.2} {:>11.3} {:>9.3} {:>9.3} {:>9.3} {:>7}",
            c.wrt.name,
            c.point.centre.y,
            c.robustness,
            s.uniform,
            s.x_known,
            s.y_known,
            s.failure_probability,
            format!("{:?}", c.route).to_lowercase()
        );
    }
    if let Some(out) = &args.out {
        let text = toml::to_string(&generated.to_library(&args.object))?;
        std::fs::write(out, text).with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
