//! `wrt bench`: the benchmark workloads of `wrt::bench`, timed in this process.

use std::time::Duration;

#[derive(clap::Args)]
pub struct Args {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Wall time to spend on each measurement, milliseconds.
    #[arg(long, default_value_t = 2000)]
    budget_ms: u64,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let r = wrt::bench::run(Duration::from_millis(args.budget_ms));
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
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
