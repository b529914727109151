//! What the node's loop decides between messages, kept in the [`Selector`] so tests reach it:
//! autostart, the wait for the command's subscribers before the first command, the deadline of
//! what the episode waits for, and when an `exit_when_done` node may exit.

use std::time::{Duration, Instant};

use wrt::policy::WrtModels;
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::msg::ExecutionStatus;

use super::{Action, Awaiting, CommandWriter, Selector};
use crate::Result;
use crate::ros::params::Params;
use crate::topics::{BELIEF, CONTACT_OBSERVATION, TRAJECTORY_COMMAND};

/// How long the episode waits for each answer (the parameters `contact_timeout` and
/// `belief_timeout`, in seconds; they can change while the node runs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timeouts {
    /// From a command to its contact observation (s).
    pub contact: f64,
    /// From a contact observation to the belief that includes it (s).
    pub belief: f64,
}

impl Timeouts {
    /// The timeouts parameters `p` (of [`super::params_table`]) give now.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when one is missing.
    pub fn from_params(p: &Params) -> Result<Timeouts> {
        Ok(Timeouts {
            contact: p.f64("contact_timeout")?,
            belief: p.f64("belief_timeout")?,
        })
    }
}

/// An episode the selector stopped itself: why (the `/rosout` error) and the statuses to
/// publish.
#[derive(Debug, Clone, PartialEq)]
pub struct Aborted {
    /// What was missing, e.g. `no /wrt/belief including command 7 within belief_timeout = 2 s`.
    pub why: String,
    /// The final status of the episode (none if no episode was running).
    pub actions: Vec<Action>,
}

/// The node's own state around the [`Selector`]'s episodes.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Session {
    /// Start an episode on the first belief.
    pub(super) autostart: bool,
    /// An episode was started (by the service or by autostart).
    pub(super) started_once: bool,
    /// The command's subscribers were found matched once; later commands do not wait.
    pub(super) matched: bool,
    /// What the armed deadline is for, and when it expires.
    pub(super) deadline: Option<(Awaiting, Instant)>,
}

impl<M: WrtModels + CommandWriter> Selector<'_, M> {
    /// The same selector starting an episode on the first belief it takes (the `autostart`
    /// parameter), once: later episodes start through [`Selector::start`].
    pub fn with_autostart(mut self, autostart: bool) -> Self {
        self.session.autostart = autostart;
        self
    }

    /// Whether an episode was ever started.
    pub fn started_once(&self) -> bool {
        self.session.started_once
    }

    /// Whether the belief that just arrived starts the first episode (autostart): no episode
    /// was started yet and none is running.
    pub(super) fn autostarts(&self) -> bool {
        self.session.autostart && !self.session.started_once && !self.running()
    }

    /// Whether the command about to be sent must first wait for [`TRAJECTORY_COMMAND`]'s
    /// subscribers to match: until one wait succeeded, every command waits (so none is lost to
    /// discovery).
    pub fn must_wait_for_match(&self) -> bool {
        !self.session.matched
    }

    /// The outcome of that wait: `found` of `want` subscribers matched within `within`, with
    /// `lacking` what the graph an episode needs still misses ([`crate::graph::missing`]). Too
    /// few aborts the episode: the command is not to be sent, and the next one waits again.
    ///
    /// # Errors
    /// [`Aborted`] naming the counts, `match_timeout` and what the graph lacks.
    pub fn on_match(
        &mut self,
        found: usize,
        want: usize,
        within: Duration,
        lacking: &[String],
        stamp: Time,
    ) -> std::result::Result<(), Aborted> {
        if found >= want {
            self.session.matched = true;
            return Ok(());
        }
        let mut why = format!(
            "{found} of {want} subscribers of {TRAJECTORY_COMMAND} matched within match_timeout = {} s",
            within.as_secs_f64()
        );
        if !lacking.is_empty() {
            why.push_str(&format!("; the graph lacks: {}", lacking.join("; ")));
        }
        let actions = self.abort(&why, stamp);
        Err(Aborted { why, actions })
    }

    /// The deadline of what the episode waits for now, armed at `now` plus its timeout when
    /// that changed since the last call (`timeouts` is read only then), none when nothing is
    /// awaited.
    ///
    /// # Errors
    /// What `timeouts` returns.
    pub fn deadline<E>(
        &mut self,
        now: Instant,
        timeouts: impl FnOnce() -> std::result::Result<Timeouts, E>,
    ) -> std::result::Result<Option<Instant>, E> {
        let awaiting = self.awaiting();
        if self.session.deadline.map(|d| d.0) != Some(awaiting) {
            let seconds = match awaiting {
                Awaiting::Nothing => None,
                Awaiting::Contact(_) => Some(timeouts()?.contact),
                Awaiting::Belief(_) => Some(timeouts()?.belief),
            };
            self.session.deadline = seconds.map(|s| (awaiting, now + Duration::from_secs_f64(s)));
        }
        Ok(self.session.deadline.map(|d| d.1))
    }

    /// The armed deadline expired: the episode is aborted, naming what it waited for and the
    /// timeout now in `timeouts`.
    pub fn on_timeout(&mut self, timeouts: &Timeouts, stamp: Time) -> Aborted {
        let why = match self.session.deadline.map(|d| d.0) {
            Some(Awaiting::Contact(id)) => format!(
                "no {CONTACT_OBSERVATION} for command {id} within contact_timeout = {} s",
                timeouts.contact
            ),
            Some(Awaiting::Belief(id)) => format!(
                "no {BELIEF} including command {id} within belief_timeout = {} s",
                timeouts.belief
            ),
            _ => "timeout".to_owned(),
        };
        let actions = self.abort(&why, stamp);
        Aborted { why, actions }
    }

    /// The final status of the last episode once it is over, for a node that exits after its
    /// first (`exit_when_done`); `None` before an episode was started and while one runs.
    pub fn finished(&self) -> Option<&ExecutionStatus> {
        self.last_status()
            .filter(|s| s.done && self.session.started_once && !self.running())
    }
}
