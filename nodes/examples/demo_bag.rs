//! Writes the demo episode of `config/demo.toml` as a bag the node set would have recorded
//! (see `wrt_nodes::replay::demo`), to try `wrt_replay` without a robot or DDS:
//!
//! ```text
//! cargo run -p wrt_nodes --example demo_bag -- /tmp/demo_bag
//! cargo run -p wrt_nodes --bin wrt_replay -- /tmp/demo_bag --params-file config/belief_estimator.yaml
//! ```

#![warn(missing_docs)]

use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args_os().skip(1);
    let dir = PathBuf::from(
        args.next()
            .ok_or_else(|| anyhow::anyhow!("usage: demo_bag DIR [SCENARIO]"))?,
    );
    let scenario = args
        .next()
        .map_or_else(|| PathBuf::from("config/demo.toml"), PathBuf::from);
    let info = wrt_nodes::replay::demo::write_demo_bag(&dir, &scenario)?;
    println!("{}: {} messages", dir.display(), info.message_count);
    Ok(())
}
