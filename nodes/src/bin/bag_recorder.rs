//! `bag_recorder`: records the node set's topics into a rosbag2 MCAP bag folder.
//!
//! ```text
//! bag_recorder --output DIR [--topics /a,/b] [--definitions DIR]... [--params-file FILE]
//!              [--chunk-bytes N] [--chunk-messages N] [--chunk-interval SECONDS]
//! bag_recorder --reindex DIR
//! ```
//!
//! Subscribes (raw, undecoded) to each listed topic once DDS discovery shows a publisher of it,
//! with that publisher's type and a QoS that matches it (transient-local when every publisher
//! is latched). SIGINT or SIGTERM finishes the MCAP summary and writes `metadata.yaml`; a
//! SIGKILL loses at most the open chunk (see `wrt_nodes::bag::BagWriter`), and
//! `--reindex DIR` makes such a bag whole again. The domain is `ROS_DOMAIN_ID` (default 0).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context as _, Result, bail};
use clap::Parser;
use futures::StreamExt;
use serde::Deserialize;
use wrt_nodes::bag::dds::{self, RawReader};
use wrt_nodes::bag::{
    BagInfo, BagWriter, Definitions, ErrorKind, TopicId, TopicSpec, WriterOptions, reindex,
};

/// The node set's topics, recorded when no `--topics` / `topics` parameter is given.
const DEFAULT_TOPICS: &[&str] = &[
    "/wrt/initial_estimate",
    "/wrt/trajectory_command",
    "/wrt/contact_observation",
    "/wrt/belief",
    "/wrt/pose_estimate",
    "/wrt/belief_markers",
    "/wrt/execution_status",
    "/wam/joint_states",
    "/wam/pose",
    "/bhand/joint_states",
];

/// How often discovery is polled for new publishers.
const DISCOVERY_PERIOD: Duration = Duration::from_millis(100);
/// Keep-last depth of every raw reader: deep enough for bursts at 500 Hz.
const READER_DEPTH: i32 = 1000;

#[derive(Debug, Parser)]
#[command(
    name = "bag_recorder",
    about = "Record ROS 2 topics into a rosbag2 MCAP bag folder"
)]
struct Cli {
    /// The bag folder to create (must not exist, or be empty).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Comma-separated absolute topic names (default: the node set's topics).
    #[arg(long, value_delimiter = ',')]
    topics: Option<Vec<String>>,
    /// Folders of extra .msg definitions laid out as PKG/msg/TYPE.msg (e.g. a ROS share/ folder).
    #[arg(long)]
    definitions: Vec<PathBuf>,
    /// ROS 2 params file (`bag_recorder: ros__parameters: {...}`); flags override it.
    #[arg(long)]
    params_file: Option<PathBuf>,
    /// A chunk closes at this many bytes.
    #[arg(long)]
    chunk_bytes: Option<u64>,
    /// A chunk closes at this many messages.
    #[arg(long)]
    chunk_messages: Option<u64>,
    /// A chunk closes when its first message is this many seconds old.
    #[arg(long)]
    chunk_interval: Option<f64>,
    /// Rebuild the summary and metadata.yaml of a bag whose recorder was killed, then exit.
    #[arg(long, conflicts_with_all = ["output", "topics"])]
    reindex: Option<PathBuf>,
}

/// The `ros__parameters` of the params file; every field optional.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    output: Option<String>,
    topics: Option<Vec<String>>,
    definitions: Option<Vec<String>>,
    chunk_bytes: Option<u64>,
    chunk_messages: Option<u64>,
    chunk_interval: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct NodeParams {
    #[serde(rename = "ros__parameters")]
    ros_parameters: Params,
}

// To be replaced by the shared node glue (nodes/src/ros/) when the branches merge: this splits
// off `--ros-args ... [--]` and understands only `--params-file FILE` inside it.
fn split_ros_args(args: Vec<String>) -> (Vec<String>, Option<PathBuf>) {
    let mut own = Vec::new();
    let mut params = None;
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        if a == "--ros-args" {
            while let Some(r) = it.next() {
                match r.as_str() {
                    "--" => break,
                    "--params-file" => params = it.next().map(PathBuf::from),
                    _ => {}
                }
            }
        } else {
            own.push(a);
        }
    }
    (own, params)
}

fn read_params(path: &Path) -> Result<Params> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let mut nodes: BTreeMap<String, NodeParams> =
        serde_saphyr::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    for key in ["bag_recorder", "/bag_recorder", "/**"] {
        if let Some(p) = nodes.remove(key) {
            return Ok(p.ros_parameters);
        }
    }
    bail!("{}: no `bag_recorder:` (or `/**:`) section", path.display())
}

/// Everything the recorder runs with, after flags, params file and defaults.
#[derive(Debug)]
struct Config {
    output: PathBuf,
    topics: BTreeSet<String>,
    definitions: Vec<PathBuf>,
    writer: WriterOptions,
}

fn config(cli: Cli, ros_params: Option<PathBuf>) -> Result<Config> {
    let params = match cli.params_file.or(ros_params) {
        Some(p) => read_params(&p)?,
        None => Params::default(),
    };
    let output = cli
        .output
        .or(params.output.filter(|s| !s.is_empty()).map(PathBuf::from))
        .unwrap_or_else(|| {
            let t = SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .unwrap_or_default();
            PathBuf::from(format!("rosbag2_{}", t.as_secs()))
        });
    let topics: BTreeSet<String> = cli
        .topics
        .or(params.topics)
        .unwrap_or_else(|| DEFAULT_TOPICS.iter().map(|s| (*s).to_owned()).collect())
        .into_iter()
        .filter(|t| !t.is_empty())
        .collect();
    for t in &topics {
        wrt_nodes::bag::check_topic_name(t)?;
    }
    if topics.is_empty() {
        bail!("topics: the list is empty");
    }
    let mut definitions: Vec<PathBuf> = params
        .definitions
        .unwrap_or_default()
        .into_iter()
        .map(PathBuf::from)
        .collect();
    definitions.extend(cli.definitions);
    let d = WriterOptions::default();
    let interval = cli.chunk_interval.or(params.chunk_interval);
    let chunk_interval = match interval {
        None => d.chunk_interval,
        Some(s) if s.is_finite() && s > 0.0 && s < 1e6 => Duration::from_secs_f64(s),
        Some(s) => bail!("chunk_interval: {s} is not a positive number of seconds"),
    };
    let writer = WriterOptions {
        chunk_bytes: cli
            .chunk_bytes
            .or(params.chunk_bytes)
            .unwrap_or(d.chunk_bytes),
        chunk_messages: cli
            .chunk_messages
            .or(params.chunk_messages)
            .unwrap_or(d.chunk_messages),
        chunk_interval,
    };
    writer.validate()?;
    Ok(Config {
        output,
        topics,
        definitions,
        writer,
    })
}

enum Cmd {
    Add(
        TopicSpec,
        tokio::sync::oneshot::Sender<wrt_nodes::bag::Result<TopicId>>,
    ),
    Write(TopicId, u64, Vec<u8>),
    Stop(tokio::sync::oneshot::Sender<wrt_nodes::bag::Result<BagInfo>>),
}

/// The writer thread: owns the bag, closes chunks on time, finishes on `Stop`.
fn writer_thread(mut w: BagWriter, defs: Definitions, rx: mpsc::Receiver<Cmd>, tick: Duration) {
    let mut warned = false;
    loop {
        match rx.recv_timeout(tick) {
            Ok(Cmd::Add(spec, reply)) => {
                let _ = reply.send(w.add_topic(&defs, spec));
            }
            Ok(Cmd::Write(t, log_time, data)) => {
                if let Err(e) = w.write(t, log_time, &data) {
                    if e.kind() != ErrorKind::Invalid {
                        eprintln!("bag_recorder: {e}; stopping");
                        return;
                    }
                    if !warned {
                        eprintln!("bag_recorder: skipped a message: {e}");
                        warned = true;
                    }
                }
            }
            Ok(Cmd::Stop(reply)) => {
                let _ = reply.send(w.finish());
                return;
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let _ = w.finish();
                return;
            }
        }
        if let Err(e) = w.flush_due(Instant::now()) {
            eprintln!("bag_recorder: {e}; stopping");
            return;
        }
    }
}

fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

async fn read_topic(reader: RawReader, topic: TopicId, tx: mpsc::Sender<Cmd>) {
    let stream = reader.as_async_stream();
    futures::pin_mut!(stream);
    while let Some(r) = stream.next().await {
        match r {
            Ok(dcc) => {
                if tx
                    .send(Cmd::Write(topic, now_ns(), dcc.into_value().0))
                    .is_err()
                {
                    return;
                }
            }
            Err(e) => eprintln!("bag_recorder: read: {e:?}"),
        }
    }
}

fn domain_id() -> Result<u16> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(s) if s.trim().is_empty() => Ok(0),
        Ok(s) => match s.trim().parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => bail!("ROS_DOMAIN_ID={s:?} is not a domain id (0..232)"),
        },
    }
}

async fn record(cfg: Config) -> Result<()> {
    let mut defs = Definitions::new();
    for d in &cfg.definitions {
        let r = defs.add_dir(d)?;
        eprintln!("bag_recorder: {} definitions from {}", r.added, d.display());
        for e in r.skipped {
            eprintln!("bag_recorder: skipped {e}");
        }
    }
    let domain = domain_id()?;
    let writer = BagWriter::create(&cfg.output, cfg.writer)?;
    eprintln!("bag_recorder: writing {}", writer.path().display());

    // To be replaced by the shared participant glue (nodes/src/ros/) when the branches merge.
    let ctx =
        ros2_client::Context::with_options(ros2_client::ContextOptions::new().domain_id(domain))
            .map_err(|e| anyhow::anyhow!("DDS participant on domain {domain}: {e:?}"))?;
    let mut node = ctx
        .new_node(
            ros2_client::NodeName::new("/", "bag_recorder")
                .map_err(|e| anyhow::anyhow!("node name: {e:?}"))?,
            ros2_client::NodeOptions::new().enable_rosout(false),
        )
        .map_err(|e| anyhow::anyhow!("node: {e:?}"))?;
    let spinner = node
        .spinner()
        .map_err(|e| anyhow::anyhow!("spinner: {e:?}"))?;
    tokio::spawn(spinner.spin());
    let dp = ctx.domain_participant();
    let subscriber = dp
        .create_subscriber(&dds::reader_qos(&[], READER_DEPTH))
        .map_err(|e| anyhow::anyhow!("subscriber: {e:?}"))?;

    let (tx, rx) = mpsc::channel();
    let tick = (cfg.writer.chunk_interval / 4).max(Duration::from_millis(5));
    let thread = std::thread::spawn(move || writer_thread(writer, defs, rx, tick));

    let mut sigint = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::interrupt())?;
    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    let mut done: BTreeSet<String> = BTreeSet::new();
    let mut tasks = Vec::new();
    let mut poll = tokio::time::interval(DISCOVERY_PERIOD);
    loop {
        tokio::select! {
            _ = sigint.recv() => break,
            _ = sigterm.recv() => break,
            _ = poll.tick() => {}
        }
        let found = dds::discovered_publishers(&dp);
        let pending: Vec<&String> = cfg.topics.iter().filter(|t| !done.contains(*t)).collect();
        for topic in pending {
            let Some(pubs) = found.get(topic) else {
                continue;
            };
            done.insert(topic.clone());
            let type_name = pubs[0].type_name.clone();
            let offered: Vec<_> = pubs.iter().map(|p| p.qos.clone()).collect();
            let (reply, answer) = tokio::sync::oneshot::channel();
            let spec = TopicSpec {
                name: topic.clone(),
                type_name: type_name.clone(),
                qos: offered.clone(),
            };
            if tx.send(Cmd::Add(spec, reply)).is_err() {
                bail!("the bag writer stopped");
            }
            let id = match answer.await {
                Ok(Ok(id)) => id,
                Ok(Err(e)) => {
                    eprintln!("bag_recorder: not recording {topic}: {e}");
                    continue;
                }
                Err(_) => bail!("the bag writer stopped"),
            };
            let qos = dds::reader_qos(&offered, READER_DEPTH);
            let reader = match dds::raw_reader(&dp, &subscriber, topic, &type_name, &qos) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("bag_recorder: not recording {topic}: {e}");
                    continue;
                }
            };
            eprintln!("bag_recorder: recording {topic} ({type_name})");
            tasks.push(tokio::spawn(read_topic(reader, id, tx.clone())));
        }
        if thread.is_finished() {
            bail!("the bag writer stopped");
        }
    }
    for t in &tasks {
        t.abort();
    }
    let (reply, answer) = tokio::sync::oneshot::channel();
    tx.send(Cmd::Stop(reply)).ok();
    let info = answer.await.context("the bag writer stopped")??;
    let _ = thread.join();
    println!(
        "bag_recorder: {} messages in {}",
        info.message_count,
        cfg.output.display()
    );
    for t in &info.topics_with_message_count {
        println!(
            "bag_recorder: {} {}",
            t.topic_metadata.name, t.message_count
        );
    }
    drop(node);
    Ok(())
}

fn main() -> std::process::ExitCode {
    let (args, ros_params) = split_ros_args(std::env::args().collect());
    let cli = Cli::parse_from(args);
    let result = if let Some(dir) = cli.reindex.clone() {
        reindex(&dir).map_err(anyhow::Error::from).map(|r| {
            if let Some(why) = &r.stopped_at {
                eprintln!("bag_recorder: read up to: {why}");
            }
            println!(
                "bag_recorder: reindexed {} messages in {}",
                r.info.message_count,
                dir.display()
            );
        })
    } else {
        config(cli, ros_params).and_then(|cfg| {
            tokio::runtime::Builder::new_multi_thread()
                .worker_threads(2)
                .enable_all()
                .build()?
                .block_on(record(cfg))
        })
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bag_recorder: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cli(args: &[&str]) -> Cli {
        Cli::parse_from(std::iter::once("bag_recorder").chain(args.iter().copied()))
    }

    #[test]
    fn ros_args_are_split_off() {
        let args = [
            "x",
            "--output",
            "b",
            "--ros-args",
            "-r",
            "__node:=r",
            "--params-file",
            "p.yaml",
            "--",
            "--topics",
            "/a",
        ];
        let (own, p) = split_ros_args(args.iter().map(|s| s.to_string()).collect());
        assert_eq!(own, ["x", "--output", "b", "--topics", "/a"]);
        assert_eq!(p, Some(PathBuf::from("p.yaml")));
    }

    #[test]
    fn flags_override_the_params_file_and_defaults_fill_the_rest() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("p.yaml");
        std::fs::write(
            &p,
            "bag_recorder:\n  ros__parameters:\n    topics: [/x, /y]\n    chunk_messages: 7\n    chunk_interval: 0.25\n",
        )
        .unwrap();
        let c = config(
            cli(&["--output", "o", "--chunk-messages", "3"]),
            Some(p.clone()),
        )
        .unwrap();
        assert_eq!(c.output, PathBuf::from("o"));
        assert_eq!(c.topics, BTreeSet::from(["/x".to_owned(), "/y".to_owned()]));
        assert_eq!(c.writer.chunk_messages, 3);
        assert_eq!(c.writer.chunk_interval, Duration::from_millis(250));
        assert_eq!(c.writer.chunk_bytes, WriterOptions::default().chunk_bytes);
        let c = config(cli(&["--output", "o"]), None).unwrap();
        assert_eq!(c.topics.len(), DEFAULT_TOPICS.len());
    }

    #[test]
    fn the_shipped_params_file_parses() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/bag_recorder.yaml");
        let c = config(cli(&["--output", "o"]), Some(p)).unwrap();
        assert!(c.topics.contains("/wam/joint_states"));
    }

    #[test]
    fn bad_configuration_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let e = config(cli(&["--topics", "/a,b"]), None).unwrap_err();
        assert!(e.to_string().contains("\"b\""), "{e}");
        let e = config(cli(&["--chunk-interval=-1"]), None).unwrap_err();
        assert!(e.to_string().contains("chunk_interval"), "{e}");
        let e = config(cli(&["--chunk-messages", "0"]), None).unwrap_err();
        assert!(e.to_string().contains("chunk_messages"), "{e}");
        let p = dir.path().join("p.yaml");
        std::fs::write(&p, "other_node:\n  ros__parameters: {}\n").unwrap();
        let e = config(cli(&[]), Some(p.clone())).unwrap_err();
        assert!(e.to_string().contains("bag_recorder"), "{e}");
        std::fs::write(&p, "bag_recorder:\n  ros__parameters:\n    chunk_size: 3\n").unwrap();
        let e = config(cli(&[]), Some(p.clone())).unwrap_err();
        assert!(e.to_string().contains("chunk_size"), "{e}");
        let e = config(cli(&[]), Some(dir.path().join("missing.yaml"))).unwrap_err();
        assert!(e.to_string().contains("missing.yaml"), "{e}");
    }
}
