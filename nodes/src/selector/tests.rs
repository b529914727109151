use super::*;
use crate::estimator::{Backend, ContactOutcome, ContactReader, Estimator, OutputSettings};
use std::time::Duration;
use wrt::policy::Outcome;
use wrt::policy::{TrueWorld, run_robust_from};
use wrt::probe::demo::Scenario;
use wrt::probe::models::{ProbeModels, ProbeTrueWorld};
use wrt::world::Pose2;

/// The demo scenario on a coarser grid (1 cm, 0.1 rad), so the debug-build tests stay quick.
fn scenario() -> Scenario {
    let mut s = Backend::demo_scenario();
    s.grid.x.resolution = 0.01;
    s.grid.y.resolution = 0.01;
    s.grid.theta.resolution = 0.1;
    s.grid.theta.half_extent = 0.5;
    s
}

fn backend() -> (ProbeModels, Arc<Grid>, f64) {
    Backend::probe(&scenario()).unwrap().into_probe()
}

fn settings(information: bool, max_attempts: usize) -> SelectorSettings {
    let mode = if information {
        Mode::Information
    } else {
        Mode::Nominal
    };
    settings_in(mode, max_attempts)
}

fn settings_in(mode: Mode, max_attempts: usize) -> SelectorSettings {
    let p = node::settings(&params_table().resolve([]).unwrap()).unwrap();
    SelectorSettings {
        mode,
        controller: ControllerParams {
            max_attempts,
            ..p.controller
        },
        ..p
    }
}

use crate::replay::demo::estimate_msg as estimate;

fn out_settings() -> OutputSettings {
    OutputSettings {
        frame_id: "table".into(),
        max_markers: 1,
        marker_diameter: 0.01,
        marker_theta_height: 0.0,
    }
}

fn belief_msg(est: &Estimator<ProbeModels>) -> BeliefMsg {
    est.outputs(Time::default(), &out_settings())
        .unwrap()
        .belief
}

/// The arm's answer: what the simulated point robot read, as the message sim_arm would send.
fn contact(
    id: u64,
    observation: &wrt::belief::Observation,
    outcome: Outcome,
) -> ContactObservation {
    let mut msg =
        crate::replay::demo::probe_contact(id, observation.touched() != 0, observation.values()[0]);
    if outcome == Outcome::Failed {
        msg.outcome = ContactObservation::OUTCOME_FAILED;
    }
    msg
}

fn commands(actions: &[Action]) -> Vec<&TrajectoryCommand> {
    actions
        .iter()
        .filter_map(|a| match a {
            Action::Command(c) => Some(c),
            _ => None,
        })
        .collect()
}

fn statuses(actions: &[Action]) -> Vec<&ExecutionStatus> {
    actions
        .iter()
        .filter_map(|a| match a {
            Action::Status(s) => Some(s),
            _ => None,
        })
        .collect()
}

const TRUE_POSE: Pose2 = Pose2 {
    x: 0.62,
    y: -0.03,
    theta: 0.1,
};

/// The selector, the estimator's logic and a simulated true world passing messages by hand: the
/// whole DDS episode without DDS.
#[test]
fn an_episode_through_messages_is_run_robust() {
    for mode in [Mode::Information, Mode::GoalDirected] {
        episode_through_messages(mode);
    }
}

fn episode_through_messages(mode: Mode) {
    let s = scenario();
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    est.on_initial_estimate(&estimate(&s)).unwrap();
    let mut sel = Selector::new(&models, grid.clone(), prune, settings_in(mode, 8), 100);
    assert!(sel.start(Time::default()).is_err(), "no belief yet");
    assert!(
        sel.on_belief(&belief_msg(&est), Time::default())
            .unwrap()
            .is_empty()
    );
    let mut world = ProbeTrueWorld::new(&models, TRUE_POSE, s.reading_noise, 7).unwrap();
    let mut actions = sel.start(Time::default()).unwrap();
    let mut seen = Vec::new();
    let mut last = None;
    for _ in 0..20 {
        let st = statuses(&actions);
        let cmds = commands(&actions);
        if let Some(done) = st.iter().find(|s| s.done) {
            last = Some((*done).clone());
            break;
        }
        assert_eq!((st.len(), cmds.len()), (1, 1), "{actions:?}");
        let c = cmds[0];
        assert_eq!(st[0].command_id, c.command_id);
        assert_eq!(st[0].attempt as usize, seen.len() + 1);
        assert_eq!(sel.awaiting(), Awaiting::Contact(c.command_id));
        let wrt = models.wrt_index(&c.wrt_name).unwrap();
        let e = Pose2::new(
            c.estimated_pose.x,
            c.estimated_pose.y,
            c.estimated_pose.theta,
        );
        assert_eq!(
            Some(e),
            est.belief().unwrap().most_likely_pose(),
            "placed at w*"
        );
        assert_eq!(c.trajectory.points.len(), 2);
        assert!(c.guarded && !c.close_hand);
        seen.push(wrt);
        est.on_command(c).unwrap();
        let executed = world.execute(wrt, &e).unwrap();
        let m = contact(c.command_id, &executed.observation, executed.outcome);
        assert!(sel.on_contact(&m, Time::default()).unwrap().is_empty());
        assert_eq!(sel.awaiting(), Awaiting::Belief(c.command_id));
        let out = est.on_contact(&m).unwrap();
        assert!(matches!(out, ContactOutcome::Updated(_)), "{out:?}");
        actions = sel.on_belief(&belief_msg(&est), Time::default()).unwrap();
    }
    let done = last.expect("the episode ends");
    assert!(!sel.running());
    assert_eq!(sel.awaiting(), Awaiting::Nothing);

    let mut world = ProbeTrueWorld::new(&models, TRUE_POSE, s.reading_noise, 7).unwrap();
    let prior = wrt::belief::Belief::gaussian(grid, &s.prior, prune).unwrap();
    let episode = run_robust_from(
        &models,
        &mut world,
        prior,
        &settings_in(mode, 8).controller,
        mode,
        None,
    )
    .unwrap();
    let want: Vec<usize> = episode.decisions.iter().map(|d| d.planned.wrt).collect();
    assert_eq!(
        seen, want,
        "{mode:?}: the same decisions as the library loop"
    );
    assert!(
        want.len() >= 2,
        "information first, then the goal: {want:?}"
    );
    assert_eq!(episode.ending, Ending::Success);
    assert!(done.success && done.ending == "success", "{done:?}");
    assert_eq!(done.attempt as usize, want.len());
    assert!(done.detail.contains("P(G)"), "{}", done.detail);
    assert_eq!(sel.last_status(), Some(&done));
    // a second episode can start on the latest belief, with fresh ids
    let again = sel.start(Time::default()).unwrap();
    let c = commands(&again)[0];
    assert!(c.command_id >= 100 + want.len() as u64, "{}", c.command_id);
}

/// A selector with an episode waiting for the answer to its first command.
fn started<'m>(
    models: &'m ProbeModels,
    est: &mut Estimator<ProbeModels>,
    information: bool,
    max_attempts: usize,
) -> (Selector<'m, ProbeModels>, TrajectoryCommand) {
    let s = scenario();
    let (_, grid, prune) = backend();
    est.on_initial_estimate(&estimate(&s)).unwrap();
    let mut sel = Selector::new(models, grid, prune, settings(information, max_attempts), 1);
    sel.on_belief(&belief_msg(est), Time::default()).unwrap();
    let a = sel.start(Time::default()).unwrap();
    let c = commands(&a)[0].clone();
    est.on_command(&c).unwrap();
    (sel, c)
}

fn reading(touched: bool, d: f64) -> wrt::belief::Observation {
    wrt::belief::Observation::new(u32::from(touched), vec![d]).unwrap()
}

#[test]
fn out_of_turn_messages_are_refused_and_change_nothing() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid, prune, 100);
    let (mut sel, c) = started(&models, &mut est, false, 3);
    let r = sel.start(Time::default()).unwrap_err();
    assert!(r.0.contains("running"), "{r}");
    let mut m = contact(
        c.command_id + 5,
        &reading(true, 0.2),
        Outcome::Ended { goal: true },
    );
    let r = sel.on_contact(&m, Time::default()).unwrap_err();
    assert!(
        r.0.contains(&format!("waiting for command {}", c.command_id)),
        "{r}"
    );
    m.command_id = c.command_id;
    m.outcome = 9;
    let r = sel.on_contact(&m, Time::default()).unwrap_err();
    assert!(r.0.contains("outcome 9"), "{r}");
    assert_eq!(sel.awaiting(), Awaiting::Contact(c.command_id));

    m.outcome = ContactObservation::OUTCOME_CONTACT;
    let mut idle = Selector::new(&models, backend().1, prune, settings(false, 3), 1);
    let r = idle.on_contact(&m, Time::default()).unwrap_err();
    assert!(r.0.contains("not waiting"), "{r}");
    assert!(
        idle.abort("why", Time::default()).is_empty(),
        "nothing to abort"
    );
}

#[test]
fn bad_beliefs_are_refused_naming_the_field() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    est.on_initial_estimate(&estimate(&scenario())).unwrap();
    let good = belief_msg(&est);
    let mut sel = Selector::new(&models, grid, prune, settings(true, 3), 1);
    type Spoil = Box<dyn Fn(&mut BeliefMsg)>;
    let cases: Vec<(Spoil, &str)> = vec![
        (Box::new(|m| m.grid.x_count += 1), "grid.x_count"),
        (Box::new(|m| m.grid.theta_step *= 2.0), "grid.theta_step"),
        (Box::new(|m| m.grid.origin.y = f64::NAN), "grid.origin.y"),
        (Box::new(|m| m.probabilities[0] = f64::NAN), "probabilities"),
        (Box::new(|m| m.probabilities[0] = -0.5), "probabilities"),
        (
            Box::new(|m| {
                m.probabilities.pop();
            }),
            "probabilities",
        ),
        (Box::new(|m| m.cell_indices[0] = u32::MAX), "cell_indices"),
        (
            Box::new(|m| m.failed_probability = f64::INFINITY),
            "failed_probability",
        ),
    ];
    for (spoil, field) in cases {
        let mut m = good.clone();
        spoil(&mut m);
        let r = sel.on_belief(&m, Time::default()).unwrap_err();
        assert!(r.0.contains(field), "{field}: {r}");
        assert!(!sel.has_belief(), "a refused belief is not kept");
    }
    sel.on_belief(&good, Time::default()).unwrap();
    assert!(sel.has_belief());
}

#[test]
fn a_restarted_estimator_aborts_the_episode_with_a_clear_status() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    let (mut sel, c) = started(&models, &mut est, true, 5);
    assert_eq!(c.wrt_name, "push_y", "an information probe first");
    let m = contact(
        c.command_id,
        &reading(true, 0.25),
        Outcome::Ended { goal: false },
    );
    sel.on_contact(&m, Time::default()).unwrap();
    // The same prior again (a restart before anything was answered) changes nothing.
    let prior = belief_msg(&est);
    assert!(sel.on_belief(&prior, Time::default()).unwrap().is_empty());
    assert!(sel.running());
    // The updated belief arrives: the next command is sent.
    est.on_contact(&m).unwrap();
    let a = sel.on_belief(&belief_msg(&est), Time::default()).unwrap();
    let next = commands(&a)[0].clone();
    assert_ne!(next.command_id, c.command_id);
    assert_ne!(next.command_id, c.command_id);
    assert_eq!(sel.awaiting(), Awaiting::Contact(next.command_id));
    // The estimator restarts: its belief is the prior again (command_id 0).
    let a = sel.on_belief(&prior, Time::default()).unwrap();
    let st = statuses(&a);
    assert_eq!(st.len(), 1);
    assert!(st[0].done && !st[0].success);
    assert_eq!(st[0].ending, ABORTED);
    assert!(
        st[0].detail.contains("restarted") && st[0].detail.contains(&c.command_id.to_string()),
        "{}",
        st[0].detail
    );
    assert!(!sel.running());
    // A new episode can start on the new belief.
    assert!(!commands(&sel.start(Time::default()).unwrap()).is_empty());
}

#[test]
fn endings_knocked_infeasible_gave_up_and_aborted() {
    let (models, grid, prune) = backend();
    // knocked: the arm's answer says so, and the episode ends at once, without the
    // controller or the updated belief (the controller cannot sense the contact)
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    let (mut sel, c) = started(&models, &mut est, false, 5);
    let m = contact(c.command_id, &reading(false, 0.1), Outcome::Failed);
    let a = sel.on_contact(&m, Time::default()).unwrap();
    let st = statuses(&a);
    assert_eq!((st[0].ending.as_str(), st[0].success), ("knocked", false));
    assert!(
        st[0].detail.contains(&c.command_id.to_string()),
        "{}",
        st[0].detail
    );
    assert!(commands(&a).is_empty());
    assert!(!sel.running());
    // the belief that includes the knock changes nothing afterwards
    est.on_contact(&m).unwrap();
    assert!(
        sel.on_belief(&belief_msg(&est), Time::default())
            .unwrap()
            .is_empty()
    );
    // the same when the estimator's update overtakes the arm's answer
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    let (mut sel, c) = started(&models, &mut est, false, 5);
    let m = contact(c.command_id, &reading(false, 0.1), Outcome::Failed);
    est.on_contact(&m).unwrap();
    assert!(
        sel.on_belief(&belief_msg(&est), Time::default())
            .unwrap()
            .is_empty()
    );
    let a = sel.on_contact(&m, Time::default()).unwrap();
    let st = statuses(&a);
    assert_eq!((st[0].ending.as_str(), st[0].success), ("knocked", false));

    // infeasible: the arm did not run the command
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    let (mut sel, c) = started(&models, &mut est, true, 5);
    let mut m = contact(
        c.command_id,
        &reading(false, 0.0),
        Outcome::Ended { goal: false },
    );
    m.outcome = ContactObservation::OUTCOME_INFEASIBLE;
    let a = sel.on_contact(&m, Time::default()).unwrap();
    let st = statuses(&a);
    assert_eq!(st[0].ending, "infeasible");
    assert!(
        st[0].detail.contains(&c.command_id.to_string()),
        "{}",
        st[0].detail
    );

    // gave up: one attempt of the nominal goal probe that does not convince the belief
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    let (mut sel, c) = started(&models, &mut est, false, 1);
    assert_eq!(c.wrt_name, "touch_face_centre", "the nominal goal probe");
    let m = contact(
        c.command_id,
        &reading(true, 0.07),
        Outcome::Ended { goal: false },
    );
    sel.on_contact(&m, Time::default()).unwrap();
    est.on_contact(&m).unwrap();
    let a = sel.on_belief(&belief_msg(&est), Time::default()).unwrap();
    let st = statuses(&a);
    assert_eq!(st[0].ending, "gave-up", "{:?}", st[0]);
    assert!(st[0].detail.contains("1 attempts"), "{}", st[0].detail);
    assert!(commands(&a).is_empty());

    // aborted: a timeout the node reports
    let mut est = Estimator::new(models.clone(), grid, prune, 100);
    let (mut sel, c) = started(&models, &mut est, true, 5);
    let a = sel.abort(
        &format!("no contact for command {}", c.command_id),
        Time::default(),
    );
    let st = statuses(&a);
    assert_eq!(st[0].ending, ABORTED);
    assert_eq!(st[0].command_id, c.command_id);
    assert!(
        st[0].detail.ends_with("episode aborted"),
        "{}",
        st[0].detail
    );
}

#[test]
fn the_parameter_table_and_the_shipped_params_file_agree() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../config/wrt_selector.yaml");
    let values =
        crate::ros::params::read_params_file(std::path::Path::new(path), "/wrt_selector").unwrap();
    assert_eq!(
        values.len(),
        params_table().specs().len(),
        "every parameter is in the file"
    );
    let p = params_table().resolve(values).unwrap();
    let s = node::settings(&p).unwrap();
    assert_eq!(s.mode, Mode::Information);
    assert_eq!(s.controller.max_attempts, 10);
    // goals_inform is stated once, by the experiment: the default and this file follow it
    let experiment = wrt::experiment::ExperimentConfig::built_in().unwrap();
    let stated = experiment.controller.selection.goals_inform;
    assert_eq!(s.controller.selection.goals_inform, stated);
    let default = params_table().resolve([]).unwrap();
    assert_eq!(default.bool("goals_inform").unwrap(), stated);
    let est = crate::estimator::params_table();
    for &name in node::BACKEND_PARAMS {
        assert_eq!(
            params_table().spec(name),
            est.spec(name),
            "{name}: one declaration"
        );
    }
    let bad = params_table().resolve([(
        "controller".to_owned(),
        ros2_client::ParameterValue::String("open-loop".into()),
    )]);
    assert!(bad.unwrap_err().to_string().contains("controller"));
}

#[test]
fn every_controller_the_parameter_accepts_runs_as_its_mode() {
    let mode = |name: &str| {
        let p = params_table()
            .resolve([(
                "controller".to_owned(),
                ros2_client::ParameterValue::String(name.into()),
            )])
            .unwrap();
        node::settings(&p).unwrap().mode
    };
    assert_eq!(mode("robust"), Mode::Nominal);
    assert_eq!(mode("robust-ig"), Mode::Information);
    assert_eq!(mode("goal-directed"), Mode::GoalDirected);
    let built_in = wrt::experiment::ExperimentConfig::built_in().unwrap();
    assert_eq!(
        mode("lookahead"),
        Mode::Lookahead(built_in.lookahead.expect("the shipped config has a search"))
    );
    assert_eq!(node::CONTROLLERS.len(), 4, "{:?}", node::CONTROLLERS);
}

#[test]
fn status_lines_say_what_happened() {
    let mut s = ExecutionStatus {
        mode: ExecutionStatus::MODE_INFORMATION,
        wrt_name: "push_y".into(),
        command_id: 12,
        attempt: 2,
        detail: "information: IG = 0.5".into(),
        ..ExecutionStatus::default()
    };
    assert_eq!(
        node::status_line(&s),
        "attempt 2: information push_y as command 12: information: IG = 0.5"
    );
    s.done = true;
    s.success = true;
    s.ending = "success".into();
    s.detail = "goal".into();
    assert_eq!(
        node::status_line(&s),
        "episode done: success (success: true) after 2 attempt(s): goal"
    );
}

/// Oversized, duplicated or out-of-range input is refused before it touches the episode: the
/// selector still waits for the same command, and the good answer then moves it on.
#[test]
fn bad_input_on_the_wire_leaves_the_episode_as_it_was() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    let (mut sel, c) = started(&models, &mut est, true, 3);
    let id = c.command_id;
    let good = contact(id, &reading(true, 0.2), Outcome::Ended { goal: false });
    type Spoil = Box<dyn Fn(&mut ContactObservation)>;
    let cases: Vec<(Spoil, &str)> = vec![
        (
            Box::new(|m| {
                m.sensor_names.push(m.sensor_names[0].clone());
                m.touched.push(false);
                m.forces.push(0.0);
            }),
            "sensor_names has duplicate \"tip\"",
        ),
        (
            Box::new(|m| m.joint_positions = vec![0.0; 1_000_000]),
            "joint_positions has 1000000 elements",
        ),
        (
            Box::new(|m| m.joint_names[0] = "j".repeat(1_000_000)),
            "joint_names[0] is 1000000 bytes long",
        ),
        (Box::new(|m| m.outcome = 200), "outcome 200 is not one of"),
    ];
    for (spoil, needle) in cases {
        let mut m = good.clone();
        spoil(&mut m);
        let r = sel.on_contact(&m, Time::default()).unwrap_err().0;
        assert!(
            r.starts_with(&format!(
                "refused /wrt/contact_observation (command {id}): "
            )) && r.contains(needle),
            "{r}"
        );
        assert_eq!(sel.awaiting(), Awaiting::Contact(id));
    }
    let last = sel.last_status().cloned();
    let mut b = belief_msg(&est);
    b.cell_indices = vec![0; 1_000_000];
    b.probabilities = vec![0.0; 1_000_000];
    let r = sel.on_belief(&b, Time::default()).unwrap_err().0;
    assert!(
        r.contains(&format!(
            "cell_indices has 1000000 elements, more than the grid's {} cells",
            grid.len()
        )),
        "{r}"
    );
    let mut b = belief_msg(&est);
    b.header.frame_id = "f".repeat(1_000_000);
    let r = sel.on_belief(&b, Time::default()).unwrap_err().0;
    assert!(r.contains("header.frame_id is 1000000 bytes long"), "{r}");
    assert_eq!(sel.awaiting(), Awaiting::Contact(id));
    assert_eq!(sel.last_status().cloned(), last);

    sel.on_contact(&good, Time::default()).unwrap();
    assert_eq!(sel.awaiting(), Awaiting::Belief(id));
}

/// With autostart the first belief starts the first episode, once; without it a belief starts
/// nothing. Later episodes start through the service only.
#[test]
fn autostart_starts_the_first_episode_only() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    est.on_initial_estimate(&estimate(&scenario())).unwrap();
    let b = belief_msg(&est);

    let mut manual = Selector::new(&models, grid.clone(), prune, settings(false, 3), 1);
    assert!(manual.on_belief(&b, Time::default()).unwrap().is_empty());
    assert!(!manual.running() && !manual.started_once());

    let mut sel = Selector::new(&models, grid, prune, settings(false, 3), 1).with_autostart(true);
    assert!(!sel.started_once());
    let a = sel.on_belief(&b, Time::default()).unwrap();
    let c = commands(&a);
    assert_eq!((statuses(&a).len(), c.len()), (1, 1), "{a:?}");
    assert!(sel.started_once());
    assert_eq!(sel.awaiting(), Awaiting::Contact(c[0].command_id));
    // The episode running: the same belief again only updates the latest.
    assert!(sel.on_belief(&b, Time::default()).unwrap().is_empty());
    assert_eq!(sel.awaiting(), Awaiting::Contact(c[0].command_id));
    sel.abort("test", Time::default());
    assert!(!sel.running());
    assert!(
        sel.on_belief(&b, Time::default()).unwrap().is_empty(),
        "autostart starts the first episode only"
    );
    assert!(!sel.running());
    assert_eq!(commands(&sel.start(Time::default()).unwrap()).len(), 1);
}

/// Whether a final status among `actions` has a detail naming `what`.
fn st_detail_names(actions: &[Action], what: &str) -> bool {
    statuses(actions)
        .iter()
        .any(|s| s.done && s.detail.contains(what))
}

/// Every command waits for the subscribers until one wait succeeds; a failed wait aborts the
/// episode naming the counts, the timeout and what the graph lacks.
#[test]
fn the_first_command_waits_for_its_subscribers_and_a_failed_wait_aborts() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid, prune, 100);
    let (mut sel, c) = started(&models, &mut est, false, 3);
    assert!(sel.must_wait_for_match());
    let within = Duration::from_millis(1500);
    let lacking = ["node sim_arm".to_owned()];
    let aborted = sel
        .on_match(1, 2, within, &lacking, Time::default())
        .unwrap_err();
    assert_eq!(
        aborted.why,
        "1 of 2 subscribers of /wrt/trajectory_command matched within match_timeout = 1.5 s; \
         the graph lacks: node sim_arm"
    );
    assert!(st_detail_names(&aborted.actions, "node sim_arm"));
    let st = statuses(&aborted.actions);
    assert_eq!(st.len(), 1);
    assert!(
        st[0].done && !st[0].success && st[0].ending == ABORTED,
        "{st:?}"
    );
    assert_eq!(st[0].command_id, c.command_id);
    assert!(st[0].detail.starts_with(&aborted.why), "{}", st[0].detail);
    assert!(!sel.running());
    assert!(sel.must_wait_for_match(), "the next command waits again");

    sel.start(Time::default()).unwrap();
    sel.on_match(2, 2, within, &[], Time::default()).unwrap();
    assert!(sel.running());
    assert!(!sel.must_wait_for_match(), "matched once: no more waits");
}

/// The deadline follows what the episode waits for: armed with the contact timeout, kept while
/// the same answer is awaited, re-armed with the belief timeout, gone when the episode ends;
/// an expired one aborts the episode naming what was missing.
#[test]
fn deadlines_follow_the_awaited_answer_and_expire_into_an_abort() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid, prune, 100);
    let (mut sel, c) = started(&models, &mut est, false, 3);
    let id = c.command_id;
    let t = Timeouts {
        contact: 5.0,
        belief: 0.25,
    };
    let t0 = std::time::Instant::now();
    let ok = || Ok::<_, ()>(t);
    assert_eq!(
        sel.deadline(t0, ok).unwrap(),
        Some(t0 + Duration::from_secs(5))
    );
    let later = t0 + Duration::from_secs(1);
    let unread = || -> Result<Timeouts, ()> { panic!("the timeouts are read only on a change") };
    assert_eq!(
        sel.deadline(later, unread).unwrap(),
        Some(t0 + Duration::from_secs(5)),
        "the same command: the deadline is kept"
    );
    sel.on_contact(
        &contact(id, &reading(true, 0.2), Outcome::Ended { goal: false }),
        Time::default(),
    )
    .unwrap();
    assert_eq!(sel.awaiting(), Awaiting::Belief(id));
    assert_eq!(
        sel.deadline(later, ok).unwrap(),
        Some(later + Duration::from_millis(250))
    );
    let aborted = sel.on_timeout(&t, Time::default());
    assert_eq!(
        aborted.why,
        format!("no /wrt/belief including command {id} within belief_timeout = 0.25 s")
    );
    assert!(statuses(&aborted.actions)[0].done);
    assert_eq!(sel.deadline(later, ok).unwrap(), None);
    assert_eq!(sel.deadline(later, || Err("unread")), Ok(None));
    let (mut sel, c) = started(&models, &mut est, false, 3);
    sel.deadline(t0, ok).unwrap();
    let aborted = sel.on_timeout(&t, Time::default());
    assert_eq!(
        aborted.why,
        format!(
            "no /wrt/contact_observation for command {} within contact_timeout = 5 s",
            c.command_id
        )
    );
    assert_eq!(sel.deadline(t0, || Err("e")), Ok(None));
}

/// `finished` gives the final status only once a started episode is over.
#[test]
fn finished_is_the_final_status_of_a_started_episode() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    let idle = Selector::new(&models, grid, prune, settings(false, 3), 1);
    assert_eq!(idle.finished(), None);
    let (mut sel, _) = started(&models, &mut est, false, 3);
    assert!(sel.last_status().is_some());
    assert_eq!(sel.finished(), None, "running");
    let a = sel.abort("stop", Time::default());
    let done = statuses(&a)[0].clone();
    assert_eq!(sel.finished(), Some(&done));
}

/// A cancel while the arm runs a command sends nothing more, sends the arm home once that
/// command's answer says it stopped, and ends the episode as canceled with the belief that
/// includes the command.
#[test]
fn a_cancel_while_a_command_runs_sends_the_arm_home_on_its_answer_and_ends_on_its_belief() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid, prune, 100);
    let (mut sel, c) = started(&models, &mut est, true, 5);
    let id = c.command_id;
    assert!(sel.cancel().is_empty(), "the arm is moving");
    assert!(sel.canceling() && sel.running());
    assert_eq!(sel.awaiting(), Awaiting::Contact(id));
    assert!(sel.cancel().is_empty(), "a second cancel changes nothing");
    let r = sel.start(Time::default()).unwrap_err();
    assert!(
        r.0.contains("running"),
        "no new episode while canceling: {r}"
    );
    let answer = contact(id, &reading(true, 0.2), Outcome::Ended { goal: false });
    assert_eq!(
        sel.on_contact(&answer, Time::default()).unwrap(),
        [Action::GoHome]
    );
    assert_eq!(sel.awaiting(), Awaiting::Belief(id));
    est.on_contact(&answer).unwrap();
    let a = sel.on_belief(&belief_msg(&est), Time::default()).unwrap();
    assert!(commands(&a).is_empty(), "no further command: {a:?}");
    assert!(!a.contains(&Action::GoHome), "home once: {a:?}");
    let end = statuses(&a);
    assert_eq!(end.len(), 1);
    assert!(end[0].done && !end[0].success);
    assert_eq!(end[0].ending, CANCELED);
    assert!(
        end[0].detail.contains(&format!("command {id}")) && end[0].detail.contains("home"),
        "{}",
        end[0].detail
    );
    assert!(!sel.running() && !sel.canceling());
    assert_eq!(
        sel.belief_summary().unwrap().command_id,
        id,
        "the belief it ended on"
    );
    assert!(sel.cancel().is_empty(), "nothing to cancel");
    // the next episode stands on that belief: its answers are not taken for a restart
    let a = sel.start(Time::default()).unwrap();
    assert_eq!(commands(&a).len(), 1, "{a:?}");
}

#[test]
fn a_cancel_while_waiting_for_the_belief_sends_the_arm_home_at_once_and_timeouts_end_it() {
    let (models, grid, prune) = backend();
    let mut est = Estimator::new(models.clone(), grid, prune, 100);
    let (mut sel, c) = started(&models, &mut est, true, 5);
    let answer = contact(
        c.command_id,
        &reading(true, 0.2),
        Outcome::Ended { goal: false },
    );
    sel.on_contact(&answer, Time::default()).unwrap();
    assert_eq!(sel.awaiting(), Awaiting::Belief(c.command_id));
    assert_eq!(sel.cancel(), [Action::GoHome]);
    est.on_contact(&answer).unwrap();
    let a = sel.on_belief(&belief_msg(&est), Time::default()).unwrap();
    assert_eq!(statuses(&a)[0].ending, CANCELED, "{a:?}");
    assert!(!a.contains(&Action::GoHome));
    assert!(!sel.running());

    // the arm never answers the running command: its contact timeout ends the cancel
    let (mut sel, c) = started(&models, &mut est, true, 5);
    sel.cancel();
    let t = Timeouts {
        contact: 5.0,
        belief: 1.0,
    };
    sel.deadline(std::time::Instant::now(), || Ok::<_, ()>(t))
        .unwrap();
    let aborted = sel.on_timeout(&t, Time::default());
    assert_eq!(aborted.actions.first(), Some(&Action::GoHome));
    let end = statuses(&aborted.actions)[0];
    assert_eq!(end.ending, CANCELED);
    assert!(end.detail.contains("contact_timeout"), "{}", end.detail);
    assert!(end.detail.contains(&format!("command {}", c.command_id)));

    // a knocked object ends the cancel at the answer: no belief is waited for
    let (mut sel, c) = started(&models, &mut est, true, 5);
    sel.cancel();
    let knocked = contact(c.command_id, &reading(false, 0.0), Outcome::Failed);
    let a = sel.on_contact(&knocked, Time::default()).unwrap();
    assert_eq!(a.first(), Some(&Action::GoHome));
    assert!(statuses(&a)[0].detail.contains("knocked"), "{a:?}");
    assert!(!sel.running());
}

/// A goal's settings hold for its episode only; the next plain start has the node's.
#[test]
fn a_goal_settings_hold_for_its_episode_only() {
    let (models, grid, prune) = backend();
    let s = scenario();
    let mut est = Estimator::new(models.clone(), grid.clone(), prune, 100);
    est.on_initial_estimate(&estimate(&s)).unwrap();
    let mut sel = Selector::new(&models, grid, prune, settings(true, 5), 1);
    sel.on_belief(&belief_msg(&est), Time::default()).unwrap();
    let one = SelectorSettings {
        controller: ControllerParams {
            max_attempts: 1,
            ..sel.settings().controller
        },
        mode: Mode::Nominal,
        ..sel.settings().clone()
    };
    let a = sel.start_with(one, Time::default()).unwrap();
    let c = commands(&a)[0].clone();
    assert_eq!(
        statuses(&a)[0].mode,
        ExecutionStatus::MODE_GOAL,
        "robust: the goal WRT"
    );
    let answer = contact(
        c.command_id,
        &reading(false, 0.0),
        Outcome::Ended { goal: false },
    );
    sel.on_contact(&answer, Time::default()).unwrap();
    est.on_command(&c).unwrap();
    est.on_contact(&answer).unwrap();
    let a = sel.on_belief(&belief_msg(&est), Time::default()).unwrap();
    let end = statuses(&a);
    assert!(end[0].done, "one attempt allowed: {a:?}");
    if !end[0].success {
        assert!(
            end[0].detail.contains("1 attempts made"),
            "{}",
            end[0].detail
        );
    }
    assert_eq!(
        sel.settings().controller.max_attempts,
        5,
        "the node's settings are kept"
    );
    let a = sel.start(Time::default()).unwrap();
    assert_eq!(
        statuses(&a)[0].mode,
        ExecutionStatus::MODE_INFORMATION,
        "robust-ig again: {a:?}"
    );
}

mod goals {
    use super::*;
    use ros2_client::action::GoalEndStatus;
    use wrt_msgs::msg::ExecuteGraspGoal;

    fn node_settings() -> SelectorSettings {
        settings(true, 10)
    }

    fn check(g: ExecuteGraspGoal) -> Result<SelectorSettings, Rejected> {
        goal::episode_settings(&g, &node_settings(), &params_table(), "pitcher")
    }

    #[test]
    fn an_empty_goal_takes_the_node_settings() {
        assert_eq!(check(ExecuteGraspGoal::default()).unwrap(), node_settings());
    }

    #[test]
    fn each_goal_field_overrides_its_parameter() {
        let s = check(ExecuteGraspGoal {
            controller: "goal-directed".into(),
            max_attempts: 3,
            delta: 0.25,
            object: "pitcher".into(),
        })
        .unwrap();
        assert_eq!(s.mode, Mode::GoalDirected);
        assert_eq!(s.controller.max_attempts, 3);
        assert_eq!(s.controller.selection.delta.get(), 0.25);
        assert_eq!(
            s.controller.selection.failure_penalty,
            node_settings().controller.selection.failure_penalty
        );
        assert!(matches!(
            check(ExecuteGraspGoal {
                controller: "lookahead".into(),
                ..Default::default()
            })
            .unwrap()
            .mode,
            Mode::Lookahead(_)
        ));
    }

    #[test]
    fn bad_goals_are_rejected_naming_the_field() {
        let cases = [
            (
                ExecuteGraspGoal {
                    controller: "open-loop".into(),
                    ..Default::default()
                },
                "goal field controller",
                "open-loop",
            ),
            (
                ExecuteGraspGoal {
                    max_attempts: 20_000,
                    ..Default::default()
                },
                "goal field max_attempts",
                "10000",
            ),
            (
                ExecuteGraspGoal {
                    delta: 1.5,
                    ..Default::default()
                },
                "goal field delta",
                "1.5",
            ),
            (
                ExecuteGraspGoal {
                    delta: f64::NAN,
                    ..Default::default()
                },
                "goal field delta",
                "NaN",
            ),
            (
                ExecuteGraspGoal {
                    delta: -0.1,
                    ..Default::default()
                },
                "goal field delta",
                "-0.1",
            ),
            (
                ExecuteGraspGoal {
                    object: "box".into(),
                    ..Default::default()
                },
                "goal field object",
                "\"pitcher\"",
            ),
        ];
        for (g, field, what) in cases {
            let r = check(g.clone()).unwrap_err();
            assert!(r.0.contains(field), "{g:?}: {r}");
            assert!(r.0.contains(what), "{g:?}: {r}");
            assert!(r.0.ends_with("goal rejected"), "{g:?}: {r}");
        }
    }

    #[test]
    fn results_say_how_the_goal_ended_with_the_belief_it_stood_on() {
        let end = |success: bool, ending: &str| ExecutionStatus {
            done: true,
            success,
            ending: ending.into(),
            detail: "why".into(),
            attempt: 4,
            ..Default::default()
        };
        let b = BeliefSummary {
            command_id: 7,
            most_likely_pose: wrt_msgs::geometry_msgs::Pose2D {
                x: 0.5,
                y: -0.1,
                theta: 0.2,
            },
            entropy: 1.25,
            goal_probability: 0.95,
            failed_probability: 0.01,
        };
        let (st, r) = goal::result(&end(true, "success"), Some(&b));
        assert_eq!(st, GoalEndStatus::Succeeded);
        assert!(r.success && r.ending == "success" && r.detail == "why" && r.attempts == 4);
        assert_eq!(
            (
                r.belief_command_id,
                r.most_likely_pose.y,
                r.entropy,
                r.goal_probability,
                r.failed_probability
            ),
            (7, -0.1, 1.25, 0.95, 0.01)
        );
        assert_eq!(
            goal::result(&end(false, CANCELED), None).0,
            GoalEndStatus::Canceled
        );
        for ending in ["gave-up", "knocked", "infeasible", ABORTED] {
            let (st, r) = goal::result(&end(false, ending), None);
            assert_eq!(st, GoalEndStatus::Aborted, "{ending}");
            assert_eq!(r.belief_command_id, 0);
        }
        let fb = goal::feedback(&end(false, ""));
        assert_eq!(fb.status.attempt, 4);
    }
}
