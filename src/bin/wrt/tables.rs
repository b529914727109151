//! `wrt tables`: build (or load from the cache) the off-line tables of an object's WRT library.

use anyhow::Context;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::path::PathBuf;
use wrt::experiment::ArmFiles;
use wrt::policy::Outcome;

#[derive(clap::Args)]
pub struct Args {
    /// The object (`box`, `pitcher`); its library is the shipped config/wrts/<object>.toml.
    #[arg(long)]
    object: String,
    /// The WRT library (default: config/wrts/<object>.toml).
    #[arg(long)]
    wrts: Option<PathBuf>,
    /// The table parameters (default: the shipped config/tables.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Where cached tables live (default: $XDG_CACHE_HOME/wrt, else ~/.cache/wrt).
    #[arg(long)]
    cache: Option<PathBuf>,
}

pub fn cache_dir(explicit: Option<&PathBuf>) -> PathBuf {
    if let Some(p) = explicit {
        return p.clone();
    }
    wrt::model::cache::default_dir()
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let files = ArmFiles {
        tables: crate::shipped::path_or(args.config.as_deref(), wrt::shipped::TABLES).into(),
        library: args.wrts.clone(),
        ..ArmFiles::shipped(&args.object)
    };
    let parts = files.load()?;
    let (library, lib_origin) = (&parts.library, &parts.library_origin);
    let cache = cache_dir(args.cache.as_ref());
    let cells = parts.tables.relative_grid()?.len() as u64;

    let multi = MultiProgress::new();
    let style = ProgressStyle::with_template(
        "{prefix:>22} [{bar:30}] {pos}/{len} cells {per_sec} eta {eta}",
    )
    .expect("a valid template")
    .progress_chars("=> ");
    let bars: Vec<ProgressBar> = library
        .wrts
        .iter()
        .map(|w| {
            let b = multi.add(ProgressBar::new(cells).with_style(style.clone()));
            b.set_prefix(w.name.clone());
            b
        })
        .collect();
    let loaded = parts
        .load_tables(&cache, &|i, n| bars[i].set_position(n))
        .with_context(|| format!("building the tables of {lib_origin}"))?;
    bars.iter().for_each(ProgressBar::finish_and_clear);

    println!(
        "tables of {} ({} relative transforms each), cache {}",
        lib_origin,
        cells,
        cache.display()
    );
    println!(
        "{:<22} {:<11} {:>9} {:>9} {:>8} {:>8} {:>9} {:>12} {:>10}",
        "wrt", "role", "obs", "goal", "ended", "failed", "seconds", "exec/s", "source"
    );
    for (w, l) in library.wrts.iter().zip(&loaded) {
        let t = &l.table;
        let (mut goal, mut ended, mut failed) = (0, 0, 0);
        for c in 0..t.grid().len() as u32 {
            match t.lookup(&t.grid().center(c)).1 {
                Outcome::Ended { goal: true } => goal += 1,
                Outcome::Ended { goal: false } => ended += 1,
                Outcome::Failed => failed += 1,
            }
        }
        let (rate, source) = match &l.rebuilt {
            Some(miss) => (
                format!("{:.0}", cells as f64 / l.seconds),
                format!("built ({miss:?})"),
            ),
            None => ("-".into(), "cache".into()),
        };
        println!(
            "{:<22} {:<11} {:>9} {:>9} {:>8} {:>8} {:>9.2} {:>12} {:>10}",
            w.name,
            format!("{:?}", w.role).to_lowercase(),
            t.observations().len(),
            goal,
            ended,
            failed,
            l.seconds,
            rate,
            source
        );
    }
    if let Some(peak) = peak_rss_mb() {
        println!("peak resident memory: {peak:.0} MB");
    }
    Ok(())
}

/// The process's peak resident set size (Linux `VmHWM`), megabytes.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}
