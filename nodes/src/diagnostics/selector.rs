//! The `wrt_selector` node's status.

use wrt::policy::WrtModels;

use super::{Health, Level, Status, seconds};
use crate::selector::{ABORTED, Awaiting, CANCELED, CommandWriter, Selector};
use crate::topics::{BELIEF, CONTACT_OBSERVATION};

/// The task of the `wrt_selector` status (its name is `wrt_selector: episode`).
pub const SELECTOR_TASK: &str = "episode";

/// The endings that leave the selector's status at `ERROR`: the episode was cut off (a timeout,
/// a lost belief) or the object was knocked over.
const ERROR_ENDINGS: [&str; 2] = [ABORTED, "knocked"];

/// The topics whose refusals the `wrt_selector` status counts by name.
pub const SELECTOR_INPUTS: &[&str] = &[BELIEF, CONTACT_OBSERVATION];

/// [`selector_base`] with the refusals of `health` (on [`SELECTOR_INPUTS`]) added.
pub fn selector_status<M: WrtModels + CommandWriter>(
    sel: &Selector<'_, M>,
    tables: &str,
    health: &Health,
) -> Status {
    let mut s = selector_base(sel, tables, health);
    health.add_refusals(&mut s, SELECTOR_INPUTS);
    s
}

/// The `wrt_selector` status but for the refusals: `ERROR` after an episode that ended aborted
/// or knocked, `WARN` after one that ended otherwise without success (until the next episode
/// starts; a canceled one is what its client asked for: `OK`), else `OK` with the episode state
/// (and, with [`selector_status`], `WARN` when messages were refused since the last report). `tables` is
/// [`super::tables_loaded`]; `health` counts the commands sent (handled) and the time from the
/// message that led to a command (belief, contact or start request) to its publication
/// (latency).
pub fn selector_base<M: WrtModels + CommandWriter>(
    sel: &Selector<'_, M>,
    tables: &str,
    health: &Health,
) -> Status {
    let mut s = Status::new("none");
    let state = match sel.awaiting() {
        Awaiting::Contact(id) => format!("running: waiting for the contact of command {id}"),
        Awaiting::Belief(id) => {
            format!("running: waiting for the belief that includes command {id}")
        }
        Awaiting::Nothing if sel.has_belief() => "idle".to_owned(),
        Awaiting::Nothing => format!("idle: no belief on {BELIEF} yet"),
    };
    s.summary(Level::Ok, state.clone());
    let last = sel.last_status();
    s.add("episode state", &state)
        .add(
            "pending commands",
            usize::from(matches!(sel.awaiting(), Awaiting::Contact(_))),
        )
        .add("attempt", last.map_or(0, |l| l.attempt))
        .add(
            "last episode",
            match last {
                Some(l) if l.done => format!("{} after {} attempt(s)", l.ending, l.attempt),
                Some(_) => "running".to_owned(),
                None => "none yet".to_owned(),
            },
        )
        .add("commands sent", health.handled_total())
        .add(
            "last decision latency (s)",
            health.latency().map_or("none yet".to_owned(), seconds),
        )
        .add("tables loaded", tables);
    if let Some(l) = last.filter(|l| l.done && !l.success && l.ending != CANCELED) {
        let level = if ERROR_ENDINGS.contains(&l.ending.as_str()) {
            Level::Error
        } else {
            Level::Warn
        };
        s.merge_summary(
            level,
            format!("the last episode ended {}: {}", l.ending, l.detail),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::Backend;
    use crate::selector::{Action, params_table};
    use std::time::Duration;
    use wrt_msgs::builtin_interfaces::Time;
    use wrt_msgs::msg::Belief as BeliefMsg;

    fn stamp() -> Time {
        Time { sec: 1, nanosec: 0 }
    }

    #[test]
    fn idle_running_then_an_aborted_episode_is_an_error() {
        let mut sc = Backend::demo_scenario();
        // A coarse grid keeps the debug-build test quick.
        sc.grid.x.resolution = 0.01;
        sc.grid.y.resolution = 0.01;
        sc.grid.theta.resolution = 0.1;
        sc.grid.theta.half_extent = 0.5;
        let backend = Backend::probe(&sc).unwrap();
        let tables = super::super::tables_loaded(&backend);
        let (models, grid, prune_below) = backend.into_probe();
        let p = params_table().resolve([]).unwrap();
        let settings = crate::selector::node::settings(&p).unwrap();
        let mut sel = Selector::new(&models, grid.clone(), prune_below, settings, 100);
        let mut h = Health::default();

        let s = selector_status(&sel, &tables, &h);
        assert_eq!(s.level, Level::Ok);
        assert_eq!(s.message, "idle: no belief on /wrt/belief yet");
        assert_eq!(s.value("last episode"), Some("none yet"));
        assert_eq!(s.value("pending commands"), Some("0"));

        // What the glue does with a refused message: count it on its topic.
        let off_grid = BeliefMsg::default();
        assert!(sel.on_belief(&off_grid, stamp()).is_err());
        h.refused(BELIEF);
        let s = selector_status(&sel, &tables, &h);
        assert_eq!(s.level, Level::Warn);
        assert_eq!(s.value("refused on /wrt/belief"), Some("1"));
        h.reported();

        let est = crate::estimator::Estimator::new(models.clone(), grid, prune_below, 10);
        let mut est = est;
        est.on_initial_estimate(&crate::replay::demo::estimate_msg(&sc))
            .unwrap();
        let b = est.belief_message(stamp(), "wam/base_link").unwrap();
        sel.on_belief(&b, stamp()).unwrap();
        assert_eq!(selector_status(&sel, &tables, &h).message, "idle");
        let actions = sel.start(stamp()).unwrap();
        let id = actions
            .iter()
            .find_map(|a| match a {
                Action::Command(c) => Some(c.command_id),
                _ => None,
            })
            .expect("a first command");
        h.handled();
        h.set_latency(Duration::from_millis(40));
        let s = selector_status(&sel, &tables, &h);
        assert_eq!(s.level, Level::Ok, "{s:?}");
        assert_eq!(
            s.message,
            format!("running: waiting for the contact of command {id}")
        );
        assert_eq!(s.value("pending commands"), Some("1"));
        assert_eq!(s.value("last episode"), Some("running"));
        assert_eq!(s.value("commands sent"), Some("1"));
        assert_eq!(s.value("last decision latency (s)"), Some("0.040"));

        // Canceled by its client (ended when the running command's wait ends): what was asked
        // for, no warning.
        assert!(sel.cancel().is_empty(), "the running command is awaited");
        sel.abort("SIGINT received", stamp());
        let s = selector_status(&sel, &tables, &h);
        assert_eq!(s.level, Level::Ok, "{s:?}");
        assert_eq!(s.value("last episode"), Some("canceled after 1 attempt(s)"));

        // A second episode, which the node stops (or a timeout ends) before the contact comes.
        sel.start(stamp()).unwrap();
        sel.abort("SIGINT received", stamp());
        let s = selector_status(&sel, &tables, &h);
        assert_eq!(s.level, Level::Error, "{s:?}");
        assert!(
            s.message.starts_with("the last episode ended aborted: "),
            "{s:?}"
        );
        assert_eq!(s.value("last episode"), Some("aborted after 1 attempt(s)"));
        assert_eq!(s.value("pending commands"), Some("0"));
    }
}
