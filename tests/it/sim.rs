//! The guarded-move simulator on hand-built scenes: stop heights, sensors, failures, closing,
//! trace back, noise, the arm's sampling bound and bad input.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use wrt::ErrorKind;
use wrt::robot::{Finger, FingerStop, HandConfig, Robot, SensorId, home};
use wrt::sim::{Environment, MotionEnd, Phase, SensorNoise, SimConfig, Simulator, Trajectory};
use wrt::world::{BodyKind, WorldBody};

/// Table top height used by these scenes (the world's default scene uses the same).
const TABLE_TOP: f64 = -0.35;
/// The box of the shipped `box` object: 0.06 x 0.20 x 0.12 m.
const BOX: [f64; 3] = [0.06, 0.20, 0.12];

fn table() -> WorldBody {
    WorldBody {
        name: "table".into(),
        kind: BodyKind::Table,
        isometry: Isometry3::translation(0.6, 0.0, TABLE_TOP - 0.02),
        shape: SharedShape::cuboid(0.4, 0.6, 0.02),
    }
}

/// A cuboid resting on the table, centred at (x, y), turned by `theta` about z.
fn resting_box(name: &str, x: f64, y: f64, theta: f64, size: [f64; 3]) -> WorldBody {
    WorldBody {
        name: name.into(),
        kind: BodyKind::Object,
        isometry: Isometry3::new(
            Vector3::new(x, y, TABLE_TOP + size[2] / 2.0),
            Vector3::z() * theta,
        ),
        shape: SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
    }
}

/// Palm facing down (tool z = -world z), tool x = -world x, as at HOME.
fn palm_down(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
    )
}

/// The fingers bent 45 degrees: fingertips lowest, about 0.117 m below the palm.
fn fingers_down() -> HandConfig {
    HandConfig {
        spread: 0.0,
        proximal: [FRAC_PI_4; 3],
    }
}

/// The largest tool-frame z (the furthest along the approach) of the named element.
fn element_depth(robot: &Robot, hand: &HandConfig, element: &str) -> f64 {
    robot
        .hand_body_poses(hand)
        .into_iter()
        .find(|(b, _)| robot.bodies()[*b].name == element)
        .map(|(b, pose)| robot.bodies()[b].shape.compute_aabb(&pose).maxs.z)
        .unwrap()
}

fn sensors(outcome: &MotionEnd) -> Vec<SensorId> {
    match outcome {
        MotionEnd::Contact(r) => r.iter().map(|r| r.sensor).collect(),
        other => panic!("expected a contact, got {other:?}"),
    }
}

#[test]
fn straight_down_onto_the_box_top_stops_at_its_height_on_the_fingertips() {
    let sim = Simulator::wam_bh8();
    // the box turned so its long side runs along the hand's x (finger to finger).
    let env =
        Environment::new(vec![table(), resting_box("box", 0.55, 0.0, FRAC_PI_2, BOX)]).unwrap();
    let hand = fingers_down();
    let t = Trajectory::new(
        vec![palm_down(0.55, 0.0, -0.05), palm_down(0.55, 0.0, -0.2)],
        hand,
        false,
    )
    .unwrap();
    let run = sim.execute(&t, &env).unwrap();
    let got = sensors(&run.outcome);
    for f in Finger::ALL {
        assert!(got.contains(&SensorId::Fingertip(f)), "{got:?}");
    }
    assert_eq!(run.segment, 1);
    let tip = element_depth(sim.robot(), &hand, "f1_tip");
    let box_top = TABLE_TOP + BOX[2];
    let stop_z = run.tool_pose.translation.z;
    assert!(
        (stop_z - tip - box_top).abs() < 1e-3,
        "tool stopped at z = {stop_z}, tips at {}, box top {box_top}",
        stop_z - tip
    );
    // the arm's joints put the tool where the motion stopped.
    let fk = sim.robot().tool_pose(&run.joints);
    assert!((fk.translation.vector - run.tool_pose.translation.vector).norm() < 1e-5);
    // travelled: home to the first via-point, then down to the stop.
    let first = (palm_down(0.55, 0.0, -0.05).translation.vector
        - sim.robot().tool_pose(&home()).translation.vector)
        .norm();
    assert!((run.travelled - first - (-0.05 - stop_z)).abs() < 1e-6);
    if let MotionEnd::Contact(readings) = &run.outcome {
        for r in readings {
            assert_eq!(r.touched, "box");
            // the tips press along the approach axis: normal along tool +z (into the box).
            assert!(r.normal.z > 0.99, "{r:?}");
            assert!((r.point.z - tip).abs() < 1e-6);
            assert_eq!(r.force, sim.config().guard_force);
            // torque = force x lever arm about the distal axis: nonzero, bounded by F * 6 cm.
            let torque = r.torque.unwrap();
            assert!(
                torque.abs() > 0.0 && torque.abs() < r.force * 0.06,
                "{torque}"
            );
        }
    }
}

#[test]
fn the_stop_height_is_exact_at_many_box_heights() {
    let sim = Simulator::wam_bh8();
    let hand = fingers_down();
    let tip = element_depth(sim.robot(), &hand, "f1_tip");
    for h in [0.05, 0.08, 0.12, 0.16] {
        let env = Environment::new(vec![
            table(),
            resting_box("box", 0.55, 0.0, FRAC_PI_2, [BOX[0], BOX[1], h]),
        ])
        .unwrap();
        let t = Trajectory::new(vec![palm_down(0.55, 0.0, -0.25)], hand, false).unwrap();
        let run = sim.execute(&t, &env).unwrap();
        assert!(
            matches!(run.outcome, MotionEnd::Contact(_)),
            "{:?}",
            run.outcome
        );
        let tips = run.tool_pose.translation.z - tip;
        assert!(
            (tips - (TABLE_TOP + h)).abs() < 1e-3,
            "height {h}: tips at {tips}"
        );
    }
}

#[test]
fn a_flat_hand_onto_the_table_is_felt_by_the_fingertips() {
    let sim = Simulator::wam_bh8();
    let env = Environment::new(vec![table()]).unwrap();
    let t = Trajectory::new(vec![palm_down(0.55, 0.0, -0.5)], HandConfig::OPEN, false).unwrap();
    let run = sim.execute(&t, &env).unwrap();
    let got = sensors(&run.outcome);
    assert!(got.iter().all(|s| !matches!(s, SensorId::Palm)));
    // the flat fingers' distal links bend 42 degrees down: their tips are lowest.
    let tip = element_depth(sim.robot(), &HandConfig::OPEN, "f1_tip");
    assert!((run.tool_pose.translation.z - tip - TABLE_TOP).abs() < 1e-3);
    assert!(got.contains(&SensorId::Fingertip(Finger::F1)), "{got:?}");
    if let MotionEnd::Contact(r) = &run.outcome {
        assert!(r.iter().all(|r| r.touched == "table"));
    }
}

#[test]
fn moving_sideways_into_a_box_hits_the_back_of_a_finger_and_fails() {
    let sim = Simulator::wam_bh8();
    // F1/F2's backs face tool +x, which is world -x with the palm down: a box on that side.
    let env = Environment::new(vec![
        table(),
        resting_box("box", 0.38, 0.0, 0.0, [0.06, 0.2, 0.3]),
    ])
    .unwrap();
    let t = Trajectory::new(
        vec![palm_down(0.55, 0.0, -0.12), palm_down(0.40, 0.0, -0.12)],
        fingers_down(),
        false,
    )
    .unwrap();
    let run = sim.execute(&t, &env).unwrap();
    match &run.outcome {
        MotionEnd::Failed {
            element,
            touched,
            phase,
            ..
        } => {
            assert!(
                element == "f1_dist_body" || element == "f2_dist_body",
                "{element}"
            );
            assert_eq!(touched, "box");
            assert_eq!(*phase, Phase::Move);
        }
        other => panic!("expected a failure, got {other:?}"),
    }
    // it stopped where the finger's back met the box's near face (x = 0.41).
    let back = element_depth_x(sim.robot(), &fingers_down(), "f1_dist_body");
    assert!((run.tool_pose.translation.x - back - 0.41).abs() < 1e-3);
}

/// The largest tool-frame x of an element.
fn element_depth_x(robot: &Robot, hand: &HandConfig, element: &str) -> f64 {
    robot
        .hand_body_poses(hand)
        .into_iter()
        .find(|(b, _)| robot.bodies()[*b].name == element)
        .map(|(b, pose)| robot.bodies()[b].shape.compute_aabb(&pose).maxs.x)
        .unwrap()
}

#[test]
fn the_palm_on_a_box_top_fails() {
    let sim = Simulator::wam_bh8();
    // the flat open hand's fingers start 5 cm out from the palm centre: a post narrower than
    // that meets the (unsensed) palm first.
    let post = resting_box("post", 0.55, 0.0, 0.0, [0.06, 0.06, 0.2]);
    let env = Environment::new(vec![table(), post]).unwrap();
    let t = Trajectory::new(vec![palm_down(0.55, 0.0, -0.25)], HandConfig::OPEN, false).unwrap();
    let run = sim.execute(&t, &env).unwrap();
    match &run.outcome {
        MotionEnd::Failed {
            link,
            element,
            touched,
            phase,
        } => {
            assert_eq!(link, "bhand/palm_link");
            assert_eq!(element, "palm_body");
            assert_eq!(touched, "post");
            assert_eq!(*phase, Phase::Move);
        }
        other => panic!("expected a palm failure, got {other:?}"),
    }
    // the palm surface (tool origin) stopped on the post's top.
    assert!((run.tool_pose.translation.z - (TABLE_TOP + 0.2)).abs() < 1e-3);
}

#[test]
fn a_trajectory_that_misses_completes() {
    let sim = Simulator::wam_bh8();
    let env = Environment::new(vec![table(), resting_box("box", 0.55, 0.3, 0.0, BOX)]).unwrap();
    let via = vec![palm_down(0.55, 0.0, -0.05), palm_down(0.5, -0.05, -0.15)];
    let t = Trajectory::new(via.clone(), fingers_down(), false).unwrap();
    let run = sim.execute(&t, &env).unwrap();
    assert_eq!(run.outcome, MotionEnd::Completed);
    assert_eq!(run.segment, 1);
    assert!(run.closing.is_none());
    let fk = sim.robot().tool_pose(&run.joints);
    assert!((fk.translation.vector - via[1].translation.vector).norm() < 1e-5);
    assert_eq!(run.path.len(), 3);
}

#[test]
fn rotating_segments_are_cast_exactly_too() {
    let sim = Simulator::wam_bh8();
    let env =
        Environment::new(vec![table(), resting_box("box", 0.55, 0.0, FRAC_PI_2, BOX)]).unwrap();
    let hand = fingers_down();
    let tip = element_depth(sim.robot(), &hand, "f1_tip");
    // the first segment also turns the hand 90 degrees about the approach axis; the box is
    // then across the fingers, so turn it with the hand: theta = 0.
    let env_turned =
        Environment::new(vec![table(), resting_box("box", 0.55, 0.0, 0.0, BOX)]).unwrap();
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2);
    let start = palm_down(0.55, 0.0, -0.05);
    let turned = Isometry3::from_parts(start.translation, turn * start.rotation);
    let down = Isometry3::from_parts(Translation3::new(0.55, 0.0, -0.2), turned.rotation);
    let t = Trajectory::new(vec![turned, down], hand, false).unwrap();
    let run = sim.execute(&t, &env_turned).unwrap();
    assert!(
        matches!(run.outcome, MotionEnd::Contact(_)),
        "{:?}",
        run.outcome
    );
    let tips = run.tool_pose.translation.z - tip;
    assert!((tips - (TABLE_TOP + BOX[2])).abs() < 1e-3, "{tips}");
    // a motion that turns while descending onto the box also stops at the top
    let env_down = env;
    let descend_turning =
        Isometry3::from_parts(Translation3::new(0.55, 0.0, -0.2), turned.rotation);
    let t = Trajectory::new(
        vec![palm_down(0.55, 0.0, -0.13), descend_turning],
        hand,
        false,
    )
    .unwrap();
    let run = sim.execute(&t, &env_down).unwrap();
    match &run.outcome {
        MotionEnd::Contact(r) => {
            // the lowest reading lies on the box top plane
            let world = r
                .iter()
                .map(|r| (run.tool_pose * r.point).z)
                .fold(f64::INFINITY, f64::min);
            assert!((world - (TABLE_TOP + BOX[2])).abs() < 1e-3, "{world}");
        }
        other => panic!("{other:?}"),
    }
}

/// Where the bar stands, its top, and the palm height above it.
const BAR_X: f64 = 0.55;
const BAR_TOP: f64 = TABLE_TOP + 0.18;
const PALM_OVER_BAR: f64 = 0.01;

/// A stand-in for the pitcher's handle: a vertical bar 0.025 m thick along world x (the
/// hand's finger-to-finger axis with the palm down), 0.07 m wide, 0.18 m tall, which the
/// fingers close around from above.
fn handle_bar() -> WorldBody {
    WorldBody {
        name: "handle".into(),
        kind: BodyKind::Object,
        isometry: Isometry3::translation(BAR_X, 0.0, BAR_TOP - 0.09),
        shape: SharedShape::cuboid(0.0125, 0.035, 0.09),
    }
}

fn over_the_bar() -> Vec<Isometry3<f64>> {
    vec![
        palm_down(BAR_X, 0.0, BAR_TOP + 0.15),
        palm_down(BAR_X, 0.0, BAR_TOP + PALM_OVER_BAR),
    ]
}

#[test]
fn closing_on_a_handle_bar_touches_it_with_every_finger() {
    let sim = Simulator::wam_bh8();
    let env = Environment::new(vec![table(), handle_bar()]).unwrap();
    let t = Trajectory::new(over_the_bar(), fingers_down(), true).unwrap();
    let run = sim.execute(&t, &env).unwrap();
    assert_eq!(run.outcome, MotionEnd::Completed, "{run:?}");
    let closing = run.closing.as_ref().unwrap();
    for f in Finger::ALL {
        let FingerStop::Contact(a) = closing.stops[f.index()] else {
            panic!("{f:?} did not touch: {closing:?}");
        };
        assert!(a > FRAC_PI_4 && a < sim.robot().hand().proximal_limits(f).1);
        assert_eq!(run.hand.proximal[f.index()], a);
        let on_finger: Vec<_> = closing
            .readings
            .iter()
            .filter(|r| match r.sensor {
                SensorId::ProximalPad(g) | SensorId::DistalPad(g) | SensorId::Fingertip(g) => {
                    g == f
                }
                SensorId::Palm => false,
            })
            .collect();
        assert!(!on_finger.is_empty(), "{f:?}: {closing:?}");
        for r in on_finger {
            assert_eq!(r.touched, "handle");
            assert_eq!(r.force, sim.config().closing_force);
            // the contact point is on one of the bar's faces across the hand (tool x =
            // +-0.0125), below the bar top.
            assert!((r.point.x.abs() - 0.0125).abs() < 1e-4, "{r:?}");
            assert!(r.point.z > PALM_OVER_BAR, "{r:?}");
            // F1, F2 sit at tool +x and push towards -x; F3 the other way.
            let expected = if f == Finger::F3 { 1.0 } else { -1.0 };
            assert!(r.normal.x * expected > 0.9, "{r:?}");
        }
    }
}

#[test]
fn closing_on_nothing_reaches_the_limits() {
    let sim = Simulator::wam_bh8();
    let env = Environment::new(vec![table()]).unwrap();
    let t = Trajectory::new(vec![palm_down(0.55, 0.0, -0.05)], fingers_down(), true).unwrap();
    let run = sim.execute(&t, &env).unwrap();
    assert_eq!(run.outcome, MotionEnd::Completed);
    let closing = run.closing.unwrap();
    assert_eq!(closing.stops, [FingerStop::Limit; 3]);
    assert!(closing.readings.is_empty());
    for f in Finger::ALL {
        assert_eq!(
            run.hand.proximal[f.index()],
            sim.robot().hand().proximal_limits(f).1
        );
    }
}

#[test]
fn closing_with_an_unsensed_finger_surface_first_fails() {
    // A finger's back trails while it closes, so the shipped hand can only touch first with
    // its pads or tip. To exercise the rule, rename F3's sensed elements so that every F3
    // surface is unsensed: closing on the bar must then fail on F3.
    let urdf = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/urdf/wam7_bh8.urdf"
    ))
    .unwrap()
    .replace("\"f3_prox_pad\"", "\"f3_prox_cover\"")
    .replace("\"f3_dist_pad\"", "\"f3_dist_cover\"")
    .replace("\"f3_tip\"", "\"f3_tip_cover\"");
    let robot = Robot::from_urdf_str(&urdf).unwrap();
    let sim = Simulator::new(robot, SimConfig::default()).unwrap();
    let env = Environment::new(vec![table(), handle_bar()]).unwrap();
    let t = Trajectory::new(over_the_bar(), fingers_down(), true).unwrap();
    let run = sim.execute(&t, &env).unwrap();
    match &run.outcome {
        MotionEnd::Failed {
            link,
            element,
            touched,
            phase,
        } => {
            assert_eq!(*phase, Phase::Closing);
            assert!(link.starts_with("bhand/finger_3/"), "{link}");
            assert!(element.starts_with("f3_"), "{element}");
            assert_eq!(touched, "handle");
        }
        other => panic!("expected a closing failure, got {other:?}"),
    }
    let closing = run.closing.as_ref().unwrap();
    assert!(matches!(closing.stops[2], FingerStop::Contact(_)));
    // F1 and F2 still felt the bar.
    assert!(closing.readings.iter().all(|r| !matches!(
        r.sensor,
        SensorId::ProximalPad(Finger::F3)
            | SensorId::DistalPad(Finger::F3)
            | SensorId::Fingertip(Finger::F3)
    )));
    assert!(!closing.readings.is_empty());
}

#[test]
fn trace_back_returns_home_without_new_contacts() {
    let sim = Simulator::wam_bh8();
    let env =
        Environment::new(vec![table(), resting_box("box", 0.55, 0.0, FRAC_PI_2, BOX)]).unwrap();
    let t = Trajectory::new(
        vec![palm_down(0.55, 0.0, -0.05), palm_down(0.55, 0.0, -0.2)],
        fingers_down(),
        false,
    )
    .unwrap();
    let run = sim.execute(&t, &env).unwrap();
    assert!(matches!(run.outcome, MotionEnd::Contact(_)));
    let q = sim.trace_back(&run, &env).unwrap();
    let back = sim.robot().tool_pose(&q);
    let home_tool = sim.robot().tool_pose(&home());
    assert!((back.translation.vector - home_tool.translation.vector).norm() < 1e-5);
    assert!(back.rotation.angle_to(&home_tool.rotation) < 1e-5);
}

#[test]
fn trace_back_reports_an_obstacle_that_appeared_on_the_path() {
    let sim = Simulator::wam_bh8();
    let env = Environment::new(vec![table()]).unwrap();
    let t = Trajectory::new(
        vec![palm_down(0.55, 0.0, -0.05), palm_down(0.55, 0.0, -0.2)],
        fingers_down(),
        false,
    )
    .unwrap();
    let run = sim.execute(&t, &env).unwrap();
    assert_eq!(run.outcome, MotionEnd::Completed);
    // something was put on the way back (above the hand's final pose).
    let blocked = Environment::new(vec![
        table(),
        WorldBody {
            name: "lid".into(),
            kind: BodyKind::Object,
            isometry: Isometry3::translation(0.55, 0.0, -0.12),
            shape: SharedShape::cuboid(0.1, 0.1, 0.005),
        },
    ])
    .unwrap();
    let e = sim.trace_back(&run, &blocked).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::TraceBackBlocked);
    assert!(e.to_string().contains("lid"), "{e}");
}

#[test]
fn an_arm_link_touching_fails_naming_the_link() {
    let sim = Simulator::wam_bh8();
    // a tall post where the forearm passes when the hand reaches low and far.
    let hand = fingers_down();
    let target = palm_down(0.7, 0.0, -0.2);
    let q = sim.robot().ik(&target, &home()).unwrap();
    // put a post around the elbow position of the final configuration.
    let elbow = sim
        .robot()
        .link_pose("wam/forearm_link", &q, &hand)
        .unwrap()
        .translation
        .vector;
    let post = WorldBody {
        name: "post".into(),
        kind: BodyKind::Object,
        // the elbow housing (radius 0.05) overlaps the post (half width 0.03) at the end.
        isometry: Isometry3::translation(elbow.x, elbow.y + 0.07, elbow.z),
        shape: SharedShape::cuboid(0.03, 0.03, 0.3),
    };
    let env = Environment::new(vec![table(), post]).unwrap();
    let t = Trajectory::new(vec![target], hand, false).unwrap();
    let run = sim.execute(&t, &env).unwrap();
    match &run.outcome {
        MotionEnd::Failed {
            link,
            touched,
            phase,
            ..
        } => {
            assert!(link.starts_with("wam/"), "{link}");
            assert_eq!(touched, "post");
            assert_eq!(*phase, Phase::Move);
        }
        other => panic!("expected an arm failure, got {other:?}"),
    }
    // the reported configuration is within the arm tolerance of touching: with the post moved
    // 1 mm further away it would still have been reached later or not at all.
    let links = sim.robot().body_poses(&run.joints, &hand);
    let d = sim
        .robot()
        .bodies()
        .iter()
        .zip(&links)
        .filter(|(b, _)| b.link_name.starts_with("wam/") && b.link_name != "wam/base_link")
        .map(|(b, pose)| {
            parry3d_f64::query::distance(
                pose,
                b.shape.as_ref(),
                &env.bodies()[1].isometry,
                env.bodies()[1].shape.as_ref(),
            )
            .unwrap()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(d <= sim.config().arm_tolerance + 1e-9, "{d}");
}

/// The sampling bound: between the samples the simulator checks, no arm point comes closer
/// than the clearances proved. Checked densely (1000 samples) on a free path near a post: the
/// simulator's verdict (free) must agree with dense sampling's minimum distance > 0, and a
/// post moved until dense sampling shows a touch must be reported.
#[test]
fn arm_sampling_misses_no_contact_that_dense_sampling_finds() {
    let sim = Simulator::wam_bh8();
    let hand = fingers_down();
    let target = palm_down(0.7, 0.0, -0.2);
    let t = Trajectory::new(vec![target], hand, false).unwrap();
    let start_tool = sim.robot().tool_pose(&home());
    // dense IK walk of the same path
    let mut q = home();
    let mut configs = vec![q];
    for i in 1..=400 {
        let s = i as f64 / 400.0;
        let p = start_tool
            .translation
            .vector
            .lerp(&target.translation.vector, s);
        let r = start_tool.rotation.slerp(&target.rotation, s);
        q = sim
            .robot()
            .ik(&Isometry3::from_parts(p.into(), r), &q)
            .unwrap();
        configs.push(q);
    }
    let forearm = sim
        .robot()
        .bodies()
        .iter()
        .position(|b| b.name == "forearm_tube")
        .unwrap();
    // a thin post beside the forearm's path at the middle of the motion, offset sideways by
    // a clearance c from the forearm at its closest (dense) approach.
    let mid = sim.robot().body_poses(&configs[200], &hand)[forearm];
    for (offset, touch) in [(0.1, false), (0.0, true)] {
        let post = WorldBody {
            name: "post".into(),
            kind: BodyKind::Object,
            isometry: Isometry3::translation(
                mid.translation.x,
                mid.translation.y + 0.04 + 0.005 + offset,
                mid.translation.z,
            ),
            shape: SharedShape::cuboid(0.005, 0.005, 0.3),
        };
        let dense_min = configs
            .iter()
            .map(|q| {
                let poses = sim.robot().body_poses(q, &hand);
                sim.robot()
                    .bodies()
                    .iter()
                    .zip(&poses)
                    .filter(|(b, _)| {
                        b.link_name.starts_with("wam/") && b.link_name != "wam/base_link"
                    })
                    .map(|(b, pose)| {
                        parry3d_f64::query::distance(
                            pose,
                            b.shape.as_ref(),
                            &post.isometry,
                            post.shape.as_ref(),
                        )
                        .unwrap()
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min);
        let env = Environment::new(vec![table(), post]).unwrap();
        let run = sim.execute(&t, &env).unwrap();
        let failed = matches!(run.outcome, MotionEnd::Failed { .. });
        if touch {
            assert!(
                dense_min <= 0.0 + 1e-9,
                "the post should intersect: {dense_min}"
            );
            assert!(
                failed,
                "dense sampling touches but the simulator says {:?}",
                run.outcome
            );
        } else {
            assert!(dense_min > 0.05, "{dense_min}");
            assert_eq!(run.outcome, MotionEnd::Completed);
        }
    }
}

#[test]
fn noise_changes_reported_values_only_and_is_seeded() {
    let sim = Simulator::wam_bh8();
    let env =
        Environment::new(vec![table(), resting_box("box", 0.55, 0.0, FRAC_PI_2, BOX)]).unwrap();
    let t = Trajectory::new(vec![palm_down(0.55, 0.0, -0.2)], fingers_down(), false).unwrap();
    let run = sim.execute(&t, &env).unwrap();
    let noise = SensorNoise {
        joint_sigma: 0.01,
        force_sigma: 0.2,
        point_sigma: 0.002,
        normal_sigma: 0.05,
        seed: 7,
    };
    let a = noise.apply(&run, &mut noise.rng()).unwrap();
    let b = noise.apply(&run, &mut noise.rng()).unwrap();
    assert_eq!(a, b, "same seed, same noise");
    let c = noise
        .apply(&run, &mut SensorNoise { seed: 8, ..noise }.rng())
        .unwrap();
    assert_ne!(a, c);
    assert_eq!(sensors(&a.outcome), sensors(&run.outcome));
    assert_eq!(a.segment, run.segment);
    assert_eq!(a.travelled, run.travelled);
    assert_eq!(a.tool_pose, run.tool_pose);
    assert_ne!(a.joints, run.joints);
    let dq = (a.joints - run.joints).amax();
    assert!(dq > 0.0 && dq < 0.06, "{dq}");
    if let (MotionEnd::Contact(x), MotionEnd::Contact(y)) = (&a.outcome, &run.outcome) {
        for (x, y) in x.iter().zip(y) {
            assert_ne!(x.force, y.force);
            assert!(x.force >= 0.0);
            assert!((x.point - y.point).norm() < 0.02);
            assert!((x.normal.norm() - 1.0).abs() < 1e-12);
        }
    }
    // zero noise is the identity.
    assert_eq!(
        SensorNoise::NONE.apply(&run, &mut noise.rng()).unwrap(),
        run
    );
    // bad sigmas are refused, naming the field.
    let bad = SensorNoise {
        force_sigma: f64::NAN,
        ..noise
    };
    let e = bad.apply(&run, &mut noise.rng()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("force_sigma"), "{e}");
    let e = SensorNoise {
        joint_sigma: -1.0,
        ..noise
    }
    .validate()
    .unwrap_err();
    assert!(e.to_string().contains("joint_sigma"), "{e}");
}

#[test]
fn an_unreachable_via_point_is_infeasible() {
    let sim = Simulator::wam_bh8();
    let env = Environment::new(vec![table()]).unwrap();
    let t = Trajectory::new(
        vec![palm_down(0.55, 0.0, -0.05), palm_down(2.0, 0.0, -0.05)],
        fingers_down(),
        false,
    )
    .unwrap();
    let run = sim.execute(&t, &env).unwrap();
    match &run.outcome {
        MotionEnd::Infeasible { via_point, reason } => {
            assert_eq!(*via_point, 1);
            assert!(!reason.is_empty());
        }
        other => panic!("{other:?}"),
    }
    // the arm stayed at the last reached via-point.
    let fk = sim.robot().tool_pose(&run.joints);
    assert!((fk.translation.vector - Vector3::new(0.55, 0.0, -0.05)).norm() < 1e-5);
}

#[test]
fn bad_trajectories_are_refused_with_clear_errors() {
    let e = Trajectory::new(vec![], HandConfig::OPEN, true).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidTrajectory);
    assert!(e.to_string().contains("via_points"), "{e}");

    let mut nan = palm_down(0.5, 0.0, 0.0);
    nan.translation.y = f64::NAN;
    let e =
        Trajectory::new(vec![palm_down(0.5, 0.0, 0.0), nan], HandConfig::OPEN, false).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidTrajectory);
    assert!(e.to_string().contains("via_points[1]"), "{e}");

    let mut bad_rot = palm_down(0.5, 0.0, 0.0);
    bad_rot.rotation =
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
    let e = Trajectory::new(vec![bad_rot], HandConfig::OPEN, false).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidTrajectory);

    let bad_hand = HandConfig {
        spread: f64::INFINITY,
        proximal: [0.0; 3],
    };
    let e = Trajectory::new(vec![palm_down(0.5, 0.0, 0.0)], bad_hand, false).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("spread"), "{e}");

    // a deserialised trajectory is validated when executed.
    let json =
        r#"{"via_points":[],"preshape":{"spread":0.0,"proximal":[0.0,0.0,0.0]},"close":false}"#;
    let t: Trajectory = serde_json::from_str(json).unwrap();
    let sim = Simulator::wam_bh8();
    let env = Environment::new(vec![table()]).unwrap();
    assert_eq!(
        sim.execute(&t, &env).unwrap_err().kind(),
        ErrorKind::InvalidTrajectory
    );

    // a NaN start configuration names the joint.
    let t = Trajectory::new(vec![palm_down(0.5, 0.0, 0.0)], HandConfig::OPEN, false).unwrap();
    let mut start = home();
    start[3] = f64::NAN;
    let e = sim.execute_from(&t, &env, &start).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("wam/elbow_pitch_joint"), "{e}");

    // placing at a NaN frame
    let mut frame = Isometry3::identity();
    frame.translation.x = f64::NAN;
    assert_eq!(
        t.placed(&frame).unwrap_err().kind(),
        ErrorKind::InvalidTrajectory
    );
}

#[test]
fn bad_environments_and_configs_are_refused() {
    let mut o = table();
    o.isometry.translation.z = f64::NAN;
    let e = Environment::new(vec![o]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("table"), "{e}");
    let mut o = table();
    o.name = " ".into();
    assert_eq!(
        Environment::new(vec![o]).unwrap_err().kind(),
        ErrorKind::InvalidConfig
    );
    for field in ["guard_force", "max_tool_step", "arm_tolerance"] {
        let mut c = SimConfig::default();
        match field {
            "guard_force" => c.guard_force = -1.0,
            "max_tool_step" => c.max_tool_step = 0.0,
            _ => c.arm_tolerance = f64::NAN,
        }
        let e = Simulator::new(Robot::wam_bh8(), c).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig);
        assert!(e.to_string().contains(field), "{e}");
    }
}

#[test]
fn placed_trajectories_move_with_the_object_frame() {
    // the invariance the observation tables rely on: moving the object and the trajectory
    // by the same planar transform gives the same contacts in the hand frame.
    let sim = Simulator::wam_bh8();
    let hand = fingers_down();
    // in the object frame: fingers along the box's long (y) side.
    let across = |z: f64| {
        Isometry3::from_parts(
            Translation3::new(0.0, 0.0, z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2)
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
        )
    };
    let local = Trajectory::new(vec![across(0.25), across(0.05)], hand, false).unwrap();
    let mut seen = Vec::new();
    for (x, y, theta) in [(0.55, 0.0, 0.0), (0.6, 0.05, 0.2)] {
        let frame = Isometry3::new(Vector3::new(x, y, TABLE_TOP), Vector3::z() * theta);
        let env = Environment::new(vec![
            table(),
            WorldBody {
                name: "box".into(),
                kind: BodyKind::Object,
                isometry: frame * Isometry3::translation(0.0, 0.0, BOX[2] / 2.0),
                shape: SharedShape::cuboid(BOX[0] / 2.0, BOX[1] / 2.0, BOX[2] / 2.0),
            },
        ])
        .unwrap();
        let run = sim.execute(&local.placed(&frame).unwrap(), &env).unwrap();
        let MotionEnd::Contact(r) = run.outcome else {
            panic!("{:?}", run.outcome);
        };
        let mut r = r;
        r.sort_by_key(|a| a.sensor);
        seen.push((
            r,
            run.travelled
                - (run.path[1].translation.vector - run.path[0].translation.vector).norm(),
        ));
    }
    let (a, b) = (&seen[0], &seen[1]);
    assert!((a.1 - b.1).abs() < 1e-6, "{} vs {}", a.1, b.1);
    assert_eq!(a.0.len(), b.0.len());
    for (x, y) in a.0.iter().zip(&b.0) {
        assert_eq!(x.sensor, y.sensor);
        // a face-on-face touch has no unique witness point; its depth along the approach
        // and its normal are determined.
        assert!((x.point.z - y.point.z).abs() < 1e-6, "{x:?} vs {y:?}");
        assert!((x.normal.into_inner() - y.normal.into_inner()).norm() < 1e-6);
    }
}

/// The shipped pitcher at (0.55, 0, 0) on the default table: body x in [0.47, 0.63], handle
/// on +x (bar x in [0.67, 0.695], 0.03 m wide in y; arms at z 0.05..0.075 and 0.205..0.23
/// above the table), top of the body 0.26 above the table.
fn pitcher_scene() -> wrt::world::Scene {
    use wrt::world::{Object, Pose2, Scene, Table};
    let table = Table::new(TABLE_TOP, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
    Scene::new(
        table,
        Object::load("pitcher").unwrap(),
        Pose2::new(0.55, 0.0, 0.0),
    )
    .unwrap()
}

/// Palm down with the fingers closing along world y (tool x = world y): F1 and F2 on +y,
/// F3 on -y; F1 sits 0.025 m further along world x than the palm centre, F2 0.025 m less.
fn palm_down_across_y(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    let r = nalgebra::Matrix3::from_columns(&[Vector3::y(), Vector3::x(), -Vector3::z()]);
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(r)),
    )
}

#[test]
fn closing_on_the_pitcher_handle_touches_it_with_every_finger() {
    let sim = Simulator::wam_bh8();
    let scene = pitcher_scene();
    let env = Environment::from_scene(&scene).unwrap();
    // Palm 1 cm above the body's top, centred 1 cm short of the bar's centre line: F1 (x +
    // 0.025) and F3 (x) then overlap the bar, F2 (x - 0.025) hangs in the gap between bar and
    // body, above the upper arm's side.
    let top = TABLE_TOP + 0.26;
    let x = 0.6825 - 0.01;
    let t = Trajectory::new(
        vec![
            palm_down_across_y(x, 0.0, top + 0.15),
            palm_down_across_y(x, 0.0, top + 0.01),
        ],
        fingers_down(),
        true,
    )
    .unwrap();
    let run = sim.execute(&t, &env).unwrap();
    assert_eq!(run.outcome, MotionEnd::Completed, "{run:?}");
    let closing = run.closing.as_ref().unwrap();
    assert!(
        closing
            .stops
            .iter()
            .all(|s| matches!(s, FingerStop::Contact(_))),
        "{closing:?}"
    );
    let on = |f: Finger| -> Vec<_> {
        closing
            .readings
            .iter()
            .filter(|r| match r.sensor {
                SensorId::ProximalPad(g) | SensorId::DistalPad(g) | SensorId::Fingertip(g) => {
                    g == f
                }
                SensorId::Palm => false,
            })
            .map(|r| {
                (
                    run.tool_pose * r.point,
                    run.tool_pose.rotation * r.normal,
                    r,
                )
            })
            .collect()
    };
    // F1 (+y) and F3 (-y) pinch the bar: contacts on its side faces |y| = 0.015 (the body's
    // are at 0.055), within its x extent, pushing towards each other.
    for (f, side) in [(Finger::F1, 1.0), (Finger::F3, -1.0)] {
        let readings = on(f);
        assert!(!readings.is_empty(), "{f:?}: {closing:?}");
        for (p, n, r) in readings {
            assert_eq!(r.touched, "pitcher");
            assert!((p.y - side * 0.015).abs() < 1e-4, "{f:?}: {p:?}");
            assert!(p.x > 0.67 - 1e-9 && p.x < 0.695 + 1e-9, "{f:?}: {p:?}");
            assert!(n.y * side < -0.99, "{f:?}: {n:?}");
        }
    }
    // F2 hangs in the gap between body and bar and closes under the upper arm, pushing up
    // against its underside (0.205 m above the table).
    let readings = on(Finger::F2);
    assert!(!readings.is_empty(), "{closing:?}");
    for (p, n, r) in readings {
        assert_eq!(r.touched, "pitcher");
        assert!((p.z - (TABLE_TOP + 0.205)).abs() < 1e-4, "{p:?}");
        assert!(p.x > 0.63 && p.x < 0.67, "{p:?}");
        assert!(p.y.abs() <= 0.015 + 1e-4, "{p:?}");
        assert!(n.z > 0.99, "{n:?}");
    }
}

#[test]
fn a_straight_approach_onto_the_shipped_box_stops_at_its_top() {
    use wrt::world::{Object, Pose2, Scene, Table};
    let table = Table::new(TABLE_TOP, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
    let scene = Scene::new(
        table,
        Object::load("box").unwrap(),
        Pose2::new(0.55, 0.0, FRAC_PI_2),
    )
    .unwrap();
    let env = Environment::from_scene(&scene).unwrap();
    let sim = Simulator::wam_bh8();
    let hand = fingers_down();
    let t = Trajectory::new(
        vec![palm_down(0.55, 0.0, -0.05), palm_down(0.55, 0.0, -0.25)],
        hand,
        false,
    )
    .unwrap();
    let run = sim.execute(&t, &env).unwrap();
    let got = sensors(&run.outcome);
    assert!(got.contains(&SensorId::Fingertip(Finger::F3)), "{got:?}");
    let tip = element_depth(sim.robot(), &hand, "f3_tip");
    let top = TABLE_TOP + scene.object().height();
    assert!((run.tool_pose.translation.z - tip - top).abs() < 1e-3);
}

#[test]
fn a_library_wrt_placed_at_the_object_pose_runs_in_the_simulator() {
    use wrt::world::{Object, Pose2, Scene, Table};
    use wrt::wrt::Library;
    let lib = Library::parse(
        r#"
object = "box"

[[wrt]]
name = "top_probe"
role = "information"
preshape = { spread = 0.0, proximal = [0.7853981633974483, 0.7853981633974483, 0.7853981633974483] }
via = [
  { position = [0.0, 0.0, 0.30], rpy = [3.141592653589793, 0.0, 1.5707963267948966] },
  { position = [0.0, 0.0, 0.05], rpy = [3.141592653589793, 0.0, 1.5707963267948966] },
]
close = false
"#,
        "probe.toml",
    )
    .unwrap();
    let wrt = lib.get("top_probe").unwrap();
    let table = Table::new(TABLE_TOP, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
    let e = Pose2::new(0.55, 0.02, 0.1);
    let scene = Scene::new(table, Object::load("box").unwrap(), e).unwrap();
    let env = Environment::from_scene(&scene).unwrap();
    let t = Trajectory::from_wrt(wrt, &e, TABLE_TOP).unwrap();
    assert_eq!(t.via_points(), wrt.place(&e, TABLE_TOP).as_slice());
    assert!(!t.closes());
    let sim = Simulator::wam_bh8();
    let run = sim.execute(&t, &env).unwrap();
    let got = sensors(&run.outcome);
    for f in Finger::ALL {
        assert!(got.contains(&SensorId::Fingertip(f)), "{got:?}");
    }
    // the fingers run along the box's long side, so all three tips land on its top.
    let tip = element_depth(sim.robot(), t.preshape(), "f1_tip");
    assert!((run.tool_pose.translation.z - tip - (TABLE_TOP + 0.12)).abs() < 1e-3);

    // a WRT without via-points is refused, naming it.
    let mut empty = wrt.clone();
    empty.via.clear();
    let err = Trajectory::from_wrt(&empty, &e, TABLE_TOP).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::InvalidTrajectory);
    assert!(err.to_string().contains("top_probe"), "{err}");
}
