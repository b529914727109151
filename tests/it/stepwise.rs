//! The step-wise robust controller (`policy::Robust`): on a three-cell toy whose every
//! decision is known by hand, driven step by step as a ROS node does and by `run_robust`; on the
//! point robot, calls out of order are refused.

use crate::support::{grid_with_cells, sensor};
use std::path::Path;
use std::sync::Arc;
use wrt::belief::{
    Belief, CellIndex, Delta, Grid, Observation, ObservationFn, SensorModel, TabulatedObservationFn,
};
use wrt::policy::{
    Conclusion, ControllerParams, Ending, Executed, Next, Robust, TrueWorld, WrtModels, run_robust,
};
use wrt::policy::{
    LookaheadParams, LookaheadWork, Mode, Outcome, ResultFn, Role, SelectionParams,
    TabulatedResultFn, lookahead, lookahead_work, run_robust_from,
};
use wrt::probe::demo::Scenario;
use wrt::probe::models::{ProbeModels, ProbeSetup};
use wrt::world::Pose2;

fn scenario() -> (ProbeModels, Belief, Scenario) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/demo.toml");
    let s: Scenario = wrt::config::load_toml(&path).unwrap();
    let grid = Arc::new(Grid::new(&s.grid).unwrap());
    let models =
        ProbeModels::new(s.world, s.probes.clone(), grid.clone(), s.sensor.clone()).unwrap();
    let prior = Belief::gaussian(grid, &s.prior, s.prune_below).unwrap();
    (models, prior, s)
}

fn params(max_attempts: usize) -> ControllerParams {
    ControllerParams {
        selection: SelectionParams {
            delta: Delta::new(0.1).unwrap(),
            failure_penalty: 1.0,
            goals_inform: false,
        },
        max_attempts,
    }
}

/// Three cells along x and two trajectories whose every outcome is known by hand: a goal grasp
/// that reaches the goal only when the object is in the cell it is placed at and observes
/// nothing, and an information probe that tells the three cells apart exactly. The probe
/// happens to end in a grasp when the object is in cell 2: only its role may keep that from
/// ending the episode. With `goal_observes`, the goal grasp's reading tells the cells apart as
/// the probe's does.
struct Toy {
    grid: Arc<Grid>,
    roles: Vec<Role>,
    sensor: SensorModel,
    goal_observes: bool,
}

const GOAL: usize = 0;
const PROBE: usize = 1;

struct ToyPlaced {
    omega: TabulatedObservationFn,
    result: TabulatedResultFn,
}

impl ObservationFn for ToyPlaced {
    fn observations(&self) -> &[Observation] {
        self.omega.observations()
    }
    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.omega.nominal_index(cell)
    }
}

impl ResultFn for ToyPlaced {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        self.result.outcome(cell)
    }
}

impl Toy {
    fn new() -> Toy {
        Toy {
            grid: grid_with_cells(3),
            roles: vec![Role::Goal, Role::Information],
            // noise-free: a reading other than a cell's nominal one is impossible there
            sensor: sensor(1.0, 0.0, 1e-6),
            goal_observes: false,
        }
    }

    /// The belief with `p[i]` on cell `i`.
    fn belief(&self, p: &[f64]) -> Belief {
        Belief::from_masses(self.grid.clone(), vec![0, 1, 2], p.to_vec(), 0.0, 0.0).unwrap()
    }
}

impl WrtModels for Toy {
    type Placed<'a> = ToyPlaced;
    fn roles(&self) -> &[Role] {
        &self.roles
    }
    fn placed(&self, wrt: usize, e: &Pose2) -> ToyPlaced {
        let n = self.grid.len();
        let at = self.grid.locate(e);
        let (values, goal): (Vec<f64>, Vec<bool>) = (0..n as CellIndex)
            .map(|c| match wrt {
                GOAL if self.goal_observes => (f64::from(c), Some(c) == at),
                GOAL => (0.0, Some(c) == at),
                _ => (f64::from(c), c == 2),
            })
            .unzip();
        ToyPlaced {
            omega: TabulatedObservationFn::from_fn(n, |c| {
                Observation::new(0, vec![values[c as usize]]).unwrap()
            }),
            result: TabulatedResultFn::new(
                goal.iter().map(|&goal| Outcome::Ended { goal }).collect(),
                n,
            )
            .unwrap(),
        }
    }
    fn feasible(&self, _wrt: usize, _e: &Pose2) -> bool {
        true
    }
    fn sensor(&self) -> &SensorModel {
        &self.sensor
    }
}

/// The object really in cell `truth`: each run returns the nominal reading and outcome there.
struct ToyWorld<'a> {
    models: &'a Toy,
    truth: CellIndex,
    runs: Vec<(usize, Pose2)>,
}

impl TrueWorld for ToyWorld<'_> {
    fn execute(&mut self, wrt: usize, e: &Pose2) -> wrt::Result<Executed> {
        self.runs.push((wrt, *e));
        let placed = self.models.placed(wrt, e);
        Ok(Executed {
            observation: placed.nominal(self.truth).clone(),
            outcome: placed.outcome(self.truth),
        })
    }
}

fn toy_params(max_attempts: usize) -> ControllerParams {
    ControllerParams {
        selection: SelectionParams {
            delta: Delta::new(0.1).unwrap(),
            failure_penalty: 1.0,
            goals_inform: false,
        },
        max_attempts,
    }
}

/// With information gathering, on the prior 0.5 / 0.3 / 0.2 and the object in cell 2: the goal
/// placed at cell 0 has P(goal) 0.5, outside the pre-image, so the probe runs first (at cell 0,
/// the most likely), with IG = H(prior); its reading leaves cell 2 alone; the probe's grasp at
/// cell 2 does not end the episode; the goal placed at cell 2 then has P(goal) 1 and succeeds.
#[test]
fn the_step_wise_controller_probes_then_grasps_where_the_probe_said() {
    let models = Toy::new();
    let centre = |c| models.grid.center(c);
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    let h_prior = -[0.5f64, 0.3, 0.2].iter().map(|p| p * p.ln()).sum::<f64>();
    let mut world = ToyWorld {
        models: &models,
        truth: 2,
        runs: vec![],
    };

    // the opening, decided by one controller and adopted by another, as the experiment does
    let opening = Robust::new(&models, toy_params(3), true)
        .next(&prior)
        .unwrap();
    let Next::Execute(first) = &opening else {
        panic!("{opening:?}")
    };
    assert_eq!((first.wrt, first.chosen_for), (PROBE, Role::Information));
    assert_eq!(first.placed_at, centre(0));
    assert!(
        (first.info_gain.unwrap() - h_prior).abs() < 1e-12,
        "{first:?}"
    );
    assert_eq!(first.info_gains.len(), 1);
    assert_eq!(first.info_gains[0].0, PROBE);
    assert!((first.goal_probability - 0.2).abs() < 1e-15);
    let mut ctl = Robust::new(&models, toy_params(3), true);
    ctl.adopt(&opening);
    assert_eq!((ctl.attempts(), ctl.pending()), (1, Some(PROBE)));

    let mut b = prior.clone();
    let got = world.execute(first.wrt, &first.placed_at).unwrap();
    assert_eq!(got.observation.values(), &[2.0]);
    ctl.update(&mut b, &got.observation).unwrap();
    assert_eq!(b.cells(), &[2]);
    assert_eq!(b.prob(2), 1.0);
    // the probe "reached the goal" in cell 2, with probability 1 under b, but it is a probe
    assert_eq!(ctl.observed(&b).unwrap(), Conclusion::Continue);
    assert_eq!(ctl.pending(), None);

    let Next::Execute(second) = ctl.next(&b).unwrap() else {
        panic!("the goal is in its pre-image")
    };
    assert_eq!((second.wrt, second.chosen_for), (GOAL, Role::Goal));
    assert_eq!(second.placed_at, centre(2));
    assert_eq!(second.goal_probability, 1.0);
    assert_eq!(second.failure_probability, 0.0);
    // a goal in its pre-image is chosen without scoring information
    assert_eq!(second.info_gain, None);
    assert!(second.info_gains.is_empty());
    assert_eq!(ctl.attempts(), 2);
    let got = world.execute(second.wrt, &second.placed_at).unwrap();
    assert_eq!(got.outcome, Outcome::Ended { goal: true });
    let before = b.clone();
    ctl.update(&mut b, &got.observation).unwrap();
    assert_eq!(b, before, "the grasp observes nothing");
    assert_eq!(ctl.observed(&b).unwrap(), Conclusion::GoalReached);

    // run_robust drives the same steps against the same world
    let mut fresh = ToyWorld {
        models: &models,
        truth: 2,
        runs: vec![],
    };
    let ep = run_robust(&models, &mut fresh, prior, &toy_params(3), true).unwrap();
    assert_eq!(ep.ending, Ending::Success);
    assert_eq!(fresh.runs, vec![(PROBE, centre(0)), (GOAL, centre(2))]);
    assert_eq!(fresh.runs, world.runs);
    assert_eq!(ep.information_actions(), 1);
    assert_eq!(ep.belief, b);
    assert_eq!(ep.decisions[0].entropy_after, 0.0);
    assert_eq!(ep.decisions[1].support_after, 1);
}

/// Without information gathering the controller retries the nominal grasp at the most likely
/// pose; an uninformative reading never moves it, so it gives up after the budget. A belief
/// confident in the wrong cell is believed a success that the world calls a wrong grasp.
#[test]
fn robust_execution_alone_retries_the_nominal_grasp_and_trusts_its_belief() {
    let models = Toy::new();
    let centre = |c| models.grid.center(c);
    let world = |models| ToyWorld {
        models,
        truth: 2,
        runs: vec![],
    };

    let mut w = world(&models);
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    let ep = run_robust(&models, &mut w, prior.clone(), &toy_params(3), false).unwrap();
    assert_eq!(ep.ending, Ending::GaveUp);
    assert_eq!(w.runs, vec![(GOAL, centre(0)); 3]);
    assert!(
        ep.decisions
            .iter()
            .all(|d| d.planned.goal_probability == 0.5)
    );
    assert_eq!(ep.belief, prior);

    let mut ctl = Robust::new(&models, toy_params(1), false);
    let Next::Execute(p) = ctl.next(&prior).unwrap() else {
        panic!("the nominal grasp is feasible")
    };
    assert_eq!((p.wrt, p.placed_at), (GOAL, centre(0)));
    assert_eq!(ctl.observed(&prior).unwrap(), Conclusion::Continue);
    assert_eq!(ctl.next(&prior).unwrap(), Next::Done(Ending::GaveUp));

    let mut w = world(&models);
    let confident = models.belief(&[0.95, 0.03, 0.02]);
    let ep = run_robust(&models, &mut w, confident, &toy_params(3), false).unwrap();
    assert_eq!(ep.ending, Ending::WrongGrasp);
    assert_eq!(w.runs, vec![(GOAL, centre(0))]);
}

#[test]
fn out_of_order_calls_are_refused_and_the_budget_holds() {
    let (models, prior, _) = scenario();
    let mut ctl = Robust::new(&models, params(1), false);
    let e = ctl.observed(&prior).unwrap_err();
    assert_eq!(e.kind(), wrt::ErrorKind::OutOfOrder);
    assert!(e.to_string().contains("Robust::observed"), "{e}");
    let mut b = prior.clone();
    let o = wrt::belief::Observation::new(1, vec![0.1]).unwrap();
    let e = ctl.update(&mut b, &o).unwrap_err();
    assert_eq!(e.kind(), wrt::ErrorKind::OutOfOrder);
    assert_eq!(b, prior, "a refused update leaves the belief");

    let Next::Execute(p) = ctl.next(&prior).unwrap() else {
        panic!("the nominal goal probe is always feasible")
    };
    assert_eq!(p.chosen_for, Role::Goal);
    assert_eq!(p.info_gain, None);
    assert_eq!(ctl.observed(&prior).unwrap(), Conclusion::Continue);
    assert_eq!(
        ctl.observed(&prior).unwrap_err().kind(),
        wrt::ErrorKind::OutOfOrder,
        "the decision was consumed"
    );
    // one attempt allowed, one made
    assert_eq!(ctl.next(&prior).unwrap(), Next::Done(Ending::GaveUp));
    let mut none = Robust::new(&models, params(0), true);
    assert_eq!(none.next(&prior).unwrap(), Next::Done(Ending::GaveUp));
}

#[test]
fn a_bad_failure_penalty_is_an_error_not_a_decision() {
    let (models, prior, _) = scenario();
    let mut p = params(3);
    p.selection.failure_penalty = f64::NAN;
    let e = Robust::new(&models, p, true).next(&prior).unwrap_err();
    assert_eq!(e.kind(), wrt::ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("failure_penalty"), "{e}");
}

/// The lookahead search on the toy, by hand, with execution cost k and prior 0.5 / 0.3 / 0.2
/// (w* = cell 0); a leaf is worth the best goal WRT run next, `P(goal) - k`. At depth 1 the
/// goal's reading tells nothing, so its posterior is the prior, outside the pre-image:
/// Q(goal) = -k + (0.5 - k). The probe's reading names the cell, where the goal then holds with
/// probability 1: Q(probe) = -k + (1 - k). At depths 2 and 3 a certain belief is worth 1 - k
/// (the grasp ends it), so the probe stays at 1 - 2k.
#[test]
fn the_lookahead_search_values_a_telling_probe_above_a_blind_grasp() {
    let models = Toy::new();
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    let delta = Delta::new(0.1).unwrap();
    let search = |b: &Belief, depth, k| {
        let la = LookaheadParams {
            depth,
            execution_cost: k,
            branch_below: 0.0,
        };
        lookahead(&models, b, delta, 1.0, la, &[]).unwrap().unwrap()
    };
    let k = 0.01;
    for depth in [1, 2, 3] {
        let plan = search(&prior, depth, k);
        assert_eq!(plan.wrt, PROBE, "depth {depth}");
        assert!(
            (plan.value - (1.0 - 2.0 * k)).abs() < 1e-12,
            "depth {depth}: {plan:?}"
        );
    }
    // In the goal's pre-image already (0.95 > 1 - delta): the grasp ends the episode at once,
    // worth 0.95 - k; probing first makes it certain, worth -k + (1 - k). The cost decides.
    let sure = models.belief(&[0.95, 0.05, 0.0]);
    let cheap = search(&sure, 2, 0.01);
    assert_eq!(cheap.wrt, PROBE);
    assert!((cheap.value - 0.98).abs() < 1e-12, "{cheap:?}");
    let dear = search(&sure, 2, 0.1);
    assert_eq!(dear.wrt, GOAL);
    assert!((dear.value - 0.85).abs() < 1e-12, "{dear:?}");
}

/// `lookahead_work` is the same search, counted: on the toy at depth 1 it places both
/// trajectories at `w*` and updates the 3-cell prior once per branch (the grasp's one reading,
/// the probe's three); each leaf places the goal at its posterior's `w*`, the grasp's branch
/// reusing the root's placement and the probe's three, searched in parallel each with its own
/// placements, once each: 2 + 3 placements. It chooses as `lookahead` does.
#[test]
fn lookahead_work_counts_the_search_and_changes_nothing() {
    let models = Toy::new();
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    let delta = Delta::new(0.1).unwrap();
    let la = LookaheadParams {
        depth: 1,
        execution_cost: 0.01,
        branch_below: 0.0,
    };
    let (choice, work) = lookahead_work(&models, &prior, delta, 1.0, la, &[]).unwrap();
    assert_eq!(
        choice,
        lookahead(&models, &prior, delta, 1.0, la, &[]).unwrap()
    );
    assert_eq!(
        work,
        LookaheadWork {
            placements: 5,
            updates: 4,
            updated_cells: 12,
        }
    );
}

#[test]
fn the_lookahead_controller_probes_then_grasps_and_succeeds() {
    let models = Toy::new();
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    let la = LookaheadParams {
        depth: 2,
        execution_cost: 0.01,
        branch_below: 0.01,
    };
    for truth in 0..3 {
        let mut world = ToyWorld {
            models: &models,
            truth,
            runs: vec![],
        };
        let episode = run_robust_from(
            &models,
            &mut world,
            prior.clone(),
            &toy_params(3),
            Mode::Lookahead(la),
            None,
        )
        .unwrap();
        assert_eq!(episode.ending, Ending::Success, "truth {truth}");
        let centre = models.grid.center(truth);
        assert_eq!(world.runs, [(PROBE, models.grid.center(0)), (GOAL, centre)]);
    }
}

#[test]
fn bad_search_parameters_are_refused_naming_the_field() {
    let models = Toy::new();
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    let ok = LookaheadParams {
        depth: 2,
        execution_cost: 0.01,
        branch_below: 0.01,
    };
    for (bad, field) in [
        (LookaheadParams { depth: 0, ..ok }, "depth"),
        (LookaheadParams { depth: 4, ..ok }, "depth"),
        (
            LookaheadParams {
                execution_cost: -0.1,
                ..ok
            },
            "execution_cost",
        ),
        (
            LookaheadParams {
                branch_below: f64::NAN,
                ..ok
            },
            "branch_below",
        ),
    ] {
        let e = lookahead(&models, &prior, Delta::new(0.1).unwrap(), 1.0, bad, &[]).unwrap_err();
        assert_eq!(e.kind(), wrt::ErrorKind::InvalidConfig);
        assert!(e.to_string().contains(field), "{e}");
    }
    let e = lookahead(&models, &prior, Delta::new(0.1).unwrap(), -1.0, ok, &[]).unwrap_err();
    assert!(e.to_string().contains("failure_penalty"), "{e}");
}

/// With `goals_inform`, a goal trajectory that tells as much as the probe wins the information
/// choice (ties go to the first candidate, the goal): it runs for its reading, and is counted as
/// an information action, not a goal one. Its reading puts the belief on cell 2, where the same
/// goal trajectory then runs for the goal.
#[test]
fn a_goal_trajectory_chosen_for_information_counts_as_an_information_action() {
    let models = Toy {
        goal_observes: true,
        ..Toy::new()
    };
    let centre = |c| models.grid.center(c);
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    let mut params = toy_params(3);
    params.selection.goals_inform = true;
    let mut world = ToyWorld {
        models: &models,
        truth: 2,
        runs: vec![],
    };
    let ep = run_robust(&models, &mut world, prior, &params, true).unwrap();
    assert_eq!(ep.ending, Ending::Success);
    assert_eq!(world.runs, vec![(GOAL, centre(0)), (GOAL, centre(2))]);
    let reasons: Vec<Role> = ep.decisions.iter().map(|d| d.planned.chosen_for).collect();
    assert_eq!(reasons, vec![Role::Information, Role::Goal]);
    assert!(ep.decisions[0].planned.info_gain.is_some());
    assert_eq!(ep.information_actions(), 1);
}

/// The toy world with the object knocked by every execution, reporting a reading that no cell
/// of the belief can give (so the belief update finds it impossible).
struct KnockingWorld;

impl TrueWorld for KnockingWorld {
    fn execute(&mut self, _wrt: usize, _e: &Pose2) -> wrt::Result<Executed> {
        Ok(Executed {
            observation: Observation::new(0, vec![7.0]).unwrap(),
            outcome: Outcome::Failed,
        })
    }
}

/// A knock is the cause of the trial's end even when its reading is impossible under the
/// belief: the harness checks the true world's outcome before the update's verdict (the old
/// order recorded this trial as `impossible-observation`).
#[test]
fn a_knock_with_an_impossible_reading_ends_as_knocked() {
    let models = Toy::new();
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    for information in [false, true] {
        // the reading is impossible indeed
        let mut ctl = Robust::new(&models, toy_params(3), information);
        let Next::Execute(p) = ctl.next(&prior).unwrap() else {
            panic!("a trajectory is feasible")
        };
        let got = KnockingWorld.execute(p.wrt, &p.placed_at).unwrap();
        let mut b = prior.clone();
        let e = ctl.update(&mut b, &got.observation).unwrap_err();
        assert_eq!(e.kind(), wrt::ErrorKind::ImpossibleObservation);

        let ep = run_robust(
            &models,
            &mut KnockingWorld,
            prior.clone(),
            &toy_params(3),
            information,
        )
        .unwrap();
        assert_eq!(ep.ending, Ending::Knocked, "information = {information}");
        assert_eq!(ep.executions(), 1);
        assert_eq!(ep.belief, prior, "the impossible reading left the belief");
    }
}

/// Regression (issue #14, the box's gave-ups at `max_attempts`): with readings that overlap, the
/// paper's rule scored a second run of a trajectory at the same placement as if its reading
/// were new evidence, and spent its attempts re-running it while the belief sharpened on
/// nothing new. The object stays put, so a repeat's reading is known: neither the rule nor the
/// search runs a (trajectory, placement) twice for its information. Here the probe runs once
/// at cell 0 (reading 0 leaves cell 0 at 0.70, outside the goal's pre-image), and with nothing
/// left to learn at w* the rule gives up instead of re-running it.
#[test]
fn regression_a_trajectory_is_not_rerun_for_information_at_the_same_placement() {
    let models = Toy {
        sensor: sensor(1.0, 0.0, 5.0),
        ..Toy::new()
    };
    let prior = models.belief(&[0.5, 0.3, 0.2]);
    let la = LookaheadParams {
        depth: 2,
        execution_cost: 0.01,
        branch_below: 0.0,
    };
    for mode in [Mode::Information, Mode::GoalDirected, Mode::Lookahead(la)] {
        let mut w = ToyWorld {
            models: &models,
            truth: 0,
            runs: vec![],
        };
        let ep =
            run_robust_from(&models, &mut w, prior.clone(), &toy_params(10), mode, None).unwrap();
        for (i, a) in w.runs.iter().enumerate() {
            assert!(
                !w.runs[i + 1..].contains(a),
                "{mode:?} ran {a:?} twice: {:?}",
                w.runs
            );
        }
        assert!(w.runs.len() < 10, "{mode:?}: {:?}", w.runs);
        if mode == Mode::Information {
            assert_eq!(w.runs, vec![(PROBE, models.grid.center(0))]);
            assert_eq!(ep.ending, Ending::GaveUp);
            let p0 = ep.belief.prob(0);
            assert!((p0 - 0.705).abs() < 1e-3, "{p0}");
        }
    }
}

/// Models that count the placements alive: [`Counting`] hands out [`Counted`] tables.
struct Counting<'m, M> {
    inner: &'m M,
    live: std::sync::atomic::AtomicUsize,
    peak: std::sync::atomic::AtomicUsize,
    made: std::sync::atomic::AtomicUsize,
}

struct Counted<'a, P> {
    inner: P,
    live: &'a std::sync::atomic::AtomicUsize,
}

impl<P> Drop for Counted<'_, P> {
    fn drop(&mut self) {
        self.live.fetch_sub(1, std::sync::atomic::Ordering::Relaxed);
    }
}

impl<P: ObservationFn> ObservationFn for Counted<'_, P> {
    fn observations(&self) -> &[Observation] {
        self.inner.observations()
    }
    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.inner.nominal_index(cell)
    }
    fn cell_nominals(&self, cell: CellIndex, each: &mut dyn FnMut(Option<usize>, f64)) {
        self.inner.cell_nominals(cell, each)
    }
}

impl<P: ResultFn> ResultFn for Counted<'_, P> {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        self.inner.outcome(cell)
    }
    fn goal_fraction(&self, cell: CellIndex) -> f64 {
        self.inner.goal_fraction(cell)
    }
    fn failure_fraction(&self, cell: CellIndex) -> f64 {
        self.inner.failure_fraction(cell)
    }
    fn uncovered_fraction(&self, cell: CellIndex) -> f64 {
        self.inner.uncovered_fraction(cell)
    }
}

impl<M: WrtModels> WrtModels for Counting<'_, M> {
    type Placed<'a>
        = Counted<'a, M::Placed<'a>>
    where
        Self: 'a;
    fn roles(&self) -> &[Role] {
        self.inner.roles()
    }
    fn placed(&self, wrt: usize, e: &Pose2) -> Self::Placed<'_> {
        use std::sync::atomic::Ordering::Relaxed;
        let live = self.live.fetch_add(1, Relaxed) + 1;
        self.peak.fetch_max(live, Relaxed);
        self.made.fetch_add(1, Relaxed);
        Counted {
            inner: self.inner.placed(wrt, e),
            live: &self.live,
        }
    }
    fn feasible(&self, wrt: usize, e: &Pose2) -> bool {
        self.inner.feasible(wrt, e)
    }
    fn sensor(&self) -> &SensorModel {
        self.inner.sensor()
    }
}

/// The point robot on the experiment tests' coarse grid (quick in a debug build), its smallest
/// level's prior, and a depth-2 search's parameters.
fn narrow_probe_search() -> (ProbeSetup, Belief, LookaheadParams, Delta) {
    let setup = crate::experiment::setup();
    let prior = Belief::gaussian(
        setup.grid.clone(),
        &wrt::belief::GaussianPrior {
            mean: setup.estimate,
            std: [0.01, 0.01, 0.05],
        },
        setup.prune_below,
    )
    .unwrap();
    let la = LookaheadParams {
        depth: 2,
        execution_cost: 0.01,
        branch_below: 0.01,
    };
    (setup, prior, la, Delta::new(0.1).unwrap())
}

/// Regression (issue #14): the search kept every placement it made until it returned, each with
/// the per-cell groups of the belief it was placed on; on the box's widest prior a depth-2 search
/// held 4.5 GB. A node's placements are now dropped when its subtree is done: on the point
/// robot's prior, fewer are ever alive at once than the search makes, and the choice is the same
/// as without counting.
#[test]
fn regression_the_search_drops_the_placements_of_finished_subtrees() {
    use std::sync::atomic::Ordering::Relaxed;
    let (setup, prior, la, delta) = narrow_probe_search();
    let models = &setup.models;
    let counting = Counting {
        inner: models,
        live: Default::default(),
        peak: Default::default(),
        made: Default::default(),
    };
    let counted = lookahead(&counting, &prior, delta, 1.0, la, &[]).unwrap();
    let plain = lookahead(models, &prior, delta, 1.0, la, &[]).unwrap();
    assert_eq!(counted, plain);
    let (peak, made) = (counting.peak.load(Relaxed), counting.made.load(Relaxed));
    assert_eq!(counting.live.load(Relaxed), 0);
    let root = models.roles().len();
    assert!(made > 3 * root, "the search made only {made} placements");
    assert!(peak < made / 2, "{peak} of {made} placements alive at once");
}

/// The root's branches are searched in parallel: the choice and its value are the same, to the
/// bit, on one thread and on several.
#[test]
fn the_search_decides_the_same_on_one_thread_and_on_several() {
    let (setup, prior, la, delta) = narrow_probe_search();
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| lookahead(&setup.models, &prior, delta, 1.0, la, &[]).unwrap())
    };
    let one = on(1).expect("a feasible action");
    let three = on(3).expect("a feasible action");
    assert_eq!(one.wrt, three.wrt);
    assert_eq!(one.value.to_bits(), three.value.to_bits());
}
