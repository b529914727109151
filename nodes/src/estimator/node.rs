//! The `belief_estimator` node's parameters and its run loop.

use futures::StreamExt;
use ros2_client::{Gid, MessageInfo, ParameterValue};
use wrt::policy::WrtModels;
use wrt_msgs::RosType;
use wrt_msgs::geometry_msgs::PoseWithCovarianceStamped;
use wrt_msgs::msg::{Belief as BeliefMsg, ContactObservation, TrajectoryCommand};
use wrt_msgs::tf2_msgs::TFMessage;
use wrt_msgs::visualization_msgs::MarkerArray;

use super::{Backend, ContactOutcome, ContactReader, Estimator, MODELS, OutputSettings};
use crate::diagnostics::{Diagnostics, ESTIMATOR_TASK, Health, estimator_status};
use crate::ros::RosNode;
use crate::ros::params::{
    ParamKind, ParamRange, ParamSpec, ParamTable, Params, input_limit_params, input_limits,
};
use crate::ros::qos::{Endpoint, LATCHED, reliable_volatile};
use crate::ros::shutdown::Signals;
use crate::topics::{
    BELIEF, BELIEF_MARKERS, CONTACT_OBSERVATION, INITIAL_ESTIMATE, POSE_ESTIMATE, TF,
    TRAJECTORY_COMMAND,
};
use crate::wire::{DEFAULT_QUEUE_DEPTH, SampleGaps};
use crate::{Error, Result};

/// The node's default name (`-r __node:=...` changes it).
pub const NODE_NAME: &str = "belief_estimator";

/// How often the estimate's frame goes out again, freshly stamped, while the belief stays as it
/// is: `/tf` is volatile, and a viewer started after the last update would not know the frame
/// until the next.
pub const OBJECT_FRAME_PERIOD: std::time::Duration = std::time::Duration::from_secs(1);

/// Every endpoint the node creates (besides ros2-client's own,
/// [`crate::endpoints::EVERY_NODE`]), in the order docs/qos.md lists them: the node creates
/// each from its row here.
pub const ENDPOINTS: [Endpoint; 7] = [
    // Latched outputs: a late joiner (RViz, a recorder, a restarted executive) gets the latest.
    Endpoint::publisher(BELIEF, BeliefMsg::TYPE_NAME, LATCHED),
    Endpoint::publisher(POSE_ESTIMATE, PoseWithCovarianceStamped::TYPE_NAME, LATCHED),
    Endpoint::publisher(BELIEF_MARKERS, MarkerArray::TYPE_NAME, LATCHED),
    // Transient local: the vision's latest estimate, even one published before the node started.
    Endpoint::subscription(
        INITIAL_ESTIMATE,
        PoseWithCovarianceStamped::TYPE_NAME,
        LATCHED,
    ),
    Endpoint::subscription(
        TRAJECTORY_COMMAND,
        TrajectoryCommand::TYPE_NAME,
        reliable_volatile(DEFAULT_QUEUE_DEPTH),
    ),
    Endpoint::subscription(
        CONTACT_OBSERVATION,
        ContactObservation::TYPE_NAME,
        reliable_volatile(DEFAULT_QUEUE_DEPTH),
    ),
    // tf2_ros's TransformBroadcaster QoS, which RViz's and tf2's listeners match.
    Endpoint::publisher(TF, TFMessage::TYPE_NAME, reliable_volatile(100)),
];

/// The node's parameter declarations (the one place that lists them).
///
/// # Panics
/// Never: the table is checked by a unit test.
pub fn params_table() -> ParamTable {
    use ParameterValue as V;
    let mut specs = vec![
        ParamSpec {
            name: "model",
            kind: ParamKind::String,
            default: V::String("probe".into()),
            range: ParamRange::OneOf(MODELS),
            description: "the models behind the estimator: probe (the point robot of a demo scenario) or arm (the WAM + BH8's off-line tables)",
            read_only: true,
        },
        ParamSpec {
            name: "probe_scenario",
            kind: ParamKind::String,
            default: V::String(wrt::shipped::DEMO.into()),
            range: ParamRange::NonEmpty,
            description: "model probe: the demo scenario file (grid, sensor model, box, probes)",
            read_only: true,
        },
    ];
    // Read by model arm only.
    specs.extend(crate::arm_config::file_params());
    specs.push(ParamSpec {
        name: "tables_cache",
        kind: ParamKind::String,
        default: V::String(String::new()),
        range: ParamRange::Any,
        description: "model arm: the folder of cached tables (empty: $XDG_CACHE_HOME/wrt, else ~/.cache/wrt); missing tables are built and stored there",
        read_only: true,
    });
    specs.extend([
        ParamSpec {
            name: "frame_id",
            kind: ParamKind::String,
            default: V::String("wam/base_link".into()),
            range: ParamRange::NonEmpty,
            description: "frame of the published belief, pose estimate and markers",
            read_only: false,
        },
        ParamSpec {
            name: "max_markers",
            kind: ParamKind::Integer,
            default: V::Integer(500),
            range: ParamRange::Integer { from: 0, to: 100_000 },
            description: "most marker spheres, one per cell, the most probable first, in one SPHERE_LIST per size",
            read_only: false,
        },
        ParamSpec {
            name: "marker_diameter",
            kind: ParamKind::Double,
            default: V::Double(0.01),
            range: ParamRange::Double { from: 0.0, to: 1.0 },
            description: "diameter of the sphere of the most probable cell (m); the others' are rounded up to tenths of it",
            read_only: false,
        },
        ParamSpec {
            name: "marker_theta_height",
            kind: ParamKind::Double,
            default: V::Double(0.1),
            range: ParamRange::Double { from: -10.0, to: 10.0 },
            description: "height of a sphere per radian of its cell's theta (m/rad), to show theta in 3-D",
            read_only: false,
        },
        ParamSpec {
            name: "max_pending_commands",
            kind: ParamKind::Integer,
            default: V::Integer(1000),
            range: ParamRange::Integer { from: 1, to: 1_000_000 },
            description: "most unanswered trajectory commands remembered (the oldest ids go first)",
            read_only: true,
        },
    ]);
    specs.extend(input_limit_params());
    specs.push(crate::diagnostics::period_param());
    ParamTable::new(specs).expect("the belief_estimator's table is valid")
}

/// The output settings as the parameters say now (they can change while the node runs).
fn settings(node: &RosNode) -> Result<OutputSettings> {
    output_settings(&node.params())
}

/// The output settings that parameters `p` (of [`params_table`]) describe.
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when `p` lacks one of them.
pub fn output_settings(p: &Params) -> Result<OutputSettings> {
    Ok(OutputSettings {
        frame_id: p.str("frame_id")?.to_owned(),
        // The table's range keeps it at 0 or more.
        max_markers: usize::try_from(p.i64("max_markers")?).unwrap_or(0),
        marker_diameter: p.f64("marker_diameter")?,
        marker_theta_height: p.f64("marker_theta_height")?,
    })
}

/// The `max_pending_commands` parameter of `p` as a count.
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when it is missing or negative.
pub fn max_pending_commands(p: &Params) -> Result<usize> {
    let n = p.i64("max_pending_commands")?;
    usize::try_from(n)
        .map_err(|_| Error::parameter("max_pending_commands", format!("{n} is negative")))
}

/// Runs the node on `backend` until SIGINT or SIGTERM.
///
/// # Behaviour
/// Subscribes to [`INITIAL_ESTIMATE`] (transient local: the vision's latest estimate, even one
/// published before the node started), [`TRAJECTORY_COMMAND`] and [`CONTACT_OBSERVATION`]
/// (reliable, volatile) and, after every prior and every update, publishes [`BELIEF`],
/// [`POSE_ESTIMATE`] and [`BELIEF_MARKERS`] (transient local, so a late joiner gets the latest)
/// and the most likely pose as a frame on [`TF`], again every [`OBJECT_FRAME_PERIOD`] while the
/// belief stays the same.
/// Rejected input is a warning on `/rosout`; the belief stays as it was and the node goes on.
///
/// # Errors
/// [`ErrorKind::Ros`](crate::ErrorKind::Ros) when an endpoint cannot be created or the signal
/// handlers cannot be installed; [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) for a bad
/// start-up parameter.
pub async fn run(node: RosNode, backend: Backend) -> Result<()> {
    let max_commands = max_pending_commands(&node.params())?;
    let limits = input_limits(&node.params())?;
    let tables = crate::diagnostics::tables_loaded(&backend);
    match backend {
        Backend::Probe {
            models,
            grid,
            prune_below,
        } => {
            run_with(
                node,
                Estimator::new(models, grid, prune_below, max_commands).with_limits(limits),
                &tables,
            )
            .await
        }
        Backend::Arm {
            models,
            grid,
            prune_below,
        } => {
            run_with(
                node,
                Estimator::new(*models, grid, prune_below, max_commands).with_limits(limits),
                &tables,
            )
            .await
        }
    }
}

async fn run_with<M: WrtModels + ContactReader>(
    mut node: RosNode,
    mut est: Estimator<M>,
    tables: &str,
) -> Result<()> {
    let mut signals = Signals::install()?;
    let depth = node.params().usize("queue_depth")?;
    let [belief, pose, markers, estimate, command, contact, tf] = &ENDPOINTS;
    let belief_pub = node.publisher::<BeliefMsg>(belief)?;
    let pose_pub = node.publisher::<PoseWithCovarianceStamped>(pose)?;
    let marker_pub = node.publisher::<MarkerArray>(markers)?;
    let estimate_sub = node.subscription::<PoseWithCovarianceStamped>(estimate)?;
    let command_sub = node.subscription::<TrajectoryCommand>(&command.with_depth(depth))?;
    let contact_sub = node.subscription::<ContactObservation>(&contact.with_depth(depth))?;
    let tf_pub = node.publisher::<TFMessage>(tf)?;
    let mut object_frame: Option<TFMessage> = None;
    let mut object_ticker = tokio::time::interval(OBJECT_FRAME_PERIOD);
    object_ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut estimates = std::pin::pin!(estimate_sub.async_stream());
    let mut commands = std::pin::pin!(command_sub.async_stream());
    let mut contacts = std::pin::pin!(contact_sub.async_stream());
    let mut diagnostics = Diagnostics::new(&mut node, ESTIMATOR_TASK)?;
    let mut health = Health::default();
    // KEEP_LAST drops the oldest queued commands and contacts, silently, once more than `depth`
    // wait while the node is busy (bench_load, debug build on a loaded machine): the gaps in
    // each publisher's numbers say how many, and the node says so.
    let (mut command_gaps, mut contact_gaps) = (SampleGaps::default(), SampleGaps::default());
    let dropped = |node: &RosNode,
                   health: &mut Health,
                   gaps: &mut SampleGaps<Gid>,
                   info: &MessageInfo,
                   topic: &str,
                   then: &str| {
        let lost = gaps.taken(info.publisher_gid(), info.sequence_number());
        if lost > 0 {
            health.lost(topic, lost);
            node.log.warn(&crate::wire::lost(topic, lost, depth, then));
        }
    };
    node.log.info(&format!(
        "belief estimator {} up: {} WRTs, {} grid cells; waiting for {INITIAL_ESTIMATE}",
        node.names.fully_qualified(),
        est.models().roles().len(),
        est_grid_len(&est),
    ));
    loop {
        // When the contact behind this update arrived (for the update's latency), its command
        // and what the update did (for the log line, written once the belief message holds the
        // entropy: a second pass over the cells for the log alone cost as much as the message).
        // The command a contact answered, its update's report and when the contact came.
        let mut updated_from = None;
        let changed = tokio::select! {
            // In this order, not at random: a contact answers a command sent before it, and a
            // node that fell behind has both queued; taking the contact first would refuse it
            // as the answer to an unknown command.
            biased;
            stop = signals.recv() => {
                node.log.info(&format!("{stop:?}: shutting down"));
                break;
            }
            Some(m) = estimates.next() => match m {
                Ok((msg, _)) => match est.on_initial_estimate(&msg) {
                    Ok(()) => {
                        let b = est.belief().expect("a prior was just set");
                        node.log.info(&format!(
                            "new prior from {INITIAL_ESTIMATE}: {} cells, entropy {:.4} nats",
                            b.cells().len(),
                            b.entropy()
                        ));
                        true
                    }
                    Err(r) => { health.refused(INITIAL_ESTIMATE); node.log.warn(&r.0); false }
                },
                Err(e) => { health.refused(INITIAL_ESTIMATE); node.log.warn(&format!("{INITIAL_ESTIMATE}: unreadable message: {e:?}")); false }
            },
            Some(m) = commands.next() => {
                match m {
                    Ok((msg, info)) => {
                        dropped(&node, &mut health, &mut command_gaps, &info, TRAJECTORY_COMMAND, "their contacts will be refused as answers to unknown commands");
                        if let Err(r) = est.on_command(&msg) { health.refused(TRAJECTORY_COMMAND); node.log.warn(&r.0) }
                    }
                    Err(e) => { health.refused(TRAJECTORY_COMMAND); node.log.warn(&format!("{TRAJECTORY_COMMAND}: unreadable message: {e:?}")) }
                }
                false
            },
            Some(m) = contacts.next() => match m {
                Ok((msg, info)) => { let received = std::time::Instant::now(); dropped(&node, &mut health, &mut contact_gaps, &info, CONTACT_OBSERVATION, "their observations are not in the belief and their commands get no answer"); match est.on_contact(&msg) {
                    Ok(ContactOutcome::Updated(r)) => {
                        updated_from = Some((msg.command_id, r, received));
                        true
                    }
                    Ok(ContactOutcome::NotRun) => {
                        node.log.info(&format!("command {} was infeasible and not run: belief unchanged", msg.command_id));
                        false
                    }
                    Err(r) => { health.refused(CONTACT_OBSERVATION); node.log.warn(&r.0); false }
                }},
                Err(e) => { health.refused(CONTACT_OBSERVATION); node.log.warn(&format!("{CONTACT_OBSERVATION}: unreadable message: {e:?}")); false }
            },
            _ = object_ticker.tick() => {
                if let Some(m) = object_frame.as_mut() {
                    restamp(m, crate::convert::stamp_now());
                    node.publish(&tf_pub, TF, m.clone()).await;
                }
                false
            },
            () = diagnostics.tick() => {
                let status = estimator_status(&est, tables, &health);
                if diagnostics.publish(&node.log, &status).await {
                    health.reported();
                }
                false
            }
        };
        if changed {
            let stamp = crate::convert::stamp_now();
            let settings = match settings(&node) {
                Ok(settings) => settings,
                Err(e) => {
                    node.log.error(&format!("output settings: {e}"));
                    continue;
                }
            };
            // The belief is what the executive waits for: it goes out before the pose estimate
            // and the markers are even computed.
            if let Some(belief) = est.belief_message(stamp.clone(), &settings.frame_id) {
                let entropy = belief.entropy;
                node.publish(&belief_pub, BELIEF, belief).await;
                // The node's own share of a contact's latency (a latency bench takes it from
                // this line): from taking the contact to the belief handed to DDS.
                if let Some((command_id, r, received)) = updated_from {
                    let latency = received.elapsed();
                    node.log.info(&format!(
                        "belief updated from command {command_id}: {} cells, entropy {entropy:.4} nats, {:.3e} pruned, published {:.3} ms after its contact",
                        r.support,
                        r.pruned_mass,
                        latency.as_secs_f64() * 1e3
                    ));
                    health.handled();
                    health.set_latency(latency);
                }
            }
            if let Some((pose, markers)) = est.pose_and_markers(stamp.clone(), &settings) {
                if let Some(p) = pose {
                    node.publish(&pose_pub, POSE_ESTIMATE, p).await;
                }
                node.publish(&marker_pub, BELIEF_MARKERS, markers).await;
            }
            object_frame = est.object_frame(stamp, &settings.frame_id);
            if let Some(m) = &object_frame {
                node.publish(&tf_pub, TF, m.clone()).await;
                object_ticker.reset();
            }
        }
    }
    Ok(())
}

/// Gives every transform of `m` the stamp `stamp`.
fn restamp(m: &mut TFMessage, stamp: wrt_msgs::builtin_interfaces::Time) {
    for t in &mut m.transforms {
        t.header.stamp = stamp.clone();
    }
}

fn est_grid_len<M: WrtModels + ContactReader>(est: &Estimator<M>) -> usize {
    est.grid.len()
}
