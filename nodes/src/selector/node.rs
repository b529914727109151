//! The `wrt_selector` node's parameters and its run loop.

use std::sync::Arc;
use std::time::Duration;

use futures::StreamExt;
use ros2_client::ParameterValue;
use wrt::belief::{Delta, Grid};
use wrt::policy::{
    ControllerKind, ControllerParams, LookaheadParams, Mode, SelectionParams, WrtModels,
};

use ros2_client::action::{AsyncActionServer, ExecutingGoalHandle, GoalError};
use wrt_msgs::msg::{
    Belief as BeliefMsg, ContactObservation, ExecuteGrasp, ExecuteGraspGoal, ExecuteGraspResult,
    ExecutionStatus, TrajectoryCommand,
};
use wrt_msgs::std_srvs::{Trigger, TriggerRequest, TriggerResponse};
use wrt_msgs::{RosAction, RosService, RosType};

use super::{Action, CommandWriter, Selector, SelectorSettings, Timeouts, goal};
use crate::convert::stamp_now;
use crate::diagnostics::{
    Diagnostics, Health, SELECTOR_INPUTS, SELECTOR_TASK, Shared, selector_base,
};
use crate::estimator::Backend;
use crate::ros::params::{
    ParamKind, ParamRange, ParamSpec, ParamTable, Params, input_limit_params, input_limits,
};
use crate::ros::qos::{Endpoint, reliable_volatile, transient_local};
use crate::ros::shutdown::Signals;
use crate::ros::{RosNode, wait_for_match};
use crate::topics::{
    BELIEF, CONTACT_OBSERVATION, EXECUTE_GRASP, EXECUTION_STATUS, GO_HOME, START_EPISODE,
    TRAJECTORY_COMMAND,
};
use crate::wire::DEFAULT_QUEUE_DEPTH;
use crate::{Error, Result};

/// The node's default name (`-r __node:=...` changes it).
pub const NODE_NAME: &str = "wrt_selector";

/// Every endpoint the node creates (besides ros2-client's own,
/// [`crate::endpoints::EVERY_NODE`]), in the order docs/qos.md lists them: the node creates
/// each from its row here.
pub const ENDPOINTS: [Endpoint; 7] = [
    Endpoint::publisher(
        TRAJECTORY_COMMAND,
        TrajectoryCommand::TYPE_NAME,
        reliable_volatile(100),
    ),
    // Transient local with a deep history: a watcher that joins late (or matches after the
    // first decision) still gets the whole episode.
    Endpoint::publisher(
        EXECUTION_STATUS,
        ExecutionStatus::TYPE_NAME,
        transient_local(1000),
    ),
    Endpoint::subscription(BELIEF, BeliefMsg::TYPE_NAME, transient_local(10)),
    Endpoint::subscription(
        CONTACT_OBSERVATION,
        ContactObservation::TYPE_NAME,
        reliable_volatile(DEFAULT_QUEUE_DEPTH),
    ),
    Endpoint::server(START_EPISODE, Trigger::TYPE_NAME, reliable_volatile(10)),
    // rcl_action's defaults: the services' and the feedback's QoS (the status is latched).
    Endpoint::action_server(
        EXECUTE_GRASP,
        ExecuteGrasp::TYPE_NAME,
        reliable_volatile(10),
    ),
    // The arm's own service: a canceled episode sends the arm home.
    Endpoint::client(GO_HOME, Trigger::TYPE_NAME, reliable_volatile(10)),
];

/// The controllers the node runs (the `controller` parameter).
pub const CONTROLLERS: &[&str] = &["robust", "robust-ig", "goal-directed", "lookahead"];

/// The parameters the node shares with the `belief_estimator`: which models, from which files.
pub const BACKEND_PARAMS: &[&str] = &[
    "model",
    "probe_scenario",
    "object",
    "scene",
    "tables",
    "experiment",
    "wrts_dir",
    "tables_cache",
];

/// The node's parameter declarations (the one place that lists them; the model parameters are
/// the `belief_estimator`'s own rows, so the two nodes cannot disagree on them).
///
/// # Panics
/// Never: the table is checked by a unit test.
pub fn params_table() -> ParamTable {
    use ParameterValue as V;
    let shipped = wrt::experiment::ExperimentConfig::built_in()
        .expect("the built-in config/experiment.toml parses");
    let mut specs: Vec<ParamSpec> = crate::estimator::params_table()
        .specs()
        .iter()
        .filter(|s| BACKEND_PARAMS.contains(&s.name))
        .cloned()
        .collect();
    specs.extend([
        ParamSpec {
            name: "controller",
            kind: ParamKind::String,
            default: V::String("robust-ig".into()),
            range: ParamRange::OneOf(CONTROLLERS),
            description: "robust: the nominal goal WRT until the goal condition holds (Section 3.4); robust-ig: with information gathering (Section 3.6); goal-directed: with the goal-directed information gain; lookahead: the first action of a search in belief space, its depth and costs from the built-in config/experiment.toml's [lookahead]",
            read_only: true,
        },
        ParamSpec {
            name: "delta",
            kind: ParamKind::Double,
            default: V::Double(0.1),
            range: ParamRange::Double { from: 1e-9, to: 0.999_999 },
            description: "goal condition confidence: done when P(G) > 1 - delta",
            read_only: true,
        },
        ParamSpec {
            name: "failure_penalty",
            kind: ParamKind::Double,
            default: V::Double(1.0),
            range: ParamRange::Double { from: 0.0, to: 1e6 },
            description: "c in IG - c * FP: nats per unit of failure probability",
            read_only: true,
        },
        ParamSpec {
            name: "goals_inform",
            kind: ParamKind::Bool,
            // The experiment's setting is the one statement of it.
            default: V::Boolean(shipped.controller.selection.goals_inform),
            range: ParamRange::Any,
            description: "goal WRTs compete on IG - c * FP too when none has the belief in its pre-image",
            read_only: true,
        },
        ParamSpec {
            name: "max_attempts",
            kind: ParamKind::Integer,
            default: V::Integer(10),
            range: ParamRange::Integer { from: 1, to: 10_000 },
            description: "most trajectories executed in one episode before giving up",
            read_only: true,
        },
        ParamSpec {
            name: "frame_id",
            kind: ParamKind::String,
            default: V::String("wam/base_link".into()),
            range: ParamRange::NonEmpty,
            description: "frame of the commands' estimated poses and of the statuses",
            read_only: false,
        },
        ParamSpec {
            name: "command_subscribers",
            kind: ParamKind::Integer,
            default: V::Integer(2),
            range: ParamRange::Integer { from: 0, to: 100 },
            description: "subscribers of /wrt/trajectory_command to wait for before the first command (the arm and the belief_estimator)",
            read_only: false,
        },
        ParamSpec {
            name: "match_timeout",
            kind: ParamKind::Double,
            default: V::Double(15.0),
            range: ParamRange::Double { from: 0.0, to: 3600.0 },
            description: "most seconds to wait for those subscribers before aborting the episode, for a caller's reply reader before a service or action reply, and from start until a warning names what the graph an episode needs (sim_arm and belief_estimator, every endpoint) still lacks (s)",
            read_only: false,
        },
        ParamSpec {
            name: "contact_timeout",
            kind: ParamKind::Double,
            default: V::Double(120.0),
            range: ParamRange::Double { from: 0.01, to: 86_400.0 },
            description: "most seconds from a command to its contact observation before aborting (s)",
            read_only: false,
        },
        ParamSpec {
            name: "belief_timeout",
            kind: ParamKind::Double,
            default: V::Double(20.0),
            range: ParamRange::Double { from: 0.01, to: 86_400.0 },
            description: "most seconds from a contact observation to the belief that includes it before aborting (s)",
            read_only: false,
        },
        ParamSpec {
            name: "autostart",
            kind: ParamKind::Bool,
            default: V::Boolean(false),
            range: ParamRange::Any,
            description: "start an episode as soon as the first belief arrives (else: call ~/start_episode)",
            read_only: true,
        },
        ParamSpec {
            name: "exit_when_done",
            kind: ParamKind::Bool,
            default: V::Boolean(false),
            range: ParamRange::Any,
            description: "exit after the first episode, with status 0 only if it succeeded",
            read_only: true,
        },
    ]);
    specs.extend(input_limit_params());
    specs.push(crate::diagnostics::period_param());
    ParamTable::new(specs).expect("the wrt_selector's table is valid")
}

/// The selector's settings from the start-up parameters.
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) naming the parameter that is out of
/// range for the core (delta).
pub fn settings(p: &Params) -> Result<SelectorSettings> {
    let delta = Delta::new(p.f64("delta")?).map_err(|e| Error::parameter("delta", e))?;
    let mode = controller_mode(p.str("controller")?)?;
    let n = p.i64("max_attempts")?;
    Ok(SelectorSettings {
        mode,
        controller: ControllerParams {
            selection: SelectionParams {
                delta,
                failure_penalty: p.f64("failure_penalty")?,
                goals_inform: p.bool("goals_inform")?,
            },
            max_attempts: usize::try_from(n)
                .map_err(|_| Error::parameter("max_attempts", format!("{n} is negative")))?,
        },
        frame_id: p.str("frame_id")?.to_owned(),
    })
}

/// The core's mode of the controller named `name` (one of [`CONTROLLERS`]).
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) naming `controller` for another name,
/// or for `lookahead` without a valid built-in search.
pub fn controller_mode(name: &str) -> Result<Mode> {
    match name.parse::<ControllerKind>() {
        Ok(ControllerKind::Robust) => Ok(Mode::Nominal),
        Ok(ControllerKind::RobustIg) => Ok(Mode::Information),
        Ok(ControllerKind::GoalDirected) => Ok(Mode::GoalDirected),
        Ok(ControllerKind::Lookahead) => Ok(Mode::Lookahead(built_in_lookahead()?)),
        _ => Err(Error::parameter(
            "controller",
            format!("{name:?} is not one of {}", CONTROLLERS.join(", ")),
        )),
    }
}

/// The search's parameters, stated once: the built-in `config/experiment.toml`'s `[lookahead]`.
fn built_in_lookahead() -> Result<LookaheadParams> {
    let experiment = wrt::experiment::ExperimentConfig::built_in()
        .map_err(|e| Error::parameter("controller", e))?;
    let la = experiment.lookahead.ok_or_else(|| {
        Error::parameter(
            "controller",
            "lookahead needs a [lookahead] table in the built-in config/experiment.toml",
        )
    })?;
    la.validate("lookahead")
        .map_err(|e| Error::parameter("controller", e))?;
    Ok(la)
}

/// How the node's run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Finished {
    /// SIGINT or SIGTERM.
    Stopped,
    /// `exit_when_done`: the first episode ended with this status.
    Episode(ExecutionStatus),
}

/// Runs the node on `backend` until SIGINT or SIGTERM, or after one episode with
/// `exit_when_done`.
///
/// # Behaviour
/// Subscribes to [`BELIEF`] (transient local: the latest belief at once) and
/// [`CONTACT_OBSERVATION`]; publishes [`TRAJECTORY_COMMAND`] (reliable, volatile) and
/// [`EXECUTION_STATUS`] (reliable, transient local, the last 1000: a late watcher asking for
/// transient local gets every status of the episode); serves [`START_EPISODE`]. Before the first command it waits (up to
/// `match_timeout`) for `command_subscribers` matched subscribers, so no command is lost to
/// discovery. Each wait for a contact or an updated belief has its timeout; an expired one aborts
/// the episode with a status naming it. Every status is also printed on stdout, one line each.
///
/// # Errors
/// [`ErrorKind::Ros`](crate::ErrorKind::Ros) when an endpoint cannot be created;
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) for a bad start-up parameter.
pub async fn run(node: RosNode, backend: Backend) -> Result<Finished> {
    let tables = crate::diagnostics::tables_loaded(&backend);
    match backend {
        Backend::Probe {
            models,
            grid,
            prune_below,
        } => run_with(node, &models, grid, prune_below, &tables).await,
        Backend::Arm {
            models,
            grid,
            prune_below,
        } => run_with(node, &*models, grid, prune_below, &tables).await,
    }
}

/// One line per status on stdout, for the launch script and a person watching.
pub fn status_line(s: &ExecutionStatus) -> String {
    let mode = if s.mode == ExecutionStatus::MODE_GOAL {
        "goal"
    } else {
        "information"
    };
    if s.done {
        format!(
            "episode done: {} (success: {}) after {} attempt(s): {}",
            s.ending, s.success, s.attempt, s.detail
        )
    } else {
        format!(
            "attempt {}: {mode} {} as command {}: {}",
            s.attempt, s.wrt_name, s.command_id, s.detail
        )
    }
}

/// The goal the running episode serves, and the result of the last one while its client has
/// not asked for it.
struct Goals<'a> {
    server: &'a AsyncActionServer<
        ExecuteGraspGoal,
        ExecuteGraspResult,
        <ExecuteGrasp as RosAction>::Feedback,
    >,
    active: Option<ExecutingGoalHandle<ExecuteGraspGoal>>,
    /// ros2-client's `send_result_response` resolves only once the client asks for the result:
    /// polled beside the node's other work, so a client that never asks stalls nothing.
    result: Option<(ExecutingGoalHandle<ExecuteGraspGoal>, ResultFuture<'a>)>,
}

type GoalId = ros2_client::action::GoalId;
type ResultFuture<'a> = std::pin::Pin<
    Box<dyn std::future::Future<Output = std::result::Result<(), GoalError<()>>> + 'a>,
>;

impl<'a> Goals<'a> {
    /// Ends the active goal, if any, with the episode's final status `end`.
    async fn finish(
        &mut self,
        end: &ExecutionStatus,
        belief: Option<&super::BeliefSummary>,
        log: &crate::ros::log::Logger,
    ) {
        let Some(handle) = self.active.take() else {
            return;
        };
        if let Some((old, waiting)) = self.result.take() {
            // The old goal's client never asked for its result (it went away). Its result is
            // dropped, and the goal is ended as aborted (ros2-client sets the end status only
            // once the result is asked for), so it leaves the status list.
            drop(waiting);
            log.warn(&format!(
                "{EXECUTE_GRASP}: the client of goal {} never asked for its result; dropped",
                goal_id_text(&old.goal_id())
            ));
            if let Err(e) = self.server.abort_executing_goal(old).await {
                log.error(&format!(
                    "{EXECUTE_GRASP}: ending the old goal failed: {e:?}"
                ));
            }
        }
        let (status, result) = goal::result(end, belief);
        let server = self.server;
        self.result = Some((
            handle.clone(),
            Box::pin(server.send_result_response(handle, status, result)),
        ));
    }
}

fn goal_id_text(id: &GoalId) -> String {
    format!("{id:?}")
}

async fn run_with<M: WrtModels + CommandWriter>(
    mut node: RosNode,
    models: &M,
    grid: Arc<Grid>,
    prune_below: f64,
    tables: &str,
) -> Result<Finished> {
    let start_params = node.params();
    let settings = settings(&start_params)?;
    let autostart = start_params.bool("autostart")?;
    let exit_when_done = start_params.bool("exit_when_done")?;
    let object = start_params.str("object")?.to_owned();
    let limits = input_limits(&start_params)?;
    let depth = start_params.usize("queue_depth")?;
    let mut signals = Signals::install()?;
    let [command, status, belief, contact, start, execute, go_home] = &ENDPOINTS;
    let command_pub = node.publisher::<TrajectoryCommand>(command)?;
    let status_pub = node.publisher::<ExecutionStatus>(status)?;
    let belief_sub = node.subscription::<BeliefMsg>(belief)?;
    let contact_sub = node.subscription::<ContactObservation>(&contact.with_depth(depth))?;
    let service = node.names.resolve(START_EPISODE)?;
    let server = node.server::<Trigger>(start)?;
    let action = node.names.resolve(EXECUTE_GRASP)?;
    let action_server = AsyncActionServer::new(node.action_server::<ExecuteGrasp>(execute)?);
    let home = node.client::<Trigger>(go_home)?;
    let mut goals = Goals {
        server: &action_server,
        active: None,
        result: None,
    };
    let mut beliefs = std::pin::pin!(belief_sub.async_stream());
    let mut contacts = std::pin::pin!(contact_sub.async_stream());
    let mut requests = std::pin::pin!(server.receive_request_stream());
    // Streams, so that a goal or cancel request half-read when another branch wins the select
    // is finished on the next turn instead of being started over.
    let mut new_goals =
        std::pin::pin!(futures::stream::repeat(()).then(|()| action_server.receive_new_goal()));
    let mut cancels = std::pin::pin!(
        futures::stream::repeat(()).then(|()| action_server.receive_cancel_request())
    );
    // Ids from the clock: a restarted selector does not reuse the ids the estimator remembers.
    let first_id = u64::try_from(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default()
            .as_millis(),
    )
    .unwrap_or(1)
        * 1000;
    let mut sel = Selector::new(models, grid, prune_below, settings, first_id)
        .with_limits(limits)
        .with_autostart(autostart);
    node.log.info(&format!(
        "wrt_selector {} up: controller {}, {} WRTs; {}",
        node.names.fully_qualified(),
        start_params.str("controller")?,
        models.roles().len(),
        if autostart {
            format!("an episode starts with the first {BELIEF}")
        } else {
            format!("send a goal to the action {action} (or call {service}) to start an episode")
        }
    ));
    let mut deadline = None;
    let needed = crate::graph::expected(&EPISODE_NODES)?;
    let match_timeout = Duration::from_secs_f64(start_params.f64("match_timeout")?);
    let up_at = tokio::time::Instant::now();
    let mut graph_check = Some(up_at + match_timeout);
    let mut graph_warned = false;
    // Reported from a task of its own: a report must not wake this loop, whose select! would
    // drop and remake the action server's futures at every period.
    let shared = Arc::new(std::sync::Mutex::new(Shared::default()));
    let reporter_log =
        crate::ros::log::Logger::new(node.node.logging_handle(), crate::ros::args::LogLevel::Info);
    let _reporter = Diagnostics::new(&mut node, SELECTOR_TASK)?.spawn(
        reporter_log,
        shared.clone(),
        SELECTOR_INPUTS,
    );
    let mut health = Health::default();
    share_status(&shared, &sel, tables, &health);
    // When the message behind the latest actions arrived, for the decision's latency.
    let mut event_at = std::time::Instant::now();
    loop {
        let timer = async {
            match deadline {
                Some(at) => tokio::time::sleep_until(tokio::time::Instant::from_std(at)).await,
                None => std::future::pending().await,
            }
        };
        let result_sent = async {
            match goals.result.as_mut() {
                Some((_, f)) => f.await,
                None => std::future::pending().await,
            }
        };
        let graph_timer = async {
            match graph_check {
                Some(at) => tokio::time::sleep_until(at).await,
                None => std::future::pending().await,
            }
        };
        let actions: Vec<Action> = tokio::select! {
            () = graph_timer => {
                let lacking = node.missing(&needed);
                let after = up_at.elapsed().as_secs_f64();
                if lacking.is_empty() {
                    if graph_warned {
                        node.log.info(&format!("the graph an episode needs is complete, {after:.1} s after start"));
                    }
                    graph_check = None;
                } else {
                    if !graph_warned {
                        node.log.warn(&format!(
                            "the graph an episode needs is incomplete after match_timeout = {} s: missing {}",
                            match_timeout.as_secs_f64(),
                            lacking.join("; ")
                        ));
                        graph_warned = true;
                    }
                    graph_check = Some(tokio::time::Instant::now() + GRAPH_RECHECK);
                }
                vec![]
            }
            stop = signals.recv() => {
                node.log.info(&format!("{stop:?}: shutting down"));
                let actions = sel.abort(&format!("{stop:?} received"), stamp_now());
                for a in actions {
                    if let Action::Status(s) = a {
                        println!("{}", status_line(&s));
                        node.publish(&status_pub, EXECUTION_STATUS, s.clone()).await;
                        goals.finish(&s, sel.belief_summary(), &node.log).await;
                    }
                }
                drain(&mut goals).await;
                return Ok(Finished::Stopped);
            }
            Some(m) = beliefs.next() => { event_at = std::time::Instant::now(); match m {
                Ok((msg, _)) => sel.on_belief(&msg, stamp_now()).unwrap_or_else(|r| { health.refused(BELIEF); node.log.warn(&r.0); vec![] }),
                Err(e) => { health.refused(BELIEF); node.log.warn(&format!("{BELIEF}: unreadable message: {e:?}")); vec![] }
            }},
            Some(m) = contacts.next() => { event_at = std::time::Instant::now(); match m {
                Ok((msg, _)) => sel.on_contact(&msg, stamp_now()).unwrap_or_else(|r| { health.refused(CONTACT_OBSERVATION); node.log.warn(&r.0); vec![] }),
                Err(e) => { health.refused(CONTACT_OBSERVATION); node.log.warn(&format!("{CONTACT_OBSERVATION}: unreadable message: {e:?}")); vec![] }
            }},
            Some(r) = requests.next() => match r {
                Ok((id, _)) => {
                    event_at = std::time::Instant::now();
                    let (reply, actions) = match sel.start(stamp_now()) {
                        Ok(a) => (TriggerResponse { success: true, message: "episode started".into() }, a),
                        Err(r) => (TriggerResponse { success: false, message: with_lacking(r.0, &node.missing(&needed)) }, vec![]),
                    };
                    let within = reply_match_timeout(&node)?;
                    if tokio::time::timeout(within, node.node.wait_for_requester(&server, id)).await.is_err() {
                        node.log.warn(&format!("{service}: the caller's reply reader did not match within match_timeout; replying anyway"));
                    }
                    if let Err(e) = server.async_send_response(id, reply).await {
                        node.log.error(&format!("{service}: reply failed: {e:?}"));
                    }
                    actions
                }
                Err(e) => { health.refused(START_EPISODE); node.log.warn(&format!("{service}: unreadable request: {e:?}")); vec![] }
            },
            Some(g) = new_goals.next() => match g {
                Ok(handle) => {
                    event_at = std::time::Instant::now();
                    let id = goal_id_text(&handle.goal_id());
                    let within = reply_match_timeout(&node)?;
                    if tokio::time::timeout(within, action_server.wait_for_goal_requester(&node.node, &handle)).await.is_err() {
                        node.log.warn(&format!("{action}: the client of goal {id} has no reply reader matched within match_timeout; answering anyway"));
                    }
                    let started = action_server
                        .get_new_goal(handle.clone())
                        .ok_or_else(|| super::Rejected("the goal was lost on arrival".into()))
                        .and_then(|g| goal::episode_settings(&g, sel.settings(), &node.table, &object))
                        .and_then(|s| sel.start_with(s, stamp_now()));
                    match started {
                        Ok(actions) => match accept(&action_server, handle).await {
                            Ok(h) => {
                                node.log.info(&format!("{action}: goal {} accepted", goal_id_text(&h.goal_id())));
                                goals.active = Some(h);
                                actions
                            }
                            Err(e) => {
                                node.log.error(&format!("{action}: accepting goal {} failed: {e:?}", id));
                                sel.abort("the action goal could not be accepted", stamp_now())
                            }
                        },
                        Err(why) => {
                            node.log.warn(&format!("{action}: goal {id} rejected: {}", with_lacking(why.0, &node.missing(&needed))));
                            if let Err(e) = action_server.reject_goal(handle).await {
                                node.log.error(&format!("{action}: rejecting goal failed: {e:?}"));
                            }
                            vec![]
                        }
                    }
                }
                Err(e) => { health.refused(&action); node.log.warn(&format!("{action}: unreadable goal: {e:?}")); vec![] }
            },
            Some(c) = cancels.next() => match c {
                Ok(cancel) => {
                    let ours = goals.active.clone().filter(|h| cancel.contains_goal(&h.goal_id()));
                    if let Err(e) = action_server
                        .respond_to_cancel_requests(&cancel, ours.iter().map(|h| h.goal_id()))
                        .await
                    {
                        node.log.error(&format!("{action}: cancel reply failed: {e:?}"));
                    }
                    match ours {
                        Some(h) => {
                            node.log.info(&format!("{action}: goal {} canceling", goal_id_text(&h.goal_id())));
                            sel.cancel()
                        }
                        None => vec![],
                    }
                }
                Err(e) => { health.refused(&action); node.log.warn(&format!("{action}: unreadable cancel request: {e:?}")); vec![] }
            },
            r = result_sent => {
                if let (Some((h, _)), Err(e)) = (goals.result.take(), r) {
                    node.log.error(&format!("{action}: result of goal {} not sent: {e:?}", goal_id_text(&h.goal_id())));
                }
                vec![]
            }
            () = timer => {
                let aborted = sel.on_timeout(&Timeouts::from_params(&node.params())?, stamp_now());
                node.log.error(&aborted.why);
                aborted.actions
            }
        };
        let mut queue: std::collections::VecDeque<Action> = actions.into();
        while let Some(action) = queue.pop_front() {
            match action {
                Action::Status(s) => {
                    println!("{}", status_line(&s));
                    if s.done {
                        node.log.info(&status_line(&s));
                    }
                    node.publish(&status_pub, EXECUTION_STATUS, s.clone()).await;
                    if s.done {
                        goals.finish(&s, sel.belief_summary(), &node.log).await;
                    } else if let Some(h) = goals.active.clone()
                        && let Err(e) = action_server.publish_feedback(h, goal::feedback(&s)).await
                    {
                        node.log
                            .error(&format!("{EXECUTE_GRASP}: feedback failed: {e:?}"));
                    }
                }
                Action::GoHome => {
                    let within = Duration::from_secs_f64(node.params().f64("contact_timeout")?);
                    let line = match tokio::time::timeout(
                        within,
                        home.async_call_service(TriggerRequest::default()),
                    )
                    .await
                    {
                        Ok(Ok(r)) if r.success => format!("{GO_HOME}: {}", r.message),
                        Ok(Ok(r)) => format!("{GO_HOME} refused: {}", r.message),
                        Ok(Err(e)) => format!("{GO_HOME} failed: {e:?}"),
                        Err(_) => format!(
                            "{GO_HOME}: no answer within contact_timeout = {} s",
                            within.as_secs_f64()
                        ),
                    };
                    node.log.info(&line);
                }
                Action::Command(c) => {
                    if sel.must_wait_for_match() {
                        let p = node.params();
                        let want = usize::try_from(p.i64("command_subscribers")?).unwrap_or(0);
                        let within = Duration::from_secs_f64(p.f64("match_timeout")?);
                        wait_for_match(within, || {
                            command_pub.get_subscription_count(&node.node) >= want
                        })
                        .await;
                        let found = command_pub.get_subscription_count(&node.node);
                        let lacking = if found >= want {
                            vec![]
                        } else {
                            node.missing(&needed)
                        };
                        if let Err(aborted) =
                            sel.on_match(found, want, within, &lacking, stamp_now())
                        {
                            node.log.error(&aborted.why);
                            queue.extend(aborted.actions);
                            continue;
                        }
                    }
                    node.publish(&command_pub, TRAJECTORY_COMMAND, c).await;
                    health.handled();
                    health.set_latency(event_at.elapsed());
                }
            }
        }
        share_status(&shared, &sel, tables, &health);
        deadline = sel.deadline(std::time::Instant::now(), || {
            Timeouts::from_params(&node.params())
        })?;
        if let Some(s) = sel.finished()
            && exit_when_done
        {
            let s = s.clone();
            // Let the final status and the result reach late readers before the participant goes.
            tokio::join!(
                tokio::time::sleep(Duration::from_millis(300)),
                drain(&mut goals)
            );
            return Ok(Finished::Episode(s));
        }
    }
}

/// The nodes an episode needs, each with every endpoint of its table (`crate::graph`): the arm
/// and the estimator. The bag recorder is not needed (an episode runs unrecorded).
pub const EPISODE_NODES: [&str; 2] = [
    crate::sim_arm::node::NODE_NAME,
    crate::estimator::node::NODE_NAME,
];

/// How often the graph is looked at again once it was found incomplete, until it is complete.
const GRAPH_RECHECK: Duration = Duration::from_secs(1);

/// `why` a start was refused, and what the graph an episode needs lacks, if anything: a start
/// refused for want of a belief says whether the node that would send it is missing.
fn with_lacking(why: String, lacking: &[String]) -> String {
    if lacking.is_empty() {
        why
    } else {
        format!("{why} (the graph lacks: {})", lacking.join("; "))
    }
}

/// How long a reply waits for the caller's reply reader to match: the `match_timeout` the
/// node waits for its command subscribers too (a ROS 2 server replies whether or not the
/// caller can receive it; rmw_fastrtps waits, and so does this node).
fn reply_match_timeout(node: &RosNode) -> Result<Duration> {
    Ok(Duration::from_secs_f64(node.params().f64("match_timeout")?))
}

/// Accepts a new goal and starts executing it.
async fn accept(
    server: &AsyncActionServer<
        ExecuteGraspGoal,
        ExecuteGraspResult,
        <ExecuteGrasp as RosAction>::Feedback,
    >,
    handle: ros2_client::action::NewGoalHandle<ExecuteGraspGoal>,
) -> std::result::Result<ExecutingGoalHandle<ExecuteGraspGoal>, GoalError<()>> {
    let accepted = server.accept_goal(handle).await?;
    server.start_executing_goal(accepted).await
}

/// Gives the last result up to the shutdown drain's time to reach a client that asks for it.
async fn drain(goals: &mut Goals<'_>) {
    if let Some((_, f)) = goals.result.take() {
        let _ = tokio::time::timeout(Duration::from_millis(300), f).await;
    }
}

/// The selector's status (but for its refusals) and counts, for its diagnostics reporter.
fn share_status<M: WrtModels + CommandWriter>(
    shared: &std::sync::Mutex<Shared>,
    sel: &super::Selector<'_, M>,
    tables: &str,
    health: &Health,
) {
    if let Ok(mut sh) = shared.lock() {
        sh.status = selector_base(sel, tables, health);
        sh.health.update_from(health);
    }
}
