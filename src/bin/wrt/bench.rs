//! `wrt bench`: the benchmark workloads of `wrt::bench`, timed in this process; with `--json`,
//! also the belief_estimator's path per contact (`wrt_node_bench`, of the `wrt_nodes` crate) with
//! the same budget, as `estimator_path`.

use std::time::Duration;

use anyhow::Context as _;

#[derive(clap::Args)]
pub struct Args {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Wall time to spend on each measurement, milliseconds.
    #[arg(long, default_value_t = 2000)]
    budget_ms: u64,
}

/// The program that times the belief_estimator's path (the `wrt_nodes` crate's: this crate
/// cannot link the ROS nodes' code, as for `wrt replay`).
const NODE_BENCH: &str = "wrt_node_bench";

/// The belief_estimator's path, timed by `wrt_node_bench` with the same budget: its JSON object,
/// or `None` with a note on stderr when the program is not built.
fn estimator_path(budget_ms: u64) -> anyhow::Result<Option<serde_json::Value>> {
    let exe = std::env::current_exe().ok();
    let Some(program) = crate::replay::find_program(
        NODE_BENCH,
        exe.as_deref(),
        std::env::var_os("PATH").as_deref(),
    ) else {
        eprintln!(
            "wrt bench: no {NODE_BENCH} beside this program or on PATH, so no estimator_path \
             (build it with `cargo build -p wrt_nodes --bin {NODE_BENCH}`, --release for a release wrt)"
        );
        return Ok(None);
    };
    let out = std::process::Command::new(&program)
        .args(["--budget-ms", &budget_ms.to_string()])
        .stderr(std::process::Stdio::inherit())
        .output()
        .with_context(|| format!("running {}", program.display()))?;
    if !out.status.success() {
        anyhow::bail!("{} failed ({})", program.display(), out.status);
    }
    let v = serde_json::from_slice(&out.stdout)
        .with_context(|| format!("reading the JSON of {}", program.display()))?;
    Ok(Some(v))
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let r = wrt::bench::run(Duration::from_millis(args.budget_ms));
    if args.json {
        let mut v = serde_json::to_value(&r)?;
        v["estimator_path"] = estimator_path(args.budget_ms)?.unwrap_or(serde_json::Value::Null);
        println!("{v}");
        return Ok(());
    }
    let ms = |t: &wrt::bench::Timing| {
        format!(
            "{:>10.3} ms  (p10 {:.3}, p90 {:.3}, n={})",
            t.median_ns / 1e6,
            t.p10_ns / 1e6,
            t.p90_ns / 1e6,
            t.samples
        )
    };
    println!("grid: {} cells (medians per call)", r.grid_cells);
    println!("update, dense            {}", ms(&r.update_dense));
    println!("baseline, scalar exp     {}", ms(&r.gaussian_pass_scalar));
    println!(
        "baseline, vector exp     {}",
        ms(&r.gaussian_pass_vectorised)
    );
    println!(
        "update / vector baseline: {:.2}x",
        r.update_dense_over_vectorised
    );
    println!("update, 10% support      {}", ms(&r.update_sparse_10pct));
    println!(
        "IG, 50k cells ({} obs)  {}",
        r.info_gain_50k_classes,
        ms(&r.info_gain_50k)
    );
    println!("IG fast, 2k cells        {}", ms(&r.info_gain_fast_2k));
    println!("IG naive, 2k cells       {}", ms(&r.info_gain_naive_2k));
    println!(
        "naive / fast at 2k: {:.0}x, |difference| {:.1e} nats",
        r.naive_over_fast_2k, r.info_gain_2k_abs_diff
    );
    Ok(())
}
