use super::*;
use crate::arm_config::testing;
use crate::estimator::{ArmReader, ContactOutcome, ContactReader, Estimator};
use wrt::model::ArmTrueWorld;
use wrt::policy::TrueWorld;

fn settings(truth: Truth, noise: SensorNoise) -> Settings {
    Settings {
        truth,
        estimate: Pose2::new(0.55, 0.0, 0.0),
        level: Level::paper()[1],
        level_index: 2,
        noise,
        joint_speed: 4.0,
        rate_hz: 50.0,
        frame_id: "wam/base_link".into(),
    }
}

fn arm(truth: Truth) -> SimArm {
    let w = testing::world();
    let noise = w.experiment.noise;
    SimArm::new(w, settings(truth, noise)).unwrap()
}

fn stamp() -> Time {
    Time { sec: 7, nanosec: 9 }
}

/// Plays the motion to its end: the samples and the answer.
fn play(a: &mut SimArm) -> (Vec<Sample>, Option<ContactObservation>) {
    let mut samples = Vec::new();
    loop {
        let step = a.next_step().expect("a motion is playing");
        samples.push(step.sample);
        if step.last {
            assert!(!a.moving());
            return (samples, step.answer);
        }
        assert!(
            step.answer.is_none(),
            "the answer comes with the last sample"
        );
    }
}

fn command(a: &SimArm, wrt: &str, e: Pose2, id: u64) -> TrajectoryCommand {
    let w = a.library().get(wrt).unwrap();
    trajectory_command(a.simulator(), w, &e, a.table_height(), id).unwrap()
}

const NOMINAL: Pose2 = Pose2 {
    x: 0.55,
    y: 0.0,
    theta: 0.0,
};

#[test]
fn the_estimators_reading_of_the_message_is_the_true_worlds_observation() {
    let world = testing::world();
    let models = testing::models(&world);
    let spec = world.tables.observation;
    let reader = ArmReader::new(testing::models(&world), spec);
    let level = Level::paper()[1];
    let mut outcomes = std::collections::BTreeSet::new();
    for trial in 0..4 {
        let truth = wrt::experiment::sample_true_pose(&NOMINAL, &level, 11, 2, trial).unwrap();
        let noise = SensorNoise {
            seed: 100 + trial as u64,
            ..world.experiment.noise
        };
        let mut library_world =
            ArmTrueWorld::new(&models, &world.scene, truth, spec, noise).unwrap();
        let mut sim = SimArm::new(world.clone(), settings(Truth::Given(truth), noise)).unwrap();
        for (i, w) in models.wrts().iter().enumerate() {
            let expected = library_world.execute(i, &NOMINAL).unwrap();
            let cmd = command(&sim, &w.name, NOMINAL, i as u64);
            assert_eq!(sim.on_command(&cmd, stamp()).unwrap(), None);
            let (samples, answer) = play(&mut sim);
            let msg = answer.expect("a command is answered");
            let observed = reader.observation(i, &NOMINAL, &msg).unwrap();
            assert_eq!(
                observed, expected.observation,
                "trial {trial}, {}: true pose {truth:?}",
                w.name
            );
            outcomes.insert(msg.outcome);
            // The played-back motion ends where the message says the arm stopped.
            let last = samples.last().unwrap();
            assert_eq!(last.arm.as_slice(), msg.joint_positions.as_slice());
            assert_eq!(hand_angles(&last.hand), msg.finger_angles);
            assert_eq!(msg.header.frame_id, "wam/base_link");
            assert_eq!(msg.command_id, i as u64);
        }
    }
    // The poses drawn exercise more than one kind of answer.
    assert!(outcomes.len() > 1, "{outcomes:?}");
}

#[test]
fn the_estimator_updates_on_what_sim_arm_publishes() {
    let world = testing::world();
    let reader = ArmReader::new(testing::models(&world), world.tables.observation);
    let mut est = Estimator::new(reader, world.grid.clone(), world.experiment.prune_below, 10);
    let mut sim = arm(Truth::Given(Pose2::new(0.56, 0.01, 0.03)));
    est.on_initial_estimate(&sim.initial_estimate(stamp()))
        .unwrap();
    let prior = est.belief().unwrap().entropy();
    let cmd = command(&sim, "handle_grasp", NOMINAL, 5);
    est.on_command(&cmd).unwrap();
    sim.on_command(&cmd, stamp()).unwrap();
    let (_, answer) = play(&mut sim);
    match est.on_contact(&answer.unwrap()).unwrap() {
        ContactOutcome::Updated(r) => assert!(r.support > 0),
        other => panic!("{other:?}"),
    }
    assert!(est.belief().unwrap().entropy() < prior);
}

#[test]
fn the_arm_reader_names_what_it_cannot_read() {
    let world = testing::world();
    let reader = ArmReader::new(testing::models(&world), world.tables.observation);
    let mut sim = arm(Truth::Given(NOMINAL));
    let cmd = command(&sim, "handle_grasp", NOMINAL, 1);
    sim.on_command(&cmd, stamp()).unwrap();
    let good = play(&mut sim).1.unwrap();
    let wrt = reader.wrt_index("handle_grasp").unwrap();
    assert!(reader.wrt_index("nope").is_none());
    let read = |m: &ContactObservation| reader.observation(wrt, &NOMINAL, m);
    let base = read(&good).unwrap();

    let mut m = good.clone();
    m.joint_names[2] = "wam/elbow".into();
    assert!(
        read(&m)
            .unwrap_err()
            .contains("\"wam/elbow\", which is not a WAM joint")
    );
    m = good.clone();
    m.joint_names[2] = m.joint_names[1].clone();
    assert!(read(&m).unwrap_err().contains("twice"));
    m = good.clone();
    m.joint_names.pop();
    m.joint_positions.pop();
    assert!(read(&m).unwrap_err().contains("no \"wam/palm_yaw_joint\""));
    m = good.clone();
    m.sensor_names[0] = "elbow_pad".into();
    assert!(
        read(&m)
            .unwrap_err()
            .contains("\"elbow_pad\", which is not a hand sensor")
    );
    m = good.clone();
    m.finger_angles.truncate(2);
    assert!(read(&m).unwrap_err().contains("finger_angles has 2 values"));

    // Joint order does not matter; an unlisted sensor did not touch.
    m = good.clone();
    m.joint_names.reverse();
    m.joint_positions.reverse();
    assert_eq!(read(&m).unwrap(), base);
    m = good.clone();
    let touched: Vec<usize> = (0..m.touched.len()).filter(|&i| m.touched[i]).collect();
    m.sensor_names.retain(|_| false);
    m.touched.clear();
    m.forces.clear();
    assert_eq!(read(&m).unwrap().touched(), 0);
    assert_eq!(
        base.touched().count_ones() as usize,
        touched.len(),
        "one bit per touched sensor"
    );
    // No finger angles: the WRT's preshape.
    m = good.clone();
    m.finger_angles.clear();
    let preshape = &reader.models().wrts()[wrt].preshape.proximal;
    let values = read(&m).unwrap();
    let q = world.tables.observation.angle_quantum;
    for (f, p) in preshape.iter().enumerate() {
        assert_eq!(values.values()[3 + f], (p / q).round() * q);
    }
}

#[test]
fn bad_commands_are_refused_and_change_nothing() {
    let mut a = arm(Truth::Given(NOMINAL));
    let good = command(&a, "handle_grasp", NOMINAL, 3);
    let before = (a.at(), a.knocked(), a.moving(), a.true_pose());
    let refuse = |a: &mut SimArm, m: &TrajectoryCommand, needle: &str| {
        let r = a.on_command(m, stamp()).unwrap_err();
        assert!(r.0.contains(needle) && r.0.contains("ignored"), "{r}");
    };
    let mut m = good.clone();
    m.trajectory.points[1].positions[3] = f64::NAN;
    refuse(
        &mut a,
        &m,
        "trajectory.points[1].positions[3] (wam/elbow_pitch_joint) is NaN",
    );
    m = good.clone();
    m.trajectory.points[0].positions.pop();
    refuse(
        &mut a,
        &m,
        "7 trajectory.joint_names but 6 trajectory.points[0].positions",
    );
    m = good.clone();
    m.trajectory.joint_names[0] = "wam/j1".into();
    refuse(&mut a, &m, "\"wam/j1\" is not a WAM joint");
    m = good.clone();
    m.trajectory.joint_names.pop();
    for p in &mut m.trajectory.points {
        p.positions.pop();
    }
    refuse(&mut a, &m, "has no \"wam/palm_yaw_joint\"");
    m = good.clone();
    m.trajectory.joint_names[1] = m.trajectory.joint_names[0].clone();
    refuse(
        &mut a,
        &m,
        "trajectory.joint_names has duplicate \"wam/base_yaw_joint\"",
    );
    m = good.clone();
    m.trajectory.points.clear();
    refuse(&mut a, &m, "trajectory.points is empty");
    m = good.clone();
    m.trajectory.points[0].positions[0] = 3.0;
    refuse(&mut a, &m, "wam/base_yaw_joint = 3 is outside its limits");
    m = good.clone();
    m.trajectory.joint_names.push(SPREAD_JOINT.into());
    for p in &mut m.trajectory.points {
        p.positions.push(0.0);
    }
    refuse(&mut a, &m, "1 of the 4 hand preshape joints");
    m = good.clone();
    m.wrt_name = "nope".into();
    refuse(&mut a, &m, "no WRT \"nope\"");
    assert_eq!(before, (a.at(), a.knocked(), a.moving(), a.true_pose()));
    assert!(a.next_step().is_none(), "nothing plays");

    // A command while moving.
    a.on_command(&good, stamp()).unwrap();
    assert!(a.moving());
    refuse(&mut a, &good, "still moving");
    assert!(!a.go_home().0);
    assert!(a.reset(None).unwrap_err().0.contains("moving"));
    let (_, answer) = play(&mut a);
    assert_eq!(
        answer.unwrap().command_id,
        3,
        "the first command is answered"
    );
    assert!(!a.moving());
}

#[test]
fn the_hand_preshape_can_come_with_the_command() {
    let mut a = arm(Truth::Given(NOMINAL));
    let mut with_hand = command(&a, "handle_grasp", NOMINAL, 1);
    let preshape = a.library().get("handle_grasp").unwrap().preshape;
    with_hand.wrt_name = "not in the library".into();
    with_hand
        .trajectory
        .joint_names
        .extend(HAND_COMMAND_JOINTS.map(String::from));
    for p in &mut with_hand.trajectory.points {
        p.positions.extend(hand_angles(&preshape));
    }
    a.on_command(&with_hand, stamp()).unwrap();
    let hand_run = play(&mut a).1.unwrap();
    let mut b = arm(Truth::Given(NOMINAL));
    b.on_command(&command(&b, "handle_grasp", NOMINAL, 1), stamp())
        .unwrap();
    let library_run = play(&mut b).1.unwrap();
    assert_eq!(hand_run, library_run);
}

#[test]
fn go_home_plays_the_way_back_and_commands_start_from_home() {
    let mut a = arm(Truth::Given(NOMINAL));
    assert_eq!(a.go_home(), (true, "already at home".into()));
    let cmd = command(&a, "handle_grasp", NOMINAL, 1);
    a.on_command(&cmd, stamp()).unwrap();
    let (out, first) = play(&mut a);
    assert_eq!(out[0].arm, home());
    assert_ne!(a.at().arm, home());
    // Samples never jump further than the joint speed allows in one period.
    let step = a.settings().joint_speed / a.settings().rate_hz;
    for w in out.windows(2) {
        assert!((w[1].arm - w[0].arm).amax() <= step + 1e-12);
    }
    assert_eq!(a.go_home(), (true, "going home".into()));
    assert_eq!(
        a.go_home(),
        (true, "going home".into()),
        "a retry on the way home"
    );
    let (back, answer) = play(&mut a);
    assert!(answer.is_none());
    assert_eq!(back.last().unwrap().arm, home());
    assert_eq!(a.at().arm, home());
    // A second command from away first returns home; the simulated run is the same.
    let mut b = arm(Truth::Given(NOMINAL));
    b.on_command(&cmd, stamp()).unwrap();
    play(&mut b);
    b.on_command(&cmd, stamp()).unwrap();
    let (samples, again) = play(&mut b);
    assert!(samples.iter().any(|s| s.arm == home()));
    let (mut f, mut g) = (first.unwrap(), again.unwrap());
    // only the noise differs (the stream goes on)
    f.joint_positions.clear();
    g.joint_positions.clear();
    f.finger_angles.clear();
    g.finger_angles.clear();
    assert_eq!(f.outcome, g.outcome);
    assert_eq!(f.touched, g.touched);
}

#[test]
fn a_knocked_object_fails_every_later_command_until_reset() {
    // Straight down onto the object's middle, fingers curled over the palm: their backs lead,
    // and the backs have no sensor.
    let mut a = arm(Truth::Given(NOMINAL));
    let robot = a.simulator().robot().clone();
    let down = nalgebra::Isometry3::rotation(nalgebra::Vector3::x() * std::f64::consts::PI);
    let above = NOMINAL.to_isometry(a.table_height())
        * nalgebra::Isometry3::translation(0.0, 0.0, 0.35)
        * down;
    let into = NOMINAL.to_isometry(a.table_height())
        * nalgebra::Isometry3::translation(0.0, 0.0, 0.05)
        * down;
    let path = robot
        .ik_path(&[above, into], &home(), std::f64::consts::PI)
        .unwrap();
    let mut cmd = command(&a, "handle_grasp", NOMINAL, 1);
    let curled = HandConfig {
        spread: 0.0,
        proximal: [2.3; 3],
    };
    cmd.trajectory
        .joint_names
        .extend(HAND_COMMAND_JOINTS.map(String::from));
    cmd.trajectory.points = path
        .iter()
        .map(|q| wrt_msgs::trajectory_msgs::JointTrajectoryPoint {
            positions: q.iter().copied().chain(hand_angles(&curled)).collect(),
            ..Default::default()
        })
        .collect();
    cmd.close_hand = false;
    a.on_command(&cmd, stamp()).unwrap();
    let answer = play(&mut a).1.unwrap();
    assert_eq!(answer.outcome, ContactObservation::OUTCOME_FAILED);
    assert_eq!(a.knocked(), Some(1));

    let good = command(&a, "handle_grasp", NOMINAL, 2);
    let warning = a.on_command(&good, stamp()).unwrap().unwrap();
    assert!(warning.contains("knocked by command 1"), "{warning}");
    let (samples, answer) = play(&mut a);
    assert_eq!(
        samples.last().unwrap().arm,
        home(),
        "only the way back home"
    );
    let answer = answer.unwrap();
    assert_eq!(
        (answer.command_id, answer.outcome),
        (2, ContactObservation::OUTCOME_FAILED)
    );

    let said = a.reset(None).unwrap();
    assert!(
        said.contains("trial 1") && said.contains("given pose"),
        "{said}"
    );
    assert_eq!(a.knocked(), None);
    assert_eq!(a.on_command(&good, stamp()).unwrap(), None);
    assert_ne!(
        play(&mut a).1.unwrap().outcome,
        ContactObservation::OUTCOME_FAILED
    );
}

#[test]
fn reset_draws_the_next_trial_or_takes_the_given_pose() {
    let mut a = arm(Truth::Sampled { seed: 3 });
    let level = Level::paper()[1];
    let draw = |trial| wrt::experiment::sample_true_pose(&NOMINAL, &level, 3, 1, trial).unwrap();
    assert_eq!(a.true_pose(), draw(0));
    assert!(a.reset(None).unwrap().contains("seed 3"));
    assert_eq!(a.true_pose(), draw(1));
    let given = Pose2::new(0.57, 0.02, 0.1);
    a.reset(Some(Truth::Given(given))).unwrap();
    assert_eq!(a.true_pose(), given);
    // Off the table: refused, nothing changed.
    let r = a
        .reset(Some(Truth::Given(Pose2::new(3.0, 0.0, 0.0))))
        .unwrap_err();
    assert!(r.0.contains("true pose"), "{r}");
    assert_eq!(a.true_pose(), given);
    assert_eq!(a.settings().truth, Truth::Given(given));
    let r = a
        .reset(Some(Truth::Given(Pose2::new(f64::NAN, 0.0, 0.0))))
        .unwrap_err();
    assert!(r.0.contains("not finite"), "{r}");
}

#[test]
fn bad_settings_are_named() {
    let w = testing::world();
    let mut s = settings(Truth::Given(NOMINAL), w.experiment.noise);
    s.joint_speed = 0.0;
    let e = SimArm::new(w.clone(), s).unwrap_err();
    assert!(e.0.contains("joint_speed"), "{e}");
    let mut s = settings(Truth::Given(NOMINAL), w.experiment.noise);
    s.rate_hz = f64::NAN;
    assert!(SimArm::new(w.clone(), s).unwrap_err().0.contains("rate"));
    let s = settings(Truth::Given(Pose2::new(5.0, 0.0, 0.0)), w.experiment.noise);
    assert!(SimArm::new(w, s).unwrap_err().0.contains("true pose"));
}

#[test]
fn the_vision_stand_in_and_the_state_messages() {
    let a = arm(Truth::Given(NOMINAL));
    let m = a.initial_estimate(stamp());
    let l = Level::paper()[1];
    assert_eq!(m.pose.pose.position.x, 0.55);
    assert_eq!(m.pose.covariance[0], l.std_xy * l.std_xy);
    assert_eq!(m.pose.covariance[7], l.std_xy * l.std_xy);
    assert_eq!(m.pose.covariance[35], l.std_theta * l.std_theta);
    let prior = crate::estimator::prior_from_estimate(&m).unwrap();
    assert!((prior.std[2] - l.std_theta).abs() < 1e-15);

    let s = a.state_messages(&a.at(), stamp());
    assert_eq!(s.wam.name, wrt::robot::ARM_JOINT_NAMES.map(String::from));
    assert_eq!(s.wam.position, wrt::robot::HOME.to_vec());
    assert_eq!(s.bhand.name.len(), 8, "{:?}", s.bhand.name);
    assert_eq!(s.bhand.name.len(), s.bhand.position.len());
    assert!(s.bhand.name.iter().any(|n| n == SPREAD_JOINT));
    let tool = a.simulator().robot().tool_pose(&home());
    assert_eq!(s.pose.pose.position.z, tool.translation.z);
    assert_eq!(s.pose.header.frame_id, "wam/base_link");
}

#[test]
fn the_parameters_give_the_settings() {
    use crate::ros::args::parse;
    let table = node::params_table();
    let w = testing::world();
    let setup = |extra: &[&str]| {
        let mut args = vec!["--ros-args".to_string()];
        for a in extra {
            args.push("-p".into());
            args.push(a.to_string());
        }
        crate::ros::NodeSetup::new("sim_arm", table.clone(), &parse(args).unwrap())
    };
    let p = setup(&[]).unwrap().params;
    let s = node::settings(&p, &w).unwrap();
    assert_eq!(s.truth, Truth::Sampled { seed: 0 });
    assert_eq!(s.estimate, w.nominal());
    assert_eq!((s.level_index, s.level), (1, Level::paper()[0]));
    let p = setup(&[
        "sample_seed:=-1",
        "true_x:=0.56",
        "true_y:=0.01",
        "true_theta:=0.1",
        "level:=3",
        "estimate_from_scene:=false",
        "estimate_x:=0.5",
    ])
    .unwrap()
    .params;
    let s = node::settings(&p, &w).unwrap();
    assert_eq!(s.truth, Truth::Given(Pose2::new(0.56, 0.01, 0.1)));
    assert_eq!(s.estimate, Pose2::new(0.5, 0.0, 0.0));
    assert_eq!(s.level, Level::paper()[2]);
    let e = setup(&["true_x:=560.0"]).unwrap_err();
    assert!(e.to_string().contains("\"true_x\""), "{e}");
    assert!(setup(&["sample_seed:=-2"]).is_err());
    assert!(setup(&["level:=5"]).is_err());
    assert!(setup(&["joint_speed:=0.0"]).is_err());
}

#[test]
fn the_shipped_params_file_is_valid_for_the_table() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../config/sim_arm.yaml");
    let values =
        crate::ros::params::read_params_file(std::path::Path::new(path), "/sim_arm").unwrap();
    let table = node::params_table();
    // The given poses default to the nominal pose of config/scene.toml, the one place it is
    // stated; the file names every other parameter.
    let mut absent: Vec<&str> = table
        .specs()
        .iter()
        .map(|s| s.name)
        .filter(|n| !values.iter().any(|(v, _)| v == n))
        .collect();
    absent.sort_unstable();
    assert_eq!(
        absent,
        [
            "estimate_theta",
            "estimate_x",
            "estimate_y",
            "true_theta",
            "true_x",
            "true_y"
        ]
    );
    let p = table.resolve(values).unwrap();
    assert_eq!(node::truth(&p).unwrap(), Truth::Sampled { seed: 0 });
}

/// Oversized input is refused before anything is simulated, and a command while a motion plays
/// leaves that motion exactly as it would have been.
#[test]
fn bad_input_on_the_wire_changes_no_motion() {
    let mut a = arm(Truth::Given(NOMINAL));
    let good = command(&a, "handle_grasp", NOMINAL, 3);
    let before = (a.at(), a.knocked(), a.moving(), a.true_pose());
    let mut big_name = good.clone();
    big_name.wrt_name = "w".repeat(1_000_000);
    let mut many_points = good.clone();
    many_points.trajectory.points = vec![good.trajectory.points[0].clone(); 1_000_000];
    let mut many_joints = good.clone();
    many_joints.trajectory.joint_names = (0..1_000_000).map(|i| format!("j{i}")).collect();
    let mut long_joint = good.clone();
    long_joint.trajectory.joint_names[2] = "j".repeat(257);
    let mut frame = good.clone();
    frame.header.frame_id = "f".repeat(257);
    for (m, needle) in [
        (
            &big_name,
            "wrt_name is 1000000 bytes long, more than max_string_length = 256",
        ),
        (
            &many_points,
            "trajectory.points has 1000000 elements, more than max_array_length = 1000",
        ),
        (&many_joints, "trajectory.joint_names has 1000000 elements"),
        (&long_joint, "trajectory.joint_names[2] is 257 bytes long"),
        (&frame, "header.frame_id is 257 bytes long"),
    ] {
        let r = a.on_command(m, stamp()).unwrap_err().0;
        assert!(
            r.starts_with("refused /wrt/trajectory_command (command 3): ") && r.contains(needle),
            "{r}"
        );
    }
    assert_eq!(before, (a.at(), a.knocked(), a.moving(), a.true_pose()));
    assert!(a.next_step().is_none(), "nothing plays");

    // The same motion, once undisturbed and once with commands arriving while it plays.
    let mut quiet = arm(Truth::Given(NOMINAL));
    quiet.on_command(&good, stamp()).unwrap();
    let (want, want_answer) = play(&mut quiet);
    a.on_command(&good, stamp()).unwrap();
    let mut got = Vec::new();
    let answer = loop {
        let step = a.next_step().unwrap();
        got.push(step.sample);
        if step.last {
            break step.answer;
        }
        if got.len() % 7 == 1 {
            let mut other = command(&a, "handle_grasp", NOMINAL, 4 + got.len() as u64);
            other.close_hand = !other.close_hand;
            let r = a.on_command(&other, stamp()).unwrap_err().0;
            assert!(r.contains("still moving") && r.contains("ignored"), "{r}");
        }
    };
    assert_eq!(got, want, "the running motion is unaffected");
    assert_eq!(answer, want_answer);
    assert_eq!(answer.unwrap().command_id, 3);
}

/// The estimator refuses a report whose joints are not the arm's: a joint missing, a hand joint
/// in place of an arm joint, the point robot's joint.
#[test]
fn the_estimator_refuses_a_contact_from_another_arm() {
    let world = testing::world();
    let reader = ArmReader::new(testing::models(&world), world.tables.observation);
    let mut est = Estimator::new(reader, world.grid.clone(), world.experiment.prune_below, 10);
    let mut sim = arm(Truth::Given(NOMINAL));
    est.on_initial_estimate(&sim.initial_estimate(stamp()))
        .unwrap();
    let cmd = command(&sim, "handle_grasp", NOMINAL, 5);
    let mut probe_cmd = cmd.clone();
    probe_cmd.trajectory.joint_names[0] = crate::estimator::PROBE_TRAVEL_JOINT.into();
    let r = est.on_command(&probe_cmd).unwrap_err().0;
    assert!(
        r.contains("trajectory.joint_names has \"probe_travel\", which is not one of wam/"),
        "{r}"
    );
    est.on_command(&cmd).unwrap();
    sim.on_command(&cmd, stamp()).unwrap();
    let (_, answer) = play(&mut sim);
    let answer = answer.unwrap();
    let before = est.belief().cloned();
    let mut missing = answer.clone();
    missing.joint_names.pop();
    missing.joint_positions.pop();
    let mut hand = answer.clone();
    hand.joint_names[6] = SPREAD_JOINT.into();
    let mut probe = answer.clone();
    probe.joint_names[0] = crate::estimator::PROBE_TRAVEL_JOINT.into();
    let mut dup = answer.clone();
    dup.joint_names[6] = dup.joint_names[5].clone();
    for (m, needle) in [
        (
            &missing,
            "the joint set is not the arm of command 5: joint_names has no \"wam/palm_yaw_joint\"",
        ),
        (
            &hand,
            "the joint set is not the arm of command 5: joint_names has \"bhand/finger_1/prox_joint\"",
        ),
        (
            &probe,
            "joint_names has \"probe_travel\", which is not one of wam/base_yaw_joint",
        ),
        (&dup, "joint_names has duplicate \"wam/"),
    ] {
        let r = est.on_contact(m).unwrap_err().0;
        assert!(
            r.starts_with("refused /wrt/contact_observation (command 5): ")
                && r.contains(needle)
                && r.ends_with("belief unchanged"),
            "{r}"
        );
        assert_eq!(est.belief().cloned(), before);
        assert_eq!(est.pending_commands(), 1);
    }
    assert!(matches!(
        est.on_contact(&answer).unwrap(),
        ContactOutcome::Updated(_)
    ));
}

// /robot_description, /tf and /tf_static.

#[test]
fn the_robot_description_is_the_simulated_urdf() {
    let a = arm(Truth::Given(NOMINAL));
    let text = a.robot_description().data;
    let read = wrt::robot::Robot::from_urdf_str(&text).unwrap();
    assert_eq!(read.urdf_digest(), a.simulator().robot().urdf_digest());
}

#[test]
fn the_tf_tool_frame_is_the_published_pose_and_the_true_pose_only_on_request() {
    use nalgebra::{Isometry3, Quaternion as NQuaternion, Translation3, UnitQuaternion};
    use std::collections::HashMap;
    let mut a = arm(Truth::Given(Pose2::new(0.56, 0.01, 0.05)));
    let frames = a.link_frames();
    let statics = frames.fixed_frames(stamp());
    let iso = |t: &wrt_msgs::geometry_msgs::Transform| {
        let q = &t.rotation;
        Isometry3::from_parts(
            Translation3::new(t.translation.x, t.translation.y, t.translation.z),
            UnitQuaternion::from_quaternion(NQuaternion::new(q.w, q.x, q.y, q.z)),
        )
    };
    // At home, then where a command left the arm (and the hand).
    let mut samples = vec![a.at()];
    let c = command(&a, "body_grasp", NOMINAL, 1);
    a.on_command(&c, stamp()).unwrap();
    samples.push(*play(&mut a).0.last().unwrap());
    assert_ne!(samples[0], samples[1]);
    for s in &samples {
        let tf = a.tf_message(&frames, s, stamp(), false);
        assert_eq!(tf.transforms.len(), frames.moving_count());
        let parent: HashMap<&str, (&str, Isometry3<f64>)> = tf
            .transforms
            .iter()
            .chain(&statics.transforms)
            .map(|t| {
                assert_eq!(t.header.stamp, stamp());
                (
                    t.child_frame_id.as_str(),
                    (t.header.frame_id.as_str(), iso(&t.transform)),
                )
            })
            .collect();
        let mut at = wrt::robot::TOOL_LINK;
        let mut tool = Isometry3::identity();
        while let Some((p, t)) = parent.get(at) {
            tool = t * tool;
            at = p;
        }
        assert_eq!(at, a.settings().frame_id);
        let pose = a.state_messages(s, stamp()).pose;
        let want = iso(&wrt_msgs::geometry_msgs::Transform {
            translation: wrt_msgs::geometry_msgs::Vector3 {
                x: pose.pose.position.x,
                y: pose.pose.position.y,
                z: pose.pose.position.z,
            },
            rotation: pose.pose.orientation.clone(),
        });
        let d = tool.inverse() * want;
        assert!(d.translation.vector.norm() < 1e-9 && d.rotation.angle() < 1e-9);
        assert!(
            !tf.transforms
                .iter()
                .any(|t| t.child_frame_id == crate::tf::TRUE_POSE_FRAME)
        );
    }
    let with = a.tf_message(&frames, &samples[0], stamp(), true);
    let t = with.transforms.last().unwrap();
    assert_eq!(t.child_frame_id, crate::tf::TRUE_POSE_FRAME);
    assert_eq!(t.header.frame_id, "wam/base_link");
    let p = a.true_pose();
    assert_eq!(
        (t.transform.translation.x, t.transform.translation.y),
        (p.x, p.y)
    );
    assert!((crate::convert::quaternion_yaw(&t.transform.rotation) - p.theta).abs() < 1e-12);
}
