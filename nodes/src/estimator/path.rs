//! The estimator's path per contact as benchmark workloads, shared by the criterion bench
//! (`cargo bench -p wrt_nodes --bench estimator_arm`) and `wrt bench --json` (through the
//! `wrt_node_bench` program), so that both time the same thing: decode the contact's CDR bytes,
//! build the tables' observation, update through the core's `policy::observe`, the node's whole
//! handler, the outputs (`/wrt/belief` first) and encoding them.
//!
//! - **probe**: the demo scenario (`config/demo.toml`, a 35 301-cell grid), its prior (which
//!   `tests/ros/bench_estimator_latency.py` uses too) and the `push_x_middle` reading after 0.24 m.
//! - **arm**: the pitcher's tables (built into the table cache when missing) on the experiment's
//!   widest prior, one handle-grasp contact with the pitcher 2 cm aside and 17 degrees turned, as
//!   sim_arm reports it.
//!
//! The files are the shipped ones, or those of `WRT_CONFIG_DIR`.

use std::path::Path;
use std::time::Duration;

use serde::Serialize;
use wrt::belief::{Belief, Observation};
use wrt::bench::{Timing, floor, time_fresh_into, time_into, timing_of};
use wrt::experiment::ArmFiles;
use wrt::policy::{WrtModels, observe};
use wrt::world::Pose2;
use wrt_msgs::geometry_msgs::PoseWithCovarianceStamped;
use wrt_msgs::msg::{ContactObservation, TrajectoryCommand};
use wrt_msgs::{from_cdr, to_cdr};

use super::{
    ArmReader, Backend, ContactReader, Estimator, KEPT_PLACEMENTS, OutputSettings,
    PROBE_TIP_SENSOR, PROBE_TRAVEL_JOINT,
};
use crate::sim_arm::simulated_exchange;
use crate::{Error, Result};

/// One backend's estimator with a prior, a command and the contact that answers it.
pub struct PathWorkload<M> {
    /// The estimator, holding the prior and the command (placed ahead, as in the node).
    pub estimator: Estimator<M>,
    /// The prior's initial estimate.
    pub estimate: PoseWithCovarianceStamped,
    /// The command.
    pub command: TrajectoryCommand,
    /// The contact answering it.
    pub contact: ContactObservation,
    /// The contact's CDR bytes, as the subscription receives them.
    pub contact_cdr: Vec<u8>,
    /// The command's trajectory, by index.
    pub wrt: usize,
    /// Where the command placed it.
    pub placed_at: Pose2,
    /// The tables' observation of the contact.
    pub observation: Observation,
    /// The prior.
    pub prior: Belief,
}

/// The output settings the node's defaults give (500 markers).
pub fn default_output_settings() -> OutputSettings {
    OutputSettings {
        frame_id: "wam/base_link".into(),
        max_markers: 500,
        marker_diameter: 0.01,
        marker_theta_height: 0.1,
    }
}

impl<M: WrtModels + ContactReader> PathWorkload<M> {
    fn new(
        mut estimator: Estimator<M>,
        estimate: PoseWithCovarianceStamped,
        command: TrajectoryCommand,
        contact: ContactObservation,
    ) -> Result<Self> {
        let refused = |r: crate::wire::Rejected| Error::invalid("the workload", r.0);
        estimator.on_initial_estimate(&estimate).map_err(refused)?;
        estimator.on_command(&command).map_err(refused)?;
        let wrt = estimator
            .models()
            .wrt_index(&command.wrt_name)
            .ok_or_else(|| Error::invalid("the workload", "its WRT is not in the library"))?;
        let p = &command.estimated_pose;
        let placed_at = Pose2::new(p.x, p.y, p.theta);
        let observation = estimator
            .models()
            .observation(wrt, &placed_at, &contact)
            .map_err(|e| Error::invalid("the workload's contact", e))?;
        let contact_cdr =
            to_cdr(&contact).map_err(|e| Error::invalid("the workload's contact", e))?;
        let prior = estimator.belief().cloned().expect("a prior was just set");
        Ok(PathWorkload {
            estimator,
            estimate,
            command,
            contact,
            contact_cdr,
            wrt,
            placed_at,
            observation,
            prior,
        })
    }

    /// Sets the prior again and remembers the command: the state before the contact.
    pub fn reset(&mut self) {
        // Both were accepted when the workload was made.
        let _ = self.estimator.on_initial_estimate(&self.estimate);
        let _ = self.estimator.on_command(&self.command);
    }

    /// Times every step (each at least `budget` in all), the steps taking turns in
    /// [`ROUNDS`] rounds so that the machine's changes of speed during a run reach the update and
    /// the overhead alike; the estimator is left after the contact.
    pub fn timings(&mut self, budget: Duration) -> PathTimings {
        let share = budget / ROUNDS;
        let settings = default_output_settings();
        let mut ns = PathSteps::<Vec<f64>>::default();
        for _ in 0..ROUNDS {
            time_into(&mut ns.decode, share, 10, || {
                from_cdr::<ContactObservation>(&self.contact_cdr).expect("encoded above")
            });
            let models = self.estimator.models();
            time_into(&mut ns.observation, share, 10, || {
                models
                    .observation(self.wrt, &self.placed_at, &self.contact)
                    .expect("read above")
            });
            // Each call on a fresh copy of the prior, the copy made outside the timed part.
            time_fresh_into(
                &mut ns.observe_core,
                share,
                3,
                self,
                |w| w.prior.clone(),
                |w, mut b| {
                    let models = w.estimator.models();
                    observe(models, w.wrt, &w.placed_at, &w.observation, &mut b)
                        .expect("possible under the prior")
                },
            );
            time_fresh_into(&mut ns.on_contact, share, 3, self, Self::reset, |w, ()| {
                let _ = w.estimator.on_contact(&w.contact);
            });
            let est = &self.estimator;
            time_into(&mut ns.belief_message, share, 3, || {
                est.belief_message(Default::default(), &settings.frame_id)
            });
            time_into(&mut ns.pose_and_markers, share, 3, || {
                est.pose_and_markers(Default::default(), &settings)
            });
            let msg = est
                .belief_message(Default::default(), &settings.frame_id)
                .expect("a belief");
            time_into(&mut ns.encode_belief, share, 10, || {
                to_cdr(&msg).expect("encodable")
            });
            let (pose, markers) = est
                .pose_and_markers(Default::default(), &settings)
                .expect("a belief");
            time_into(&mut ns.encode_pose_and_markers, share, 10, || {
                (
                    pose.as_ref().map(|p| to_cdr(p).expect("encodable")),
                    to_cdr(&markers).expect("encodable"),
                )
            });
            let b = est.belief().expect("a belief");
            time_into(&mut ns.floor_logs, share, 10, || floor::logs(b.masses()));
            time_into(&mut ns.floor_in_order_sum, share, 10, || {
                floor::in_order_sum(b.masses())
            });
            time_into(&mut ns.floor_copy, share, 10, || {
                (b.cells().to_vec(), b.masses().to_vec())
            });
        }
        PathTimings {
            prior_cells: self.prior.cells().len(),
            posterior_cells: self.estimator.belief().map_or(0, |b| b.cells().len()),
            steps: ns.map(timing_of),
        }
    }
}

/// Rounds in which [`PathWorkload::timings`] alternates its steps.
pub const ROUNDS: u32 = 8;

/// What [`PathWorkload::timings`] measured.
#[derive(Debug, Clone, Serialize)]
pub struct PathTimings {
    /// Cells of the prior.
    pub prior_cells: usize,
    /// Cells of the belief after the contact.
    pub posterior_cells: usize,
    /// Each step's timing.
    #[serde(flatten)]
    pub steps: PathSteps<Timing>,
}

/// A value for each step of the estimator's path that [`PathWorkload::timings`] times.
#[derive(Debug, Clone, Default, Serialize)]
pub struct PathSteps<T> {
    /// The contact's CDR bytes to the message.
    pub decode: T,
    /// The message to the tables' observation.
    pub observation: T,
    /// The core's update (the placement kept, as the node has it), on a copy of the prior made
    /// outside the timed part.
    pub observe_core: T,
    /// The node's handler: checks, observation, update.
    pub on_contact: T,
    /// `/wrt/belief`, built.
    pub belief_message: T,
    /// `/wrt/pose_estimate` and the markers, built.
    pub pose_and_markers: T,
    /// `/wrt/belief` to CDR bytes.
    pub encode_belief: T,
    /// `/wrt/pose_estimate` and `/wrt/belief_markers` to CDR bytes.
    pub encode_pose_and_markers: T,
    /// [`floor::logs`] of the belief after the contact: the entropy's logarithms.
    pub floor_logs: T,
    /// [`floor::in_order_sum`] of its masses: one sum that keeps its order.
    pub floor_in_order_sum: T,
    /// A copy of its cells and masses.
    pub floor_copy: T,
}

impl<T> PathSteps<T> {
    /// Each step's value through `f`.
    pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> PathSteps<U> {
        PathSteps {
            decode: f(self.decode),
            observation: f(self.observation),
            observe_core: f(self.observe_core),
            on_contact: f(self.on_contact),
            belief_message: f(self.belief_message),
            pose_and_markers: f(self.pose_and_markers),
            encode_belief: f(self.encode_belief),
            encode_pose_and_markers: f(self.encode_pose_and_markers),
            floor_logs: f(self.floor_logs),
            floor_in_order_sum: f(self.floor_in_order_sum),
            floor_copy: f(self.floor_copy),
        }
    }
}

impl PathTimings {
    /// The node's work beyond the core's update over the update itself (medians): the
    /// handler's own part, the outputs and the codec of every message.
    pub fn overhead_over_update(&self) -> f64 {
        let s = &self.steps;
        let extra = (s.on_contact.median_ns - s.observe_core.median_ns).max(0.0)
            + s.decode.median_ns
            + s.belief_message.median_ns
            + s.pose_and_markers.median_ns
            + s.encode_belief.median_ns
            + s.encode_pose_and_markers.median_ns;
        extra / s.observe_core.median_ns
    }

    /// The least [`PathTimings::overhead_over_update`] can be with outputs that keep their
    /// numbers ([`floor`]): the entropy's logarithms, the moments' two sums in order and a copy
    /// of the cells and masses, over the update (medians).
    pub fn floor_over_update(&self) -> f64 {
        let s = &self.steps;
        (s.floor_logs.median_ns + 2.0 * s.floor_in_order_sum.median_ns + s.floor_copy.median_ns)
            / s.observe_core.median_ns
    }
}

/// The probe backend's workload on the demo scenario `scenario` (`config/demo.toml`): its prior,
/// then `push_x_middle` placed at the prior's mean, reading 0.24 m.
///
/// # Errors
/// The scenario's errors, as [`Backend::load`] gives them; a workload the models refuse.
pub fn probe(scenario: &Path) -> Result<PathWorkload<wrt::probe::models::ProbeModels>> {
    let shown = scenario.display().to_string();
    let s: wrt::probe::demo::Scenario = wrt::config::load_toml(scenario)
        .map_err(|e| Error::model(format!("probe scenario {shown}"), e))?;
    let Backend::Probe {
        models,
        grid,
        prune_below,
    } = Backend::probe(&s).map_err(|e| Error::model(format!("probe scenario {shown}"), e))?
    else {
        unreachable!("Backend::probe makes the probe backend")
    };
    let at = s.prior.mean;
    let command = TrajectoryCommand {
        command_id: 1,
        wrt_name: "push_x_middle".into(),
        estimated_pose: crate::convert::pose2d(&at),
        ..Default::default()
    };
    let contact = ContactObservation {
        command_id: 1,
        joint_names: vec![PROBE_TRAVEL_JOINT.into()],
        joint_positions: vec![0.24],
        sensor_names: vec![PROBE_TIP_SENSOR.into()],
        touched: vec![true],
        forces: vec![1.0],
        ..Default::default()
    };
    let estimate = crate::replay::demo::pose_estimate(at, s.prior.std);
    PathWorkload::new(
        Estimator::new(models, grid, prune_below, 1000),
        estimate,
        command,
        contact,
    )
}

/// The arm backend's workload: `object`'s shipped files (or `WRT_CONFIG_DIR`'s), its tables
/// from `cache` (built there when missing), the experiment's widest prior, the handle grasp.
///
/// # Errors
/// The files' and the tables' errors; a workload the models refuse.
pub fn arm(object: &str, cache: &Path) -> Result<PathWorkload<ArmReader>> {
    let model = |e: wrt::Error| Error::model(format!("the {object} workload"), e);
    let parts = ArmFiles::shipped(object).load().map_err(model)?;
    let tables = parts.load_tables(cache, &|_, _| {}).map_err(model)?;
    let models = parts.models(tables).map_err(model)?;
    let e = parts.nominal();
    let widest = parts
        .experiment
        .levels
        .last()
        .ok_or_else(|| Error::invalid("the arm workload", "the experiment has no levels"))?;
    let estimate =
        crate::replay::demo::pose_estimate(e, [widest.std_xy, widest.std_xy, widest.std_theta]);
    let wrt = models
        .wrts()
        .iter()
        .find(|w| w.role == wrt::policy::Role::Goal)
        .ok_or_else(|| Error::invalid("the arm workload", "the library has no goal WRT"))?
        .clone();
    let truth = Pose2::new(e.x + 0.004, e.y + 0.022, e.theta - 0.305);
    let (command, contact) =
        simulated_exchange(models.simulator(), &parts.scene, &wrt, &e, &truth, 1)
            .map_err(model)?
            .ok_or_else(|| {
                Error::invalid(
                    "the arm workload",
                    format!("{} cannot run at the prior's mean", wrt.name),
                )
            })?;
    let reader = ArmReader::new(
        models.keeping_placements(KEPT_PLACEMENTS),
        parts.tables.observation,
    );
    PathWorkload::new(
        Estimator::new(
            reader,
            parts.grid.clone(),
            parts.experiment.prune_below,
            1000,
        ),
        estimate,
        command,
        contact,
    )
}
