//! The `belief_estimator` node's status.

use wrt::policy::WrtModels;

use super::{Health, Level, Status, seconds};
use crate::estimator::{Backend, ContactReader, Estimator};
use crate::topics::{CONTACT_OBSERVATION, INITIAL_ESTIMATE, TRAJECTORY_COMMAND};

/// The task of the `belief_estimator` status (its name is `belief_estimator: belief`).
pub const ESTIMATOR_TASK: &str = "belief";

/// What `backend` loaded off-line, for the `tables loaded` key of the estimator's and the
/// selector's statuses.
pub fn tables_loaded(backend: &Backend) -> String {
    match backend {
        Backend::Probe { models, .. } => format!(
            "none: the probe model is computed exactly ({} probes)",
            models.probes().len()
        ),
        Backend::Arm { models, grid, .. } => format!(
            "{} WRTs' observation and outcome tables, on a {}-cell grid",
            models.models().wrts().len(),
            grid.len()
        ),
    }
}

/// The `belief_estimator` status: `WARN` when messages were refused since the last report, else
/// `OK` with the belief (or that it waits for its prior). `tables` is [`tables_loaded`];
/// `health` counts the updates (handled) and the time from a contact's arrival to the belief
/// that includes it published (latency).
pub fn estimator_status<M: WrtModels + ContactReader>(
    est: &Estimator<M>,
    tables: &str,
    health: &Health,
) -> Status {
    let mut s = Status::new("none");
    let belief = match est.belief() {
        None => {
            let waiting = format!("no belief yet: waiting for {INITIAL_ESTIMATE}");
            s.summary(Level::Ok, waiting.clone());
            waiting
        }
        Some(b) => {
            let text = format!("{} cells, entropy {:.4} nats", b.cells().len(), b.entropy());
            s.summary(Level::Ok, format!("belief of {text}"));
            text
        }
    };
    s.add("belief", belief)
        .add("last command included", est.last_command())
        .add("pending commands", est.pending_commands())
        .add("updates", health.handled_total())
        .add(
            "last update latency (s)",
            health.latency().map_or("none yet".to_owned(), seconds),
        )
        .add("tables loaded", tables)
        .add("WRTs", est.models().roles().len());
    health.add_refusals(
        &mut s,
        &[INITIAL_ESTIMATE, TRAJECTORY_COMMAND, CONTACT_OBSERVATION],
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::REFUSED_KEY;
    use std::time::Duration;
    use wrt::probe::models::ProbeModels;
    use wrt_msgs::msg::TrajectoryCommand;

    fn estimator() -> (Estimator<ProbeModels>, String) {
        let backend = Backend::probe(&Backend::demo_scenario()).unwrap();
        let tables = tables_loaded(&backend);
        let (models, grid, prune_below) = backend.into_probe();
        (Estimator::new(models, grid, prune_below, 10), tables)
    }

    #[test]
    fn waiting_then_a_belief_then_a_refusal() {
        let (mut est, tables) = estimator();
        let mut h = Health::default();
        let s = estimator_status(&est, &tables, &h);
        assert_eq!(s.level, Level::Ok);
        assert_eq!(
            s.message,
            "no belief yet: waiting for /wrt/initial_estimate"
        );
        assert!(
            s.value("tables loaded")
                .unwrap()
                .starts_with("none: the probe model"),
            "{s:?}"
        );
        assert_eq!(s.value("pending commands"), Some("0"));
        assert_eq!(s.value("last update latency (s)"), Some("none yet"));
        assert_eq!(
            s.value("WRTs"),
            Some(est.models().roles().len().to_string().as_str())
        );

        let prior = crate::replay::demo::pose_estimate(
            wrt::world::Pose2::new(0.6, 0.0, 0.0),
            [0.03, 0.03, 0.157],
        );
        est.on_initial_estimate(&prior).unwrap();
        let cmd = TrajectoryCommand {
            command_id: 5,
            wrt_name: "push_x_middle".into(),
            ..Default::default()
        };
        est.on_command(&cmd).unwrap();
        h.handled();
        h.set_latency(Duration::from_millis(12));
        let s = estimator_status(&est, &tables, &h);
        assert_eq!(s.level, Level::Ok);
        assert!(s.message.starts_with("belief of "), "{s:?}");
        assert_eq!(s.value("pending commands"), Some("1"));
        assert_eq!(s.value("updates"), Some("1"));
        assert_eq!(s.value("last update latency (s)"), Some("0.012"));

        // What the glue does with a refused message: count it on its topic.
        let bad = TrajectoryCommand {
            command_id: 6,
            wrt_name: "no such probe".into(),
            ..Default::default()
        };
        assert!(est.on_command(&bad).is_err());
        h.refused(TRAJECTORY_COMMAND);
        let s = estimator_status(&est, &tables, &h);
        assert_eq!(s.level, Level::Warn, "{s:?}");
        assert_eq!(s.value(REFUSED_KEY), Some("1"));
        assert_eq!(s.value("refused on /wrt/trajectory_command"), Some("1"));
        assert_eq!(s.value("refused on /wrt/contact_observation"), Some("0"));
        assert_eq!(
            s.value("pending commands"),
            Some("1"),
            "the refused one is not pending"
        );
    }
}
