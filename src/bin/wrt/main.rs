//! The `wrt` command line.

mod bench;
mod demo;
mod episode;
mod experiment;
mod render;
mod replay;
mod shipped;
mod tables;
mod wrts;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Robust belief-based execution of world-relative grasp trajectories
/// (Hsiao, Lozano-Perez, Kaelbling, WAFR 2008).
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the scripted belief-update demo on the point robot and print each step.
    Demo(demo::Args),
    /// Measure the belief update and the information gain; medians per call.
    Bench(bench::Args),
    /// Draw pictures: `wrt render scene` shows the arm, hand and object from above and the side.
    Render(render::Args),
    /// Build (or load from the cache) the off-line Omega / R tables of an object's WRT library.
    Tables(tables::Args),
    /// Run the paper's comparison of controllers at four uncertainty levels on the simulated arm.
    Experiment(experiment::Args),
    /// Run one trial of the experiment and draw each step as in the paper's Figure 2: belief,
    /// hand at the contact, likelihood of the reading, updated belief.
    Episode(episode::Args),
    /// Generate an object's information grasps (Section 3.7) and score them: robustness, IG, FP.
    Wrts(wrts::Args),
    /// Replay a recorded bag through the belief estimator and check every recorded belief
    /// (runs the wrt-replay program of the wrt_nodes crate; `wrt replay --help` for its options).
    #[command(disable_help_flag = true)]
    Replay(replay::Args),
}

fn main() -> ExitCode {
    // A reader that stops early (`wrt tables | head`) closes the pipe: end as other Unix tools
    // do, by SIGPIPE, rather than by println!'s panic on the write error.
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(a) => demo::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Render(a) => render::run(&a),
        Command::Tables(a) => tables::run(&a),
        Command::Experiment(a) => experiment::run(&a),
        Command::Wrts(a) => wrts::run(&a),
        Command::Episode(a) => episode::run(&a),
        Command::Replay(a) => replay::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
