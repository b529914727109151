//! Reading what a replay needs from a rosbag2 MCAP bag: the estimator's inputs and the beliefs it
//! published, decoded, in log-time order.

use std::path::{Path, PathBuf};

use wrt_msgs::geometry_msgs::PoseWithCovarianceStamped;
use wrt_msgs::msg::{Belief as BeliefMsg, ContactObservation, TrajectoryCommand};
use wrt_msgs::{RosType, from_cdr};

use crate::bag::find_mcap;
use crate::topics::{BELIEF, CONTACT_OBSERVATION, INITIAL_ESTIMATE, TRAJECTORY_COMMAND};
use crate::{Error, Result};

/// The names of the four topics a replay reads, as the recorded node resolved them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topics {
    /// The vision estimate ([`INITIAL_ESTIMATE`] unless remapped).
    pub initial_estimate: String,
    /// The executive's commands ([`TRAJECTORY_COMMAND`] unless remapped).
    pub trajectory_command: String,
    /// The arm's readings ([`CONTACT_OBSERVATION`] unless remapped).
    pub contact_observation: String,
    /// The estimator's output ([`BELIEF`] unless remapped).
    pub belief: String,
}

impl Default for Topics {
    /// The node's own names, unremapped.
    fn default() -> Self {
        Topics {
            initial_estimate: INITIAL_ESTIMATE.into(),
            trajectory_command: TRAJECTORY_COMMAND.into(),
            contact_observation: CONTACT_OBSERVATION.into(),
            belief: BELIEF.into(),
        }
    }
}

/// One recorded message that a replay uses, decoded.
#[derive(Debug, Clone, PartialEq)]
pub enum Recorded {
    /// On the initial-estimate topic: a new prior.
    Estimate(PoseWithCovarianceStamped),
    /// On the trajectory-command topic.
    Command(TrajectoryCommand),
    /// On the contact-observation topic.
    Contact(ContactObservation),
    /// On the belief topic: what the recorded estimator published.
    Belief(BeliefMsg),
}

/// A recorded message with its place in the bag.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Receive time at the recorder (ns since the epoch).
    pub log_time: u64,
    /// The MCAP message sequence number (the recorder counts across topics).
    pub sequence: u32,
    /// The message.
    pub message: Recorded,
}

/// The replay-relevant content of one bag.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The `.mcap` file read.
    pub path: PathBuf,
    /// The messages of the four topics, by log time (file order among equal times).
    pub events: Vec<Event>,
}

impl Recording {
    /// Reads `bag`: a rosbag2 bag folder (its one `.mcap` file) or an `.mcap` file.
    ///
    /// # Performance
    /// Reads the whole file into memory; messages of other topics are skipped undecoded.
    ///
    /// # Errors
    /// - [`ErrorKind::Io`](crate::ErrorKind::Io) naming the path when it does not exist or
    ///   cannot be read; [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) for a folder without
    ///   exactly one `.mcap` file.
    /// - [`ErrorKind::Mcap`](crate::ErrorKind::Mcap) naming the file when it is not MCAP or is
    ///   cut short (a recorder killed before it finished: `bag_recorder --reindex` repairs it).
    /// - [`ErrorKind::MissingTopic`](crate::ErrorKind::MissingTopic) when the bag has no message
    ///   on the initial-estimate or the belief topic, or one of the four topics has another
    ///   type or encoding.
    /// - [`ErrorKind::Decode`](crate::ErrorKind::Decode) naming topic, sequence number and log
    ///   time of a message that does not decode as its type.
    pub fn read(bag: &Path, topics: &Topics) -> Result<Recording> {
        let meta = std::fs::metadata(bag).map_err(|e| Error::io(bag, e))?;
        let path = if meta.is_dir() {
            find_mcap(bag)?
        } else {
            bag.to_owned()
        };
        let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
        Self::from_bytes(&path, &bytes, topics)
    }

    /// As [`Recording::read`], from the bytes of the `.mcap` file `path`.
    ///
    /// # Errors
    /// As [`Recording::read`], except `Io`.
    pub fn from_bytes(path: &Path, bytes: &[u8], topics: &Topics) -> Result<Recording> {
        let stream = mcap::MessageStream::new(bytes).map_err(|e| Error::mcap(path, e))?;
        let mut events = Vec::new();
        let wanted = [
            (
                &topics.initial_estimate,
                PoseWithCovarianceStamped::TYPE_NAME,
            ),
            (&topics.trajectory_command, TrajectoryCommand::TYPE_NAME),
            (&topics.contact_observation, ContactObservation::TYPE_NAME),
            (&topics.belief, BeliefMsg::TYPE_NAME),
        ];
        for m in stream {
            let m = m.map_err(|e| Error::mcap(path, e))?;
            let Some(slot) = wanted.iter().position(|(t, _)| **t == m.channel.topic) else {
                continue;
            };
            let (topic, type_name) = wanted[slot];
            check_channel(path, &m.channel, type_name)?;
            let decode_err =
                |e: wrt_msgs::Error| Error::decode(path, topic.as_str(), m.sequence, m.log_time, e);
            let message = match slot {
                0 => Recorded::Estimate(from_cdr(&m.data).map_err(decode_err)?),
                1 => Recorded::Command(from_cdr(&m.data).map_err(decode_err)?),
                2 => Recorded::Contact(from_cdr(&m.data).map_err(decode_err)?),
                _ => Recorded::Belief(from_cdr(&m.data).map_err(decode_err)?),
            };
            events.push(Event {
                log_time: m.log_time,
                sequence: m.sequence,
                message,
            });
        }
        let has = |pick: fn(&Recorded) -> bool| events.iter().any(|e| pick(&e.message));
        let needed = [
            (
                has(|m| matches!(m, Recorded::Estimate(_))),
                &topics.initial_estimate,
                "initial estimate",
            ),
            (
                has(|m| matches!(m, Recorded::Belief(_))),
                &topics.belief,
                "belief",
            ),
        ];
        for (present, topic, kind) in needed {
            if !present {
                return Err(Error::missing_topic(
                    path,
                    format!(
                        "no message on {topic} (the {kind} topic); record it, or remap with -r if the node used another name"
                    ),
                ));
            }
        }
        // The recorder writes in arrival order; the sort only matters for merged or edited bags.
        events.sort_by_key(|e| e.log_time);
        Ok(Recording {
            path: path.to_owned(),
            events,
        })
    }

    /// The number of recorded beliefs.
    pub fn beliefs(&self) -> usize {
        self.events
            .iter()
            .filter(|e| matches!(e.message, Recorded::Belief(_)))
            .count()
    }
}

/// The channel carries `type_name` as CDR.
fn check_channel(path: &Path, channel: &mcap::Channel<'_>, type_name: &str) -> Result<()> {
    let recorded = channel.schema.as_ref().map_or("", |s| s.name.as_str());
    if recorded != type_name {
        return Err(Error::missing_topic(
            path,
            format!(
                "{} has type {recorded:?}, replay needs {type_name}",
                channel.topic
            ),
        ));
    }
    if channel.message_encoding != "cdr" {
        return Err(Error::missing_topic(
            path,
            format!(
                "{} is encoded as {:?}, replay needs cdr",
                channel.topic, channel.message_encoding
            ),
        ));
    }
    Ok(())
}
