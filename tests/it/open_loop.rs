//! The open-loop controllers' choice of goal WRT: the first one feasible at the placement.

use std::sync::Arc;
use wrt::belief::{
    AxisConfig, Belief, CellIndex, Grid, GridConfig, Observation, ObservationFn, SensorModel,
    TabulatedObservationFn,
};
use wrt::policy::{Ending, Executed, TrueWorld, WrtModels, run_open_loop};
use wrt::policy::{Outcome, ResultFn, Role, TabulatedResultFn};
use wrt::world::Pose2;

/// Two goal WRTs over a one-axis grid; the first is infeasible for x > 0.
struct TwoGoals {
    roles: Vec<Role>,
    omega: TabulatedObservationFn,
    result: TabulatedResultFn,
    sensor: SensorModel,
}

#[derive(Clone, Copy)]
struct Placed<'a>(&'a TwoGoals);

impl ObservationFn for Placed<'_> {
    fn observations(&self) -> &[Observation] {
        self.0.omega.observations()
    }
    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.0.omega.nominal_index(cell)
    }
}

impl ResultFn for Placed<'_> {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        self.0.result.outcome(cell)
    }
}

impl WrtModels for TwoGoals {
    type Placed<'a> = Placed<'a>;
    fn roles(&self) -> &[Role] {
        &self.roles
    }
    fn placed(&self, _wrt: usize, _e: &Pose2) -> Placed<'_> {
        Placed(self)
    }
    fn feasible(&self, wrt: usize, e: &Pose2) -> bool {
        wrt != 0 || e.x <= 0.0
    }
    fn sensor(&self) -> &SensorModel {
        &self.sensor
    }
}

/// Records which WRT it was asked to run; every run reaches the goal.
struct Recorder(Vec<usize>);

impl TrueWorld for Recorder {
    fn execute(&mut self, wrt: usize, _e: &Pose2) -> wrt::Result<Executed> {
        self.0.push(wrt);
        Ok(Executed {
            observation: Observation::new(0, vec![0.0]).unwrap(),
            outcome: Outcome::Ended { goal: true },
        })
    }
}

fn setup() -> (TwoGoals, Belief) {
    let axis = |half: f64| AxisConfig {
        resolution: 0.01,
        half_extent: half,
    };
    let grid = Arc::new(
        Grid::new(&GridConfig {
            nominal: Pose2::new(0.0, 0.0, 0.0),
            x: axis(0.02),
            y: axis(0.0),
            theta: axis(0.0),
        })
        .unwrap(),
    );
    let n = grid.len();
    let models = TwoGoals {
        roles: vec![Role::Goal, Role::Goal],
        omega: TabulatedObservationFn::from_fn(n, |_| Observation::new(0, vec![0.0]).unwrap()),
        result: TabulatedResultFn::new(vec![Outcome::Ended { goal: true }; n], n).unwrap(),
        sensor: SensorModel {
            sigma: vec![0.01],
            sensors: 0,
            error_rate: 0.0,
            cutoff: f64::INFINITY,
            failed_likelihood: 0.0,
        },
    };
    (models, Belief::uniform(grid, 0.0).unwrap())
}

#[test]
fn open_loop_runs_the_first_goal_wrt_where_it_is_feasible() {
    let (models, b) = setup();
    let mut world = Recorder(vec![]);
    let ep = run_open_loop(&models, &mut world, b, &Pose2::new(-0.01, 0.0, 0.0)).unwrap();
    assert_eq!(world.0, vec![0]);
    assert_eq!(ep.ending, Ending::Success);
}

#[test]
fn open_loop_falls_back_to_the_next_goal_wrt_where_the_first_is_infeasible() {
    let (models, b) = setup();
    let mut world = Recorder(vec![]);
    let ep = run_open_loop(&models, &mut world, b, &Pose2::new(0.01, 0.0, 0.0)).unwrap();
    assert_eq!(world.0, vec![1]);
    assert_eq!(ep.decisions[0].planned.wrt, 1);
    assert_eq!(ep.ending, Ending::Success);
}
