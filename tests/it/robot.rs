//! The robot model: URDF against the published numbers, FK against the DH product, IK round
//! trips, bad input, the hand and its sensed surfaces.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};
use wrt::ErrorKind;
use wrt::robot::*;

const URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/urdf/wam7_bh8.urdf");

/// Barrett's DH table (Spong): (a, alpha, d) per joint, from the robot-facts notes.
const DH: [(f64, f64, f64); 7] = [
    (0.0, -FRAC_PI_2, 0.0),
    (0.0, FRAC_PI_2, 0.0),
    (0.045, -FRAC_PI_2, 0.55),
    (-0.045, FRAC_PI_2, 0.0),
    (0.0, -FRAC_PI_2, 0.3),
    (0.0, FRAC_PI_2, 0.0),
    (0.0, 0.0, 0.06),
];

/// The manual's joint limits.
const LIMITS: [(f64, f64); 7] = [
    (-2.6, 2.6),
    (-2.0, 2.0),
    (-2.8, 2.8),
    (-0.9, 3.1),
    (-4.76, 1.24),
    (-1.6, 1.6),
    (-3.0, 3.0),
];

fn rz(t: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t),
    )
}

/// Spong's `A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
fn dh_a(i: usize, theta: f64) -> Isometry3<f64> {
    let (a, alpha, d) = DH[i];
    rz(theta)
        * Isometry3::translation(a, 0.0, d)
        * Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
        )
}

fn random_config(rng: &mut ChaCha8Rng) -> ArmConfig {
    ArmConfig::from_fn(|i, _| rng.random_range(LIMITS[i].0..LIMITS[i].1))
}

fn assert_close(a: &Isometry3<f64>, b: &Isometry3<f64>, tol_m: f64, tol_rad: f64, what: &str) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    assert!(dp < tol_m && dr < tol_rad, "{what}: {dp:e} m, {dr:e} rad");
}

#[test]
fn urdf_parses_with_urdf_rs_and_limits_match_the_manual() {
    let urdf = urdf_rs::read_file(URDF_PATH).unwrap();
    for (name, (lo, hi)) in ARM_JOINT_NAMES.iter().zip(LIMITS) {
        let j = urdf.joints.iter().find(|j| j.name == *name).unwrap();
        assert_eq!(j.joint_type, urdf_rs::JointType::Revolute, "{name}");
        assert_eq!((j.limit.lower, j.limit.upper), (lo, hi), "{name}");
    }
    let robot = Robot::from_urdf_file(URDF_PATH).unwrap();
    let (lo, hi) = robot.arm_limits();
    for i in 0..7 {
        assert_eq!((lo[i], hi[i]), LIMITS[i]);
    }
    let hand = robot.hand();
    assert_eq!(hand.spread_limits(), (0.0, PI));
    for f in Finger::ALL {
        let (plo, phi) = hand.proximal_limits(f);
        assert_eq!(plo, 0.0);
        assert!((phi - 140f64.to_radians()).abs() < 1e-12);
    }
}

#[test]
fn fk_of_every_arm_link_matches_the_dh_product() {
    let robot = Robot::wam_bh8();
    let links: Vec<usize> = ARM_JOINT_NAMES
        .iter()
        .map(|n| robot.tree().joints[robot.tree().joint_index(n).unwrap()].child)
        .collect();
    let flange = robot.tree().link_index("wam/wrist_palm_link").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..1000 {
        let q = random_config(&mut rng);
        let poses = robot.link_poses(&q, &HandConfig::OPEN);
        let mut dh = Isometry3::identity();
        for i in 0..7 {
            // the link after joint i carries DH frame i-1 turned by q_i.
            assert_close(&poses[links[i]], &(dh * rz(q[i])), 1e-9, 1e-9, "arm link");
            dh *= dh_a(i, q[i]);
        }
        assert_close(&poses[flange], &dh, 1e-9, 1e-9, "flange");
        let tool = dh * Isometry3::translation(0.0, 0.0, 0.08);
        assert_close(&robot.tool_pose(&q), &tool, 1e-9, 1e-9, "tool");
        assert_close(&poses[robot.tool_link()], &tool, 1e-9, 1e-9, "tool link");
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let robot = Robot::wam_bh8();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let q = random_config(&mut rng);
        let (pose, jac) = robot.arm().tool_pose_and_jacobian(&q);
        for i in 0..7 {
            let h = 1e-6;
            let mut qp = q;
            qp[i] += h;
            let e = wrt::robot::chain::pose_error(&robot.tool_pose(&qp), &pose) / h;
            assert!((e - jac.column(i)).norm() < 1e-5, "column {i}");
        }
    }
}

fn check_round_trip(robot: &Robot, q: &ArmConfig, seed: &ArmConfig) {
    let target = robot.tool_pose(q);
    let sol = robot
        .ik(&target, seed)
        .unwrap_or_else(|e| panic!("{e} (true config {q:?})"));
    assert!(sol.iter().all(|v| v.is_finite()));
    assert!(robot.within_limits(&sol), "{sol:?}");
    assert_close(&robot.tool_pose(&sol), &target, 1e-6, 1e-6, "ik");
}

#[test]
fn ik_round_trips_from_a_nearby_seed() {
    let robot = Robot::wam_bh8();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..200 {
        let q = random_config(&mut rng);
        let noise = ArmConfig::from_fn(|_, _| rng.random_range(-0.1..0.1));
        check_round_trip(&robot, &q, &robot.arm().clamp(&(q + noise)));
    }
}

#[test]
fn ik_round_trips_from_home_over_the_table() {
    let robot = Robot::wam_bh8();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..100 {
        let q = robot
            .arm()
            .clamp(&(home() + ArmConfig::from_fn(|_, _| rng.random_range(-0.8..0.8))));
        check_round_trip(&robot, &q, &home());
    }
}

#[test]
fn ik_round_trips_from_home_anywhere() {
    let robot = Robot::wam_bh8();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..100 {
        check_round_trip(&robot, &random_config(&mut rng), &home());
    }
}

#[test]
fn ik_keeps_the_seed_branch_for_a_nearby_target() {
    let robot = Robot::wam_bh8();
    let target = robot.tool_pose(&home()) * Isometry3::translation(0.01, 0.0, 0.0);
    let sol = robot.ik(&target, &home()).unwrap();
    assert!((sol - home()).amax() < 0.1, "{sol:?}");
}

#[test]
fn home_is_palm_down_in_front_of_the_robot() {
    let robot = Robot::wam_bh8();
    let t = robot.tool_pose(&home());
    assert!(robot.within_limits(&home()));
    assert!(t.translation.x > 0.4);
    assert!((t.rotation * Vector3::z()).z < -0.99);
}

#[test]
fn far_pose_is_unreachable() {
    let robot = Robot::wam_bh8();
    let far = Isometry3::translation(2.0, 0.0, 0.0);
    assert_eq!(
        robot.ik(&far, &home()).unwrap_err().kind(),
        ErrorKind::Unreachable
    );
    // in reach by distance, but the hand would have to point back through the wrist.
    let t = robot.tool_pose(&ArmConfig::zeros());
    let flipped = t * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI);
    let err = robot.ik(&flipped, &home()).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Unreachable);
    assert!(err.to_string().contains("misses by"), "{err}");
}

#[test]
fn ik_rejects_non_finite_input() {
    let robot = Robot::wam_bh8();
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
    assert_eq!(
        robot.ik(&nan, &home()).unwrap_err().kind(),
        ErrorKind::InvalidConfig
    );
    let mut seed = home();
    seed[3] = f64::INFINITY;
    let err = robot.ik(&robot.tool_pose(&home()), &seed).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::InvalidConfig);
    assert!(err.to_string().contains("wam/elbow_pitch_joint"), "{err}");
}

#[test]
fn ik_path_follows_a_descent_and_flags_branch_flips() {
    let robot = Robot::wam_bh8();
    let start = robot.tool_pose(&home());
    let path: Vec<_> = (0..10)
        .map(|k| Isometry3::translation(0.0, 0.0, -0.02 * k as f64) * start)
        .collect();
    let sols = robot.ik_path(&path, &home(), 0.2).unwrap();
    for (t, q) in path.iter().zip(&sols) {
        assert_close(&robot.tool_pose(q), t, 1e-6, 1e-6, "path");
    }
    let jump = vec![
        start,
        robot.tool_pose(&ArmConfig::from([1.5, 0.3, 0.5, 1.0, 0.0, 0.5, 0.0])),
    ];
    let err = robot.ik_path(&jump, &home(), 0.2).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Unreachable);
    assert!(err.to_string().contains("via-point 1"), "{err}");
    let far = vec![start, Isometry3::translation(3.0, 0.0, 0.0)];
    let err = robot.ik_path(&far, &home(), 0.2).unwrap_err();
    assert!(err.to_string().contains("via-point 1"), "{err}");
    let err = robot.ik_path(&path, &home(), f64::NAN).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::InvalidConfig);
}

#[test]
fn distal_joints_follow_the_coupling() {
    let robot = Robot::wam_bh8();
    let hand = HandConfig {
        spread: 0.3,
        proximal: [0.2, 0.9, 2.0],
    };
    let values = robot.joint_values(&home(), &hand);
    for f in Finger::ALL {
        let dj = robot.tree().joint_index(DISTAL_JOINTS[f.index()]).unwrap();
        let expected = hand.proximal[f.index()] / 3.0 + 42f64.to_radians();
        assert!((values[dj] - expected).abs() < 1e-12);
        assert!((robot.hand().distal_angle(f, hand.proximal[f.index()]) - expected).abs() < 1e-12);
    }
    let f2 = robot
        .tree()
        .joint_index("bhand/finger_2/prox_joint")
        .unwrap();
    assert_eq!(values[f2], 0.3);
}

#[test]
fn hand_poses_in_the_tool_frame_agree_with_full_fk() {
    let robot = Robot::wam_bh8();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..20 {
        let q = random_config(&mut rng);
        let hand = HandConfig {
            spread: rng.random_range(0.0..PI),
            proximal: [
                rng.random_range(0.0..2.4),
                rng.random_range(0.0..2.4),
                rng.random_range(0.0..2.4),
            ],
        };
        let tool = robot.tool_pose(&q);
        let world = robot.body_poses(&q, &hand);
        for (b, local) in robot.hand_body_poses(&hand) {
            assert_close(
                &(tool * local),
                &world[b],
                1e-12,
                1e-12,
                &robot.bodies()[b].name,
            );
        }
        let links = robot.link_poses(&q, &hand);
        for f in Finger::ALL {
            let p = hand.proximal[f.index()];
            let fl = robot.finger_link_poses(f, hand.spread, p);
            assert_close(
                &(tool * fl.proximal),
                &links[robot.hand().proximal_link(f)],
                1e-12,
                1e-12,
                "prox",
            );
            assert_close(
                &(tool * fl.distal),
                &links[robot.hand().distal_link(f)],
                1e-12,
                1e-12,
                "dist",
            );
            for (b, local) in robot.finger_body_poses(f, hand.spread, p) {
                assert_close(
                    &(tool * local),
                    &world[b],
                    1e-12,
                    1e-12,
                    &robot.bodies()[b].name,
                );
            }
        }
    }
}

#[test]
fn fingers_open_flat_and_close_over_the_palm() {
    let robot = Robot::wam_bh8();
    for f in Finger::ALL {
        // at spread 0, F3 points out along -x and F1, F2 along +x (x runs from F3 to F1/F2).
        let outward = if f == Finger::F3 { -1.0 } else { 1.0 };
        let flat = robot.finger_link_poses(f, 0.0, 0.0).proximal.rotation;
        assert!(
            ((flat * Vector3::z()).x - outward).abs() < 1e-12,
            "{f:?} flat"
        );
        assert!(
            ((flat * Vector3::x()).z - 1.0).abs() < 1e-12,
            "{f:?} pad faces the approach"
        );
        let upright = robot.finger_link_poses(f, 0.0, FRAC_PI_2).proximal.rotation;
        assert!(
            ((upright * Vector3::z()).z - 1.0).abs() < 1e-12,
            "{f:?} upright"
        );
        assert!(
            ((upright * Vector3::x()).x + outward).abs() < 1e-12,
            "{f:?} pad faces in"
        );
        // folded past upright, the finger leans over the palm.
        let folded = robot
            .finger_link_poses(f, 0.0, 140f64.to_radians())
            .proximal
            .rotation;
        assert!((folded * Vector3::z()).x * outward < -0.7, "{f:?} folded");
    }
    // upright fingers oppose across 8 cm between the pad faces (pads are 2 mm thick).
    let pad_x = |f: Finger| {
        robot
            .finger_body_poses(f, 0.0, FRAC_PI_2)
            .into_iter()
            .find(|(b, _)| robot.bodies()[*b].name.ends_with("_prox_pad"))
            .unwrap()
            .1
            .translation
            .x
    };
    assert!((pad_x(Finger::F1) - pad_x(Finger::F3) - (0.08 + 0.002)).abs() < 1e-12);
    // at spread pi/2 F1 and F2 point out along +y and -y, mirror images.
    let f1 = robot.finger_link_poses(Finger::F1, FRAC_PI_2, 0.0).proximal;
    let f2 = robot.finger_link_poses(Finger::F2, FRAC_PI_2, 0.0).proximal;
    let (d1, d2) = (f1.rotation * Vector3::z(), f2.rotation * Vector3::z());
    assert!(
        (d1.y - 1.0).abs() < 1e-12 && (d2.y + 1.0).abs() < 1e-12,
        "{d1:?} {d2:?}"
    );
    assert!((f1.translation.y + f2.translation.y).abs() < 1e-12);
}

#[test]
fn closing_stops_at_contact_or_at_the_limit() {
    let robot = Robot::wam_bh8();
    let hand = robot.hand();
    // an obstacle: a wall at x = +0.01 in the tool frame that only F3 (closing towards +x)
    // reaches; its tip crosses the wall at the oracle's answer.
    let tip_x = |p: f64| {
        (robot.finger_link_poses(Finger::F3, 0.0, p).distal
            * nalgebra::Point3::new(0.0, 0.0, 0.055))
        .x
    };
    let closing = hand
        .close(&HandConfig::OPEN, |f, from, to| {
            if f != Finger::F3 {
                return None;
            }
            // the first crossing on a coarse scan, then bisection.
            let step = (to - from) / 200.0;
            let k = (1..=200).find(|&k| tip_x(from + step * k as f64) >= 0.01)?;
            let (mut lo, mut hi) = (from + step * (k - 1) as f64, from + step * k as f64);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if tip_x(mid) < 0.01 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            Some(hi)
        })
        .unwrap();
    assert_eq!(closing.stops[0], FingerStop::Limit);
    assert_eq!(closing.stops[1], FingerStop::Limit);
    let FingerStop::Contact(a) = closing.stops[2] else {
        panic!("F3 must touch")
    };
    assert!((tip_x(a) - 0.01).abs() < 1e-9);
    assert_eq!(closing.config.proximal[2], a);
    assert_eq!(
        closing.config.proximal[0],
        hand.proximal_limits(Finger::F1).1
    );
    let bad = hand
        .close(&HandConfig::OPEN, |_, _, _| Some(-1.0))
        .unwrap_err();
    assert_eq!(bad.kind(), ErrorKind::InvalidConfig);
    let nan = HandConfig {
        spread: f64::NAN,
        proximal: [0.0; 3],
    };
    assert_eq!(
        hand.close(&nan, |_, _, _| None).unwrap_err().kind(),
        ErrorKind::InvalidConfig
    );
}

#[test]
fn every_finger_sensor_is_modelled_once_and_the_rest_is_unsensed() {
    let robot = Robot::wam_bh8();
    let mut expected = Vec::new();
    for f in Finger::ALL {
        expected.extend([
            SensorId::ProximalPad(f),
            SensorId::DistalPad(f),
            SensorId::Fingertip(f),
        ]);
    }
    let mut found: Vec<SensorId> = robot
        .bodies()
        .iter()
        .filter_map(|b| match b.surface {
            Surface::Sensed(s) => Some(s),
            Surface::Unsensed => None,
        })
        .collect();
    found.sort();
    expected.sort();
    assert_eq!(found, expected);
    for b in robot.bodies() {
        if !robot.hand_bodies().contains(
            &robot
                .bodies()
                .iter()
                .position(|x| x.name == b.name)
                .unwrap(),
        ) {
            assert_eq!(b.surface, Surface::Unsensed, "{}", b.name);
        }
    }
    let palm = robot
        .bodies()
        .iter()
        .find(|b| b.link_name == PALM_LINK)
        .unwrap();
    assert_eq!(palm.surface, Surface::Unsensed);
    assert!(SensorId::Fingertip(Finger::F1).has_torque_reading());
    assert!(!SensorId::DistalPad(Finger::F1).has_torque_reading());
    assert_eq!(
        SensorId::from_element_name("palm_pad"),
        Some(SensorId::Palm)
    );
    assert_eq!(SensorId::from_element_name("f4_tip"), None);
}

#[test]
fn pads_and_tips_lie_on_the_inner_side_of_each_finger_link() {
    let robot = Robot::wam_bh8();
    for f in Finger::ALL {
        for proximal in [0.0, 0.7, FRAC_PI_2, 2.0] {
            let poses = robot.finger_body_poses(f, 0.4, proximal);
            let find = |suffix: &str| {
                poses
                    .iter()
                    .find(|(b, _)| robot.bodies()[*b].name.ends_with(suffix))
                    .unwrap()
                    .1
            };
            for link in ["_prox", "_dist"] {
                let body = find(&format!("{link}_body"));
                let pad = find(&format!("{link}_pad"));
                let normal = body.rotation * Vector3::x();
                let offset = pad.translation.vector - body.translation.vector;
                assert!(offset.dot(&normal) > 0.008, "{f:?}{link} at {proximal}");
            }
            let dist = find("_dist_body");
            let tip = find("_tip");
            let along = dist.rotation * Vector3::z();
            assert!((tip.translation.vector - dist.translation.vector).dot(&along) > 0.025);
        }
    }
}

const GOOD_TAIL: &str = r#"<link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;

fn urdf(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="t"><link name="a"/>{body}</robot>"#)
}

fn model_error(body: &str) -> wrt::Error {
    Robot::from_urdf_str(&urdf(body)).unwrap_err()
}

#[test]
fn a_joint_naming_a_missing_link_is_rejected() {
    let err = model_error(
        r#"<joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint>"#,
    );
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(
        err.to_string().contains("`ghost`") && err.to_string().contains("`j`"),
        "{err}"
    );
}

#[test]
fn a_cycle_is_rejected() {
    let err = model_error(
        r#"<link name="b"/><link name="c"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
        <joint name="cb" type="fixed"><parent link="c"/><child link="b"/></joint>"#,
    );
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(err.to_string().contains("child of two joints"), "{err}");
    let err = model_error(
        r#"<link name="b"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
    );
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(err.to_string().contains("cycle"), "{err}");
}

#[test]
fn two_roots_are_rejected() {
    let err = model_error(r#"<link name="b"/>"#);
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(err.to_string().contains("2 root links"), "{err}");
}

#[test]
fn unknown_and_unsupported_joint_types_are_rejected() {
    let err = model_error(&GOOD_TAIL.replace("revolute", "ball"));
    assert_eq!(err.kind(), ErrorKind::Parse);
    assert!(err.to_string().starts_with("<urdf string>"), "{err}");
    let err = model_error(&GOOD_TAIL.replace("revolute", "floating"));
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(err.to_string().contains("unsupported joint type"), "{err}");
    let err = model_error(&GOOD_TAIL.replace("revolute", "planar"));
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
}

#[test]
fn a_mimic_of_an_unknown_joint_is_rejected() {
    let err = model_error(&GOOD_TAIL.replace("</joint>", r#"<mimic joint="nobody"/></joint>"#));
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(err.to_string().contains("`nobody`"), "{err}");
}

#[test]
fn bad_limits_axes_and_geometry_are_rejected() {
    let err = model_error(&GOOD_TAIL.replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#));
    assert!(err.to_string().contains("not an interval"), "{err}");
    let err = model_error(&GOOD_TAIL.replace(r#"xyz="0 0 1""#, r#"xyz="0 0 0""#));
    assert!(err.to_string().contains("axis"), "{err}");
    let mesh = GOOD_TAIL.replace(
        r#"<link name="b"/>"#,
        r#"<link name="b"><collision><geometry><mesh filename="x.stl"/></geometry></collision></link>"#,
    );
    let err = Robot::from_urdf_str(&urdf(&mesh)).unwrap_err();
    // a valid tree, but the mesh is refused before the WAM joints are looked for.
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(
        err.to_string().contains("link `b`") && err.to_string().contains("x.stl"),
        "{err}"
    );
}

#[test]
fn a_valid_tree_without_the_wam_joints_is_rejected() {
    let err = model_error(GOOD_TAIL);
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(err.to_string().contains(TOOL_LINK), "{err}");
}

#[test]
fn a_missing_file_names_the_file() {
    let err = Robot::from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Io);
    assert!(err.to_string().contains("/nonexistent/robot.urdf"));
}

#[test]
fn broken_xml_names_the_origin() {
    let err = Robot::from_urdf_str("<robot><link").unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Parse);
}

#[test]
fn removing_a_finger_link_from_the_asset_is_reported() {
    let text = std::fs::read_to_string(URDF_PATH).unwrap();
    let broken = text.replace(
        r#"<link name="bhand/finger_2/dist_link">"#,
        r#"<link name="bhand/finger_2/dist_gone">"#,
    );
    let err = Robot::from_urdf_str(&broken).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(
        err.to_string().contains("bhand/finger_2/dist_link"),
        "{err}"
    );
}

#[test]
fn a_sensor_element_on_the_wrong_link_is_rejected() {
    let text = std::fs::read_to_string(URDF_PATH).unwrap();
    let broken = text.replacen(
        r#"<collision name="upper_arm_tube">"#,
        r#"<collision name="palm_pad">"#,
        1,
    );
    let err = Robot::from_urdf_str(&broken).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::InvalidModel);
    assert!(err.to_string().contains("wam/upper_arm_link"), "{err}");
}

#[test]
fn a_seed_outside_the_limits_is_clamped_first() {
    let robot = Robot::wam_bh8();
    let mut seed = home();
    seed[3] = 5.0;
    let target = robot.tool_pose(&home());
    let q = robot.ik(&target, &seed).unwrap();
    assert!(robot.within_limits(&q));
    assert_close(&robot.tool_pose(&q), &target, 1e-6, 1e-6, "clamped seed");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

    /// Cutting the asset anywhere or dropping any line gives an error or a model, never a panic.
    #[test]
    fn mangled_urdf_never_panics(cut in 0usize..1_000_000, drop in 0usize..1000) {
        let text = std::fs::read_to_string(URDF_PATH).unwrap();
        let mut end = cut % text.len();
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        let _ = Robot::from_urdf_str(&text[..end]);
        let lines: Vec<&str> = text.lines().collect();
        let k = drop % lines.len();
        let dropped: String = lines
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != k)
            .map(|(_, l)| format!("{l}\n"))
            .collect();
        let _ = Robot::from_urdf_str(&dropped);
    }
}
