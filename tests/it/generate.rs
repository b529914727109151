//! Automatic information grasps (Section 3.7): face pairs, grasp points, hand frames, planned
//! paths, kinematic robustness.

use nalgebra::{Isometry3, Vector3};
use std::path::Path;
use std::sync::OnceLock;
use wrt::ErrorKind;
use wrt::belief::{AxisConfig, GridAxes};
use wrt::generate::{
    Clearance, GenerateConfig, Generated, HandGeometry, RrtConfig, face_pairs, feasible_fraction,
    generate, grasp_points, hand_frames, preshape, rrt_connect,
};
use wrt::policy::Role;
use wrt::robot::{ArmConfig, Finger, Robot, home};
use wrt::world::{BodyKind, Object, Pose2, Scene, Table, WorldBody};
use wrt::wrt::Library;

/// The shipped scene with `object` on it at the nominal pose of config/scene.toml.
fn scene_of(object: &Object) -> Scene {
    let shipped = Scene::shipped("box").unwrap();
    Scene::new(*shipped.table(), object.clone(), shipped.pose()).unwrap()
}

fn table() -> Table {
    *Scene::shipped("box").unwrap().table()
}

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A small but complete run: three grasp points on the box (both ends and the middle), a
/// three-pose region (x = nominal +- 2 cm), so that the test stays fast unoptimised.
fn small_config() -> GenerateConfig {
    let axis = |resolution, half_extent| AxisConfig {
        resolution,
        half_extent,
    };
    GenerateConfig {
        spacing: 0.08,
        region: GridAxes {
            x: axis(0.02, 0.02),
            y: axis(0.02, 0.0),
            theta: axis(0.1, 0.0),
        },
        ..GenerateConfig::default()
    }
}

/// The small run on the box, shared: generation is the slow part of these tests.
fn small_box_run() -> &'static Generated {
    static RUN: OnceLock<Generated> = OnceLock::new();
    RUN.get_or_init(|| {
        generate(
            &scene_of(&Object::load("box").unwrap()),
            &Robot::wam_bh8(),
            &small_config(),
        )
        .unwrap()
    })
}

fn object_toml(name: &str, size: [f64; 3]) -> Object {
    let text = format!(
        "name = \"{name}\"\n[shape.box]\nsize = [{}, {}, {}]\n",
        size[0], size[1], size[2]
    );
    Object::from_toml_str(&text, &format!("{name}.toml"), None).unwrap()
}

#[test]
fn box_has_one_pair_its_narrow_sides() {
    let object = Object::load("box").unwrap();
    let pairs = face_pairs(&object, 0.13, 0.1).unwrap();
    assert_eq!(pairs.len(), 1, "{pairs:?}");
    let p = &pairs[0];
    let faces = object.faces();
    assert!((faces[p.first].normal.x + 1.0).abs() < 1e-12);
    assert!((faces[p.second].normal.x - 1.0).abs() < 1e-12);
    assert!((p.axis.into_inner() - Vector3::x()).norm() < 1e-12);
    assert!((p.separation - 0.06).abs() < 1e-9);
    assert!(p.angle.abs() < 1e-9);
    // The whole 0.20 x 0.12 side overlaps; the sampling estimate is within 2 %.
    assert!(
        (p.overlap_area - 0.024).abs() < 0.024 * 0.02,
        "{}",
        p.overlap_area
    );
    // Centre of the overlap, halfway between the faces.
    let o = p.frame.translation.vector;
    assert!((o - Vector3::new(0.0, 0.0, 0.06)).norm() < 1e-3, "{o}");
}

#[test]
fn a_wider_hand_also_finds_the_long_sides_after_the_larger_overlap() {
    let object = Object::load("box").unwrap();
    let pairs = face_pairs(&object, 0.25, 0.1).unwrap();
    assert_eq!(pairs.len(), 2);
    // 0.06 x 0.12 overlap of the long sides is smaller than the 0.20 x 0.12 of the narrow ones.
    assert!((pairs[0].separation - 0.06).abs() < 1e-9);
    assert!((pairs[1].separation - 0.20).abs() < 1e-9);
    assert!(pairs[0].overlap_area > pairs[1].overlap_area);
}

#[test]
fn grasp_points_are_evenly_spaced_inside_the_margins() {
    let object = Object::load("box").unwrap();
    let pair = &face_pairs(&object, 0.13, 0.1).unwrap()[0];
    let points = grasp_points(pair, 0.04, 0.01).unwrap();
    // y in {0, +-0.04, +-0.08} (0.09 from the middle is the margin), z in {0.02, 0.06, 0.10}.
    assert_eq!(points.len(), 15);
    for p in &points {
        assert!(p.centre.x.abs() < 1e-9);
        assert!((p.on_first.x + 0.03).abs() < 1e-9 && (p.on_second.x - 0.03).abs() < 1e-9);
        assert!((p.separation - 0.06).abs() < 1e-9);
        assert!(p.centre.y.abs() <= 0.09 + 1e-9);
        assert!(p.centre.z >= 0.01 - 1e-9 && p.centre.z <= 0.11 + 1e-9);
        let on_grid = |v: f64| ((v / 0.04).round() * 0.04 - v).abs() < 1e-9;
        assert!(on_grid(p.centre.y) && on_grid(p.centre.z - 0.06), "{p:?}");
    }
    let wide = grasp_points(pair, 0.04, 0.05).unwrap();
    assert!(wide.iter().all(|p| p.centre.z == points[7].centre.z));
}

#[test]
fn bad_grasp_point_parameters_name_the_field() {
    let object = Object::load("box").unwrap();
    let pair = &face_pairs(&object, 0.13, 0.1).unwrap()[0];
    for (spacing, margin, field) in [
        (0.0, 0.01, "spacing"),
        (f64::NAN, 0.01, "spacing"),
        (1e-5, 0.01, "millimetres"),
        (0.04, -0.01, "edge_margin"),
    ] {
        let e = grasp_points(pair, spacing, margin).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig);
        assert!(e.to_string().contains(field), "{e}");
    }
}

#[test]
fn fingertips_land_on_the_grasp_points() {
    let robot = Robot::wam_bh8();
    let hand = HandGeometry::new(&robot).unwrap();
    let object = Object::load("box").unwrap();
    let pair = &face_pairs(&object, 0.13, 0.1).unwrap()[0];
    let point = grasp_points(pair, 0.04, 0.01).unwrap()[7];
    let contact = hand.proximal_for(point.separation, 0.0, "test").unwrap();
    let (frames, below) = hand_frames(pair, &point, 8, hand.depth(contact));
    // About a horizontal axis: down, two at 45 degrees down, two horizontal; three from below.
    assert_eq!((frames.len(), below), (5, 3));
    assert_eq!(
        frames.iter().map(|f| f.azimuth).collect::<Vec<_>>(),
        [0, 1, 2, 6, 7]
    );
    assert!((frames[0].approach.into_inner() + Vector3::z()).norm() < 1e-12);
    for f in &frames {
        let r = f.grasp.rotation;
        assert!((r * Vector3::x() - pair.axis.into_inner()).norm() < 1e-12);
        assert!((r * Vector3::z() - f.approach.into_inner()).norm() < 1e-12);
        assert!(f.approach.z <= 1e-9);
        let f3 = f.grasp * hand.tip(Finger::F3, contact);
        assert!(
            (f3 - point.on_first).norm() < 1e-9,
            "{f3} vs {}",
            point.on_first
        );
        // F1 sits beside the axis (its knuckle is off the palm's centre line).
        let f1 = f.grasp.inverse() * point.on_second;
        let tip = hand.tip(Finger::F1, contact);
        assert!((f1.x - tip.x).abs() < 1e-9 && (f1.z - tip.z).abs() < 1e-9);
    }
}

#[test]
fn hand_opening_comes_from_the_model() {
    let hand = HandGeometry::new(&Robot::wam_bh8()).unwrap();
    // Fingertips spread wider the flatter the fingers, and meet when closed.
    let open = hand.opening(std::f64::consts::FRAC_PI_4);
    assert!(open > 0.1 && open < 0.2, "{open}");
    assert!(hand.opening(0.5) > open);
    let p = hand.proximal_for(0.06, 0.0, "test").unwrap();
    assert!((hand.separation(p) - 0.06).abs() < 1e-9);
    let e = hand.proximal_for(0.5, 0.7, "preshape").unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("preshape"), "{e}");
}

#[test]
fn box_generation_finds_end_and_middle_grasps_with_free_plans() {
    let robot = Robot::wam_bh8();
    let object = Object::load("box").unwrap();
    let config = small_config();
    let out = small_box_run();
    assert_eq!(out.pairs.len(), 1);
    assert_eq!(out.report.grasp_points, 3);
    assert_eq!(out.report.frames + out.report.from_below, 3 * 8);
    let dropped = out.report.hand_collision
        + out.report.unreachable
        + out.report.approach_collision
        + out.report.plan_failed
        + out.report.replay_failed;
    assert_eq!(out.candidates.len() + dropped, out.report.frames);

    let ys: Vec<f64> = out.candidates.iter().map(|c| c.point.centre.y).collect();
    assert!(ys.iter().any(|y| y.abs() < 1e-9), "no middle grasp: {ys:?}");
    assert!(
        ys.iter().any(|y| (y.abs() - 0.08).abs() < 1e-9),
        "no end grasp: {ys:?}"
    );
    // The paper's box grasps come from above.
    assert!(out.candidates.iter().any(|c| c.azimuth == 0));

    let scene = scene_of(&object);
    let nominal = scene.pose();
    let object_pose = nominal.to_isometry(table().height());
    let world = scene.bodies();
    let mut names = std::collections::HashSet::new();
    for c in &out.candidates {
        let w = &c.wrt;
        assert!(names.insert(w.name.clone()), "{} twice", w.name);
        assert!(w.name.starts_with("info_pair0_pt") && w.name.contains("_az"));
        assert_eq!(w.role, Role::Information);
        assert!(w.close && w.goal.is_none());
        assert!(
            c.robustness > 0.0 && c.robustness <= 1.0,
            "{}",
            c.robustness
        );
        // The fingers are open wider than the box.
        let hand = HandGeometry::new(&robot).unwrap();
        assert!(hand.separation(w.preshape.proximal[0]) > 0.06 + 0.02);
        // Checked again, independently of the generator's bookkeeping.
        assert_eq!(c.joint_path[0], home());
        let check = Clearance::new(&robot, w.preshape, &world, config.collision_margin).unwrap();
        assert!(check.path_free(&c.joint_path), "{} collides", w.name);
        let end = robot.tool_pose(c.joint_path.last().unwrap());
        let grasp = object_pose * w.via.last().unwrap().isometry();
        assert!((end.translation.vector - grasp.translation.vector).norm() < 1e-5);
        // The via-points replay at the nominal pose.
        let replay = w
            .joint_path(
                &robot,
                &nominal,
                table().height(),
                &home(),
                config.max_joint_step,
            )
            .unwrap();
        assert_eq!(replay.len(), w.via.len());
    }
    assert!(
        out.candidates
            .windows(2)
            .all(|p| p[0].robustness >= p[1].robustness)
    );
}

#[test]
fn generated_wrts_round_trip_through_a_library_file() {
    let out = small_box_run();
    let library = out.to_library("box");
    assert_eq!(library.wrts.len(), out.candidates.len());
    let text = toml::to_string(&library).unwrap();
    let back = Library::parse(&text, "generated.toml").unwrap();
    assert_eq!(back.wrts.len(), library.wrts.len());
    for (a, b) in library.wrts.iter().zip(&back.wrts) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.preshape, b.preshape);
        assert_eq!(a.via.len(), b.via.len());
        for (p, q) in a.via.iter().zip(&b.via) {
            let d = p.isometry().inverse() * q.isometry();
            assert!(d.translation.vector.norm() < 1e-12 && d.rotation.angle() < 1e-12);
        }
    }
}

#[test]
fn a_box_wider_than_the_hand_has_no_pair() {
    let object = object_toml("crate", [0.3, 0.3, 0.1]);
    let e = face_pairs(&object, 0.13, 0.1).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NoCandidate);
    let msg = e.to_string();
    assert!(
        msg.contains("\"crate\"") && msg.contains("max_opening"),
        "{msg}"
    );
    let robot = Robot::wam_bh8();
    let e = generate(&scene_of(&object), &robot, &small_config()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NoCandidate);
    let msg = e.to_string();
    assert!(
        msg.contains("crate") && msg.contains("min_proximal"),
        "{msg}"
    );
}

#[test]
fn a_tetrahedron_has_no_opposite_faces() {
    let text = "name = \"tetra\"\n[shape.mesh]\n\
        vertices = [[0.0, 0.0, 0.0], [0.06, 0.0, 0.0], [0.0, 0.06, 0.0], [0.0, 0.0, 0.06]]\n\
        triangles = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]\n";
    let object = Object::from_toml_str(text, "tetra.toml", None).unwrap();
    let e = face_pairs(&object, 0.13, 0.1).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NoCandidate);
    assert!(e.to_string().contains("max_angle"), "{e}");
}

#[test]
fn bad_face_pair_limits_name_the_parameter() {
    let object = Object::load("box").unwrap();
    for (opening, angle, field) in [
        (0.0, 0.1, "max_opening"),
        (f64::INFINITY, 0.1, "max_opening"),
        (0.13, f64::NAN, "max_angle"),
        (0.13, 2.0, "max_angle"),
    ] {
        let e = face_pairs(&object, opening, angle).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig);
        assert!(e.to_string().contains(field), "{e}");
    }
}

#[test]
fn shipped_config_is_the_default() {
    let path = repo("config/generate.toml");
    let config = GenerateConfig::load(&path).unwrap();
    assert_eq!(
        config,
        GenerateConfig {
            origin: path.display().to_string(),
            ..GenerateConfig::default()
        }
    );
}

#[test]
fn bad_config_values_name_the_file_and_field() {
    let shipped = std::fs::read_to_string(repo("config/generate.toml")).unwrap();
    for (from, to, field) in [
        ("spacing = 0.04", "spacing = 40.0", "spacing"),
        ("clearance = 0.015", "clearance = -0.015", "clearance"),
        (
            "approach_angles = 8",
            "approach_angles = 0",
            "approach_angles",
        ),
        ("max_angle = 0.1", "max_angle = 5.0", "max_angle"),
        ("step = 0.2", "step = 0.0", "rrt.step"),
        (
            "max_iterations = 2000",
            "max_iterations = 0",
            "rrt.max_iterations",
        ),
        (
            "x = { resolution = 0.01, half_extent = 0.03 }",
            "x = { resolution = 0.0, half_extent = 0.03 }",
            "region",
        ),
    ] {
        assert!(shipped.contains(from), "{from}");
        let e = GenerateConfig::parse(&shipped.replace(from, to), "gen.toml").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{e}");
        let msg = e.to_string();
        assert!(msg.contains("gen.toml") && msg.contains(field), "{msg}");
    }
    let e = GenerateConfig::parse(&format!("{shipped}\nspeed = 1.0\n"), "gen.toml").unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Parse);
    assert!(e.to_string().contains("gen.toml") && e.to_string().contains("speed"));
}

#[test]
fn motion_check_catches_an_obstacle_between_free_samples() {
    let robot = Robot::wam_bh8();
    let (a, b) = (
        home(),
        home() + ArmConfig::from([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    );
    let middle = home() + ArmConfig::from([0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let ball = WorldBody {
        name: "ball".into(),
        kind: BodyKind::Object,
        isometry: Isometry3::from(robot.tool_pose(&middle).translation),
        shape: parry3d_f64::shape::SharedShape::ball(0.01),
    };
    let check = Clearance::new(&robot, preshape(0.0), &[ball], 0.005).unwrap();
    assert!(check.is_free(&a) && check.is_free(&b));
    assert!(!check.is_free(&middle));
    assert!(!check.motion_free(&a, &b));
    // The bound covers the swept hand: the tool is half a metre from J1's axis.
    assert!(check.radii()[0] > 0.5);
    let e = Clearance::new(&robot, preshape(0.0), &[], 0.0).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("collision_margin"));
}

/// A joint-space wall `|q1| < 0.1, |q2| < 0.3` the planner has to go round: the segment test is
/// exact (Liang-Barsky clipping in the (q1, q2) plane).
fn wall_free(a: &ArmConfig, b: &ArmConfig) -> bool {
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (k, half) in [(0, 0.1), (1, 0.3)] {
        let (p, d) = (a[k], b[k] - a[k]);
        if d == 0.0 {
            if p.abs() >= half {
                return true;
            }
            continue;
        }
        let (u, v) = ((-half - p) / d, (half - p) / d);
        t0 = t0.max(u.min(v));
        t1 = t1.min(u.max(v));
    }
    t0 >= t1
}

#[test]
fn rrt_connect_goes_round_a_wall_deterministically() {
    let limits = (ArmConfig::repeat(-1.0), ArmConfig::repeat(1.0));
    let start = ArmConfig::from([-0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let goal = ArmConfig::from([0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let config = RrtConfig {
        max_iterations: 5000,
        ..RrtConfig::default()
    };
    let path = rrt_connect(&start, &goal, &limits, wall_free, &config, 3).unwrap();
    assert_eq!(path[0], start);
    assert_eq!(*path.last().unwrap(), goal);
    assert!(path.len() >= 3);
    assert!(path.windows(2).all(|w| wall_free(&w[0], &w[1])));
    assert!(path.iter().any(|q| q[1].abs() >= 0.3));
    let again = rrt_connect(&start, &goal, &limits, wall_free, &config, 3).unwrap();
    assert_eq!(path, again);
    let blocked = rrt_connect(&start, &goal, &limits, |_, _| false, &config, 3);
    assert!(blocked.is_none());
}

#[test]
fn feasible_fraction_counts_reachable_placements() {
    let robot = Robot::wam_bh8();
    let wrt = &small_box_run().candidates[0].wrt;
    let h = table().height();
    let nominal = [scene_of(&Object::load("box").unwrap()).pose()];
    let fraction = |r: &[Pose2]| feasible_fraction(wrt, &robot, r, h, &home(), 0.5);
    assert_eq!(fraction(&nominal).unwrap(), 1.0);
    // Two metres away the arm cannot reach: half of this region is infeasible.
    let far = [nominal[0], Pose2::new(2.5, 0.0, 0.0)];
    assert_eq!(fraction(&far).unwrap(), 0.5);
    for bad in [&[][..], &[Pose2::new(f64::NAN, 0.0, 0.0)][..]] {
        let e = fraction(bad).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig);
        assert!(e.to_string().contains("region"));
    }
    let e = feasible_fraction(wrt, &robot, &nominal, h, &home(), 0.0).unwrap_err();
    assert!(e.to_string().contains("max_joint_step"));
}

#[test]
fn tapered_sides_pair_at_their_mean_distance() {
    // A wedge: 0.06 m wide at the bottom, 0.05 m at the top (0.1 m up), 0.1 m long.
    let vertices: Vec<String> = (0..8)
        .map(|i| {
            let top = (i >> 2) & 1 == 1;
            let half = if top { 0.025 } else { 0.03 };
            let x = if i & 1 == 1 { half } else { -half };
            let y = if (i >> 1) & 1 == 1 { 0.05 } else { -0.05 };
            format!("[{x:?}, {y:?}, {:?}]", if top { 0.1 } else { 0.0 })
        })
        .collect();
    let text = format!(
        "name = \"wedge\"\n[shape.mesh]\nvertices = [{}]\ntriangles = [[0, 2, 1], [1, 2, 3], \
         [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7], [0, 4, 2], \
         [2, 4, 6], [1, 3, 5], [3, 7, 5]]\n",
        vertices.join(", ")
    );
    let object = Object::from_toml_str(&text, "wedge.toml", None).unwrap();
    let tilt = 2.0 * (0.005_f64 / 0.1).atan();
    // 0.08 m leaves out the 0.1 m apart ends.
    assert!(face_pairs(&object, 0.08, tilt * 0.9).is_err());
    let pairs = face_pairs(&object, 0.08, tilt * 1.1).unwrap();
    assert_eq!(pairs.len(), 1);
    let p = &pairs[0];
    assert!((p.angle - tilt).abs() < 1e-9, "{}", p.angle);
    // Measured along the bisector at the overlap's centre, half-way up.
    assert!((p.separation - 0.055).abs() < 1e-3, "{}", p.separation);
    let points = grasp_points(p, 0.02, 0.01).unwrap();
    assert!(!points.is_empty());
    for pt in &points {
        // Lower points span more: the faces lean in towards the top.
        let expected = 0.06 - 0.01 * pt.centre.z / 0.1;
        assert!(
            (pt.on_second.x - pt.on_first.x - expected).abs() < 1e-3,
            "{pt:?}"
        );
    }
}

#[test]
fn a_home_posture_inside_the_table_is_refused() {
    // A table top 2.5 cm above the palm at home: the hand starts inside the slab.
    let high = Table::new(0.1, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
    let nominal = scene_of(&Object::load("box").unwrap()).pose();
    let scene = Scene::new(high, Object::load("box").unwrap(), nominal).unwrap();
    let e = generate(&scene, &Robot::wam_bh8(), &small_config()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("home posture"), "{e}");
}
