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
    /// A folder of your own configuration files laid out as the shipped config/ (scene.toml,
    /// tables.toml, experiment.toml, wrts/<object>.toml, ...); each file it holds replaces the
    /// shipped one. Default: $WRT_CONFIG_DIR, if set.
    #[arg(long, global = true, value_name = "DIR")]
    config_dir: Option<std::path::PathBuf>,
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

/// `--controller NAME`: the library's names (`robust-ig`, ...), so that the command line, the
/// config files and the CSV files spell them alike.
fn controller_kind(name: &str) -> Result<wrt::policy::ControllerKind, String> {
    name.parse().map_err(|e: wrt::Error| e.to_string())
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
    if let Some(dir) = &cli.config_dir {
        // The library and `wrt replay`'s child read the folder from the environment.
        // SAFETY: no other thread exists yet to read the environment concurrently.
        unsafe { std::env::set_var(wrt::shipped::CONFIG_DIR_VAR, dir) };
    }
    // A mistyped folder would otherwise fall back to the shipped files without a word.
    if let Some(dir) = wrt::shipped::user_config_dir().filter(|d| !d.is_dir()) {
        let given = if cli.config_dir.is_some() {
            "--config-dir".to_owned()
        } else {
            wrt::shipped::CONFIG_DIR_VAR.to_owned()
        };
        eprintln!("error: {given} {}: not a folder", dir.display());
        return ExitCode::FAILURE;
    }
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
