use super::*;
use wrt::belief::{Belief, GaussianLikelihood, GaussianPrior, Observation};
use wrt::policy::FailuresOf;
use wrt::probe::demo::Scenario;
use wrt::probe::models::ProbeModels;
use wrt_msgs::geometry_msgs::Pose2D;
use wrt_msgs::visualization_msgs::{Marker, MarkerArray};

fn scenario() -> Scenario {
    Backend::demo_scenario()
}

fn estimator() -> (Estimator<ProbeModels>, Scenario) {
    let s = scenario();
    let (models, grid, prune_below) = Backend::probe(&s).unwrap().into_probe();
    (Estimator::new(models, grid, prune_below, 4), s)
}

fn estimate(x: f64, y: f64, yaw: f64, std: [f64; 3]) -> PoseWithCovarianceStamped {
    crate::replay::demo::pose_estimate(wrt::world::Pose2::new(x, y, yaw), std)
}

fn command(id: u64, wrt: &str, e: (f64, f64, f64)) -> TrajectoryCommand {
    TrajectoryCommand {
        command_id: id,
        wrt_name: wrt.into(),
        estimated_pose: Pose2D {
            x: e.0,
            y: e.1,
            theta: e.2,
        },
        guarded: true,
        ..TrajectoryCommand::default()
    }
}

use crate::replay::demo::probe_contact as contact;

/// An estimator with a prior at the demo's estimate and command 1 (push_x_middle at it) pending.
fn primed() -> (Estimator<ProbeModels>, Scenario) {
    let (mut est, s) = estimator();
    est.on_initial_estimate(&estimate(0.6, 0.0, 0.0, [0.03, 0.03, 0.157]))
        .unwrap();
    est.on_command(&command(1, "push_x_middle", (0.6, 0.0, 0.0)))
        .unwrap();
    (est, s)
}

#[test]
fn prior_is_the_library_gaussian() {
    let (mut est, s) = estimator();
    assert!(est.belief().is_none());
    est.on_initial_estimate(&estimate(0.61, -0.01, 0.05, [0.02, 0.03, 0.1]))
        .unwrap();
    let p = GaussianPrior {
        mean: Pose2::new(0.61, -0.01, 0.05),
        std: [0.02, 0.03, 0.1],
    };
    let grid = Arc::new(wrt::belief::Grid::new(&s.grid).unwrap());
    let want = Belief::gaussian(grid, &p, s.prune_below).unwrap();
    let got = est.belief().unwrap();
    assert_eq!(got.cells(), want.cells());
    for (a, b) in got.masses().iter().zip(want.masses()) {
        assert!((a - b).abs() <= 1e-12 * b.max(1e-300), "{a} vs {b}");
    }
}

#[test]
fn contact_updates_like_the_library() {
    let (mut est, s) = primed();
    let before = est.belief().unwrap().clone();
    let out = est.on_contact(&contact(1, true, 0.22)).unwrap();
    let ContactOutcome::Updated(report) = out else {
        panic!("{out:?}")
    };
    let models = est.models().clone();
    let placed = models.placed(1, &Pose2::new(0.6, 0.0, 0.0));
    let o = Observation::new(1, vec![0.22]).unwrap();
    let lik = GaussianLikelihood::new(&placed, &s.sensor, &o).unwrap();
    let mut want = before.clone();
    let want_report = want
        .update(models.transition(), &FailuresOf(&placed), &lik)
        .unwrap();
    assert_eq!(est.belief().unwrap(), &want);
    assert_eq!(report, want_report);
    assert!(est.belief().unwrap().entropy() < before.entropy());
    assert_eq!(
        est.pending_commands(),
        0,
        "an answered command is forgotten"
    );
}

fn assert_rejected(
    est: &mut Estimator<ProbeModels>,
    msg: &ContactObservation,
    needle: &str,
) -> String {
    let before = est.belief().cloned();
    let pending = est.pending_commands();
    let r = est.on_contact(msg).unwrap_err();
    assert!(r.0.contains(needle), "{r}");
    assert!(r.0.contains("belief unchanged"), "{r}");
    assert_eq!(est.belief().cloned(), before);
    assert_eq!(est.pending_commands(), pending);
    r.0
}

#[test]
fn unknown_command_id_is_rejected() {
    let (mut est, _) = primed();
    let r = assert_rejected(&mut est, &contact(99, true, 0.2), "unknown command id 99");
    assert!(r.contains("1 pending"), "{r}");
}

#[test]
fn non_finite_values_are_rejected() {
    let (mut est, _) = primed();
    assert_rejected(
        &mut est,
        &contact(1, true, f64::NAN),
        "joint_positions[0] (probe_travel) is NaN",
    );
    let mut m = contact(1, true, 0.2);
    m.forces[0] = f64::INFINITY;
    assert_rejected(&mut est, &m, "forces[0] (tip) is inf");
    let mut m = contact(1, true, 0.2);
    m.finger_angles = vec![0.0, f64::NAN];
    assert_rejected(&mut est, &m, "finger_angles[1] is NaN");
}

#[test]
fn mismatched_lengths_are_rejected() {
    let (mut est, _) = primed();
    let mut m = contact(1, true, 0.2);
    m.joint_positions.push(0.1);
    assert_rejected(&mut est, &m, "1 joint_names but 2 joint_positions");
    let mut m = contact(1, true, 0.2);
    m.touched.clear();
    assert_rejected(&mut est, &m, "1 sensor_names but 0 touched flags");
    let mut m = contact(1, true, 0.2);
    m.forces.push(1.0);
    assert_rejected(&mut est, &m, "1 sensor_names but 2 forces");
}

#[test]
fn unreadable_or_impossible_readings_are_rejected() {
    let (mut est, _) = primed();
    let mut m = contact(1, true, 0.2);
    m.sensor_names = vec!["palm".into()];
    assert_rejected(
        &mut est,
        &m,
        "sensor_names has \"palm\", which is not one of tip",
    );
    let mut m = contact(1, true, 0.2);
    m.joint_names = vec!["j1".into()];
    assert_rejected(
        &mut est,
        &m,
        "the joint set is not the arm of command 1: joint_names has \"j1\"",
    );
    let mut m = contact(1, true, 0.2);
    m.outcome = 7;
    assert_rejected(&mut est, &m, "outcome 7");
    // a contact 3 m along a 0.4 m probe cannot have happened
    assert_rejected(&mut est, &contact(1, true, 3.0), "impossible observation");
}

#[test]
fn contact_before_a_prior_is_rejected() {
    let (mut est, _) = estimator();
    est.on_command(&command(1, "push_y", (0.6, 0.0, 0.0)))
        .unwrap();
    assert_rejected(&mut est, &contact(1, true, 0.2), "no initial estimate");
}

#[test]
fn infeasible_commands_change_nothing() {
    let (mut est, _) = primed();
    let before = est.belief().cloned();
    let mut m = contact(1, false, 0.0);
    m.outcome = ContactObservation::OUTCOME_INFEASIBLE;
    assert_eq!(est.on_contact(&m).unwrap(), ContactOutcome::NotRun);
    assert_eq!(est.belief().cloned(), before);
}

#[test]
fn bad_commands_are_rejected() {
    let (mut est, _) = estimator();
    let r = est
        .on_command(&command(3, "fly", (0.6, 0.0, 0.0)))
        .unwrap_err();
    assert!(r.0.contains("unknown WRT \"fly\""), "{r}");
    let r = est
        .on_command(&command(3, "push_y", (f64::NAN, 0.0, 0.0)))
        .unwrap_err();
    assert!(r.0.contains("estimated_pose.x is NaN"), "{r}");
    assert_eq!(est.pending_commands(), 0);
    for id in 0..6 {
        est.on_command(&command(id, "push_y", (0.6, 0.0, 0.0)))
            .unwrap();
    }
    assert_eq!(
        est.pending_commands(),
        4,
        "capped, the oldest ids forgotten"
    );
    assert!(est.on_contact(&contact(0, true, 0.3)).is_err());
}

fn assert_estimate_rejected(m: &PoseWithCovarianceStamped, needle: &str) {
    let (mut est, _) = primed();
    let before = est.belief().cloned();
    let r = est.on_initial_estimate(m).unwrap_err();
    assert!(r.0.contains(needle), "{r}");
    assert_eq!(est.belief().cloned(), before, "the old belief stays");
}

#[test]
fn bad_initial_estimates_are_rejected() {
    let good = estimate(0.6, 0.0, 0.0, [0.03, 0.03, 0.1]);
    let mut m = good.clone();
    m.pose.covariance[35] = 0.0;
    assert_estimate_rejected(&m, "not positive definite");
    let mut m = good.clone();
    m.pose.covariance[0] = -1e-4;
    assert_estimate_rejected(&m, "not positive definite");
    let mut m = good.clone();
    // |corr(x, y)| > 1
    m.pose.covariance[1] = 0.002;
    m.pose.covariance[6] = 0.002;
    assert_estimate_rejected(&m, "not positive definite");
    let mut m = good.clone();
    m.pose.covariance[5] = 1e-5;
    assert_estimate_rejected(&m, "not symmetric: [30] = 0 but [5] = 0.00001");
    let mut m = good.clone();
    m.pose.covariance[14] = f64::NAN;
    assert_estimate_rejected(&m, "pose.covariance[14] is NaN");
    let mut m = good.clone();
    m.pose.pose.position.y = f64::INFINITY;
    assert_estimate_rejected(&m, "pose.position");
    let mut m = good.clone();
    m.pose.pose.orientation.w = 0.0;
    assert_estimate_rejected(&m, "pose.orientation");
    assert_estimate_rejected(&estimate(9.0, 0.0, 0.0, [0.001; 3]), "no mass on the grid");
}

#[test]
fn prior_reads_yaw_and_ignores_off_axis_terms() {
    let mut m = estimate(0.6, 0.01, -0.3, [0.02, 0.03, 0.1]);
    // an x-y correlation of 0.5: positive definite, and not part of the independent-axes prior
    m.pose.covariance[1] = 0.5 * 0.02 * 0.03;
    m.pose.covariance[6] = 0.5 * 0.02 * 0.03;
    let p = prior_from_estimate(&m).unwrap();
    assert!((p.mean.theta + 0.3).abs() < 1e-12, "{:?}", p.mean);
    assert!((p.std[1] - 0.03).abs() < 1e-15 && (p.std[2] - 0.1).abs() < 1e-15);
}

fn settings(max_markers: usize) -> OutputSettings {
    OutputSettings {
        frame_id: "table".into(),
        max_markers,
        marker_diameter: 0.02,
        marker_theta_height: 0.1,
    }
}

#[test]
fn outputs_describe_the_belief() {
    let (mut est, _) = primed();
    assert!(
        estimator()
            .0
            .outputs(Default::default(), &settings(5))
            .is_none()
    );
    est.on_contact(&contact(1, true, 0.22)).unwrap();
    let b = est.belief().unwrap().clone();
    let out = est.outputs(Default::default(), &settings(5)).unwrap();
    let m = &out.belief;
    assert_eq!(m.header.frame_id, "table");
    assert_eq!(m.cell_indices, b.cells());
    assert_eq!(m.probabilities, b.masses());
    assert_eq!(m.entropy, b.entropy());
    let ml = b.most_likely().unwrap();
    assert_eq!(m.most_likely_probability, b.prob(ml));
    // The message's flat index and origin/steps give back the core's cell centres.
    let g = &m.grid;
    for &c in b.cells().iter().step_by(97) {
        let c32 = c as usize;
        let (nt, ny) = (g.theta_count as usize, g.y_count as usize);
        let (ix, iy, it) = (c32 / (ny * nt), (c32 / nt) % ny, c32 % nt);
        let centre = b.grid().center(c);
        assert!((g.origin.x + ix as f64 * g.x_step - centre.x).abs() < 1e-12);
        assert!((g.origin.y + iy as f64 * g.y_step - centre.y).abs() < 1e-12);
        assert!((g.origin.theta + it as f64 * g.theta_step - centre.theta).abs() < 1e-12);
    }
    assert!(m.goal_probability > 0.0 && m.goal_probability <= 1.0);
    let mom = b.moments().unwrap();
    let pose = out.pose.unwrap();
    assert_eq!(pose.pose.pose.position.x, mom.mean.x);
    assert_eq!(pose.pose.covariance[0], mom.covariance[(0, 0)]);
    assert_eq!(pose.pose.covariance[5], mom.covariance[(0, 2)]);
    assert_eq!(pose.pose.covariance[35], mom.covariance[(2, 2)]);
    let q = pose.pose.pose.orientation;
    assert!(((2.0 * q.w * q.z).atan2(1.0 - 2.0 * q.z * q.z) - mom.mean.theta).abs() < 1e-12);
    assert_markers_show(&b, &out.markers, 5);
    let all = est
        .outputs(Default::default(), &settings(usize::MAX))
        .unwrap();
    assert_markers_show(&b, &all.markers, usize::MAX);
}

/// `markers` is a DELETEALL, then the `k` most probable cells of `b` (ties to the lower index)
/// in that order, in lists of one sphere size each, largest first, each sphere's diameter its
/// volume ratio's cube root rounded up to a tenth of the most probable cell's.
fn assert_markers_show(b: &Belief, markers: &MarkerArray, k: usize) {
    let mk = &markers.markers;
    assert_eq!(mk[0].action, Marker::DELETEALL);
    let lists = &mk[1..];
    assert!(lists.iter().all(|m| m.r#type == Marker::SPHERE_LIST
        && m.action == Marker::ADD
        && !m.points.is_empty()
        && m.points.len() == m.colors.len()));
    assert!(
        lists
            .windows(2)
            .all(|w| w[0].id > w[1].id && w[0].scale.x > w[1].scale.x)
    );
    let mut by_mass: Vec<usize> = (0..b.cells().len()).collect();
    by_mass.sort_by(|&i, &j| b.masses()[j].total_cmp(&b.masses()[i]).then(i.cmp(&j)));
    by_mass.truncate(k);
    let top = b.masses()[by_mass[0]];
    let spheres: Vec<(&Marker, &wrt_msgs::geometry_msgs::Point)> = lists
        .iter()
        .flat_map(|m| m.points.iter().map(move |p| (m, p)))
        .collect();
    assert_eq!(spheres.len(), by_mass.len());
    assert_eq!(
        lists[0].scale.x, 0.02,
        "the most likely cell has the full diameter"
    );
    for ((list, p), &i) in spheres.iter().zip(&by_mass) {
        let centre = b.grid().center(b.cells()[i]);
        assert_eq!((p.x, p.y, p.z), (centre.x, centre.y, centre.theta * 0.1));
        let step = list.id as f64 / MARKER_SIZE_STEPS as f64;
        assert_eq!(
            list.scale.x,
            0.02 * list.id as f64 / MARKER_SIZE_STEPS as f64
        );
        let d = (b.masses()[i] / top).cbrt();
        assert!(
            d <= step + 1e-12 && (list.id == 1 || d > step - 0.1 - 1e-12),
            "cell {i}: diameter ratio {d} drawn at {step}"
        );
    }
}

#[test]
fn the_parameter_table_is_valid() {
    let t = params_table();
    assert!(t.spec("model").unwrap().read_only);
    assert_eq!(
        t.resolve([]).unwrap().str("frame_id").unwrap(),
        "wam/base_link"
    );
}

#[test]
fn unknown_models_and_scenarios_are_named() {
    let e = Backend::load("hand", std::path::Path::new("x.toml")).unwrap_err();
    assert_eq!(e.kind(), crate::ErrorKind::Parameter);
    assert!(e.to_string().contains("\"hand\""), "{e}");
    let e = Backend::load("arm", std::path::Path::new("x.toml")).unwrap_err();
    assert!(e.to_string().contains("Backend::from_params"), "{e}");
    let p = params_table()
        .resolve(
            [
                ("model", "arm"),
                ("tables", "/nonexistent/tables.toml"),
                (
                    "scene",
                    concat!(env!("CARGO_MANIFEST_DIR"), "/../config/scene.toml"),
                ),
            ]
            .map(|(k, v)| (k.to_string(), ros2_client::ParameterValue::String(v.into()))),
        )
        .unwrap();
    let e = Backend::from_params(&p, &|_| {}).unwrap_err();
    assert_eq!(e.kind(), crate::ErrorKind::Model);
    assert!(e.to_string().contains("/nonexistent/tables.toml"), "{e}");
    let e = Backend::load("probe", std::path::Path::new("/nonexistent/s.toml")).unwrap_err();
    assert_eq!(e.kind(), crate::ErrorKind::Model);
    assert!(e.to_string().contains("/nonexistent/s.toml"), "{e}");
}

#[test]
fn the_shipped_params_file_is_valid_for_the_table() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../config/belief_estimator.yaml"
    );
    let values =
        crate::ros::params::read_params_file(std::path::Path::new(path), "/belief_estimator")
            .unwrap();
    assert_eq!(
        values.len(),
        params_table().specs().len(),
        "every parameter is in the file"
    );
    let p = params_table().resolve(values).unwrap();
    assert_eq!(p.str("model").unwrap(), "probe");
    assert_eq!(p.str("probe_scenario").unwrap(), "config/demo.toml");
    assert_eq!(p.str("object").unwrap(), "pitcher");
    assert_eq!(p.str("tables_cache").unwrap(), "");
}

#[test]
fn a_knock_puts_mass_on_the_failed_state_and_the_message_says_so() {
    let (mut est, _) = primed();
    est.on_command(&command(2, "touch_face_centre", (0.6, 0.0, 0.0)))
        .unwrap();
    let mut m = contact(2, false, 0.12);
    m.outcome = ContactObservation::OUTCOME_FAILED;
    est.on_contact(&m).unwrap();
    let b = est.belief().unwrap();
    assert!(b.failed() > 0.0, "{}", b.failed());
    let out = est.outputs(Default::default(), &settings(5)).unwrap();
    assert_eq!(out.belief.failed_probability, b.failed());
    let total: f64 = out.belief.probabilities.iter().sum::<f64>() + out.belief.failed_probability;
    assert!((total - 1.0).abs() < 1e-12, "{total}");
}

#[test]
fn the_belief_names_the_last_command_it_includes() {
    let (mut est, _) = primed();
    let id = |est: &Estimator<ProbeModels>| {
        est.outputs(Default::default(), &settings(1))
            .unwrap()
            .belief
            .command_id
    };
    assert_eq!(id(&est), 0, "a prior includes no observation");
    est.on_command(&command(7, "push_x_middle", (0.6, 0.0, 0.0)))
        .unwrap();
    est.on_contact(&contact(7, true, 0.22)).unwrap();
    assert_eq!((est.last_command(), id(&est)), (7, 7));
    // an infeasible or refused answer adds nothing: the id stays
    est.on_command(&command(8, "push_x_middle", (0.6, 0.0, 0.0)))
        .unwrap();
    let mut not_run = contact(8, false, 0.0);
    not_run.outcome = ContactObservation::OUTCOME_INFEASIBLE;
    est.on_contact(&not_run).unwrap();
    assert!(est.on_contact(&contact(1, true, f64::NAN)).is_err());
    assert_eq!(id(&est), 7);
    est.on_initial_estimate(&estimate(0.6, 0.0, 0.0, [0.03, 0.03, 0.157]))
        .unwrap();
    assert_eq!(id(&est), 0, "a new prior starts over");
}

/// Every refusal of the estimator leaves the belief, the last command and the pending commands
/// as they were, and the next good message is still used.
#[test]
fn bad_input_on_the_wire_is_refused_naming_the_field() {
    let (mut est, _) = primed();
    let before = (est.belief().cloned(), est.last_command());
    type Spoil = Box<dyn Fn(&mut ContactObservation)>;
    let cases: Vec<(Spoil, &str)> = vec![
        (
            Box::new(|m| {
                m.joint_names.push(PROBE_TRAVEL_JOINT.into());
                m.joint_positions.push(0.2);
            }),
            "refused /wrt/contact_observation (command 1): joint_names has duplicate \"probe_travel\"",
        ),
        (
            Box::new(|m| {
                m.sensor_names.push(PROBE_TIP_SENSOR.into());
                m.touched.push(false);
                m.forces.push(0.0);
            }),
            "sensor_names has duplicate \"tip\"",
        ),
        (
            Box::new(|m| {
                m.joint_names.push("wam/base_yaw_joint".into());
                m.joint_positions.push(0.0);
            }),
            "the joint set is not the arm of command 1: joint_names has \"wam/base_yaw_joint\", which is not one of probe_travel",
        ),
        (
            Box::new(|m| {
                m.joint_names.clear();
                m.joint_positions.clear();
            }),
            "joint_names has no \"probe_travel\"",
        ),
        (
            Box::new(|m| m.forces = vec![0.0; 1_000_000]),
            "forces has 1000000 elements, more than max_array_length = 1000",
        ),
        (
            Box::new(|m| m.sensor_names[0] = "s".repeat(1_000_000)),
            "sensor_names[0] is 1000000 bytes long, more than max_string_length = 256",
        ),
        (
            Box::new(|m| m.header.frame_id = "f".repeat(300)),
            "header.frame_id is 300 bytes long",
        ),
        (Box::new(|m| m.outcome = 4), "outcome 4 is not one of 0..=3"),
        (
            Box::new(|m| m.finger_angles = vec![f64::NEG_INFINITY]),
            "finger_angles[0] is -inf",
        ),
    ];
    for (spoil, needle) in cases {
        let mut m = contact(1, true, 0.2);
        spoil(&mut m);
        assert_rejected(&mut est, &m, needle);
    }

    let mut big = command(2, "push_y", (0.6, 0.0, 0.0));
    big.wrt_name = "w".repeat(1_000_000);
    let mut dup = command(2, "push_y", (0.6, 0.0, 0.0));
    dup.trajectory.joint_names = vec![PROBE_TRAVEL_JOINT.into(); 2];
    let mut other_arm = command(2, "push_y", (0.6, 0.0, 0.0));
    other_arm.trajectory.joint_names = vec!["wam/base_yaw_joint".into()];
    let mut many = command(2, "push_y", (0.6, 0.0, 0.0));
    many.trajectory.joint_names = vec![PROBE_TRAVEL_JOINT.into()];
    many.trajectory.points = vec![Default::default(); 1_000_000];
    for (m, needle) in [
        (&big, "wrt_name is 1000000 bytes long"),
        (
            &dup,
            "trajectory.joint_names has duplicate \"probe_travel\"",
        ),
        (
            &other_arm,
            "trajectory.joint_names has \"wam/base_yaw_joint\", which is not one of probe_travel",
        ),
        (&many, "trajectory.points has 1000000 elements"),
    ] {
        let r = est.on_command(m).unwrap_err().0;
        assert!(
            r.starts_with("refused /wrt/trajectory_command (command 2): ") && r.contains(needle),
            "{r}"
        );
        assert_eq!(est.pending_commands(), 1, "{r}");
    }
    let mut estimate_msg = estimate(0.6, 0.0, 0.0, [0.03, 0.03, 0.157]);
    estimate_msg.header.frame_id = "f".repeat(1000);
    let r = est.on_initial_estimate(&estimate_msg).unwrap_err().0;
    assert!(
        r.starts_with("refused /wrt/initial_estimate: header.frame_id is 1000 bytes long"),
        "{r}"
    );
    assert_eq!((est.belief().cloned(), est.last_command()), before);

    // Still working: the good answer to command 1 updates the belief.
    assert!(matches!(
        est.on_contact(&contact(1, true, 0.2)).unwrap(),
        ContactOutcome::Updated(_)
    ));
    assert_eq!(est.last_command(), 1);
}

#[test]
fn the_limits_are_parameters() {
    let p = params_table()
        .resolve([
            (
                "max_array_length".to_owned(),
                ros2_client::ParameterValue::Integer(16),
            ),
            (
                "max_string_length".to_owned(),
                ros2_client::ParameterValue::Integer(16),
            ),
        ])
        .unwrap();
    let limits = crate::ros::params::input_limits(&p).unwrap();
    assert_eq!(
        (limits.max_array_length, limits.max_string_length),
        (16, 16)
    );
    let (est, _) = estimator();
    let mut est = est.with_limits(limits);
    let mut m = command(1, "push_y", (0.6, 0.0, 0.0));
    m.wrt_name = "p".repeat(17);
    let r = est.on_command(&m).unwrap_err().0;
    assert!(
        r.contains("wrt_name is 17 bytes long, more than max_string_length = 16"),
        "{r}"
    );
    let defaults = crate::ros::params::input_limits(&params_table().resolve([]).unwrap()).unwrap();
    assert_eq!(defaults, crate::wire::Limits::default());
    let bad = params_table().resolve([(
        "max_array_length".to_owned(),
        ros2_client::ParameterValue::Integer(0),
    )]);
    assert!(bad.unwrap_err().to_string().contains("max_array_length"));
}
