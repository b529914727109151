//! # Replaying a recorded bag through the estimator (`wrt-replay`, `wrt replay`)
//!
//! A bag recorded from a running `belief_estimator` holds its inputs (`/wrt/initial_estimate`,
//! `/wrt/trajectory_command`, `/wrt/contact_observation`) and its outputs (`/wrt/belief`).
//! [`Replay`] feeds the inputs, in log-time order, to a fresh [`Estimator`], the same code the
//! node runs, and checks that each belief it publishes is the recorded one: the same most likely
//! cell, the same cells, and probabilities within [`TOLERANCE`] (see [`compare`]). No DDS is
//! involved: the bag is read with the `mcap` crate and decoded with `wrt_msgs`.
//!
//! A bag does not store the estimator's parameters: they are given as to the node
//! (`--params-file`, `-p`), see the `wrt-replay` binary.
//!
//! # Pairing
//! Replayed and recorded beliefs are paired by order: the k-th belief the replay makes is
//! compared with the k-th recorded one. Recorded beliefs logged before the bag's first initial
//! estimate are not compared (a recorder that starts after the node receives its latched last
//! belief; it answers nothing in the bag). A message the replay refuses where the bag shows a
//! belief before the next estimate or contact, a replayed belief with no recorded one left, and
//! recorded beliefs left over at the end are mismatches too. (Once `Belief.msg` carries the
//! `command_id` it answers, pairing can use it instead.)
//!
//! # Example
//! ```
//! # fn main() -> wrt_nodes::Result<()> {
//! use std::path::Path;
//! use wrt_nodes::estimator::{output_settings, params_table};
//! use wrt_nodes::replay::{Recording, Replay, Topics, demo};
//! let scenario = Path::new("../config/demo.toml");
//! # let dir = tempfile::tempdir().unwrap();
//! # let bag = dir.path().join("bag");
//! # demo::write_demo_bag(&bag, scenario)?;
//! let recording = Recording::read(&bag, &Topics::default())?;
//! let s = wrt::config::load_toml(scenario).unwrap();
//! let estimator = demo::probe_estimator(&s, 1000)?;
//! let settings = output_settings(&params_table().resolve([])?)?;
//! let mut replay = Replay::new(estimator, settings, &recording);
//! while let Some(step) = replay.next_step() {
//!     assert!(!step.verdict.is_mismatch(), "{step:?}");
//! }
//! assert_eq!(replay.compared(), recording.beliefs());
//! # Ok(())
//! # }
//! ```

mod compare;
pub mod demo;
mod recording;
mod table;

pub use compare::{Comparison, TOLERANCE, cell_text, compare};
pub use recording::{Event, Recorded, Recording, Topics};
pub use table::{TABLE_HEADER, row};

use wrt::belief::CellIndex;
use wrt::policy::WrtModels;

use crate::estimator::{ContactOutcome, ContactReader, Estimator, OutputSettings};

/// What a step's message was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StepKind {
    /// An initial estimate.
    Estimate,
    /// A trajectory command.
    Command,
    /// A contact observation.
    Contact,
    /// A recorded belief that is not compared (logged before the first initial estimate).
    Belief,
    /// The end of the bag.
    End,
}

impl StepKind {
    /// The kind's name in the table.
    pub fn name(self) -> &'static str {
        match self {
            StepKind::Estimate => "estimate",
            StepKind::Command => "command",
            StepKind::Contact => "contact",
            StepKind::Belief => "belief",
            StepKind::End => "end",
        }
    }
}

/// How a step went.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// The replay made a belief and it is the recorded one.
    Match,
    /// A command was remembered; no belief is due.
    Stored,
    /// The estimator refused the message (the reason, as the node logs it); no belief is due
    /// and the bag shows none.
    Refused(String),
    /// The command was infeasible and not run; the belief is unchanged.
    NotRun,
    /// A recorded belief from before the first initial estimate, not compared.
    Skipped,
    /// The replay does not reproduce the recording here: what differed.
    Mismatch(String),
}

impl Verdict {
    /// Whether this is a [`Verdict::Mismatch`].
    pub fn is_mismatch(&self) -> bool {
        matches!(self, Verdict::Mismatch(_))
    }
}

/// One row of the replay: a recorded input (or an uncompared belief, or the end).
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// 1 for the first row.
    pub index: usize,
    /// The message's log time (ns since the epoch); `None` for the end.
    pub log_time: Option<u64>,
    /// What the message was.
    pub kind: StepKind,
    /// The command id of a command or contact.
    pub command_id: Option<u64>,
    /// The most likely cell of the recorded belief this step was compared with.
    pub recorded_cell: Option<CellIndex>,
    /// The most likely cell of the belief the replay made here.
    pub replayed_cell: Option<CellIndex>,
    /// The largest probability difference, when a belief was compared.
    pub max_dp: Option<f64>,
    /// How it went.
    pub verdict: Verdict,
}

/// What the estimator did with one input.
enum Applied {
    Changed,
    Stored,
    NotRun,
    Refused(String),
}

/// A replay in progress: the estimator, the recording and where it has got to.
///
/// Steps come one at a time from [`Replay::next_step`] (or the [`Iterator`]), so a caller can
/// stop at the first mismatch and look at [`Replay::estimator`]'s belief after each step.
#[derive(Debug)]
pub struct Replay<'r, M> {
    est: Estimator<M>,
    settings: OutputSettings,
    recording: &'r Recording,
    next_event: usize,
    /// Indices in `recording.events` of the recorded beliefs to compare, in order.
    beliefs: Vec<usize>,
    next_belief: usize,
    /// Index of the first initial estimate in `recording.events`.
    first_estimate: usize,
    rows: usize,
    ended: bool,
    compared: usize,
    max_dp: f64,
}

impl<'r, M: WrtModels + ContactReader> Replay<'r, M> {
    /// A replay of `recording` on `estimator` (fresh: no prior yet), whose published beliefs
    /// are built with `settings` (only the marker settings matter: beliefs carry no markers).
    pub fn new(
        estimator: Estimator<M>,
        settings: OutputSettings,
        recording: &'r Recording,
    ) -> Self {
        let first_estimate = recording
            .events
            .iter()
            .position(|e| matches!(e.message, Recorded::Estimate(_)))
            .unwrap_or(recording.events.len());
        // A recorder logs each topic as it receives it, so the prior the first estimate made can
        // be logged just before that estimate (the estimator got the latched estimate sooner
        // than the recorder did). The last such prior (`command_id` 0) counts; earlier beliefs
        // are what a late-starting recorder received latched, and are skipped.
        let leading_prior = recording.events[..first_estimate]
            .iter()
            .rposition(|e| matches!(&e.message, Recorded::Belief(b) if b.command_id == 0));
        let beliefs = leading_prior
            .into_iter()
            .chain(
                recording
                    .events
                    .iter()
                    .enumerate()
                    .skip(first_estimate)
                    .filter(|(_, e)| matches!(e.message, Recorded::Belief(_)))
                    .map(|(i, _)| i),
            )
            .collect();
        Replay {
            est: estimator,
            settings,
            recording,
            next_event: 0,
            beliefs,
            next_belief: 0,
            first_estimate,
            rows: 0,
            ended: false,
            compared: 0,
            max_dp: 0.0,
        }
    }

    /// The estimator, as the steps so far left it.
    pub fn estimator(&self) -> &Estimator<M> {
        &self.est
    }

    /// Recorded beliefs compared so far.
    pub fn compared(&self) -> usize {
        self.compared
    }

    /// The largest probability difference over the beliefs compared so far.
    pub fn max_dp(&self) -> f64 {
        self.max_dp
    }

    /// The next row, or `None` after the end of the bag.
    pub fn next_step(&mut self) -> Option<Step> {
        let recording: &'r Recording = self.recording;
        let events = &recording.events;
        loop {
            let Some(ev) = events.get(self.next_event) else {
                return self.end();
            };
            let at = self.next_event;
            self.next_event += 1;
            let (kind, command_id, applied) = match &ev.message {
                Recorded::Belief(_)
                    if at < self.first_estimate && self.beliefs.first() != Some(&at) =>
                {
                    return Some(self.row(ev.log_time, StepKind::Belief, None, Verdict::Skipped));
                }
                // Compared when the replay makes its counterpart.
                Recorded::Belief(_) => continue,
                Recorded::Estimate(m) => (
                    StepKind::Estimate,
                    None,
                    match self.est.on_initial_estimate(m) {
                        Ok(()) => Applied::Changed,
                        Err(r) => Applied::Refused(r.0),
                    },
                ),
                Recorded::Command(m) => (
                    StepKind::Command,
                    Some(m.command_id),
                    match self.est.on_command(m) {
                        Ok(()) => Applied::Stored,
                        Err(r) => Applied::Refused(r.0),
                    },
                ),
                Recorded::Contact(m) => (
                    StepKind::Contact,
                    Some(m.command_id),
                    match self.est.on_contact(m) {
                        Ok(ContactOutcome::Updated(_)) => Applied::Changed,
                        Ok(ContactOutcome::NotRun) => Applied::NotRun,
                        Err(r) => Applied::Refused(r.0),
                    },
                ),
            };
            let mut step = self.row(ev.log_time, kind, command_id, Verdict::Stored);
            step.verdict = match applied {
                Applied::Changed => self.compare_next(&mut step),
                Applied::Stored => Verdict::Stored,
                Applied::NotRun => self.unanswered(at, Verdict::NotRun),
                Applied::Refused(why) if kind == StepKind::Command => Verdict::Refused(why),
                Applied::Refused(why) => self.unanswered(at, Verdict::Refused(why)),
            };
            return Some(step);
        }
    }

    fn row(
        &mut self,
        log_time: u64,
        kind: StepKind,
        command_id: Option<u64>,
        verdict: Verdict,
    ) -> Step {
        self.rows += 1;
        Step {
            index: self.rows,
            log_time: Some(log_time),
            kind,
            command_id,
            recorded_cell: None,
            replayed_cell: None,
            max_dp: None,
            verdict,
        }
    }

    /// Compares the belief the replay just made with the next recorded one.
    fn compare_next(&mut self, step: &mut Step) -> Verdict {
        let recording: &'r Recording = self.recording;
        let events = &recording.events;
        let Some(&at) = self.beliefs.get(self.next_belief) else {
            return Verdict::Mismatch(format!(
                "the replay made a belief, but the bag's {} beliefs are all used (did the recording stop early?)",
                self.beliefs.len()
            ));
        };
        self.next_belief += 1;
        let Recorded::Belief(recorded) = &events[at].message else {
            unreachable!("`beliefs` indexes belief events only")
        };
        let Some(out) = self
            .est
            .outputs(recorded.header.stamp.clone(), &self.settings)
        else {
            unreachable!("a changed estimator has a belief")
        };
        let grid = self.est.belief().map(|b| b.grid().clone());
        let Some(grid) = grid else {
            unreachable!("a changed estimator has a belief")
        };
        let c = compare(recorded, &out.belief, &grid);
        step.recorded_cell = c.recorded_cell;
        step.replayed_cell = c.replayed_cell;
        step.max_dp = Some(c.max_dp);
        self.compared += 1;
        if !self.max_dp.is_nan() && (c.max_dp.is_nan() || c.max_dp > self.max_dp) {
            self.max_dp = c.max_dp;
        }
        match c.difference {
            None => Verdict::Match,
            Some(d) => Verdict::Mismatch(format!(
                "recorded belief #{} (sequence {}): {d}",
                self.next_belief, events[at].sequence
            )),
        }
    }

    /// `verdict` for an estimate or contact that made no belief, unless the bag has a belief
    /// logged before the next estimate or contact: then this step must have made it.
    fn unanswered(&self, at: usize, verdict: Verdict) -> Verdict {
        let events = &self.recording.events;
        let Some(&b) = self.beliefs.get(self.next_belief) else {
            return verdict;
        };
        let next_input = events[at + 1..]
            .iter()
            .find(|e| matches!(e.message, Recorded::Estimate(_) | Recorded::Contact(_)));
        let belief_time = events[b].log_time;
        if next_input.is_some_and(|n| n.log_time <= belief_time) {
            return verdict;
        }
        let why = match verdict {
            Verdict::Refused(r) => format!("refused: {r}"),
            _ => "the command was not run".to_owned(),
        };
        Verdict::Mismatch(format!(
            "the bag has a belief (sequence {}) logged {:.6} s after this message, the replay made none ({why})",
            events[b].sequence,
            belief_time.saturating_sub(events[at].log_time) as f64 * 1e-9
        ))
    }

    fn end(&mut self) -> Option<Step> {
        if self.ended {
            return None;
        }
        self.ended = true;
        let left = self.beliefs.len() - self.next_belief;
        if left == 0 {
            return None;
        }
        let first = &self.recording.events[self.beliefs[self.next_belief]];
        self.rows += 1;
        Some(Step {
            index: self.rows,
            log_time: None,
            kind: StepKind::End,
            command_id: None,
            recorded_cell: None,
            replayed_cell: None,
            max_dp: None,
            verdict: Verdict::Mismatch(format!(
                "{left} recorded beliefs (from sequence {}) were not reproduced",
                first.sequence
            )),
        })
    }
}

impl<M: WrtModels + ContactReader> Iterator for Replay<'_, M> {
    type Item = Step;

    fn next(&mut self) -> Option<Step> {
        self.next_step()
    }
}

#[cfg(test)]
mod tests;
