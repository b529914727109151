//! `/diagnostics`: each node's health as ROS 2's diagnostic_updater reports it, for
//! rqt_runtime_monitor, a diagnostic aggregator or a recorder.
//!
//! Every node of the set publishes one `diagnostic_msgs/DiagnosticArray` holding one
//! `DiagnosticStatus` every `diagnostics_period` seconds (default 1 s, as diagnostic_updater; 0
//! turns it off). The status is a pure function of the node's state: [`Status`] (level, message,
//! hardware id, key values, with diagnostic_updater's `summary` / `merge_summary` / `add`), built
//! by each node's function ([`arm_status`], [`estimator_status`], [`selector_status`],
//! [`recorder_status`]) from its logic struct and a [`Health`] (what the glue counts: refused
//! messages, handled ones, the last latency). [`Diagnostics`] is the one publisher and timer
//! every node runs in its loop. The keys and level rules are listed in docs/nodes.md.

mod arm;
mod estimator;
mod recorder;
mod selector;

pub use arm::{ARM_TASK, ArmDiagnostics, arm_status};
pub use estimator::{ESTIMATOR_TASK, estimator_status, tables_loaded};
pub use recorder::{RECORDER_TASK, Recording, recorder_status};
pub use selector::{SELECTOR_INPUTS, SELECTOR_TASK, selector_base, selector_status};

use std::collections::BTreeMap;
use std::fmt::Display;
use std::time::Duration;

use ros2_client::{ParameterValue, Publisher};
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};

use crate::endpoints::DIAGNOSTICS;
use crate::ros::RosNode;
use crate::ros::log::Logger;
use crate::ros::params::{ParamKind, ParamRange, ParamSpec, Params};
use crate::topics::DIAGNOSTICS as DIAGNOSTICS_TOPIC;
use crate::{Error, Result};

/// The parameter that sets the period (s); 0 publishes nothing.
pub const PERIOD_PARAM: &str = "diagnostics_period";

/// The longest period the parameter allows (s): a monitor marks a status stale after a few
/// seconds without news, so much longer periods would only show stale nodes.
pub const MAX_PERIOD: f64 = 60.0;

/// The shortest period other than 0 (s): faster reports load the graph and tell nothing new.
pub const MIN_PERIOD: f64 = 0.01;

/// The `diagnostics_period` row every node's parameter table holds.
pub fn period_param() -> ParamSpec {
    ParamSpec {
        name: PERIOD_PARAM,
        kind: ParamKind::Double,
        // diagnostic_updater's default period.
        default: ParameterValue::Double(1.0),
        range: ParamRange::Double {
            from: 0.0,
            to: MAX_PERIOD,
        },
        description: "seconds between two /diagnostics reports (diagnostic_msgs/DiagnosticArray, one status of this node); 0: none; at least 0.01 otherwise",
        read_only: true,
    }
}

/// The period that parameters `p` set, `None` for 0 (off).
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when the parameter is missing, or is
/// between 0 and [`MIN_PERIOD`].
pub fn period(p: &Params) -> Result<Option<Duration>> {
    let s = p.f64(PERIOD_PARAM)?;
    if s == 0.0 {
        return Ok(None);
    }
    if !(MIN_PERIOD..=MAX_PERIOD).contains(&s) {
        return Err(Error::parameter(
            PERIOD_PARAM,
            format!("{s} s is neither 0 (off) nor in [{MIN_PERIOD}, {MAX_PERIOD}]"),
        ));
    }
    Ok(Some(Duration::from_secs_f64(s)))
}

/// The level of a status, `DiagnosticStatus`'s constants in order of severity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum Level {
    /// `OK`.
    #[default]
    Ok,
    /// `WARN`.
    Warn,
    /// `ERROR`.
    Error,
    /// `STALE`: no news (a monitor's verdict on a silent node; the nodes never send it).
    Stale,
}

impl Level {
    /// The `level` byte of the message.
    pub fn byte(self) -> u8 {
        match self {
            Level::Ok => DiagnosticStatus::OK,
            Level::Warn => DiagnosticStatus::WARN,
            Level::Error => DiagnosticStatus::ERROR,
            Level::Stale => DiagnosticStatus::STALE,
        }
    }
}

/// One status being built: diagnostic_updater's `DiagnosticStatusWrapper` without the name
/// (which [`Diagnostics`] gives).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Status {
    /// The level.
    pub level: Level,
    /// What the level is about.
    pub message: String,
    /// `hardware_id`: what the node drives (`none` for software alone, as diagnostic_updater
    /// suggests).
    pub hardware_id: String,
    /// The key values, in order.
    pub values: Vec<(String, String)>,
}

impl Status {
    /// An `OK` status with an empty message for `hardware_id`.
    pub fn new(hardware_id: impl Into<String>) -> Status {
        Status {
            hardware_id: hardware_id.into(),
            ..Status::default()
        }
    }

    /// Sets the level and message (diagnostic_updater's `summary`).
    pub fn summary(&mut self, level: Level, message: impl Into<String>) {
        self.level = level;
        self.message = message.into();
    }

    /// Merges a finding (diagnostic_updater's `mergeSummary`): the more severe level; the
    /// messages of findings above OK are joined with `; `, an OK message gives way to them.
    pub fn merge_summary(&mut self, level: Level, message: impl Into<String>) {
        let message = message.into();
        if level > Level::Ok && self.level > Level::Ok {
            if !self.message.is_empty() {
                self.message.push_str("; ");
            }
            self.message.push_str(&message);
        } else if level > self.level {
            self.message = message;
        }
        self.level = self.level.max(level);
    }

    /// Adds a key value (diagnostic_updater's `add`).
    pub fn add(&mut self, key: impl Into<String>, value: impl Display) -> &mut Status {
        self.values.push((key.into(), value.to_string()));
        self
    }

    /// The value of `key`, if added.
    pub fn value(&self, key: &str) -> Option<&str> {
        self.values
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The message of this status named `name`.
    pub fn to_msg(&self, name: &str) -> DiagnosticStatus {
        DiagnosticStatus {
            level: self.level.byte(),
            name: name.to_owned(),
            message: self.message.clone(),
            hardware_id: self.hardware_id.clone(),
            values: self
                .values
                .iter()
                .map(|(key, value)| KeyValue {
                    key: key.clone(),
                    value: value.clone(),
                })
                .collect(),
        }
    }
}

/// A status's name in diagnostic_updater's form: the node's name (without namespace), `: `, the
/// task.
pub fn status_name(node: &str, task: &str) -> String {
    format!("{node}: {task}")
}

/// The array of `statuses` stamped `stamp` (no frame, as diagnostic_updater sends it).
pub fn array(stamp: Time, statuses: Vec<DiagnosticStatus>) -> DiagnosticArray {
    DiagnosticArray {
        header: crate::convert::header(stamp, ""),
        status: statuses,
    }
}

/// Seconds with millisecond resolution, for latency values.
pub fn seconds(d: Duration) -> String {
    format!("{:.3}", d.as_secs_f64())
}

/// What a node's glue counts for its status: the messages it refused (each also a `/rosout`
/// warning), by topic or service, how many of them the last report already showed, how many
/// messages it handled, and its last update latency (each node says of what).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Health {
    refused: BTreeMap<String, u64>,
    reported: u64,
    handled: u64,
    latency: Option<Duration>,
}

/// The key of the total of refused messages.
pub const REFUSED_KEY: &str = "messages refused";

/// The key of the refused messages of one topic or service.
pub fn refused_key(topic: &str) -> String {
    format!("refused on {topic}")
}

impl Health {
    /// Counts a message refused on `topic` (a topic or service name).
    pub fn refused(&mut self, topic: &str) {
        *self.refused.entry(topic.to_owned()).or_default() += 1;
    }

    /// Counts `n` messages on `topic` that the node never got to use (dropped from a
    /// subscription's queue before the node took them: [`crate::wire::SampleGaps`]) with the
    /// refused ones: the node did not act on them either.
    pub fn lost(&mut self, topic: &str, n: u64) {
        let count = self.refused.entry(topic.to_owned()).or_default();
        *count = count.saturating_add(n);
    }

    /// Every message refused so far.
    pub fn refused_total(&self) -> u64 {
        self.refused.values().sum()
    }

    /// The messages refused since the last published report.
    pub fn refused_since_report(&self) -> u64 {
        self.refused_total() - self.reported
    }

    /// Notes that a report showing the counts now was published.
    pub fn reported(&mut self) {
        self.reported = self.refused_total();
    }

    /// Notes that a report showing `total` refusals was published (for a node whose counts may
    /// have grown since the status was made).
    pub fn reported_up_to(&mut self, total: u64) {
        self.reported = self.reported.max(total.min(self.refused_total()));
    }

    /// Counts a message handled (each node says which: commands run, updates, commands sent).
    pub fn handled(&mut self) {
        self.handled += 1;
    }

    /// The messages handled so far.
    pub fn handled_total(&self) -> u64 {
        self.handled
    }

    /// Sets the last update latency.
    pub fn set_latency(&mut self, d: Duration) {
        self.latency = Some(d);
    }

    /// The last update latency, if there was an update.
    pub fn latency(&self) -> Option<Duration> {
        self.latency
    }

    /// Takes `newer`'s counts and latency, keeping what this one says was reported (the
    /// reporter of [`Diagnostics::spawn`] marks the reports in its copy).
    pub fn update_from(&mut self, newer: &Health) {
        let reported = self.reported;
        *self = newer.clone();
        self.reported = reported.min(self.refused_total());
    }

    /// Adds the refusal counts to `status` ([`REFUSED_KEY`], then [`refused_key`] for each of
    /// `topics` and any other topic with refusals), and a `WARN` when some came since the last
    /// report.
    pub fn add_refusals(&self, status: &mut Status, topics: &[&str]) {
        status.add(REFUSED_KEY, self.refused_total());
        for t in topics {
            status.add(refused_key(t), self.refused.get(*t).copied().unwrap_or(0));
        }
        for (t, n) in &self.refused {
            if !topics.contains(&t.as_str()) {
                status.add(refused_key(t), n);
            }
        }
        let new = self.refused_since_report();
        if new > 0 {
            status.merge_summary(
                Level::Warn,
                format!("{new} message(s) refused since the last report (see /rosout)"),
            );
        }
    }
}

/// The `/diagnostics` publisher and timer of one node: created from the node's
/// `diagnostics_period`, it ticks at the period (never when off) and publishes one status named
/// `node: task`.
pub struct Diagnostics {
    publisher: Option<Publisher<DiagnosticArray>>,
    timer: Option<tokio::time::Interval>,
    name: String,
}

impl std::fmt::Debug for Diagnostics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Diagnostics")
            .field("name", &self.name)
            .field("on", &self.publisher.is_some())
            .finish_non_exhaustive()
    }
}

impl Diagnostics {
    /// The publisher of `node`'s status for `task`, on [`DIAGNOSTICS`] (none when the period is
    /// 0); the first tick comes one period after this call.
    ///
    /// # Errors
    /// As [`period`] and [`RosNode::publisher`].
    pub fn new(node: &mut RosNode, task: &str) -> Result<Diagnostics> {
        let name = status_name(node.names.node(), task);
        let Some(every) = period(&node.params())? else {
            return Ok(Diagnostics {
                publisher: None,
                timer: None,
                name,
            });
        };
        let publisher = node.publisher::<DiagnosticArray>(&DIAGNOSTICS)?;
        let mut timer = tokio::time::interval_at(tokio::time::Instant::now() + every, every);
        // A node busy for a while reports once when free, not a burst of stale reports.
        timer.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        Ok(Diagnostics {
            publisher: Some(publisher),
            timer: Some(timer),
            name,
        })
    }

    /// The status name, `node: task`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Waits for the next report; never returns when diagnostics are off.
    pub async fn tick(&mut self) {
        match &mut self.timer {
            Some(t) => {
                t.tick().await;
            }
            None => std::future::pending().await,
        }
    }

    /// Publishes `status` (a failure is logged on `/rosout` through `log`, as for any publish);
    /// returns whether it was sent (then mark the report in the node's [`Health`]).
    pub async fn publish(&self, log: &Logger, status: &Status) -> bool {
        let Some(p) = &self.publisher else {
            return false;
        };
        let m = array(crate::convert::stamp_now(), vec![status.to_msg(&self.name)]);
        match p.async_publish(m).await {
            Ok(()) => true,
            Err(e) => {
                log.error(&format!("publishing on {DIAGNOSTICS_TOPIC} failed: {e:?}"));
                false
            }
        }
    }
}

/// What a node's loop shares with the reporter [`Diagnostics::spawn`] starts: the status without
/// the refusals (remade by the loop after each event) and the counts.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Shared {
    /// The node's status but for [`Health::add_refusals`].
    pub status: Status,
    /// The node's counts (refreshed with [`Health::update_from`]).
    pub health: Health,
}

impl Diagnostics {
    /// Reports from a task of its own, for a node whose loop must not wake up for the reports
    /// (the selector: its `select!` would drop and remake the action server's futures every
    /// period). At each tick the task publishes `shared`'s status with the refusals on
    /// `topics` added, and marks the report; it ends when the [`Reporter`] is dropped. Nothing
    /// runs when diagnostics are off.
    ///
    /// # Panics
    /// Outside a tokio runtime.
    pub fn spawn(
        mut self,
        log: Logger,
        shared: std::sync::Arc<std::sync::Mutex<Shared>>,
        topics: &'static [&'static str],
    ) -> Reporter {
        if self.publisher.is_none() {
            return Reporter(None);
        }
        Reporter(Some(tokio::spawn(async move {
            loop {
                self.tick().await;
                // No guard lives across the await below (a poisoned lock ends the reports).
                let made = shared.lock().ok().map(|sh| {
                    let mut status = sh.status.clone();
                    sh.health.add_refusals(&mut status, topics);
                    (status, sh.health.refused_total())
                });
                let Some((status, shown)) = made else {
                    return;
                };
                if self.publish(&log, &status).await
                    && let Ok(mut sh) = shared.lock()
                {
                    sh.health.reported_up_to(shown);
                }
            }
        })))
    }
}

/// The task [`Diagnostics::spawn`] started; dropping it stops the reports.
#[derive(Debug)]
pub struct Reporter(Option<tokio::task::JoinHandle<()>>);

impl Drop for Reporter {
    fn drop(&mut self) {
        if let Some(t) = &self.0 {
            t.abort();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::params::ParamTable;

    #[test]
    fn a_shared_copy_keeps_its_reported_mark() {
        let mut loop_side = Health::default();
        let mut shared = Health::default();
        loop_side.refused("/a");
        shared.update_from(&loop_side);
        assert_eq!(shared.refused_since_report(), 1);
        shared.reported_up_to(1);
        loop_side.refused("/a");
        loop_side.handled();
        shared.update_from(&loop_side);
        assert_eq!(
            (shared.refused_total(), shared.refused_since_report()),
            (2, 1)
        );
        assert_eq!(shared.handled_total(), 1);
    }

    #[test]
    fn merge_summary_is_diagnostic_updaters() {
        let mut s = Status::new("none");
        s.summary(Level::Ok, "idle");
        s.merge_summary(Level::Ok, "still idle");
        assert_eq!((s.level, s.message.as_str()), (Level::Ok, "idle"));
        s.merge_summary(Level::Warn, "a refusal");
        assert_eq!((s.level, s.message.as_str()), (Level::Warn, "a refusal"));
        s.merge_summary(Level::Error, "knocked");
        assert_eq!(
            (s.level, s.message.as_str()),
            (Level::Error, "a refusal; knocked")
        );
        s.merge_summary(Level::Ok, "fine");
        assert_eq!(s.level, Level::Error, "an OK finding lowers nothing");
        assert_eq!(s.message, "a refusal; knocked");
    }

    #[test]
    fn the_message_has_the_levels_bytes_name_and_values() {
        let mut s = Status::new("hw");
        s.summary(Level::Warn, "m");
        s.add("k", 3).add("l", "x");
        let m = s.to_msg(&status_name("sim_arm", "simulated arm"));
        assert_eq!(m.level, DiagnosticStatus::WARN);
        assert_eq!(m.name, "sim_arm: simulated arm");
        assert_eq!((m.message.as_str(), m.hardware_id.as_str()), ("m", "hw"));
        let kv: Vec<_> = m
            .values
            .iter()
            .map(|v| (v.key.as_str(), v.value.as_str()))
            .collect();
        assert_eq!(kv, [("k", "3"), ("l", "x")]);
        assert_eq!(
            [Level::Ok, Level::Warn, Level::Error, Level::Stale].map(Level::byte),
            [0, 1, 2, 3]
        );
        let a = array(Time { sec: 4, nanosec: 5 }, vec![m.clone()]);
        assert_eq!((a.header.stamp.sec, a.status), (4, vec![m]));
    }

    #[test]
    fn refusals_warn_until_a_report_showed_them() {
        let mut h = Health::default();
        let status = |h: &Health| {
            let mut s = Status::new("none");
            s.summary(Level::Ok, "fine");
            h.add_refusals(&mut s, &["/a", "/b"]);
            s
        };
        let s = status(&h);
        assert_eq!(s.level, Level::Ok);
        assert_eq!(s.value(REFUSED_KEY), Some("0"));
        assert_eq!(s.value("refused on /a"), Some("0"));
        h.refused("/a");
        h.refused("/a");
        h.refused("/c");
        let s = status(&h);
        assert_eq!(s.level, Level::Warn, "{s:?}");
        assert!(s.message.starts_with("3 message(s) refused"), "{s:?}");
        assert_eq!(s.value(REFUSED_KEY), Some("3"));
        assert_eq!(s.value("refused on /a"), Some("2"));
        assert_eq!(s.value("refused on /b"), Some("0"));
        assert_eq!(s.value("refused on /c"), Some("1"));
        h.reported();
        let s = status(&h);
        assert_eq!(
            (s.level, s.message.as_str()),
            (Level::Ok, "fine"),
            "reported: back to OK"
        );
        assert_eq!(s.value(REFUSED_KEY), Some("3"), "the counts stay");
        h.refused("/b");
        assert_eq!(h.refused_since_report(), 1);
        assert_eq!(status(&h).level, Level::Warn);
    }

    #[test]
    fn the_period_is_a_parameter_with_zero_for_off() {
        let table = ParamTable::new(vec![period_param()]).unwrap();
        let p = |v: f64| table.resolve([(PERIOD_PARAM.to_owned(), ParameterValue::Double(v))]);
        assert_eq!(
            period(&table.resolve([]).unwrap()).unwrap(),
            Some(Duration::from_secs(1))
        );
        assert_eq!(period(&p(0.0).unwrap()).unwrap(), None);
        assert_eq!(
            period(&p(2.5).unwrap()).unwrap(),
            Some(Duration::from_millis(2500))
        );
        let e = period(&p(0.001).unwrap()).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Parameter);
        assert!(e.to_string().contains(PERIOD_PARAM), "{e}");
        for bad in [-1.0, 61.0] {
            let e = p(bad).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::Parameter, "{bad}");
        }
    }
}
