//! `bag_recorder`: records the node set's topics into a rosbag2 MCAP bag folder.
//!
//! ```text
//! bag_recorder [--output DIR] [--topics /a,/b] [--definitions DIR]...
//!              [--ros-args [-r from:=to] [-r __ns:=/ns] [-r __node:=name] [-p name:=value]
//!                          [--params-file file.yaml] [--log-level level]]
//! bag_recorder --reindex DIR
//! ```
//!
//! Subscribes (raw, undecoded) to each listed topic once DDS discovery shows a publisher of it,
//! with that publisher's type and a QoS that matches it (transient-local when every publisher
//! is latched). SIGINT or SIGTERM finishes the MCAP summary and writes `metadata.yaml`; a
//! SIGKILL loses at most the open chunk (see `wrt_nodes::bag::BagWriter`), and
//! `--reindex DIR` makes such a bag whole again.
//!
//! The node glue is the shared one (`wrt_nodes::ros`): the domain is `ROS_DOMAIN_ID`, the
//! parameters (`output`, `topics`, `definitions`, `chunk_bytes`, `chunk_messages`,
//! `chunk_interval`) come from `--params-file` (e.g. `config/bag_recorder.yaml`) and `-p`, the
//! topic names are resolved with the node's namespace and `-r` remaps, and progress goes to
//! `/rosout` and the console. The plain flags `--output`, `--topics` and `--definitions` are
//! shorthands that win over (for `--definitions`: add to) the parameters. The program is
//! `wrt_nodes::bag::recorder::main`.

#![warn(missing_docs)]

use std::process::ExitCode;

fn main() -> ExitCode {
    match wrt_nodes::bag::recorder::main(std::env::args().skip(1)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bag_recorder: {e:#}");
            ExitCode::FAILURE
        }
    }
}
