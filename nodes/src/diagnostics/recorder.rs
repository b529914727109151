//! The `bag_recorder` node's status.

use std::collections::{BTreeMap, BTreeSet};

use super::{Health, Level, Status};

/// The task of the `bag_recorder` status (its name is `bag_recorder: recording`).
pub const RECORDER_TASK: &str = "recording";

/// What the recorder has done so far: its logic state for the status, shared by the discovery
/// loop (which topics are recorded) and the writer thread (what was written).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    bag: String,
    listed: BTreeSet<String>,
    messages: BTreeMap<String, u64>,
    bytes: u64,
    not_recorded: BTreeMap<String, String>,
    failed: Option<String>,
    /// The messages the writer skipped (refused), by topic.
    pub health: Health,
}

impl Recording {
    /// A recording into `bag` of the `listed` topics, none subscribed yet.
    pub fn new(bag: impl Into<String>, listed: impl IntoIterator<Item = String>) -> Recording {
        Recording {
            bag: bag.into(),
            listed: listed.into_iter().collect(),
            ..Recording::default()
        }
    }

    /// `topic` is being recorded (a publisher was found and its reader made).
    pub fn subscribed(&mut self, topic: &str) {
        self.messages.entry(topic.to_owned()).or_default();
    }

    /// `topic` will not be recorded, for `why` (no definition of its type, a reader DDS refused).
    pub fn not_recorded(&mut self, topic: &str, why: impl Into<String>) {
        self.not_recorded.insert(topic.to_owned(), why.into());
    }

    /// A message of `bytes` bytes on `topic` was written to the bag.
    pub fn written(&mut self, topic: &str, bytes: usize) {
        *self.messages.entry(topic.to_owned()).or_default() += 1;
        self.bytes += u64::try_from(bytes).unwrap_or(u64::MAX);
    }

    /// The writer stopped for `why`: nothing more is recorded.
    pub fn failed(&mut self, why: impl Into<String>) {
        self.failed = Some(why.into());
    }
}

/// The `bag_recorder` status: `ERROR` once the writer stopped on an error, `WARN` while a listed
/// topic cannot be recorded and when messages were skipped since the last report, else `OK`
/// with how many of the listed topics are recorded. `bytes recorded` counts the messages' CDR
/// data (the bag adds its records and indexes).
pub fn recorder_status(r: &Recording) -> Status {
    let mut s = Status::new("none");
    let waiting: Vec<&str> = r
        .listed
        .iter()
        .filter(|t| !r.messages.contains_key(*t) && !r.not_recorded.contains_key(*t))
        .map(String::as_str)
        .collect();
    s.summary(
        Level::Ok,
        format!(
            "recording {} of {} topics into {}",
            r.messages.len(),
            r.listed.len(),
            r.bag
        ),
    );
    let list = |v: Vec<&str>| {
        if v.is_empty() {
            "none".to_owned()
        } else {
            v.join(", ")
        }
    };
    s.add("bag", &r.bag)
        .add("messages recorded", r.messages.values().sum::<u64>())
        .add("bytes recorded", r.bytes)
        .add("topics recorded", r.messages.len())
        .add("waiting for a publisher", list(waiting))
        .add(
            "not recorded",
            list(r.not_recorded.keys().map(String::as_str).collect()),
        );
    for (t, n) in &r.messages {
        s.add(format!("messages on {t}"), n);
    }
    r.health.add_refusals(&mut s, &[]);
    if !r.not_recorded.is_empty() {
        let why: Vec<String> = r
            .not_recorded
            .iter()
            .map(|(t, why)| format!("{t}: {why}"))
            .collect();
        s.merge_summary(Level::Warn, format!("not recording {}", why.join("; ")));
    }
    if let Some(why) = &r.failed {
        s.merge_summary(Level::Error, format!("the writer stopped: {why}"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::REFUSED_KEY;

    #[test]
    fn counts_per_topic_waiting_topics_and_the_levels() {
        let mut r = Recording::new("bag", ["/a".to_owned(), "/b".to_owned(), "/c".to_owned()]);
        let s = recorder_status(&r);
        assert_eq!(
            (s.level, s.message.as_str()),
            (Level::Ok, "recording 0 of 3 topics into bag")
        );
        assert_eq!(s.value("waiting for a publisher"), Some("/a, /b, /c"));
        assert_eq!(s.value("messages recorded"), Some("0"));
        r.subscribed("/a");
        r.written("/a", 10);
        r.written("/a", 5);
        let s = recorder_status(&r);
        assert_eq!(s.level, Level::Ok);
        assert_eq!(s.value("messages on /a"), Some("2"));
        assert_eq!(s.value("bytes recorded"), Some("15"));
        assert_eq!(s.value("waiting for a publisher"), Some("/b, /c"));
        assert_eq!(s.value("not recorded"), Some("none"));

        r.not_recorded("/b", "no definition of x/msg/Y");
        let s = recorder_status(&r);
        assert_eq!(s.level, Level::Warn);
        assert_eq!(s.message, "not recording /b: no definition of x/msg/Y");
        assert_eq!(s.value("not recorded"), Some("/b"));
        assert_eq!(s.value("waiting for a publisher"), Some("/c"));

        r.health.refused("/a");
        let s = recorder_status(&r);
        assert_eq!(s.value(REFUSED_KEY), Some("1"));
        assert_eq!(s.value("refused on /a"), Some("1"));
        r.failed("disk full");
        let s = recorder_status(&r);
        assert_eq!(s.level, Level::Error);
        assert!(
            s.message.ends_with("; the writer stopped: disk full"),
            "{s:?}"
        );
    }
}
