//! The experiment runner on the point robot: determinism, outputs, causes.

use std::path::Path;
use std::sync::Arc;
use wrt::belief::{AxisConfig, Grid};
use wrt::experiment::{self, ExperimentParams, Level, summarise};
use wrt::policy::{ControllerKind, ControllerParams, Ending};
use wrt::probe::demo::Scenario;
use wrt::probe::models::{ProbeModels, ProbeSetup};

pub(super) fn setup() -> ProbeSetup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/demo.toml");
    let mut s: Scenario = wrt::config::load_toml(&path).unwrap();
    // a coarser grid keeps the debug-build test quick
    s.grid.x = AxisConfig {
        resolution: 0.01,
        half_extent: 0.1,
    };
    s.grid.y = s.grid.x;
    s.grid.theta = AxisConfig {
        resolution: 0.1,
        half_extent: 0.5,
    };
    let grid = Arc::new(Grid::new(&s.grid).unwrap());
    ProbeSetup {
        models: ProbeModels::new(s.world, s.probes, grid.clone(), s.sensor).unwrap(),
        grid,
        estimate: s.prior.mean,
        prune_below: s.prune_below,
        reading_noise: s.reading_noise,
    }
}

pub(super) fn params(seed: u64) -> ExperimentParams {
    let [a, b, ..] = Level::paper();
    ExperimentParams {
        levels: vec![a, b],
        controllers: vec![
            ControllerKind::PerfectInfo,
            ControllerKind::OpenLoop,
            ControllerKind::Robust,
            ControllerKind::RobustIg,
        ],
        trials: 6,
        seed,
        controller: ControllerParams {
            selection: wrt::policy::SelectionParams {
                delta: wrt::belief::Delta::new(0.1).unwrap(),
                failure_penalty: 1.0,
                goals_inform: false,
            },
            max_attempts: 6,
        },
        guarded_script: None,
        lookahead: None,
    }
}

#[test]
fn same_seed_same_csv_and_outputs_are_valid() {
    let s = setup();
    let dir = tempfile::tempdir().unwrap();
    let run = |seed, name: &str| {
        let records = experiment::run(&s, &params(seed), &|_| {}).unwrap();
        let path = dir.path().join(name);
        experiment::write_trials_csv(&path, &records).unwrap();
        (records, std::fs::read(&path).unwrap())
    };
    let (records, a) = run(1, "a.csv");
    let (_, b) = run(1, "b.csv");
    let (_, c) = run(2, "c.csv");
    assert_eq!(a, b, "same seed, different CSV");
    assert_ne!(a, c, "another seed should draw other poses");
    assert_eq!(records.len(), 2 * 4 * 6);
    let text = String::from_utf8(a).unwrap();
    assert_eq!(text.lines().count(), 1 + records.len());
    assert!(
        text.lines()
            .next()
            .unwrap()
            .starts_with("controller,level,trial,true_x")
    );

    let summaries = summarise(&records);
    assert_eq!(summaries.len(), 8);
    let png = dir.path().join("chart.png");
    experiment::bar_chart_png(&png, "point robot", &params(1).levels, &summaries).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let info = decoder.read_info().unwrap().info().clone();
    assert_eq!((info.width, info.height), (1000, 560));
    let decisions = dir.path().join("decisions.csv");
    experiment::write_decisions_csv(&decisions, &records).unwrap();
    let lines = std::fs::read_to_string(&decisions).unwrap().lines().count();
    let total: usize = records.iter().map(|r| r.executions).sum();
    assert_eq!(lines, 1 + total);
}

#[test]
fn the_shared_opening_decision_changes_no_trial() {
    let s = setup();
    let p = params(4);
    let records = experiment::run(&s, &p, &|_| {}).unwrap();
    let mut robust = 0;
    for r in &records {
        let alone = experiment::run_trial(&s, &p, r.level, r.controller, r.trial).unwrap();
        let without_times = |r: &experiment::TrialRecord| experiment::TrialRecord {
            decide_seconds: vec![],
            ..r.clone()
        };
        assert_eq!(without_times(r), without_times(&alone), "{r:?}");
        assert_eq!(r.decide_seconds.len(), alone.decide_seconds.len());
        if matches!(
            r.controller,
            ControllerKind::Robust | ControllerKind::RobustIg
        ) {
            robust += 1;
        }
    }
    assert_eq!(robust, 2 * 2 * 6);
}

#[test]
fn trials_are_paired_and_failures_carry_causes() {
    let records = experiment::run(&setup(), &params(3), &|_| {}).unwrap();
    for r in &records {
        let twin = records
            .iter()
            .find(|o| {
                o.level == r.level
                    && o.trial == r.trial
                    && o.controller == ControllerKind::PerfectInfo
            })
            .unwrap();
        assert_eq!(
            (r.true_x, r.true_y, r.true_theta),
            (twin.true_x, twin.true_y, twin.true_theta)
        );
        assert_eq!(r.success, r.ending == Ending::Success);
        if r.controller == ControllerKind::PerfectInfo {
            // the goal probe placed at the true pose always touches the face centre
            assert!(r.success, "{r:?}");
        }
        if matches!(
            r.controller,
            ControllerKind::PerfectInfo | ControllerKind::OpenLoop
        ) {
            assert_eq!(r.executions, 1);
        }
    }
    let failures = records.iter().filter(|r| !r.success).count();
    assert!(failures > 0, "open loop at 3 cm should miss sometimes");
}

/// No trial is redrawn or dropped: at a level wider than the belief grid, every trial runs with
/// the level's one draw as its true pose, wherever it fell; the records say which lie off the
/// grid, the summaries count them among the trials, and they are scored as they end (perfect
/// information, placed at the true pose, succeeds there too: the true world holds the object
/// anywhere).
#[test]
fn true_poses_off_the_belief_grid_are_kept_run_and_reported() {
    let s = setup();
    let mut p = params(5);
    p.levels = vec![Level::paper()[3]];
    p.controllers = vec![ControllerKind::PerfectInfo, ControllerKind::OpenLoop];
    p.trials = 20;
    let records = experiment::run(&s, &p, &|_| {}).unwrap();
    assert_eq!(records.len(), 2 * 20);
    for r in &records {
        let pose =
            experiment::sample_true_pose(&s.estimate, &p.levels[0], p.seed, 0, r.trial).unwrap();
        assert_eq!(
            (r.true_x, r.true_y, r.true_theta),
            (pose.x, pose.y, pose.theta)
        );
        assert_eq!(r.on_grid, s.grid.locate(&pose).is_some(), "{r:?}");
    }
    let off: Vec<_> = records
        .iter()
        .filter(|r| !r.on_grid && r.controller == ControllerKind::PerfectInfo)
        .collect();
    assert!(
        !off.is_empty() && off.len() < 20,
        "{} off the grid",
        off.len()
    );
    assert!(off.iter().all(|r| r.success), "{off:?}");
    for sm in summarise(&records) {
        let mine = |r: &&experiment::TrialRecord| r.controller == sm.controller && !r.on_grid;
        assert_eq!(sm.trials, 20);
        assert_eq!(sm.off_grid, off.len());
        let won = records.iter().filter(mine).filter(|r| r.success).count();
        assert_eq!(sm.off_grid_successes, won);
    }
}

#[test]
fn bad_parameters_are_refused() {
    let s = setup();
    let mut p = params(1);
    p.trials = 0;
    assert_eq!(
        experiment::run(&s, &p, &|_| {}).unwrap_err().kind(),
        wrt::ErrorKind::InvalidConfig
    );
    let mut p = params(1);
    p.controllers.push(ControllerKind::GuardedScript);
    let e = experiment::run(&s, &p, &|_| {}).unwrap_err();
    assert!(e.to_string().contains("GuardedScript"), "{e}");
    let mut p = params(1);
    p.levels[0].std_xy = -0.01;
    let e = experiment::run(&s, &p, &|_| {}).unwrap_err();
    assert!(e.to_string().contains("std_xy"), "{e}");
}

#[test]
fn controller_names_agree_with_config_and_command_line_spellings() {
    for k in ControllerKind::ALL {
        assert_eq!(serde_json::to_value(k).unwrap(), k.name());
        assert_eq!(k.name().parse::<ControllerKind>().unwrap(), k);
    }
    let e = "robust_ig".parse::<ControllerKind>().unwrap_err();
    assert_eq!(e.kind(), wrt::ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("robust-ig"), "{e}");
}

/// The trial CSV of seed 1 (both selection readings, and the two controllers beyond the paper)
/// against the golden files recorded before the robust controller became step-wise
/// (`policy::Robust`), and for the lookahead and goal-directed controllers when they were
/// built: a refactor must not change a single bit. `WRT_BLESS=1` rewrites them (only for an
/// intended change of behaviour).
#[test]
fn experiment_records_equal_the_golden_files() {
    let s = setup();
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    for (goals_inform, beyond_the_paper, name) in [
        (false, false, "probe_experiment_seed1.csv"),
        (true, false, "probe_experiment_seed1_goals_inform.csv"),
        (true, true, "probe_experiment_seed1_beyond_the_paper.csv"),
    ] {
        let mut p = params(1);
        p.controller.selection.goals_inform = goals_inform;
        if beyond_the_paper {
            p.controllers = vec![ControllerKind::Lookahead, ControllerKind::GoalDirected];
            p.lookahead = Some(wrt::policy::LookaheadParams {
                depth: 2,
                execution_cost: 0.01,
                branch_below: 0.01,
            });
        }
        let records = experiment::run(&s, &p, &|_| {}).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        experiment::write_trials_csv(&path, &records).unwrap();
        let got = std::fs::read_to_string(&path).unwrap();
        let want_path = golden.join(name);
        if std::env::var_os("WRT_BLESS").is_some() {
            std::fs::create_dir_all(&golden).unwrap();
            std::fs::write(&want_path, &got).unwrap();
        }
        let want = std::fs::read_to_string(&want_path)
            .unwrap_or_else(|e| panic!("{}: {e}", want_path.display()));
        assert_eq!(got, want, "{name} differs from the golden file");
    }
}

#[test]
fn ending_names_are_the_csv_spellings() {
    for e in [
        Ending::Success,
        Ending::WrongGrasp,
        Ending::Knocked,
        Ending::Infeasible,
        Ending::GaveUp,
        Ending::ImpossibleObservation,
    ] {
        assert_eq!(serde_json::to_value(e).unwrap(), e.name());
    }
}

/// The point-robot setup claiming to support every controller, to reach the checks behind
/// `supports`.
struct EveryController(ProbeSetup);

impl experiment::Setup for EveryController {
    type Models = ProbeModels;
    type World = wrt::probe::models::ProbeTrueWorld;

    fn models(&self) -> &ProbeModels {
        self.0.models()
    }
    fn grid(&self) -> &Arc<Grid> {
        self.0.grid()
    }
    fn estimate(&self) -> wrt::world::Pose2 {
        self.0.estimate()
    }
    fn prune_below(&self) -> f64 {
        self.0.prune_below()
    }
    fn world(&self, p: wrt::world::Pose2, seed: u64) -> wrt::Result<Self::World> {
        self.0.world(p, seed)
    }
    fn supports(&self, _: ControllerKind) -> bool {
        true
    }
}

#[test]
fn the_guarded_script_needs_a_script_and_a_world_that_runs_it() {
    use wrt::policy::{GuardedScript, ScriptConfig};
    let s = EveryController(setup());
    let mut p = params(1);
    p.controllers = vec![ControllerKind::GuardedScript];
    let e = experiment::run(&s, &p, &|_| {}).unwrap_err();
    assert_eq!(e.kind(), wrt::ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("guarded_script"), "{e}");
    // the point robot's world keeps the default: it cannot run a script
    let cfg: ScriptConfig = toml::from_str("steps = [{ close = true }]").unwrap();
    p.guarded_script = Some(GuardedScript::new(&cfg, "test").unwrap());
    let e = experiment::run(&s, &p, &|_| {}).unwrap_err();
    assert_eq!(e.kind(), wrt::ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("cannot run a guarded script"), "{e}");
}
