//! `wrt_node_bench`: the belief_estimator's path per contact, timed step by step on both backends
//! against the core's update in the same process ([`wrt_nodes::estimator::path`]), as one JSON
//! object on stdout. `wrt bench --json` runs it and includes its object as `estimator_path`.
//!
//! ```text
//! wrt_node_bench [--budget-ms 2000] [--object pitcher] [--cache DIR]
//! ```

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context as _;
use clap::Parser;
use wrt_nodes::estimator::path;

/// Times the belief_estimator's path per contact (decode, observation, the core's update, the
/// handler, the outputs, encoding) on the probe and arm backends; prints one JSON object.
#[derive(Parser)]
#[command(name = "wrt_node_bench")]
struct Args {
    /// Wall time to spend on each measurement, milliseconds.
    #[arg(long, default_value_t = 2000)]
    budget_ms: u64,
    /// The arm backend's object (its tables are built into the cache when missing).
    #[arg(long, default_value = "pitcher")]
    object: String,
    /// The table cache (default: $XDG_CACHE_HOME/wrt, else ~/.cache/wrt).
    #[arg(long)]
    cache: Option<PathBuf>,
}

fn report(t: &path::PathTimings) -> serde_json::Value {
    let mut v = serde_json::to_value(t).expect("timings serialise");
    v["overhead_over_update"] = serde_json::json!(t.overhead_over_update());
    v["floor_over_update"] = serde_json::json!(t.floor_over_update());
    v
}

fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    let budget = Duration::from_millis(a.budget_ms);
    let mut probe =
        path::probe(std::path::Path::new(wrt::shipped::DEMO)).context("the probe workload")?;
    let cache = a.cache.unwrap_or_else(wrt::model::cache::default_dir);
    let mut arm = path::arm(&a.object, &cache).context("the arm workload")?;
    let out = serde_json::json!({
        "probe": report(&probe.timings(budget)),
        "arm": report(&arm.timings(budget)),
        "arm_object": a.object,
    });
    println!("{out}");
    Ok(())
}
