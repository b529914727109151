//! Controller 3, the guarded script, on the simulated arm: hand-checked runs of the shipped
//! scripts and bad script configs.

use crate::support::shipped_scene;
use std::collections::BTreeMap;
use std::path::Path;
use wrt::ErrorKind;
use wrt::model::arm_outcome::outcome;
use wrt::model::arm_script::run_script;
use wrt::policy::Outcome as Result_;
use wrt::policy::{GuardedScript, ScriptConfig, ScriptEnd, ScriptRun};
use wrt::sim::{Environment, Simulator, Trajectory};
use wrt::world::{Object, Pose2, Scene, Table};
use wrt::wrt::{Library, Wrt};

/// The estimate every case places the script at: the nominal pose of config/scene.toml.
fn estimate() -> Pose2 {
    shipped_scene().pose
}

fn manifest(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

#[derive(serde::Deserialize)]
struct Scripts {
    guarded_script: BTreeMap<String, ScriptConfig>,
}

/// The shipped script of `object` (the `[guarded_script]` tables of config/experiment.toml).
fn shipped_script(object: &str) -> GuardedScript {
    let text = std::fs::read_to_string(manifest("config/experiment.toml")).unwrap();
    let all: toml::Table = toml::from_str(&text).unwrap();
    let scripts: Scripts = toml::Value::Table(all).try_into().unwrap();
    GuardedScript::new(&scripts.guarded_script[object], object).unwrap()
}

struct Case {
    sim: Simulator,
    scene: Scene,
    goal: Wrt,
}

impl Case {
    fn new(object: &str) -> Case {
        let sc = shipped_scene();
        let table = Table::try_from(sc.table).unwrap();
        let lib = Library::load(&manifest(&format!("config/wrts/{object}.toml"))).unwrap();
        Case {
            sim: Simulator::wam_bh8(),
            scene: Scene::new(table, Object::load(object).unwrap(), sc.pose).unwrap(),
            goal: lib.goals().next().unwrap().clone(),
        }
    }

    fn height(&self) -> f64 {
        self.scene.table().height()
    }

    fn env(&self, truth: &Pose2) -> Environment {
        Environment::from_scene_at(&self.scene, truth).unwrap()
    }

    /// The script placed at `e` with the object really at `truth`.
    fn script(&self, script: &GuardedScript, e: &Pose2, truth: &Pose2) -> ScriptRun {
        let h = self.height();
        run_script(
            &self.sim,
            &self.env(truth),
            &self.goal,
            script,
            e,
            h,
            &truth.to_isometry(h),
        )
        .unwrap()
    }

    /// The goal WRT open loop at the estimate, for contrast.
    fn open_loop(&self, truth: &Pose2) -> Result_ {
        let h = self.height();
        let t = Trajectory::from_wrt(&self.goal, &estimate(), h).unwrap();
        let exec = self.sim.execute(&t, &self.env(truth)).unwrap();
        outcome(&exec, &self.goal, &truth.to_isometry(h))
    }

    /// The intended final tool position of the goal WRT, object frame.
    fn intended(&self) -> nalgebra::Vector3<f64> {
        self.goal.via.last().unwrap().isometry().translation.vector
    }
}

#[test]
fn the_pitcher_script_at_the_true_pose_touches_twice_and_grasps_the_handle() {
    let c = Case::new("pitcher");
    let run = c.script(&shipped_script("pitcher"), &estimate(), &estimate());
    assert_eq!(run.end, ScriptEnd::Closed { goal: true }, "{run:?}");
    // the +y move ends on F3 against the handle, the -x move on F3 against the body
    assert_eq!(run.touched, vec![1, 3]);
    let miss = (run.final_position - c.intended()).norm();
    assert!(miss < 1e-3, "ends {miss} m from the intended grasp");
}

#[test]
fn the_pitcher_script_corrects_an_offset_the_open_loop_grasp_misses() {
    let c = Case::new("pitcher");
    let truth = estimate().compose(&Pose2::new(0.02, -0.025, 0.0));
    assert_ne!(c.open_loop(&truth), Result_::Ended { goal: true });
    let run = c.script(&shipped_script("pitcher"), &estimate(), &truth);
    assert_eq!(run.end, ScriptEnd::Closed { goal: true }, "{run:?}");
    assert_eq!(run.touched, vec![1, 3]);
    // both touches measured the error: the hand ends where the grasp wants it, to the
    // precision of the sweeps
    let miss = (run.final_position - c.intended()).norm();
    assert!(miss < 1e-3, "ends {miss} m from the intended grasp");
}

#[test]
fn the_pitcher_script_cannot_correct_a_rotation_beyond_the_goal_tolerance() {
    let c = Case::new("pitcher");
    let truth = estimate().compose(&Pose2::new(0.0, 0.0, 0.25));
    let run = c.script(&shipped_script("pitcher"), &estimate(), &truth);
    // the hand keeps the estimate's orientation, 0.25 rad off the handle's, beyond the goal's
    // 0.15 rad: whatever the touches do, the grasp cannot satisfy the predicate
    assert!(
        !matches!(run.end, ScriptEnd::Closed { goal: true }),
        "{run:?}"
    );
}

#[test]
fn the_box_script_centres_the_hand_across_the_box() {
    let c = Case::new("box");
    let script = shipped_script("box");
    let run = c.script(&script, &estimate(), &estimate());
    assert_eq!(run.end, ScriptEnd::Closed { goal: true }, "{run:?}");
    assert_eq!(run.touched, vec![1]);
    let truth = estimate().compose(&Pose2::new(0.025, 0.01, 0.0));
    assert_ne!(c.open_loop(&truth), Result_::Ended { goal: true });
    let run = c.script(&script, &estimate(), &truth);
    assert_eq!(run.end, ScriptEnd::Closed { goal: true }, "{run:?}");
    // x is measured by the touch; y is not, and stays 1 cm off
    let off = run.final_position - c.intended();
    assert!(
        off.x.abs() < 1e-3 && (off.y.abs() - 0.01).abs() < 1e-3,
        "{off:?}"
    );
}

#[test]
fn a_pregrasp_out_of_reach_is_infeasible_before_any_step() {
    let c = Case::new("box");
    let far = Pose2::new(1.6, 0.0, 0.0);
    let run = c.script(&shipped_script("box"), &far, &estimate());
    assert_eq!(run.end, ScriptEnd::Infeasible { step: None });
    assert_eq!(run.end.ending(), wrt::policy::Ending::Infeasible);
}

fn parse(text: &str) -> wrt::Result<GuardedScript> {
    let cfg: ScriptConfig = wrt::config::parse_toml(text, "test.toml")?;
    GuardedScript::new(&cfg, "test.toml: guarded_script.box")
}

#[test]
fn a_touch_on_a_move_that_expects_none_abandons_the_script() {
    let c = Case::new("box");
    let script = parse(
        "steps = [{ move = [0.0, 0.0, -0.16] }, { move = [-0.06, 0.0, 0.0] }, { close = true }]",
    )
    .unwrap();
    let run = c.script(&script, &estimate(), &estimate());
    assert_eq!(run.end, ScriptEnd::UnexpectedTouch { step: Some(1) });
    assert_eq!(run.end.ending(), wrt::policy::Ending::GaveUp);
}

#[test]
fn bad_scripts_are_refused_naming_the_step_and_field() {
    let err = |text: &str| parse(text).unwrap_err();
    let e = err("steps = [{ close = true, speed = 3 }]");
    assert_eq!(e.kind(), ErrorKind::Parse);
    assert!(e.to_string().contains("speed"), "{e}");
    // 7 cm written in millimetres
    let e = err("steps = [{ move = [0.0, 70.0, 0.0], until_touch = true }, { close = true }]");
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    let m = e.to_string();
    assert!(
        m.contains("guarded_script.box: steps[0].move") && m.contains("millimetres"),
        "{m}"
    );
    let e = err("steps = [{ move = [0.0, 0.01, 0.0] }, { back_off = 6.5 }, { close = true }]");
    assert!(e.to_string().contains("steps[1].back_off"), "{e}");
    let cases = [
        (
            "steps = [{ back_off = 0.01 }, { close = true }]",
            "steps[0].back_off",
        ),
        (
            "steps = [{ move = [0.0, 0.01, 0.0] }, { back_off = -0.01 }, { close = true }]",
            "positive",
        ),
        (
            "steps = [{ close = true }, { move = [0.0, 0.01, 0.0] }]",
            "last step",
        ),
        ("steps = [{ move = [0.0, 0.01, 0.0] }]", "must end with"),
        (
            "steps = [{ move = [0.0, 0.01, 0.0], back_off = 0.01 }, { close = true }]",
            "exactly one",
        ),
        (
            "steps = [{ back_off = 0.01, until_touch = true }, { close = true }]",
            "until_touch",
        ),
        ("steps = [{ close = false }]", "steps[0].close"),
        (
            "steps = [{ move = [0.0, nan, 0.0] }, { close = true }]",
            "finite",
        ),
    ];
    for (text, needle) in cases {
        let e = err(text);
        assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{text}");
        assert!(e.to_string().contains(needle), "{text}: {e}");
    }
}

#[test]
fn a_script_survives_a_serde_round_trip() {
    let s = shipped_script("pitcher");
    let text = toml::to_string(&s).unwrap();
    let back: GuardedScript = toml::from_str(&text).unwrap();
    assert_eq!(back, s);
    assert_eq!(s.steps().len(), 7);
}
