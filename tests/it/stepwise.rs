//! The step-wise robust controller (`policy::Robust`) on the point robot: the loop a
//! ROS node runs by hand gives the episode `run_robust` gives, and calls out of order are refused.

use std::path::Path;
use std::sync::Arc;
use wrt::belief::{Belief, Delta, Grid};
use wrt::policy::{Conclusion, ControllerParams, Ending, Next, Robust, TrueWorld, run_robust};
use wrt::policy::{Outcome, Role, SelectionParams};
use wrt::probe::demo::Scenario;
use wrt::probe::models::{ProbeModels, ProbeTrueWorld};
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

fn true_pose() -> Pose2 {
    Pose2::new(0.615, -0.02, 0.08)
}

#[test]
fn the_hand_driven_loop_is_run_robust() {
    let (models, prior, s) = scenario();
    let world = || ProbeTrueWorld::new(&models, true_pose(), s.reading_noise, 7).unwrap();
    let episode = run_robust(&models, &mut world(), prior.clone(), &params(8), true).unwrap();
    assert!(episode.executions() >= 2, "{:?}", episode.ending);

    let mut b = prior;
    let mut w = world();
    let mut ctl = Robust::new(&models, params(8), true);
    let mut chosen = Vec::new();
    let ending = loop {
        let planned = match ctl.next(&b).unwrap() {
            Next::Execute(p) => p,
            Next::Done(e) => break e,
        };
        assert_eq!(ctl.pending(), Some(planned.wrt));
        assert_eq!(planned.placed_at, b.most_likely_pose().unwrap());
        let executed = w.execute(planned.wrt, &planned.placed_at).unwrap();
        ctl.update(&mut b, &executed.observation).unwrap();
        chosen.push((planned.wrt, planned.role, planned.info_gain));
        match ctl
            .observed(&b, executed.outcome == Outcome::Failed)
            .unwrap()
        {
            Conclusion::Continue => assert_eq!(ctl.pending(), None),
            Conclusion::Knocked => break Ending::Knocked,
            Conclusion::GoalReached => {
                assert_eq!(planned.role, Role::Goal);
                break match executed.outcome {
                    Outcome::Ended { goal: true } => Ending::Success,
                    _ => Ending::WrongGrasp,
                };
            }
        }
    };
    assert_eq!(ending, episode.ending);
    assert_eq!(ctl.attempts(), episode.executions());
    let want: Vec<_> = episode
        .decisions
        .iter()
        .map(|d| (d.planned.wrt, d.planned.role, d.planned.info_gain))
        .collect();
    assert_eq!(chosen, want);
    assert_eq!(b, episode.belief);
}

#[test]
fn out_of_order_calls_are_refused_and_the_budget_holds() {
    let (models, prior, _) = scenario();
    let mut ctl = Robust::new(&models, params(1), false);
    let e = ctl.observed(&prior, false).unwrap_err();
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
    assert_eq!(p.role, Role::Goal);
    assert_eq!(p.info_gain, None);
    // an unsensed contact ends the episode whatever the belief says
    assert_eq!(ctl.observed(&prior, true).unwrap(), Conclusion::Knocked);
    assert_eq!(
        ctl.observed(&prior, false).unwrap_err().kind(),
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
