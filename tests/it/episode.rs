//! One trial replayed step by step: the experiment's records against their episodes, beliefs
//! that chain to the episode's final one, and a picture per step.

use super::experiment::{params, setup};
use std::collections::HashSet;
use wrt::ErrorKind;
use wrt::belief::{Belief, GaussianPrior};
use wrt::experiment::{self, run_episode, sample_true_pose};
use wrt::policy::{ControllerKind, Ending, WrtModels};
use wrt::policy::{Outcome, Role, goal_probability, replay, updates_belief};
use wrt::render::episode::{Picture, StepPicture, step_picture, step_png};

/// Every trial `experiment::run` records (through its shared opening decisions and its threads)
/// against the episode `run_episode` gives for it, checked from the outside: the true pose is
/// the level's own draw, the prior the level's Gaussian, the record's counts and ending are the
/// episode's decisions counted by hand, the ending is the one the last execution's hidden
/// outcome and the goal condition call for, every trajectory was placed at the most likely pose
/// of the belief it was chosen on, and the replayed beliefs chain to the final one.
#[test]
fn the_experiments_records_are_the_episodes_and_their_replay_chains_to_the_final_belief() {
    let s = setup();
    let mut p = params(7);
    p.controllers = vec![ControllerKind::Robust, ControllerKind::RobustIg];
    p.trials = 3;
    let records = experiment::run(&s, &p, &|_| {}).unwrap();
    assert_eq!(records.len(), 2 * 2 * 3);
    let delta = p.controller.selection.delta;
    let mut informative = 0;
    let mut endings = HashSet::new();
    for r in &records {
        let (level, kind) = (&p.levels[r.level], r.controller);
        let t = run_episode(&s, &p, r.level, kind, r.trial).unwrap();
        let pose = sample_true_pose(&s.estimate, level, p.seed, r.level, r.trial).unwrap();
        let on_grid = s.grid.locate(&pose).is_some();
        assert_eq!((t.true_pose, t.on_grid), (pose, on_grid));
        assert_eq!(
            (r.true_x, r.true_y, r.true_theta, r.on_grid),
            (pose.x, pose.y, pose.theta, on_grid)
        );
        let gaussian = GaussianPrior {
            mean: s.estimate,
            std: [level.std_xy, level.std_xy, level.std_theta],
        };
        assert_eq!(
            t.prior,
            Belief::gaussian(s.grid.clone(), &gaussian, s.prune_below).unwrap()
        );

        let ds = &t.episode.decisions;
        assert_eq!(r.ending, t.episode.ending);
        assert_eq!(r.success, r.ending == Ending::Success);
        assert_eq!(r.executions, ds.len());
        let probes = ds
            .iter()
            .filter(|d| d.planned.chosen_for == Role::Information)
            .count();
        assert_eq!(r.information_actions, probes);
        if kind == ControllerKind::Robust {
            assert_eq!(probes, 0, "robust execution alone never probes");
        }
        assert_eq!(r.final_entropy, t.episode.belief.entropy());
        assert!((1..=p.controller.max_attempts).contains(&ds.len()), "{r:?}");
        // a knock ends the episode at once
        assert!(
            ds[..ds.len() - 1]
                .iter()
                .all(|d| d.executed.outcome != Outcome::Failed)
        );
        let last = ds.last().unwrap();
        let believed_done = s.models.roles()[last.planned.wrt] == Role::Goal
            && delta.accepts(goal_probability(
                &t.episode.belief,
                &s.models.placed(last.planned.wrt, &last.planned.placed_at),
            ));
        let want = match last.executed.outcome {
            Outcome::Failed => Ending::Knocked,
            _ if !believed_done => Ending::GaveUp,
            Outcome::Ended { goal: true } => Ending::Success,
            Outcome::Ended { goal: false } => Ending::WrongGrasp,
        };
        if r.ending != Ending::ImpossibleObservation {
            assert_eq!(r.ending, want, "{r:?}");
        }
        if r.ending == Ending::GaveUp {
            // the budget ran out, no cell kept any mass to place a trajectory at, or (choosing
            // for information) every trajectory that may run for information and is feasible at
            // w* had already run there
            let ran: Vec<_> = ds
                .iter()
                .map(|d| (d.planned.wrt, d.planned.placed_at))
                .collect();
            let informs = |w: usize| {
                s.models.roles()[w] == Role::Information || p.controller.selection.goals_inform
            };
            let nothing_new = t.episode.belief.most_likely_pose().is_none_or(|e| {
                (0..s.models.roles().len())
                    .filter(|&w| informs(w) && s.models.feasible(w, &e))
                    .all(|w| ran.contains(&(w, e)))
            });
            assert!(
                ds.len() == p.controller.max_attempts
                    || (kind != ControllerKind::Robust && nothing_new),
                "{r:?}"
            );
        }
        endings.insert(r.ending);

        let steps = replay(&s.models, &t.prior, &t.episode, updates_belief(kind)).unwrap();
        assert_eq!(steps.len(), ds.len());
        assert_eq!(steps[0].prior, t.prior);
        for w in steps.windows(2) {
            assert_eq!(w[0].posterior, w[1].prior);
        }
        for (step, d) in steps.iter().zip(ds) {
            assert_eq!(&step.decision, d);
            // the paper's w*(b): placed at the most likely pose of the belief it was chosen on
            assert_eq!(Some(d.planned.placed_at), step.prior.most_likely_pose());
            assert_eq!(step.likelihood.len(), s.grid.len());
            assert!(step.likelihood.iter().all(|l| l.is_finite() && *l >= 0.0));
            // the recorded entropy and support are the replayed posterior's
            assert!((step.posterior.entropy() - d.entropy_after).abs() < 1e-12);
            assert_eq!(step.posterior.cells().len(), d.support_after);
            // the probe scenario has one goal probe; its P(goal) is the decision's when chosen
            assert_eq!(step.goal_probabilities.len(), 1);
            let (g, pg) = step.goal_probabilities[0];
            assert!((0.0..=1.0).contains(&pg));
            if d.planned.wrt == g {
                assert_eq!(pg, d.planned.goal_probability);
            }
            if step.posterior.entropy() < step.prior.entropy() - 0.1 {
                informative += 1;
            }
        }
        if t.episode.ending != Ending::ImpossibleObservation {
            assert_eq!(steps.last().unwrap().posterior, t.episode.belief);
        }
    }
    assert!(informative > 0, "some reading should shrink the belief");
    // the ending checks above met more than one kind of ending
    assert!(endings.len() >= 3, "{endings:?}");
}

#[test]
fn open_loop_steps_keep_the_prior() {
    let s = setup();
    let t = run_episode(&s, &params(7), 1, ControllerKind::OpenLoop, 0).unwrap();
    assert!(!updates_belief(ControllerKind::OpenLoop));
    let steps = replay(&s.models, &t.prior, &t.episode, false).unwrap();
    assert_eq!(steps.len(), 1);
    assert_eq!(steps[0].posterior, t.prior);
    assert_eq!(steps[0].report, None);
}

#[test]
fn a_level_past_the_list_is_a_typed_error() {
    let s = setup();
    let e = run_episode(&s, &params(7), 2, ControllerKind::Robust, 0).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{e}");
    assert!(e.to_string().contains("level"), "{e}");
}

#[test]
fn a_step_picture_has_four_non_trivial_panels_and_checks_its_input() {
    let s = setup();
    let t = run_episode(&s, &params(7), 1, ControllerKind::RobustIg, 0).unwrap();
    let steps = replay(&s.models, &t.prior, &t.episode, true).unwrap();
    let opts = StepPicture {
        panel: 200,
        title: "step 1".into(),
        true_pose: Some(t.true_pose),
        ..StepPicture::default()
    };
    let (cw, ch) = opts.contact_size();
    let contact = Picture {
        width: cw,
        height: ch,
        rgb: [10u8, 200, 30].repeat(cw as usize * ch as usize),
    };
    let pic = step_picture(&steps[0], Some(&contact), &opts).unwrap();
    assert_eq!((pic.width, pic.height), opts.size());
    let colours: HashSet<&[u8]> = pic.rgb.chunks_exact(3).collect();
    assert!(colours.len() > 20, "{} colours", colours.len());
    // the contact picture sits in the second and third panel, below the title
    let at = |c: u32, r: u32| {
        let i = ((r * pic.width + c) * 3) as usize;
        [pic.rgb[i], pic.rgb[i + 1], pic.rgb[i + 2]]
    };
    assert_eq!(at(opts.panel + 5, pic.height - 5), [10, 200, 30]);
    assert_eq!(
        at(3 * opts.panel - 1, pic.height - opts.panel),
        [10, 200, 30]
    );
    assert_ne!(at(3 * opts.panel, pic.height - 5), [10, 200, 30]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("step-01.png");
    step_png(&path, &steps[0], None, &opts).unwrap();
    assert_eq!(&std::fs::read(&path).unwrap()[..8], b"\x89PNG\r\n\x1a\n");

    let wrong = Picture {
        width: 10,
        ..contact.clone()
    };
    let e = step_picture(&steps[0], Some(&wrong), &opts).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ShapeMismatch, "{e}");
    let mut short = steps[0].clone();
    short.likelihood.pop();
    let e = step_picture(&short, None, &opts).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ShapeMismatch, "{e}");
    assert!(e.to_string().contains("likelihood"), "{e}");
    let tiny = StepPicture {
        panel: 100,
        ..opts.clone()
    };
    let e = step_picture(&steps[0], None, &tiny).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{e}");
    let e = step_png(&dir.path().join("missing/step.png"), &steps[0], None, &opts).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io, "{e}");
}

/// A reading impossible in every cell (as a true pose off the belief grid can give) has a
/// likelihood of zero everywhere: its panel says so instead of failing the whole picture, and
/// the belief panels are drawn as ever.
#[test]
fn a_step_with_an_impossible_reading_still_has_a_picture() {
    let s = setup();
    let t = run_episode(&s, &params(7), 1, ControllerKind::RobustIg, 0).unwrap();
    let steps = replay(&s.models, &t.prior, &t.episode, true).unwrap();
    let opts = StepPicture {
        panel: 200,
        title: "impossible".into(),
        ..StepPicture::default()
    };
    let mut step = steps[0].clone();
    let drawn = step_picture(&step, None, &opts).unwrap();
    step.likelihood.iter_mut().for_each(|l| *l = 0.0);
    let pic = step_picture(&step, None, &opts).unwrap();
    assert_eq!((pic.width, pic.height), opts.size());
    // only the likelihood panel (the fourth) differs
    let p = opts.panel as usize;
    let row_bytes = pic.width as usize * 3;
    let differs = |cols: std::ops::Range<usize>| {
        (0..pic.height as usize).any(|r| {
            let span = r * row_bytes + cols.start * 3..r * row_bytes + cols.end * 3;
            pic.rgb[span.clone()] != drawn.rgb[span]
        })
    };
    assert!(differs(3 * p..4 * p));
    assert!(!differs(0..p) && !differs(4 * p..5 * p));
}
