//! The `sim_arm` node's parameters and its run loop.

use futures::StreamExt;
use ros2_client::ParameterValue;
use wrt::experiment::{ArmParts, Level};
use wrt::world::Pose2;
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped};
use wrt_msgs::msg::{ContactObservation, TrajectoryCommand};
use wrt_msgs::sensor_msgs::JointState;
use wrt_msgs::std_msgs::String as StringMsg;
use wrt_msgs::std_srvs::{Trigger, TriggerResponse};
use wrt_msgs::tf2_msgs::TFMessage;
use wrt_msgs::{RosService, RosType};

use super::{Settings, SimArm, Truth};
use crate::convert::stamp_now;
use crate::diagnostics::{ARM_TASK, ArmDiagnostics, Diagnostics, Health, arm_status};
use crate::ros::RosNode;
use crate::ros::params::{
    ParamKind, ParamRange, ParamSpec, ParamTable, Params, input_limit_params, input_limits,
};
use crate::ros::qos::{Endpoint, LATCHED, reliable_volatile};
use crate::ros::shutdown::Signals;
use crate::topics::{
    BHAND_JOINT_STATES, CONTACT_OBSERVATION, GO_HOME, INITIAL_ESTIMATE, RESET, ROBOT_DESCRIPTION,
    TF, TF_STATIC, TRAJECTORY_COMMAND, WAM_JOINT_STATES, WAM_POSE,
};
use crate::wire::DEFAULT_QUEUE_DEPTH;
use crate::{Error, Result};

/// The most the node waits on SIGINT or SIGTERM, before it exits, for every matched reliable
/// reader to acknowledge its last messages (DDS repairs what they missed meanwhile). It exits as
/// soon as they have, at once in the usual case; the bound is for a reader that never answers
/// (one that died and whose lease has not expired yet).
pub const SHUTDOWN_DRAIN: std::time::Duration = std::time::Duration::from_secs(2);

/// Every this many state messages, sim_arm keeps the stamp of one for its shutdown summary.
const CHECKPOINT_EVERY: u64 = 1000;
/// How many of those stamps it keeps (the latest).
const CHECKPOINTS_KEPT: usize = 10;

/// The node's default name (`-r __node:=...` changes it).
pub const NODE_NAME: &str = "sim_arm";

/// Every endpoint the node creates (besides ros2-client's own,
/// [`crate::endpoints::EVERY_NODE`]), in the order docs/qos.md lists them: [`run`] creates each
/// from its row here.
pub const ENDPOINTS: [Endpoint; 11] = [
    // Latched: the estimator reads it whenever it starts.
    Endpoint::publisher(
        INITIAL_ESTIMATE,
        PoseWithCovarianceStamped::TYPE_NAME,
        LATCHED,
    ),
    Endpoint::publisher(
        WAM_JOINT_STATES,
        JointState::TYPE_NAME,
        reliable_volatile(10),
    ),
    Endpoint::publisher(
        BHAND_JOINT_STATES,
        JointState::TYPE_NAME,
        reliable_volatile(10),
    ),
    Endpoint::publisher(WAM_POSE, PoseStamped::TYPE_NAME, reliable_volatile(10)),
    Endpoint::publisher(
        CONTACT_OBSERVATION,
        ContactObservation::TYPE_NAME,
        reliable_volatile(100),
    ),
    Endpoint::subscription(
        TRAJECTORY_COMMAND,
        TrajectoryCommand::TYPE_NAME,
        reliable_volatile(DEFAULT_QUEUE_DEPTH),
    ),
    Endpoint::server(GO_HOME, Trigger::TYPE_NAME, reliable_volatile(10)),
    Endpoint::server(RESET, Trigger::TYPE_NAME, reliable_volatile(10)),
    // As robot_state_publisher and tf2_ros's broadcasters offer them, so RViz, Foxglove and tf2
    // listeners match: the description and the fixed frames latched, the moving frames volatile
    // with tf2's depth.
    Endpoint::publisher(ROBOT_DESCRIPTION, StringMsg::TYPE_NAME, LATCHED),
    Endpoint::publisher(TF, TFMessage::TYPE_NAME, reliable_volatile(100)),
    Endpoint::publisher(TF_STATIC, TFMessage::TYPE_NAME, LATCHED),
];

/// The node's parameter declarations (the one place that lists them).
///
/// # Panics
/// Never: the table is checked by a unit test.
pub fn params_table() -> ParamTable {
    use ParameterValue as V;
    let double = |name, default, range, description, read_only| ParamSpec {
        name,
        kind: ParamKind::Double,
        default: V::Double(default),
        range,
        description,
        read_only,
    };
    let integer = |name, default, from, to, description, read_only| ParamSpec {
        name,
        kind: ParamKind::Integer,
        default: V::Integer(default),
        range: ParamRange::Integer { from, to },
        description,
        read_only,
    };
    // The defaults of the given poses are the nominal pose, stated once in config/scene.toml.
    let nominal = wrt::world::Scene::built_in_nominal();
    let mut specs = crate::arm_config::file_params();
    specs.extend([
        integer(
            "sample_seed",
            0,
            -1,
            i64::MAX,
            "seed of the true-pose draws (the experiment's sample_true_pose; each reset draws the next trial); -1: the true pose is true_x, true_y, true_theta (read at start and on reset)",
            false,
        ),
        double(
            "true_x",
            nominal.x,
            ParamRange::Double { from: -2.0, to: 2.0 },
            "sample_seed -1: the hidden true object pose, x (m)",
            false,
        ),
        double(
            "true_y",
            nominal.y,
            ParamRange::Double { from: -2.0, to: 2.0 },
            "sample_seed -1: the hidden true object pose, y (m)",
            false,
        ),
        double(
            "true_theta",
            nominal.theta,
            ParamRange::Double { from: -7.0, to: 7.0 },
            "sample_seed -1: the hidden true object pose, theta (rad)",
            false,
        ),
        integer(
            "level",
            1,
            1,
            4,
            "the paper's uncertainty level (1: 1 cm / 3 deg ... 4: 5 cm / 30 deg): the spread of the draws and of the published estimate",
            false,
        ),
        ParamSpec {
            name: "estimate_from_scene",
            kind: ParamKind::Bool,
            default: V::Boolean(true),
            range: ParamRange::Any,
            description: "the vision estimate is the scene's nominal object pose; false: estimate_x, estimate_y, estimate_theta",
            read_only: true,
        },
        double(
            "estimate_x",
            nominal.x,
            ParamRange::Double { from: -2.0, to: 2.0 },
            "estimate_from_scene false: the vision estimate, x (m)",
            true,
        ),
        double(
            "estimate_y",
            nominal.y,
            ParamRange::Double { from: -2.0, to: 2.0 },
            "estimate_from_scene false: the vision estimate, y (m)",
            true,
        ),
        double(
            "estimate_theta",
            nominal.theta,
            ParamRange::Double { from: -7.0, to: 7.0 },
            "estimate_from_scene false: the vision estimate, theta (rad)",
            true,
        ),
        integer(
            "noise_seed",
            0,
            0,
            i64::MAX,
            "seed of the reporting noise (sigmas from the experiment file); trial k uses seed + k",
            true,
        ),
        double(
            "joint_state_rate_hz",
            50.0,
            ParamRange::Double {
                from: 1.0,
                to: 1000.0,
            },
            "rate of /wam/joint_states, /bhand/joint_states and /wam/pose (Hz)",
            true,
        ),
        double(
            "joint_speed",
            1.0,
            ParamRange::Double {
                from: 0.01,
                to: 100.0,
            },
            "speed of the played-back motion: the fastest joint moves at this rate (rad/s)",
            true,
        ),
        ParamSpec {
            name: "frame_id",
            kind: ParamKind::String,
            default: V::String("wam/base_link".into()),
            range: ParamRange::NonEmpty,
            description: "frame of /wam/pose, the contact observations and the initial estimate",
            read_only: true,
        },
    ]);
    specs.push(ParamSpec {
        name: "debug_true_pose_frame",
        kind: ParamKind::Bool,
        default: V::Boolean(false),
        range: ParamRange::Any,
        description: "debug, simulation only: also publish the hidden true object pose on /tf as the frame sim/object_true under frame_id (planar, z = 0), beside the estimate's wrt/object_estimate",
        read_only: true,
    });
    specs.extend(input_limit_params());
    specs.push(crate::diagnostics::period_param());
    ParamTable::new(specs).expect("the sim_arm's table is valid")
}

fn pose_param(p: &Params, names: [&str; 3]) -> Result<Pose2> {
    Ok(Pose2::new(
        p.f64(names[0])?,
        p.f64(names[1])?,
        p.f64(names[2])?,
    ))
}

/// Where the true pose comes from, as the parameters say now.
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) for a missing parameter.
pub fn truth(p: &Params) -> Result<Truth> {
    let seed = p.i64("sample_seed")?;
    Ok(match u64::try_from(seed) {
        Ok(seed) => Truth::Sampled { seed },
        // The table's range leaves -1 as the only negative value.
        Err(_) => Truth::Given(pose_param(p, ["true_x", "true_y", "true_theta"])?),
    })
}

/// The settings the parameters describe for `world`.
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) naming the parameter.
pub fn settings(p: &Params, world: &ArmParts) -> Result<Settings> {
    let level_index = usize::try_from(p.i64("level")?)
        .ok()
        .filter(|l| (1..=4).contains(l))
        .ok_or_else(|| Error::parameter("level", "is not one of 1, 2, 3, 4"))?;
    let level: Level = Level::paper()[level_index - 1];
    let estimate = if p.bool("estimate_from_scene")? {
        world.nominal()
    } else {
        pose_param(p, ["estimate_x", "estimate_y", "estimate_theta"])?
    };
    let mut noise = world.experiment.noise;
    noise.seed = u64::try_from(p.i64("noise_seed")?).unwrap_or(0);
    Ok(Settings {
        truth: truth(p)?,
        estimate,
        level,
        level_index,
        noise,
        joint_speed: p.f64("joint_speed")?,
        rate_hz: p.f64("joint_state_rate_hz")?,
        frame_id: p.str("frame_id")?.to_owned(),
    })
}

/// Runs the node on `arm` until SIGINT or SIGTERM.
///
/// # Behaviour
/// Publishes [`INITIAL_ESTIMATE`] (transient local) at once and after each reset, and
/// [`ROBOT_DESCRIPTION`] and [`TF_STATIC`] (transient local) at once; subscribes to
/// [`TRAJECTORY_COMMAND`]; publishes [`WAM_JOINT_STATES`], [`BHAND_JOINT_STATES`], [`WAM_POSE`]
/// and [`TF`] (same stamp) at the rate (moving or not, as the real driver does) and a [`CONTACT_OBSERVATION`]
/// when a motion stops; serves [`GO_HOME`] and [`RESET`] (`std_srvs/Trigger`). The first reply
/// to a new rclpy client can take about 3 s to arrive: a caller that retries sooner runs a
/// reset twice (a trial is skipped). Rejected input is
/// a warning on `/rosout`; the state stays as it was and the node goes on.
///
/// # Errors
/// [`ErrorKind::Ros`](crate::ErrorKind::Ros) when an endpoint cannot be created or the signal
/// handlers cannot be installed.
pub async fn run(mut node: RosNode, arm: SimArm) -> Result<()> {
    let mut arm = arm.with_limits(input_limits(&node.params())?);
    let depth = node.params().usize("queue_depth")?;
    let mut signals = Signals::install()?;
    let [
        estimate,
        wam,
        bhand,
        pose,
        contact,
        command,
        home,
        reset,
        description,
        tf,
        tf_static,
    ] = &ENDPOINTS;
    let estimate_pub = node.publisher::<PoseWithCovarianceStamped>(estimate)?;
    let wam_pub = node.publisher::<JointState>(wam)?;
    let bhand_pub = node.publisher::<JointState>(bhand)?;
    let pose_pub = node.publisher::<PoseStamped>(pose)?;
    let contact_pub = node.publisher::<ContactObservation>(contact)?;
    let command_sub = node.subscription::<TrajectoryCommand>(&command.with_depth(depth))?;
    let go_home = node.server::<Trigger>(home)?;
    let reset = node.server::<Trigger>(reset)?;
    let description_pub = node.publisher::<StringMsg>(description)?;
    let tf_pub = node.publisher::<TFMessage>(tf)?;
    let tf_static_pub = node.publisher::<TFMessage>(tf_static)?;
    let frames = arm.link_frames();
    let true_pose_frame = node.params().bool("debug_true_pose_frame")?;
    let mut commands = std::pin::pin!(command_sub.async_stream());
    let mut home_requests = std::pin::pin!(go_home.receive_request_stream());
    let mut reset_requests = std::pin::pin!(reset.receive_request_stream());
    let mut ticker = tokio::time::interval(arm.period());
    ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut diagnostics = Diagnostics::new(&mut node, ARM_TASK)?;
    let mut health = Health::default();
    // When the command being run arrived, for its answer's latency.
    let mut command_at = None;

    node.publish(
        &estimate_pub,
        INITIAL_ESTIMATE,
        arm.initial_estimate(stamp_now()),
    )
    .await;
    node.publish(&description_pub, ROBOT_DESCRIPTION, arm.robot_description())
        .await;
    node.publish(&tf_static_pub, TF_STATIC, frames.fixed_frames(stamp_now()))
        .await;
    let s = arm.settings();
    node.log.info(&format!(
        "sim_arm {} up: object {}, estimate ({:.3}, {:.3}, {:.3}) at level {} ({}), published on {INITIAL_ESTIMATE}; waiting for {TRAJECTORY_COMMAND}",
        node.names.fully_qualified(),
        node.params().str("object")?,
        s.estimate.x,
        s.estimate.y,
        s.estimate.theta,
        s.level_index,
        s.level.label(),
    ));
    let t = arm.true_pose();
    node.log.debug(&format!(
        "hidden true pose ({:.4}, {:.4}, {:.4})",
        t.x, t.y, t.theta
    ));
    // State messages published on each of the four state topics, and the stamps of every
    // CHECKPOINT_EVERY-th (the latest few): a recorder that matched late still has every message
    // from a checkpoint on, and can tell by counting (tests/ros/bench_load.py).
    let mut published: u64 = 0;
    let mut checkpoints = std::collections::VecDeque::new();
    loop {
        tokio::select! {
            stop = signals.recv() => {
                let marks: Vec<String> = checkpoints
                    .iter()
                    .map(|(n, t): &(u64, Time)| format!("{n}@{}.{:09}", t.sec, t.nanosec))
                    .collect();
                node.log.info(&format!(
                    "{stop:?}: shutting down: {published} messages published on each of \
                     {WAM_JOINT_STATES}, {BHAND_JOINT_STATES}, {WAM_POSE} and {TF} (message number@stamp: {})",
                    marks.join(" ")
                ));
                // Reliable readers may still be asking for the last samples; the DDS threads
                // answer them while this task waits, instead of the process taking them along.
                // A fixed sleep (0.2 s) was too short for a recorder starved of CPU: it lost
                // the last joint states (tests/ros/bench_load.py on a loaded machine).
                let acked = async {
                    futures::join!(
                        estimate_pub.wait_for_all_acked(),
                        wam_pub.wait_for_all_acked(),
                        bhand_pub.wait_for_all_acked(),
                        pose_pub.wait_for_all_acked(),
                        contact_pub.wait_for_all_acked(),
                        description_pub.wait_for_all_acked(),
                        tf_pub.wait_for_all_acked(),
                        tf_static_pub.wait_for_all_acked(),
                    )
                };
                if tokio::time::timeout(SHUTDOWN_DRAIN, acked).await.is_err() {
                    node.log.warn(&format!(
                        "not every reader acknowledged the last messages within {SHUTDOWN_DRAIN:?}: exiting anyway"
                    ));
                }
                break;
            }
            Some(m) = commands.next() => match m {
                Ok((msg, _)) => match arm.on_command(&msg, stamp_now()) {
                    Ok(warning) => {
                        health.handled();
                        command_at = Some(std::time::Instant::now());
                        match warning {
                            None => node.log.info(&format!(
                                "trajectory command {} ({}): {} via-points, running",
                                msg.command_id, msg.wrt_name, msg.trajectory.points.len()
                            )),
                            Some(warning) => node.log.warn(&warning),
                        }
                    }
                    Err(r) => { health.refused(TRAJECTORY_COMMAND); node.log.warn(&r.0) }
                },
                Err(e) => { health.refused(TRAJECTORY_COMMAND); node.log.warn(&format!("{TRAJECTORY_COMMAND}: unreadable message: {e:?}")) }
            },
            Some(r) = home_requests.next() => match r {
                Ok((id, _)) => {
                    let (success, message) = arm.go_home();
                    if !success { node.log.warn(&format!("{GO_HOME}: {message}")); }
                    if let Err(e) = go_home.async_send_response(id, TriggerResponse { success, message }).await {
                        node.log.error(&format!("{GO_HOME}: reply failed: {e:?}"));
                    }
                }
                Err(e) => { health.refused(GO_HOME); node.log.warn(&format!("{GO_HOME}: unreadable request: {e:?}")) }
            },
            Some(r) = reset_requests.next() => match r {
                Ok((id, _)) => {
                    let outcome = truth(&node.params())
                        .map_err(|e| e.to_string())
                        .and_then(|t| arm.reset(Some(t)).map_err(|r| r.0));
                    let response = match outcome {
                        Ok(message) => {
                            node.log.info(&format!("{RESET}: {message}"));
                            let t = arm.true_pose();
                            node.log.debug(&format!("hidden true pose ({:.4}, {:.4}, {:.4})", t.x, t.y, t.theta));
                            node.publish(&estimate_pub, INITIAL_ESTIMATE, arm.initial_estimate(stamp_now())).await;
                            TriggerResponse { success: true, message }
                        }
                        Err(why) => {
                            node.log.warn(&format!("{RESET}: {why}; state unchanged"));
                            TriggerResponse { success: false, message: why }
                        }
                    };
                    if let Err(e) = reset.async_send_response(id, response).await {
                        node.log.error(&format!("{RESET}: reply failed: {e:?}"));
                    }
                }
                Err(e) => { health.refused(RESET); node.log.warn(&format!("{RESET}: unreadable request: {e:?}")) }
            },
            _ = ticker.tick() => {
                let (sample, answer) = match arm.next_step() {
                    None => (arm.at(), None),
                    Some(step) => (step.sample, step.answer),
                };
                let stamp = stamp_now();
                let m = arm.state_messages(&sample, stamp.clone());
                node.publish(&wam_pub, WAM_JOINT_STATES, m.wam).await;
                node.publish(&bhand_pub, BHAND_JOINT_STATES, m.bhand).await;
                node.publish(&pose_pub, WAM_POSE, m.pose).await;
                let tf_msg = arm.tf_message(&frames, &sample, stamp.clone(), true_pose_frame);
                node.publish(&tf_pub, TF, tf_msg).await;
                published += 1;
                if (published - 1).is_multiple_of(CHECKPOINT_EVERY) {
                    if checkpoints.len() == CHECKPOINTS_KEPT {
                        checkpoints.pop_front();
                    }
                    checkpoints.push_back((published, stamp));
                }
                if let Some(a) = answer {
                    node.log.info(&format!(
                        "command {} answered: outcome {} at via-point {}",
                        a.command_id, a.outcome, a.waypoint_index
                    ));
                    node.publish(&contact_pub, CONTACT_OBSERVATION, a).await;
                    if let Some(at) = command_at.take() {
                        health.set_latency(at.elapsed());
                    }
                }
            }
            () = diagnostics.tick() => {
                let status = arm_status(&ArmDiagnostics::of(&arm), &health);
                if diagnostics.publish(&node.log, &status).await {
                    health.reported();
                }
            }
        }
    }
    Ok(())
}
