//! Bags without a robot or DDS: the demo episode of `wrt demo` as the node set would have
//! recorded it, for trying `wrt-replay` and for tests.
//!
//! [`demo_events`] runs the scenario's episode (the core's controller on the simulated point
//! robot) and feeds its prior, commands and readings to an [`Estimator`], which gives the
//! beliefs; [`write_bag`] writes such messages with the recorder's [`BagWriter`].

use std::path::Path;
use std::sync::Arc;

use wrt::belief::Grid;
use wrt::probe::models::ProbeModels;
use wrt::world::Pose2;

use wrt::probe::demo::Scenario;
use wrt_msgs::geometry_msgs::{Pose2D, PoseWithCovarianceStamped};
use wrt_msgs::msg::{ContactObservation, TrajectoryCommand};
use wrt_msgs::{RosType, to_cdr};

use super::{Recorded, Topics};
use crate::bag::{BagInfo, BagWriter, Definitions, OfferedQos, TopicSpec, WriterOptions};
use crate::estimator::{
    ContactOutcome, Estimator, PROBE_TIP_SENSOR, PROBE_TRAVEL_JOINT, max_pending_commands,
    output_settings, params_table,
};
use crate::{Error, Result};

/// Log time of the first message of a demo bag (ns since the epoch: 2023-11-14).
pub const DEMO_START: u64 = 1_700_000_000_000_000_000;
/// Log time between two messages of a demo bag (ns).
pub const DEMO_PERIOD: u64 = 10_000_000;

/// The initial estimate whose prior is `s`'s.
pub fn estimate_msg(s: &Scenario) -> PoseWithCovarianceStamped {
    let mut m = pose_estimate(s.prior.mean, s.prior.std);
    m.header.frame_id = "wam/base_link".into();
    m
}

/// A vision estimate at `mean` with standard deviations `std` (x, y, yaw) on the covariance's
/// diagonal, as `prior_from_estimate` reads it.
pub fn pose_estimate(mean: Pose2, std: [f64; 3]) -> PoseWithCovarianceStamped {
    let mut m = PoseWithCovarianceStamped::default();
    m.pose.pose.position.x = mean.x;
    m.pose.pose.position.y = mean.y;
    m.pose.pose.orientation.z = (mean.theta / 2.0).sin();
    m.pose.pose.orientation.w = (mean.theta / 2.0).cos();
    m.pose.covariance[0] = std[0] * std[0];
    m.pose.covariance[7] = std[1] * std[1];
    m.pose.covariance[35] = std[2] * std[2];
    m
}

/// The probe reading `touched` after travelling `distance` (m), answering command `id`.
pub fn probe_contact(id: u64, touched: bool, distance: f64) -> ContactObservation {
    ContactObservation {
        command_id: id,
        outcome: if touched {
            ContactObservation::OUTCOME_CONTACT
        } else {
            ContactObservation::OUTCOME_COMPLETED
        },
        joint_names: vec![PROBE_TRAVEL_JOINT.into()],
        joint_positions: vec![distance],
        sensor_names: vec![PROBE_TIP_SENSOR.into()],
        touched: vec![touched],
        forces: vec![if touched { 1.0 } else { 0.0 }],
        ..ContactObservation::default()
    }
}

/// A fresh estimator on the point robot of scenario `s` (what `model: probe` loads), remembering
/// at most `max_commands` unanswered commands.
///
/// # Errors
/// [`ErrorKind::Model`](crate::ErrorKind::Model) when the core refuses the scenario's grid,
/// sensor model, box or probes.
pub fn probe_estimator(s: &Scenario, max_commands: usize) -> Result<Estimator<ProbeModels>> {
    let build = || -> wrt::Result<_> {
        let grid = Arc::new(Grid::new(&s.grid)?);
        let models = ProbeModels::new(s.world, s.probes.clone(), grid.clone(), s.sensor.clone())?;
        Ok(Estimator::new(models, grid, s.prune_below, max_commands))
    };
    build().map_err(|e| Error::model("probe scenario", e))
}

/// The messages of `s`'s demo episode with their log times, [`DEMO_PERIOD`] apart from
/// [`DEMO_START`]: the initial estimate, then per decision its command (ids from 1) and its
/// contact, each followed by the belief the estimator (default parameters) publishes for it.
///
/// # Errors
/// [`ErrorKind::Model`](crate::ErrorKind::Model) when the core refuses the scenario;
/// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) when the estimator refuses one of the
/// episode's messages.
pub fn demo_events(s: &Scenario) -> Result<Vec<(u64, Recorded)>> {
    let demo = wrt::probe::demo::run(s).map_err(|e| Error::model("demo episode", e))?;
    let params = params_table().resolve([])?;
    let settings = output_settings(&params)?;
    let mut est = probe_estimator(s, max_pending_commands(&params)?)?;
    let names: Vec<String> = est
        .models()
        .probes()
        .iter()
        .map(|p| p.name.clone())
        .collect();
    let mut out = Vec::new();
    let mut push = |m: Recorded| {
        let t = DEMO_START + out.len() as u64 * DEMO_PERIOD;
        out.push((t, m));
    };
    let refused = |r: crate::estimator::Rejected| Error::invalid("demo episode", r);
    let estimate = estimate_msg(s);
    est.on_initial_estimate(&estimate).map_err(refused)?;
    push(Recorded::Estimate(estimate));
    let belief = |est: &Estimator<_>| {
        est.outputs(Default::default(), &settings)
            .map(|o| Recorded::Belief(o.belief))
    };
    push(belief(&est).ok_or_else(|| Error::invalid("demo episode", "no prior"))?);
    for (i, d) in demo.episode.decisions.iter().enumerate() {
        let id = i as u64 + 1;
        let e = d.planned.placed_at;
        let command = TrajectoryCommand {
            command_id: id,
            wrt_name: names[d.planned.wrt].clone(),
            estimated_pose: Pose2D {
                x: e.x,
                y: e.y,
                theta: e.theta,
            },
            guarded: true,
            ..TrajectoryCommand::default()
        };
        est.on_command(&command).map_err(refused)?;
        push(Recorded::Command(command));
        let o = &d.executed.observation;
        let contact = probe_contact(id, o.touched() != 0, o.values()[0]);
        let outcome = est.on_contact(&contact).map_err(refused)?;
        push(Recorded::Contact(contact));
        if let ContactOutcome::Updated(_) = outcome {
            push(belief(&est).ok_or_else(|| Error::invalid("demo episode", "no belief"))?);
        }
    }
    Ok(out)
}

/// Writes `events` into a new bag folder `dir` with the recorder's writer, one channel per topic
/// of `topics` (reliable QoS; latched for the belief).
///
/// # Errors
/// As [`BagWriter::create`], [`BagWriter::add_topic`], [`BagWriter::write`] and
/// [`BagWriter::finish`]; [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) when a message
/// does not encode.
pub fn write_bag(dir: &Path, topics: &Topics, events: &[(u64, Recorded)]) -> Result<BagInfo> {
    let defs = Definitions::new();
    let mut w = BagWriter::create(dir, WriterOptions::default())?;
    let mut latched = OfferedQos::ros_default();
    latched.durability = "transient_local".into();
    let mut add = |name: &str, type_name: &str, qos: OfferedQos| {
        w.add_topic(
            &defs,
            TopicSpec {
                name: name.into(),
                type_name: type_name.into(),
                qos: vec![qos],
            },
        )
    };
    let ids = [
        add(
            &topics.initial_estimate,
            PoseWithCovarianceStamped::TYPE_NAME,
            OfferedQos::ros_default(),
        )?,
        add(
            &topics.trajectory_command,
            TrajectoryCommand::TYPE_NAME,
            OfferedQos::ros_default(),
        )?,
        add(
            &topics.contact_observation,
            ContactObservation::TYPE_NAME,
            OfferedQos::ros_default(),
        )?,
        add(&topics.belief, wrt_msgs::msg::Belief::TYPE_NAME, latched)?,
    ];
    for (t, m) in events {
        let encoded = match m {
            Recorded::Estimate(m) => to_cdr(m).map(|b| (0, b)),
            Recorded::Command(m) => to_cdr(m).map(|b| (1, b)),
            Recorded::Contact(m) => to_cdr(m).map(|b| (2, b)),
            Recorded::Belief(m) => to_cdr(m).map(|b| (3, b)),
        };
        let (slot, bytes) = encoded.map_err(|e| Error::invalid("demo bag message", e))?;
        w.write(ids[slot], *t, &bytes)?;
    }
    w.finish()
}

/// [`demo_events`] of the scenario file `scenario` (e.g. `config/demo.toml`) written by
/// [`write_bag`] into the new bag folder `dir`, on the default topics.
///
/// # Errors
/// [`ErrorKind::Model`](crate::ErrorKind::Model) naming the file when it cannot be read; as
/// [`demo_events`] and [`write_bag`] otherwise.
pub fn write_demo_bag(dir: &Path, scenario: &Path) -> Result<BagInfo> {
    let s: Scenario = wrt::config::load_toml(scenario)
        .map_err(|e| Error::model(format!("probe scenario {}", scenario.display()), e))?;
    write_bag(dir, &Topics::default(), &demo_events(&s)?)
}
