//! The recorder node: its command line and parameters, and the loop that discovers publishers,
//! subscribes to each listed topic raw and hands the samples to the writer thread.
//!
//! The binary `bag_recorder` only calls [`main`]; everything it does is here, so the
//! configuration is unit-tested without DDS.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use clap::{CommandFactory, FromArgMatches, Parser};
use futures::StreamExt;
use ros2_client::{Context, ParameterValue};

use super::dds::{self, READER_DEPTH, RawReader};
use super::{
    BagInfo, BagWriter, Definitions, NODE_NAME, TopicId, TopicSpec, WriterOptions, reindex,
};
use crate::diagnostics::{Diagnostics, RECORDER_TASK, Recording, recorder_status};
use crate::ros::log::Logger;
use crate::ros::params::{ParamKind, ParamRange, ParamSpec, ParamTable};
use crate::ros::shutdown::Signals;
use crate::ros::{NodeSetup, RosNode, args, participant};
use crate::{Error, ErrorKind, Result};

/// The topics recorded when neither `--topics` nor the `topics` parameter is given: every topic
/// a node of the set publishes ([`crate::endpoints::node_set_topics`]).
pub fn default_topics() -> Vec<&'static str> {
    crate::endpoints::node_set_topics()
}

/// How often discovery is polled for new publishers.
const DISCOVERY_PERIOD: Duration = Duration::from_millis(100);

/// The recorder's own flags (outside `--ros-args`).
#[derive(Debug, Parser)]
#[command(
    name = "bag_recorder",
    about = "Record ROS 2 topics into a rosbag2 MCAP bag folder",
    override_usage = "bag_recorder [OPTIONS] [--ros-args [-r from:=to] [-r __ns:=/ns] \
                      [-r __node:=name] [-p name:=value] [--params-file FILE] [--log-level LEVEL]]"
)]
pub struct Cli {
    /// The bag folder to create (must not exist, or be empty); wins over the `output` parameter.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Comma-separated topic names; wins over the `topics` parameter.
    #[arg(long, value_delimiter = ',')]
    pub topics: Option<Vec<String>>,
    /// Folders of extra .msg definitions laid out as PKG/msg/TYPE.msg (e.g. a ROS share/ folder),
    /// added to the `definitions` parameter.
    #[arg(long)]
    pub definitions: Vec<PathBuf>,
    /// Rebuild the summary and metadata.yaml of a bag whose recorder was killed, then exit.
    #[arg(long, conflicts_with_all = ["output", "topics"])]
    pub reindex: Option<PathBuf>,
}

impl Cli {
    /// The user arguments (outside `--ros-args`) parsed, with the parameter table in `--help`;
    /// clap prints the help or the error and exits, as for any command-line tool.
    pub fn parse_user(user: &[String]) -> Cli {
        let command = Cli::command().after_help(format!(
            "Parameters (--ros-args -p name:=value or --params-file FILE):\n{}",
            params_table().help()
        ));
        let matches = command
            .get_matches_from(std::iter::once(NODE_NAME.to_owned()).chain(user.iter().cloned()));
        Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
    }
}

/// The recorder's parameter declarations (the one place that lists them). The chunk defaults
/// are the writer's.
///
/// # Panics
/// Never: the table is checked by a unit test.
pub fn params_table() -> ParamTable {
    use ParameterValue as V;
    let d = WriterOptions::default();
    ParamTable::new(vec![
        ParamSpec {
            name: "output",
            kind: ParamKind::String,
            default: V::String(String::new()),
            range: ParamRange::Any,
            description: "the bag folder (must not exist, or be empty); empty: rosbag2_ and the Unix time in seconds",
            read_only: true,
        },
        ParamSpec {
            name: "topics",
            kind: ParamKind::StringArray,
            default: V::StringArray(default_topics().into_iter().map(str::to_owned).collect()),
            range: ParamRange::NonEmpty,
            description: "the topics to record, each once a publisher is discovered; relative names go under the namespace, -r remaps apply",
            read_only: true,
        },
        ParamSpec {
            name: "definitions",
            kind: ParamKind::StringArray,
            default: V::StringArray(vec![]),
            range: ParamRange::Any,
            description: "folders of extra .msg definitions laid out as PKG/msg/TYPE.msg",
            read_only: true,
        },
        ParamSpec {
            name: "chunk_bytes",
            kind: ParamKind::Integer,
            default: V::Integer(i64::try_from(d.chunk_bytes).unwrap_or(i64::MAX)),
            range: ParamRange::Integer { from: 1, to: 1 << 40 },
            description: "a chunk closes at this many bytes",
            read_only: true,
        },
        ParamSpec {
            name: "chunk_messages",
            kind: ParamKind::Integer,
            default: V::Integer(i64::try_from(d.chunk_messages).unwrap_or(i64::MAX)),
            range: ParamRange::Integer { from: 1, to: 1 << 40 },
            description: "a chunk closes at this many messages",
            read_only: true,
        },
        ParamSpec {
            name: "chunk_interval",
            kind: ParamKind::Double,
            default: V::Double(d.chunk_interval.as_secs_f64()),
            range: ParamRange::Double { from: 1e-3, to: 1e6 },
            description: "a chunk closes when its first message is this old (s)",
            read_only: true,
        },
        crate::diagnostics::period_param(),
    ])
    .expect("the bag_recorder's table is valid")
}

/// Everything the recorder runs with, after flags, parameters and defaults.
#[derive(Debug)]
pub struct Config {
    /// The bag folder.
    pub output: PathBuf,
    /// The topics to record, resolved (namespace, remaps).
    pub topics: BTreeSet<String>,
    /// Folders of extra `.msg` definitions.
    pub definitions: Vec<PathBuf>,
    /// When chunks close.
    pub writer: WriterOptions,
}

/// The configuration that the flags `cli` and the set-up's parameters and names describe: the
/// flags win over the parameters (`--definitions` adds to them); an empty `output` is
/// `rosbag2_` and the Unix time in seconds.
///
/// # Errors
/// [`ErrorKind::Name`] for a topic that is not a valid name,
/// [`ErrorKind::Parameter`] or [`ErrorKind::Invalid`] for chunk limits the writer refuses.
pub fn config(cli: &Cli, setup: &NodeSetup) -> Result<Config> {
    let params = &setup.params;
    let output = match &cli.output {
        Some(o) => o.clone(),
        None => match params.str("output")? {
            "" => {
                let t = SystemTime::now()
                    .duration_since(UNIX_EPOCH)
                    .unwrap_or_default();
                PathBuf::from(format!("rosbag2_{}", t.as_secs()))
            }
            o => PathBuf::from(o),
        },
    };
    let names: Vec<String> = match &cli.topics {
        Some(t) => t.clone(),
        None => params.strings("topics")?.to_vec(),
    };
    let topics = names
        .iter()
        .map(|t| setup.names.resolve(t))
        .collect::<Result<BTreeSet<String>>>()?;
    let mut definitions: Vec<PathBuf> = params
        .strings("definitions")?
        .iter()
        .map(PathBuf::from)
        .collect();
    definitions.extend(cli.definitions.iter().cloned());
    // The table's ranges keep the counts at 1 or more, so the conversions cannot fail.
    let count = |name: &str| -> Result<u64> {
        let n = params.i64(name)?;
        u64::try_from(n).map_err(|_| Error::parameter(name, format!("{n} is negative")))
    };
    let writer = WriterOptions {
        chunk_bytes: count("chunk_bytes")?,
        chunk_messages: count("chunk_messages")?,
        chunk_interval: Duration::from_secs_f64(params.f64("chunk_interval")?),
    };
    writer.validate()?;
    Ok(Config {
        output,
        topics,
        definitions,
        writer,
    })
}

/// What the DDS side asks of the writer thread.
enum Cmd {
    Add(TopicSpec, tokio::sync::oneshot::Sender<Result<TopicId>>),
    Write(TopicId, u64, Vec<u8>),
    Stop(tokio::sync::oneshot::Sender<Result<BagInfo>>),
}

fn writer_stopped() -> Error {
    Error::state("stopped")
}

/// The writer thread: owns the bag, closes chunks on time, finishes on `Stop`.
fn writer_thread(
    mut w: BagWriter,
    defs: Definitions,
    rx: mpsc::Receiver<Cmd>,
    tick: Duration,
    log: Arc<Logger>,
    recording: Arc<Mutex<Recording>>,
) {
    let mut warned = false;
    let mut names: BTreeMap<TopicId, String> = BTreeMap::new();
    let note = |f: &dyn Fn(&mut Recording)| {
        if let Ok(mut r) = recording.lock() {
            f(&mut r);
        }
    };
    loop {
        match rx.recv_timeout(tick) {
            Ok(Cmd::Add(spec, reply)) => {
                let name = spec.name.clone();
                let added = w.add_topic(&defs, spec);
                if let Ok(id) = &added {
                    names.insert(*id, name);
                }
                let _ = reply.send(added);
            }
            Ok(Cmd::Write(t, log_time, data)) => {
                let topic = names.get(&t).map_or("", String::as_str);
                if let Err(e) = w.write(t, log_time, &data) {
                    if e.kind() != ErrorKind::Invalid {
                        log.error(&format!("{e}; stopping"));
                        note(&|r| r.failed(e.to_string()));
                        return;
                    }
                    note(&|r| r.health.refused(topic));
                    if !warned {
                        log.warn(&format!("skipped a message: {e}"));
                        warned = true;
                    }
                } else {
                    note(&|r| r.written(topic, data.len()));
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
            log.error(&format!("{e}; stopping"));
            note(&|r| r.failed(e.to_string()));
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

async fn read_topic(
    reader: RawReader,
    topic: TopicId,
    tx: mpsc::Sender<Cmd>,
    log: Arc<Logger>,
    mut stop: tokio::sync::watch::Receiver<bool>,
) {
    {
        let stream = reader.as_async_stream();
        futures::pin_mut!(stream);
        loop {
            let r = tokio::select! {
                biased;
                _ = stop.wait_for(|stop| *stop) => break,
                r = stream.next() => match r {
                    Some(r) => r,
                    None => return,
                },
            };
            match r {
                Ok(dcc) => {
                    if tx
                        .send(Cmd::Write(topic, now_ns(), dcc.into_value().0))
                        .is_err()
                    {
                        return;
                    }
                }
                Err(e) => log.warn(&format!("read: {e:?}")),
            }
        }
    }
    // Stopped: what DDS has received and this task not yet taken (it lags under load) goes into
    // the bag too, not away with the process.
    loop {
        match reader.try_take_one() {
            Ok(Some(dcc)) => {
                if tx
                    .send(Cmd::Write(topic, now_ns(), dcc.into_value().0))
                    .is_err()
                {
                    return;
                }
            }
            Ok(None) => return,
            Err(e) => log.warn(&format!("read: {e:?}")),
        }
    }
}

/// Records `cfg.topics` on `ctx` until SIGINT or SIGTERM, then finishes the bag and prints the
/// counts on stdout. Each topic is subscribed once discovery shows a publisher of it; a topic
/// whose type has no known definition is a warning and is not recorded.
///
/// # Errors
/// As [`BagWriter::create`] and [`Definitions::add_dir`]; [`ErrorKind::Ros`] when DDS refuses
/// the subscriber or the signal handlers; [`ErrorKind::State`] when the writer thread stopped
/// (a write error) or the bag cannot be finished.
pub async fn record(cfg: Config, ctx: &Context, mut node: RosNode) -> Result<()> {
    let mut diagnostics = Diagnostics::new(&mut node, RECORDER_TASK)?;
    let RosNode { mut node, log, .. } = node;
    let log = Arc::new(log);
    let mut defs = Definitions::new();
    for d in &cfg.definitions {
        let r = defs.add_dir(d)?;
        log.info(&format!("{} definitions from {}", r.added, d.display()));
        for e in r.skipped {
            log.warn(&format!("skipped {e}"));
        }
    }
    let writer = BagWriter::create(&cfg.output, cfg.writer)?;
    log.info(&format!("writing {}", writer.path().display()));

    let dp = ctx.domain_participant();
    // Only a default for the readers: each gets the QoS its publishers offer (dds::reader_qos).
    let subscriber = dp
        .create_subscriber(&dds::reader_qos(&[], READER_DEPTH))
        .map_err(|e| Error::ros("DDS subscriber", e))?;

    let (tx, rx) = mpsc::channel();
    let tick = (cfg.writer.chunk_interval / 4).max(Duration::from_millis(5));
    let thread_log = log.clone();
    // The readers advertise each type's hash, as rosbag2's do; the writer thread owns `defs`.
    let reader_defs = defs.clone();
    let recording = Arc::new(Mutex::new(Recording::new(
        cfg.output.display().to_string(),
        cfg.topics.iter().cloned(),
    )));
    let thread_recording = recording.clone();
    let thread = std::thread::spawn(move || {
        writer_thread(writer, defs, rx, tick, thread_log, thread_recording)
    });
    let note = |f: &dyn Fn(&mut Recording)| {
        if let Ok(mut r) = recording.lock() {
            f(&mut r);
        }
    };

    let mut signals = Signals::install()?;
    let mut done: BTreeSet<String> = BTreeSet::new();
    let mut tasks = Vec::new();
    let (stop, stopped) = tokio::sync::watch::channel(false);
    let mut poll = tokio::time::interval(DISCOVERY_PERIOD);
    loop {
        tokio::select! {
            _ = signals.recv() => break,
            _ = poll.tick() => {}
            () = diagnostics.tick() => {
                let made = recording
                    .lock()
                    .ok()
                    .map(|r| (recorder_status(&r), r.health.refused_total()));
                if let Some((status, shown)) = made
                    && diagnostics.publish(&log, &status).await
                {
                    note(&|r| r.health.reported_up_to(shown));
                }
                continue;
            }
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
                return Err(writer_stopped());
            }
            let id = match answer.await {
                Ok(Ok(id)) => id,
                Ok(Err(e)) => {
                    log.warn(&format!("not recording {topic}: {e}"));
                    note(&|r| r.not_recorded(topic, e.to_string()));
                    continue;
                }
                Err(_) => return Err(writer_stopped()),
            };
            let mut qos = dds::reader_qos(&offered, READER_DEPTH);
            // Known once the writer took the topic: the same definitions give its schema.
            if let Ok(hash) = reader_defs.type_hash(&type_name) {
                qos = qos.with_user_data(ros2_client::type_hash::user_data(&hash));
            }
            let reader = match dds::raw_reader(&dp, &subscriber, topic, &type_name, &qos) {
                Ok(r) => r,
                Err(e) => {
                    log.warn(&format!("not recording {topic}: {e}"));
                    note(&|r| r.not_recorded(topic, e.to_string()));
                    continue;
                }
            };
            // Listed under this node in the ROS graph, as a typed subscription would be.
            node.announce_reader(reader.guid());
            note(&|r| r.subscribed(topic));
            log.info(&format!("recording {topic} ({type_name})"));
            tasks.push(tokio::spawn(read_topic(
                reader,
                id,
                tx.clone(),
                log.clone(),
                stopped.clone(),
            )));
        }
        if thread.is_finished() {
            return Err(writer_stopped());
        }
    }
    // Each reader hands over what it holds before the bag is finished.
    stop.send_replace(true);
    for t in tasks {
        let _ = t.await;
    }
    let (reply, answer) = tokio::sync::oneshot::channel();
    tx.send(Cmd::Stop(reply)).ok();
    let info = answer.await.map_err(|_| writer_stopped())??;
    let _ = thread.join();
    // The result on stdout, for the user and scripts; progress went to the log.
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

/// The `bag_recorder` program: `--reindex DIR`, or records until SIGINT / SIGTERM and prints
/// the counts on stdout. Clap prints the help or a command-line error and exits, as for any
/// command-line tool.
///
/// # Errors
/// As [`args::parse`], [`NodeSetup::new`], [`config`], [`reindex`] and [`record`];
/// [`ErrorKind::Io`] when the runtime cannot be built.
pub fn main(argv: impl IntoIterator<Item = String>) -> Result<()> {
    let line = args::parse(argv)?;
    let cli = Cli::parse_user(&line.user);
    if let Some(dir) = &cli.reindex {
        let r = reindex(dir)?;
        if let Some(why) = &r.stopped_at {
            eprintln!("bag_recorder: read up to: {why}");
        }
        println!(
            "bag_recorder: reindexed {} messages in {}",
            r.info.message_count,
            dir.display()
        );
        return Ok(());
    }
    let setup = NodeSetup::new(NODE_NAME, params_table(), &line)?;
    let cfg = config(&cli, &setup)?;
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| Error::io(std::path::Path::new("tokio runtime"), e))?
        .block_on(async {
            let ctx = participant::context_from_env(setup.enclave.as_deref())?;
            let node = setup.create(&ctx)?;
            record(cfg, &ctx, node).await
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The configuration of a full command line (program name excluded).
    fn config_of(line: &[&str]) -> Result<Config> {
        let line = args::parse(line.iter().map(|s| s.to_string()))?;
        let cli =
            Cli::try_parse_from(std::iter::once(NODE_NAME.to_owned()).chain(line.user.clone()))
                .map_err(|e| Error::args(line.user.join(" "), e))?;
        let setup = NodeSetup::new(NODE_NAME, params_table(), &line)?;
        config(&cli, &setup)
    }

    #[test]
    fn the_table_is_valid_and_listed_in_help() {
        let h = params_table().help();
        for name in [
            "output",
            "topics",
            "definitions",
            "chunk_bytes",
            "chunk_messages",
            "chunk_interval",
        ] {
            assert!(h.contains(&format!("  {name} (")), "{name}: {h}");
        }
    }

    #[test]
    fn flags_override_the_params_file_and_defaults_fill_the_rest() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("p.yaml");
        std::fs::write(
            &p,
            "bag_recorder:\n  ros__parameters:\n    topics: [/x, /y]\n    chunk_messages: 7\n    chunk_interval: 0.25\n    output: from_file\n",
        )
        .unwrap();
        let p = p.to_str().unwrap();
        let c = config_of(&[
            "--output",
            "o",
            "--ros-args",
            "--params-file",
            p,
            "-p",
            "chunk_messages:=3",
        ])
        .unwrap();
        assert_eq!(c.output, PathBuf::from("o"));
        assert_eq!(c.topics, BTreeSet::from(["/x".to_owned(), "/y".to_owned()]));
        assert_eq!(c.writer.chunk_messages, 3);
        assert_eq!(c.writer.chunk_interval, Duration::from_millis(250));
        assert_eq!(c.writer.chunk_bytes, WriterOptions::default().chunk_bytes);
        let c = config_of(&["--topics", "/a", "--ros-args", "--params-file", p]).unwrap();
        assert_eq!(c.output, PathBuf::from("from_file"));
        assert_eq!(c.topics, BTreeSet::from(["/a".to_owned()]));
        let c = config_of(&["--output", "o"]).unwrap();
        assert_eq!(c.topics.len(), default_topics().len());
        assert!(c.output.to_str().unwrap() == "o");
        let c = config_of(&[]).unwrap();
        assert!(c.output.to_str().unwrap().starts_with("rosbag2_"), "{c:?}");
    }

    #[test]
    fn topics_follow_the_namespace_and_remaps() {
        let c = config_of(&[
            "--topics",
            "joint_states,/wrt/belief",
            "--ros-args",
            "-r",
            "__ns:=/robot",
            "-r",
            "/wrt/belief:=/other/belief",
        ])
        .unwrap();
        assert_eq!(
            c.topics,
            BTreeSet::from(["/robot/joint_states".to_owned(), "/other/belief".to_owned()])
        );
    }

    #[test]
    fn the_shipped_params_file_parses() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/bag_recorder.yaml");
        let c = config_of(&["--ros-args", "--params-file", p.to_str().unwrap()]).unwrap();
        let defaults: BTreeSet<String> = default_topics().into_iter().map(str::to_owned).collect();
        assert_eq!(
            c.topics, defaults,
            "config/bag_recorder.yaml lists the default topics"
        );
        assert!(c.output.to_str().unwrap().starts_with("rosbag2_"), "{c:?}");
    }

    #[test]
    fn bad_configuration_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let e = config_of(&["--topics", "/a,b c"]).unwrap_err();
        assert!(format!("{e:#}").contains("\"b c\""), "{e:#}");
        for (arg, name) in [
            ("chunk_interval:=-1.0", "chunk_interval"),
            ("chunk_interval:=0", "chunk_interval"),
            ("chunk_messages:=0", "chunk_messages"),
            ("chunk_bytes:=0", "chunk_bytes"),
            ("topics:=[]", "topics"),
            ("chunk_size:=3", "chunk_size"),
        ] {
            let e = config_of(&["--ros-args", "-p", arg]).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Parameter, "{e}");
            assert!(e.to_string().contains(name), "{e}");
        }
        let p = dir.path().join("p.yaml");
        std::fs::write(&p, "bag_recorder:\n  ros__parameters:\n    chunk_size: 3\n").unwrap();
        let e = config_of(&["--ros-args", "--params-file", p.to_str().unwrap()]).unwrap_err();
        assert!(format!("{e:#}").contains("chunk_size"), "{e:#}");
        let missing = dir.path().join("missing.yaml");
        let e = config_of(&["--ros-args", "--params-file", missing.to_str().unwrap()]).unwrap_err();
        assert!(format!("{e:#}").contains("missing.yaml"), "{e:#}");
        let e = config_of(&["--chunk-messages", "3"]).unwrap_err();
        assert!(format!("{e:#}").contains("--chunk-messages"), "{e:#}");
    }
}
