//! The arm's off-line tables: agreement with direct simulation, the goal predicate, the
//! likelihood of a simulated contact, and the cache.

use crate::support::shipped_scene;
use std::path::Path;
use std::sync::{Arc, OnceLock};
use wrt::belief::{AxisConfig, GaussianLikelihood, Grid, GridConfig, Likelihood, ObservationFn};
use wrt::model::RelativeTable;
use wrt::model::cache::{self, CacheKey, Miss};
use wrt::model::{self, ObservationSpec, arm_outcome};
use wrt::policy::{Outcome, ResultFn};
use wrt::sim::{Environment, Simulator, Trajectory};
use wrt::world::{Object, Pose2, Scene, Table};
use wrt::wrt::{Library, Wrt};

const SPEC: ObservationSpec = ObservationSpec {
    position_quantum: 0.001,
    angle_quantum: 0.01,
};

/// The nominal object pose of the shipped `config/scene.toml`: the reference every table here
/// is built at.
fn nominal() -> Pose2 {
    shipped_scene().pose
}

/// The shipped scene's table with the pitcher at the nominal pose.
fn scene() -> Scene {
    let sc = shipped_scene();
    let table = Table::try_from(sc.table).unwrap();
    Scene::new(table, Object::load("pitcher").unwrap(), sc.pose).unwrap()
}

fn handle_grasp() -> Wrt {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/wrts/pitcher.toml");
    Library::load(&path)
        .unwrap()
        .get("handle_grasp")
        .unwrap()
        .clone()
}

/// 1 cm and 0.05 rad cells, +-2 cm and +-0.1 rad: 5 x 5 x 5 relative transforms.
fn grid(nominal: Pose2) -> Grid {
    let xy = AxisConfig {
        resolution: 0.01,
        half_extent: 0.02,
    };
    Grid::new(&GridConfig {
        nominal,
        x: xy,
        y: xy,
        theta: AxisConfig {
            resolution: 0.05,
            half_extent: 0.1,
        },
    })
    .unwrap()
}

fn table() -> &'static (Simulator, Scene, Wrt, RelativeTable) {
    static T: OnceLock<(Simulator, Scene, Wrt, RelativeTable)> = OnceLock::new();
    T.get_or_init(|| {
        let (sim, scene, wrt) = (Simulator::wam_bh8(), scene(), handle_grasp());
        let t = model::build_table(
            &sim,
            &scene,
            &wrt,
            &nominal(),
            &SPEC,
            grid(Pose2::IDENTITY),
            &|_| {},
        )
        .unwrap();
        (sim, scene, wrt, t)
    })
}

#[test]
fn relative_table_agrees_with_direct_simulation_where_the_assumption_holds() {
    let (sim, scene, wrt, rel) = table();
    let cells = grid(nominal());
    let h = scene.table().height();
    // estimates near the reference, unrotated, on the grid, each with two true cells whose
    // e^-1 w is a table cell (cell = 25 ix + 5 iy + itheta, index 2 the nominal)
    for (e_cell, w_cells) in [
        (0u32, [0u32, 50]),
        (31, [7, 63]),
        (62, [14, 76]),
        (93, [89, 110]),
        (124, [73, 112]),
    ] {
        let e = cells.center(e_cell);
        let e = Pose2::new(e.x, e.y, 0.0);
        let placed = rel.placed(&cells, e);
        let traj = Trajectory::from_wrt(wrt, &e, h).unwrap();
        for w_cell in w_cells {
            let w = cells.center(w_cell);
            assert!(
                rel.grid().locate(&e.relative(&w)).is_some(),
                "e {e:?} w {w:?}: e^-1 w is off the table's grid"
            );
            let exec = sim
                .execute(&traj, &Environment::from_scene_at(scene, &w).unwrap())
                .unwrap();
            let tool = sim.robot().tool_pose(&exec.joints);
            let direct = SPEC.observe(&exec, &tool, &e.to_isometry(h));
            // equal up to one quantum: forward kinematics of the stopping joints carries the
            // inverse kinematics' 1e-9 m error, which can tip a value across a rounding edge
            let tabled = placed.nominal(w_cell);
            assert_eq!(tabled.touched(), direct.touched(), "e {e:?} w {w:?}");
            for (k, (a, b)) in tabled.values().iter().zip(direct.values()).enumerate() {
                let quantum = if k < 3 {
                    SPEC.position_quantum
                } else {
                    SPEC.angle_quantum
                };
                assert!(
                    (a - b).abs() <= quantum * (1.0 + 1e-9),
                    "e {e:?} w {w:?}: {tabled:?} vs {direct:?}"
                );
            }
            assert_eq!(
                placed.outcome(w_cell),
                arm_outcome::outcome(&exec, wrt, &w.to_isometry(h))
            );
        }
    }
}

#[test]
fn goal_predicate_by_hand() {
    let (sim, scene, wrt, _) = table();
    let h = scene.table().height();
    let traj = Trajectory::from_wrt(wrt, &nominal(), h).unwrap();
    let run = |w: Pose2| {
        let exec = sim
            .execute(&traj, &Environment::from_scene_at(scene, &w).unwrap())
            .unwrap();
        arm_outcome::outcome(&exec, wrt, &w.to_isometry(h))
    };
    // on target: F1 and F3 pinch the bar, the tool ends where the WRT says
    assert_eq!(run(nominal()), Outcome::Ended { goal: true });
    // 3 cm towards the body: the hand completes but ends 3 cm from the intended grasp
    let off = |x, y| nominal().compose(&Pose2::new(x, y, 0.0));
    assert_eq!(run(off(-0.03, 0.0)), Outcome::Ended { goal: false });
    // 3 cm away and 2 cm aside: a finger lands on the bar's top and stops the descent
    assert_eq!(run(off(0.03, 0.02)), Outcome::Ended { goal: false });
}

#[test]
fn a_simulated_contact_is_most_likely_at_its_own_cell() {
    let (sim, scene, wrt, rel) = table();
    let cells = Arc::new(grid(nominal()));
    let h = scene.table().height();
    let sensor = model::sensor_model(0.003, 0.05, 0.02, 5.0, 0.01);
    let traj = Trajectory::from_wrt(wrt, &nominal(), h).unwrap();
    let placed = rel.placed(&cells, nominal());
    for true_cell in [12u32, 60, 87, 111] {
        let w = cells.center(true_cell);
        let exec = sim
            .execute(&traj, &Environment::from_scene_at(scene, &w).unwrap())
            .unwrap();
        let tool = sim.robot().tool_pose(&exec.joints);
        let o = SPEC.observe(&exec, &tool, &nominal().to_isometry(h));
        let l = GaussianLikelihood::new(&placed, &sensor, &o).unwrap();
        let best = (0..cells.len() as u32)
            .map(|c| l.likelihood(c))
            .fold(0.0, f64::max);
        assert!(best > 0.0);
        assert_eq!(l.likelihood(true_cell), best, "cell {true_cell}");
    }
}

#[test]
fn a_corrupted_cache_is_detected_and_rebuilt() {
    let (_, _, _, rel) = table();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("handle_grasp.table");
    let mut key = CacheKey::new("relative-table");
    key.add_value("wrt", &handle_grasp()).unwrap();
    let mut builds = 0;
    let (first, miss) = cache::load_or_build(&path, &key, || {
        builds += 1;
        Ok(rel.clone())
    })
    .unwrap();
    assert_eq!((miss, builds), (Some(Miss::Absent), 1));
    let (again, miss) = cache::load_or_build(&path, &key, || -> wrt::Result<RelativeTable> {
        unreachable!()
    })
    .unwrap();
    assert_eq!((miss, &again), (None, &first));
    let mut bytes = std::fs::read(&path).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0xff;
    std::fs::write(&path, bytes).unwrap();
    let (rebuilt, miss) = cache::load_or_build(&path, &key, || {
        builds += 1;
        Ok(rel.clone())
    })
    .unwrap();
    assert!(matches!(miss, Some(Miss::Corrupt(_))), "{miss:?}");
    assert_eq!((builds, &rebuilt), (2, rel));
}

#[test]
fn the_shipped_tables_config_is_valid_and_bad_ones_are_named() {
    use wrt::model::tables::TablesConfig;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/tables.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let cfg: TablesConfig = wrt::config::parse_toml(&text, "tables.toml").unwrap();
    cfg.validate().unwrap();
    assert_eq!(cfg.relative_grid().unwrap().len(), 81 * 81 * 121);
    // the extent is derived: the tables reach as far as the belief grid, so every cell of the
    // prior is predicted at the first placement, at the nominal pose
    let belief = wrt::experiment::ExperimentConfig::built_in().unwrap().grid;
    for (table, grid) in [
        (cfg.relative.x, belief.x),
        (cfg.relative.y, belief.y),
        (cfg.relative.theta, belief.theta),
    ] {
        assert!(
            (table.half_extent - grid.half_extent).abs() < 1e-9,
            "{table:?} against the belief grid's {grid:?}"
        );
    }
    let edit = |from: &str, to: &str| {
        assert!(text.contains(from), "{from}");
        let t = text.replacen(from, to, 1);
        match wrt::config::parse_toml::<TablesConfig>(&t, "tables.toml") {
            Err(e) => e,
            Ok(c) => c.validate().unwrap_err(),
        }
    };
    for (from, to, needle) in [
        (
            "sigma = [0.004, 0.004, 0.004, 0.05, 0.05, 0.05]",
            "sigma = [0.004, 0.05]",
            "6 values",
        ),
        ("sensors = 10", "sensors = 9", "touched flags"),
        (
            "position_quantum = 0.001",
            "position_quantum = 0.0",
            "position_quantum",
        ),
        (
            "x = { resolution = 0.005",
            "x = { resolution = -0.005",
            "relative",
        ),
        ("cutoff = 5.0", "cutoff = 5.0\nspeed = 1", "speed"),
    ] {
        let e = edit(from, to);
        assert!(e.to_string().contains(needle), "{to}: {e}");
    }
}

#[test]
fn sensor_elements_name_their_bits() {
    for (bit, name) in model::SENSOR_ELEMENTS.iter().enumerate() {
        let sensor = wrt::robot::SensorId::from_element_name(name).unwrap();
        assert_eq!(model::sensor_bit(sensor), bit as u32, "{name}");
    }
}

#[test]
fn an_observation_from_the_reported_stop_is_the_tables_observation() {
    let (sim, scene, wrt, _) = table();
    let h = scene.table().height();
    let e = nominal().compose(&Pose2::new(0.01, -0.01, 0.05));
    let w = nominal().compose(&Pose2::new(0.015, 0.0, 0.02));
    let exec = sim
        .execute(
            &Trajectory::from_wrt(wrt, &e, h).unwrap(),
            &Environment::from_scene_at(scene, &w).unwrap(),
        )
        .unwrap();
    let stop = model::Stop::of(&exec);
    assert_eq!(stop.touched, model::touched_flags(&exec));
    let from_stop = model::observation_from_stop(&SPEC, sim.robot(), &stop, &e, h).unwrap();
    let tool = sim.robot().tool_pose(&exec.joints);
    assert_eq!(from_stop, SPEC.observe(&exec, &tool, &e.to_isometry(h)));

    let mut bad = stop;
    bad.joints[3] = f64::NAN;
    let err = model::observation_from_stop(&SPEC, sim.robot(), &bad, &e, h).unwrap_err();
    assert_eq!(err.kind(), wrt::ErrorKind::NonFiniteObservation, "{err}");
    let mut bad = stop;
    bad.proximal[1] = f64::INFINITY;
    let err = model::observation_from_stop(&SPEC, sim.robot(), &bad, &e, h).unwrap_err();
    assert!(err.to_string().contains("observation value 4"), "{err}");
}

/// Regression (pitcher, level 3, trial 85 of seed 1, which gave up): closing on the handle, F2's
/// angle changes by 0.7 rad within 2.5 mm (it closes on the handle or slips past it). The
/// reading from a true pose 4 mm off its cell's centre was impossible under that cell's centre
/// prediction; the one neighbour that allowed it had been ruled out by the first contact, so the
/// whole belief went to `failed`. Integrated over the cell, the true pose's own cell keeps the
/// reading possible. (Found with the nominal pose then at x = 0.55; the premise is asserted, so
/// the case is known to hold at the shipped pose.)
#[test]
fn regression_a_reading_that_changes_inside_a_cell_is_possible_at_the_true_cell() {
    let (sim, scene, wrt, _) = table();
    let h = scene.table().height();
    let centre = Pose2::new(0.0, 0.02, -0.31416);
    let fine = |resolution: f64, half_extent: f64| AxisConfig {
        resolution,
        half_extent,
    };
    // 5 mm / 2 degree relative transforms around the cell, as config/tables.toml has them
    let rel_grid = Grid::new(&GridConfig {
        nominal: centre,
        x: fine(0.005, 0.01),
        y: fine(0.005, 0.01),
        theta: fine(0.034907, 0.069814),
    })
    .unwrap();
    let rel = model::build_table(sim, scene, wrt, &nominal(), &SPEC, rel_grid, &|_| {}).unwrap();
    // the 1 cm / 3 degree belief cell at nominal * centre, and its neighbours
    let cells = Grid::new(&GridConfig {
        nominal: nominal().compose(&centre),
        x: fine(0.01, 0.01),
        y: fine(0.01, 0.01),
        theta: fine(0.05236, 0.05236),
    })
    .unwrap();
    let placed = rel.placed(&cells, nominal());
    let truth = nominal().compose(&Pose2::new(0.0044, 0.0219, -0.3054));
    let true_cell = cells.locate(&truth).unwrap();
    assert_eq!(true_cell, cells.nearest(&nominal().compose(&centre)));
    let exec = sim
        .execute(
            &Trajectory::from_wrt(wrt, &nominal(), h).unwrap(),
            &Environment::from_scene_at(scene, &truth).unwrap(),
        )
        .unwrap();
    let tool = sim.robot().tool_pose(&exec.joints);
    let o = SPEC.observe(&exec, &tool, &nominal().to_isometry(h));
    let sensor = model::sensor_model(0.004, 0.05, 0.02, 5.0, 0.01);
    // the bug's premise: the true cell's centre prediction rules the reading out
    let centre_only = sensor.likelihood(&o, placed.nominal(true_cell));
    assert_eq!(
        centre_only,
        0.0,
        "{:?} against {o:?}",
        placed.nominal(true_cell)
    );
    let l = GaussianLikelihood::new(&placed, &sensor, &o).unwrap();
    assert!(l.likelihood(true_cell) > 0.0, "{o:?}");
}
