//! One trial replayed step by step: the same trial as the experiment's, beliefs that chain to
//! the episode's final one, and a picture per step.

use super::experiment::{params, setup};
use std::collections::HashSet;
use wrt::ErrorKind;
use wrt::experiment::{run_episode, run_trial};
use wrt::policy::{ControllerKind, Ending};
use wrt::policy::{replay, updates_belief};
use wrt::render::episode::{Picture, StepPicture, step_picture, step_png};

#[test]
fn the_episode_is_the_experiments_trial_and_its_replay_chains_to_the_final_belief() {
    let s = setup();
    let p = params(7);
    let mut informative = 0;
    for trial in 0..2 {
        for level in 0..2 {
            let kind = ControllerKind::RobustIg;
            let t = run_episode(&s, &p, level, kind, trial).unwrap();
            let record = run_trial(&s, &p, level, kind, trial).unwrap();
            assert_eq!(
                (t.true_pose.x, t.true_pose.y, t.true_pose.theta),
                (record.true_x, record.true_y, record.true_theta)
            );
            assert_eq!(t.episode.ending, record.ending);
            assert_eq!(t.episode.executions(), record.executions);
            let steps = replay(&s.models, &t.prior, &t.episode, updates_belief(kind)).unwrap();
            assert_eq!(steps.len(), t.episode.executions());
            assert_eq!(steps[0].prior, t.prior);
            for w in steps.windows(2) {
                assert_eq!(w[0].posterior, w[1].prior);
            }
            for (step, d) in steps.iter().zip(&t.episode.decisions) {
                assert_eq!(&step.decision, d);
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
    }
    assert!(informative > 0, "some reading should shrink the belief");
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
