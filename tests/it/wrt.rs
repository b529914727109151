//! WRT libraries: parsing, validation with clear errors, and placement tau(e).

use std::f64::consts::PI;
use wrt::ErrorKind;
use wrt::policy::Role;
use wrt::world::Pose2;
use wrt::wrt::Library;

const LIB: &str = r#"
object = "box"

[[wrt]]
name = "top_grasp"
role = "goal"
preshape = { spread = 0.0, proximal = [1.2, 1.2, 1.2] }
via = [
  { position = [0.0, 0.0, 0.35], rpy = [3.14159, 0.0, 0.0] },
  { position = [0.0, 0.0, 0.20], rpy = [3.14159, 0.0, 0.0] },
]
close = true
goal = { position_tolerance = 0.01, angle_tolerance = 0.1, contacts = ["f1_dist_pad"] }

[[wrt]]
name = "end_grasp"
role = "information"
preshape = { spread = 0.0, proximal = [1.2, 1.2, 1.2] }
via = [{ position = [0.0, 0.08, 0.30], rpy = [3.14159, 0.0, 0.0] }]
close = true
"#;

fn edited(from: &str, to: &str) -> wrt::Error {
    assert!(LIB.contains(from), "{from}");
    Library::parse(&LIB.replacen(from, to, 1), "box.toml").unwrap_err()
}

#[test]
fn a_valid_library_parses() {
    let lib = Library::parse(LIB, "box.toml").unwrap();
    assert_eq!(lib.wrts.len(), 2);
    assert_eq!(lib.get("end_grasp").unwrap().role, Role::Information);
    assert_eq!(lib.goals().count(), 1);
}

#[test]
fn unknown_field_is_a_parse_error_naming_file_and_key() {
    let e = edited("close = true\ngoal", "close = true\nspeed = 2\ngoal");
    assert_eq!(e.kind(), ErrorKind::Parse);
    assert!(
        e.to_string().contains("box.toml") && e.to_string().contains("speed"),
        "{e}"
    );
}

#[test]
fn millimetres_and_degrees_are_refused_with_the_unit_named() {
    let e = edited("[0.0, 0.0, 0.35]", "[0.0, 0.0, 350.0]");
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    let msg = e.to_string();
    assert!(
        msg.contains("top_grasp") && msg.contains("via[0].position") && msg.contains("millimetres"),
        "{msg}"
    );
    let e = edited(
        "rpy = [3.14159, 0.0, 0.0] },\n  { position = [0.0, 0.0, 0.20]",
        "rpy = [180.0, 0.0, 0.0] },\n  { position = [0.0, 0.0, 0.20]",
    );
    let msg = e.to_string();
    assert!(
        msg.contains("via[0].rpy") && msg.contains("degrees"),
        "{msg}"
    );
}

#[test]
fn structural_mistakes_are_named() {
    for (from, to, needle) in [
        (
            ", contacts = [\"f1_dist_pad\"] }",
            " }\nrole_typo = 1",
            "role_typo",
        ),
        (
            "goal = { position_tolerance = 0.01, angle_tolerance = 0.1, contacts = [\"f1_dist_pad\"] }",
            "",
            "needs a goal predicate",
        ),
        (
            "via = [{ position = [0.0, 0.08, 0.30], rpy = [3.14159, 0.0, 0.0] }]",
            "via = []",
            "at least one via-point",
        ),
        ("name = \"end_grasp\"", "name = \"top_grasp\"", "used twice"),
        (
            "position_tolerance = 0.01",
            "position_tolerance = -0.01",
            "position_tolerance",
        ),
        (
            "proximal = [1.2, 1.2, 1.2] }\nvia = [{",
            "proximal = [1.2, f64, 1.2] }\nvia = [{",
            "box.toml",
        ),
    ] {
        let e = edited(from, to);
        assert!(e.to_string().contains(needle), "{to}: {e}");
    }
}

#[test]
fn placement_is_the_object_frame_pose_carried_by_the_estimate() {
    let lib = Library::parse(LIB, "box.toml").unwrap();
    let w = lib.get("top_grasp").unwrap();
    let e = Pose2::new(0.6, -0.1, PI / 2.0);
    let placed = w.place(&e, -0.3);
    // the first via-point is 0.35 m above the object's origin, which sits at (0.6, -0.1, -0.3)
    let p = placed[0].translation.vector;
    assert!((p.x - 0.6).abs() < 1e-12 && (p.y + 0.1).abs() < 1e-12 && (p.z - 0.05).abs() < 1e-12);
    // seen from the estimate, the placed pose is the library's pose
    let back = e.to_isometry(-0.3).inverse() * placed[1];
    assert!((back.translation.vector - nalgebra::Vector3::new(0.0, 0.0, 0.2)).norm() < 1e-12);
}

#[test]
fn the_shipped_libraries_load_and_their_goal_grasps_work_at_the_nominal_pose() {
    use wrt::sim::{Environment, Simulator, Trajectory};
    use wrt::world::{Object, Scene, Table};
    let sim = Simulator::wam_bh8();
    for (object, goals, infos) in [("box", 1, 3), ("pitcher", 2, 3)] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("config/wrts/{object}.toml"));
        let lib = Library::load(&path).unwrap();
        assert_eq!(lib.object, object);
        assert_eq!(lib.goals().count(), goals, "{object}");
        assert_eq!(
            lib.wrts
                .iter()
                .filter(|w| w.role == Role::Information)
                .count(),
            infos,
            "{object}"
        );
        let nominal = Pose2::new(0.65, 0.0, 0.0);
        let table = Table::new(-0.35, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
        let scene = Scene::new(table, Object::load(object).unwrap(), nominal).unwrap();
        let env = Environment::from_scene(&scene).unwrap();
        for g in lib.goals() {
            let exec = sim
                .execute(&Trajectory::from_wrt(g, &nominal, -0.35).unwrap(), &env)
                .unwrap();
            let outcome = wrt::model::arm_outcome::outcome(&exec, g, &nominal.to_isometry(-0.35));
            assert_eq!(
                outcome,
                wrt::policy::Outcome::Ended { goal: true },
                "{object}: {}",
                g.name
            );
        }
    }
}
