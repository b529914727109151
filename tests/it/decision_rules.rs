//! Information gain, belief pre-image, failure probability and the selection step, on tiny grids
//! against hand-computed numbers.

use crate::support::*;
use wrt::belief::{Delta, NeverFails, Transition};
use wrt::policy::{
    Candidate, Choice, FailuresOf, InfoGainWork, InformationTerm, Outcome, ResultFn, Role, Score,
    SelectionParams, TabulatedResultFn, belief_preimage, failure_probability, goal_probability,
    info_gain, info_gain_naive, info_gain_work, select, select_with,
};

const LN2: f64 = std::f64::consts::LN_2;

/// A noise-free sensor: equal nominal observations are indistinguishable, others exclusive.
fn exact() -> wrt::belief::SensorModel {
    sensor(1.0, 0.0, 1e-6)
}

fn ig(
    b: &wrt::belief::Belief,
    o: &wrt::belief::TabulatedObservationFn,
    s: &wrt::belief::SensorModel,
) -> (f64, f64) {
    let fast = info_gain(b, o, s, &Transition::IDENTITY, &NeverFails).unwrap();
    let naive = info_gain_naive(b, o, s, &Transition::IDENTITY, &NeverFails).unwrap();
    (fast, naive)
}

/// The selection rule on `cands` with exact readings, a failed state that explains any reading,
/// delta 0.1, goals not informing, and failure penalty `c`.
fn select_penalised(
    b: &wrt::belief::Belief,
    cands: &[Candidate<'_>],
    c: f64,
) -> wrt::policy::Selection {
    let mut s = exact();
    s.failed_likelihood = 1.0;
    let params = SelectionParams {
        delta: Delta::new(0.1).unwrap(),
        failure_penalty: c,
        goals_inform: false,
    };
    select(b, cands, &s, &Transition::IDENTITY, &params).unwrap()
}

#[test]
fn noise_free_info_gain_is_the_entropy_of_the_partition() {
    // two equally likely states told apart: one bit
    let b = belief(&[0.5, 0.5]);
    let (fast, naive) = ig(&b, &omega(&[0.0, 1.0], &[0, 1], 3), &exact());
    assert!((fast - LN2).abs() < 1e-15 && (naive - LN2).abs() < 1e-15);
    // three states, the last two share an observation: H(b) - 0.5 ln 2 = 0.5 ln 4
    let b = belief(&[0.5, 0.25, 0.25]);
    let (fast, naive) = ig(&b, &omega(&[0.0, 1.0, 1.0], &[0, 1, 1], 3), &exact());
    assert!((fast - LN2).abs() < 1e-15, "{fast}");
    assert!((fast - naive).abs() < 1e-15);
}

/// The counted form is the same computation: the same number, bit for bit, and the counts of
/// the formula's terms, by hand. Readings 0, 1 and 10 with sigma 1 and a cutoff of 4: 0 and 1
/// reach each other and themselves, 10 only itself; no cell mixes classes.
#[test]
fn info_gain_work_counts_the_terms_and_changes_nothing() {
    let b = belief(&[0.2, 0.3, 0.5]);
    let o = omega(&[0.0, 1.0, 10.0], &[0, 0, 0], 3);
    let s = sensor(1.0, 0.0, 4.0);
    let plain = info_gain(&b, &o, &s, &Transition::IDENTITY, &NeverFails).unwrap();
    let (counted, work) = info_gain_work(&b, &o, &s, &Transition::IDENTITY, &NeverFails).unwrap();
    assert_eq!(plain.to_bits(), counted.to_bits());
    assert_eq!(
        work,
        InfoGainWork {
            classes: 3,
            observing: 3,
            mixtures: 0,
            shares: 0,
            tested: 5,
            pairs: 5,
            share_adds: 0,
            mixture_terms: 0,
        }
    );
}

#[test]
fn uninformative_trajectory_gains_nothing() {
    let b = belief(&[0.2, 0.3, 0.5]);
    let (fast, naive) = ig(&b, &omega(&[0.4], &[1], 3), &sensor(0.01, 0.05, 4.0));
    assert!(fast.abs() < 1e-15 && naive.abs() < 1e-15, "{fast} {naive}");
}

#[test]
fn overlapping_gaussians_by_hand() {
    // nominal readings 0 and 1 with sigma 1: L = exp(-1/2) across
    let b = belief(&[0.5, 0.5]);
    let a = (-0.5f64).exp();
    let posterior_h = (1.0 + a).ln() - a * a.ln() / (1.0 + a);
    let (fast, naive) = ig(
        &b,
        &omega(&[0.0, 1.0], &[0, 0], 3),
        &sensor(1.0, 0.0, f64::INFINITY),
    );
    assert!((fast - (LN2 - posterior_h)).abs() < 1e-15, "{fast}");
    assert!((fast - naive).abs() < 1e-15);
}

#[test]
fn sensor_error_rate_by_hand() {
    // same reading, touched flags differ: the flag is right with 0.9
    let b = belief(&[0.5, 0.5]);
    let (fast, naive) = ig(
        &b,
        &omega(&[0.0, 0.0], &[0, 1], 3),
        &sensor(1.0, 0.1, f64::INFINITY),
    );
    let posterior_h = -(0.9f64 * 0.9f64.ln() + 0.1 * 0.1f64.ln());
    assert!((fast - (LN2 - posterior_h)).abs() < 1e-15, "{fast}");
    assert!((fast - naive).abs() < 1e-15);
}

/// The paper's formula plugs in each state's nominal observation instead of averaging over
/// noisy readings, so for strongly overlapping Gaussian predictions it can go below zero. Found
/// by random search; pinned so that nobody "fixes" it by clamping or by loosening a bound.
#[test]
fn info_gain_of_overlapping_gaussians_can_be_negative() {
    let p = [0.09872752, 0.39949106, 0.37441689, 0.08675569, 0.04060884];
    let values = [
        -0.43134091,
        0.18376354,
        -0.5602117,
        -0.27604491,
        -0.20899814,
    ];
    let b = belief(&p);
    let (fast, naive) = ig(
        &b,
        &omega(&values, &[0; 5], 5),
        &sensor(1.0, 0.0, f64::INFINITY),
    );
    assert!(fast < -0.008 && fast > -0.009, "{fast}");
    assert!((fast - naive).abs() < 1e-12);
}

#[test]
fn failures_enter_the_information_gain_through_the_transition() {
    let b = belief(&[0.5, 0.5]);
    let o = omega(&[0.0, 1.0], &[0, 1], 3);
    let r = TabulatedResultFn::new(
        vec![
            Outcome::Ended { goal: false },
            Outcome::Failed,
            Outcome::Ended { goal: false },
        ],
        3,
    )
    .unwrap();
    let mut s = exact();
    s.failed_likelihood = 1.0;
    let f = FailuresOf(&r);
    let fast = info_gain(&b, &o, &s, &Transition::IDENTITY, &f).unwrap();
    let naive = info_gain_naive(&b, &o, &s, &Transition::IDENTITY, &f).unwrap();
    // state 0 observes o0: posterior (0.5 : failed 0.5) -> ln 2; state 1 observes o1, possible only
    // if knocked: posterior all failed -> 0
    assert!((fast - (LN2 - 0.5 * LN2)).abs() < 1e-15, "{fast}");
    assert!((fast - naive).abs() < 1e-15);
}

fn results(outcomes: &[Outcome]) -> TabulatedResultFn {
    TabulatedResultFn::new(outcomes.to_vec(), outcomes.len()).unwrap()
}

/// Cells that reach the goal over part of their extent.
struct Fractions(Vec<f64>);

impl ResultFn for Fractions {
    fn outcome(&self, cell: wrt::belief::CellIndex) -> Outcome {
        Outcome::Ended {
            goal: self.0[cell as usize] > 0.5,
        }
    }
    fn goal_fraction(&self, cell: wrt::belief::CellIndex) -> f64 {
        self.0[cell as usize]
    }
}

#[test]
fn goal_probability_weighs_each_cell_by_its_goal_fraction() {
    let b = belief(&[0.5, 0.3, 0.2]);
    let r = Fractions(vec![1.0, 5.0 / 9.0, 0.0]);
    let expected = 0.5 + 0.3 * 5.0 / 9.0;
    assert!((goal_probability(&b, &r) - expected).abs() < 1e-15);
    assert!(belief_preimage(&b, &r, Delta::new(0.4).unwrap()));
    assert!(!belief_preimage(&b, &r, Delta::new(0.3).unwrap()));
}

#[test]
fn preimage_and_failure_probability_by_hand() {
    let b = belief(&[0.5, 0.3, 0.2]);
    let r = results(&[
        Outcome::Ended { goal: true },
        Outcome::Ended { goal: false },
        Outcome::Failed,
    ]);
    assert!((goal_probability(&b, &r) - 0.5).abs() < 1e-15);
    assert!((failure_probability(&b, &r) - 0.2).abs() < 1e-15);
    assert!(belief_preimage(&b, &r, Delta::new(0.6).unwrap()));
    assert!(!belief_preimage(&b, &r, Delta::new(0.5).unwrap()));
}

/// The goal chosen among goal candidates on belief `b`, each given by its result table, with
/// delta 0.2 (the pre-image needs P(goal) > 0.8); and the scores.
fn goal_choice(b: &[f64], goals: &[&TabulatedResultFn]) -> (Option<Choice>, Vec<Score>) {
    let b = belief(b);
    let o = omega(&[0.0], &[0], b.grid().len());
    let cands: Vec<Candidate<'_>> = goals
        .iter()
        .map(|&r| Candidate {
            role: Role::Goal,
            omega: &o,
            result: r,
            repeat: false,
        })
        .collect();
    let params = SelectionParams {
        delta: Delta::new(0.2).unwrap(),
        failure_penalty: 1.0,
        goals_inform: false,
    };
    let s = select(&b, &cands, &exact(), &Transition::IDENTITY, &params).unwrap();
    (s.choice, s.scores)
}

#[test]
fn among_goals_in_their_preimage_the_lowest_failure_probability_wins_over_goal_probability() {
    use Outcome::*;
    let b = [0.9, 0.06, 0.04];
    // P(goal) 0.96 with FP 0.04, listed first, against P(goal) 0.9 with FP 0: only the failure
    // probability prefers the second
    let risky = results(&[Ended { goal: true }, Ended { goal: true }, Failed]);
    let safe = results(&[
        Ended { goal: true },
        Ended { goal: false },
        Ended { goal: false },
    ]);
    let (choice, scores) = goal_choice(&b, &[&risky, &safe]);
    assert_eq!(choice, Some(Choice::Goal(1)));
    assert!((scores[0].goal_probability - 0.96).abs() < 1e-15);
    assert!((scores[1].goal_probability - 0.9).abs() < 1e-15);
    assert!((scores[0].failure_probability - 0.04).abs() < 1e-15);
    assert_eq!(scores[1].failure_probability, 0.0);
    assert!(
        scores
            .iter()
            .all(|s| s.in_preimage && s.info_gain.is_none())
    );
}

#[test]
fn at_equal_failure_probability_the_higher_goal_probability_wins_and_the_preimage_comes_first() {
    use Outcome::*;
    let b = [0.9, 0.06, 0.04];
    // never fails, but P(goal) 0 is outside the pre-image: it must not win on its FP of 0
    let outside = results(&[Ended { goal: false }; 3]);
    let lower = results(&[Ended { goal: true }, Ended { goal: false }, Failed]);
    let higher = results(&[Ended { goal: true }, Ended { goal: true }, Failed]);
    let (choice, scores) = goal_choice(&b, &[&outside, &lower, &higher]);
    assert_eq!(choice, Some(Choice::Goal(2)));
    assert!(!scores[0].in_preimage && scores[1].in_preimage && scores[2].in_preimage);
    assert_eq!(scores[1].failure_probability, scores[2].failure_probability);
    assert!(scores[2].goal_probability > scores[1].goal_probability);
}

#[test]
fn goals_equal_in_failure_and_goal_probability_go_to_the_first() {
    use Outcome::*;
    let b = [0.9, 0.06, 0.04];
    let outside = results(&[Ended { goal: false }; 3]);
    let a = results(&[Ended { goal: true }, Ended { goal: true }, Failed]);
    // another table, the same scores: knocks the same cell, reaches the goal on the same mass
    let b_ = results(&[Ended { goal: true }, Ended { goal: true }, Failed]);
    let (choice, scores) = goal_choice(&b, &[&outside, &a, &b_]);
    assert_eq!(choice, Some(Choice::Goal(1)));
    assert_eq!(scores[1], scores[2]);
    // and with no goal in its pre-image, no goal is chosen, however safe
    let (choice, _) = goal_choice(&b, &[&outside, &outside]);
    assert_eq!(choice, None);
}

#[test]
fn selection_falls_back_to_the_best_information_gain_minus_penalty() {
    use Outcome::*;
    let b = belief(&[0.5, 0.5]);
    let tells = omega(&[0.0, 1.0], &[0, 1], 3);
    let blind = omega(&[0.0], &[0], 3);
    let goal = results(&[
        Ended { goal: true },
        Ended { goal: false },
        Ended { goal: false },
    ]);
    let knocks_half = results(&[Ended { goal: false }, Failed, Ended { goal: false }]);
    let harmless = results(&[Ended { goal: false }; 3]);
    let cands = [
        Candidate {
            role: Role::Goal,
            omega: &blind,
            result: &goal,
            repeat: false,
        },
        Candidate {
            role: Role::Information,
            omega: &blind,
            result: &harmless,
            repeat: false,
        },
        Candidate {
            role: Role::Information,
            omega: &tells,
            result: &knocks_half,
            repeat: false,
        },
        Candidate {
            role: Role::Information,
            omega: &tells,
            result: &harmless,
            repeat: false,
        },
    ];
    let pick = |c: f64| select_penalised(&b, &cands, c);
    let sel = pick(1.0);
    assert_eq!(sel.choice, Some(Choice::Information(3)));
    assert!((sel.scores[3].info_gain.unwrap() - LN2).abs() < 1e-15);
    assert!(sel.scores[1].info_gain.unwrap().abs() < 1e-15);
    assert!((sel.scores[2].failure_probability - 0.5).abs() < 1e-15);
    // the risky one: IG = ln2 - 0.5 ln 2 (see failures test) minus c * 0.5
    assert!((sel.scores[2].info_gain.unwrap() - 0.5 * LN2).abs() < 1e-15);
    assert_eq!(sel.scores[0].info_gain, None);
}

#[test]
fn a_failure_penalty_past_the_break_even_flips_the_choice_to_the_safe_trajectory() {
    use Outcome::*;
    let b = belief(&[0.5, 0.25, 0.25]);
    // safe: tells cell 0 from cells 1 and 2, knocks nothing: IG = H(b) - 0.5 ln 2 = ln 2
    let halves = omega(&[0.0, 1.0, 1.0], &[0, 1, 1], 3);
    let harmless = results(&[Ended { goal: false }; 3]);
    // risky: tells every cell apart but knocks cell 0 (FP 0.5); the knocked mass goes to the
    // failed state, which explains any reading: posteriors {0}: failed alone (0 nats),
    // {1}: 1/3 : 2/3 failed, {2}: the same. IG = 1.5 ln 2 - 0.5 (ln 3 - 2/3 ln 2)
    let all = omega(&[0.0, 1.0, 2.0], &[0, 1, 1], 3);
    let knocks_first = results(&[Failed, Ended { goal: false }, Ended { goal: false }]);
    let cands = [
        Candidate {
            role: Role::Information,
            omega: &halves,
            result: &harmless,
            repeat: false,
        },
        Candidate {
            role: Role::Information,
            omega: &all,
            result: &knocks_first,
            repeat: false,
        },
    ];
    let pick = |c: f64| select_penalised(&b, &cands, c);
    let ig_safe = LN2;
    let ig_risky = 1.5 * LN2 - 0.5 * (3f64.ln() - 2.0 / 3.0 * LN2);
    let sel = pick(0.0);
    assert!((sel.scores[0].info_gain.unwrap() - ig_safe).abs() < 1e-14);
    assert!((sel.scores[1].info_gain.unwrap() - ig_risky).abs() < 1e-14);
    assert_eq!(sel.scores[1].failure_probability, 0.5);
    // without a penalty the extra information wins
    assert_eq!(sel.choice, Some(Choice::Information(1)));
    // IG - c FP is equal at c* = (0.7215 - 0.6931) / 0.5, about 0.057
    let c_star = (ig_risky - ig_safe) / 0.5;
    assert!(c_star > 0.05 && c_star < 0.06, "{c_star}");
    assert_eq!(pick(0.9 * c_star).choice, Some(Choice::Information(1)));
    assert_eq!(pick(1.1 * c_star).choice, Some(Choice::Information(0)));
    assert_eq!(pick(1.0).choice, Some(Choice::Information(0)));
}

#[test]
fn selection_ties_go_to_the_first_candidate_and_a_negative_penalty_is_refused() {
    use Outcome::*;
    let b = belief(&[0.5, 0.5]);
    let tells = omega(&[0.0, 1.0], &[0, 1], 3);
    let harmless = results(&[Ended { goal: false }; 3]);
    let cands = [
        Candidate {
            role: Role::Information,
            omega: &tells,
            result: &harmless,
            repeat: false,
        },
        Candidate {
            role: Role::Information,
            omega: &tells,
            result: &harmless,
            repeat: false,
        },
    ];
    let params = SelectionParams {
        delta: Delta::new(0.1).unwrap(),
        failure_penalty: 0.0,
        goals_inform: false,
    };
    let sel = select(&b, &cands, &exact(), &Transition::IDENTITY, &params).unwrap();
    assert_eq!(sel.choice, Some(Choice::Information(0)));
    let bad = SelectionParams {
        failure_penalty: -1.0,
        ..params
    };
    let e = select(&b, &cands, &exact(), &Transition::IDENTITY, &bad).unwrap_err();
    assert_eq!(e.kind(), wrt::ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("failure_penalty"));
    // nothing to choose: no goal in its pre-image and no information trajectory
    let only_goal = [Candidate {
        role: Role::Goal,
        omega: &tells,
        result: &harmless,
        repeat: false,
    }];
    let sel = select(&b, &only_goal, &exact(), &Transition::IDENTITY, &params).unwrap();
    assert_eq!(sel.choice, None);
}

#[test]
fn with_goals_inform_a_goal_trajectory_can_win_on_information() {
    use Outcome::*;
    let b = belief(&[0.5, 0.5]);
    let tells = omega(&[0.0, 1.0], &[0, 1], 3);
    let blind = omega(&[0.0], &[0], 3);
    let goal = results(&[
        Ended { goal: true },
        Ended { goal: false },
        Ended { goal: false },
    ]);
    let harmless = results(&[Ended { goal: false }; 3]);
    // the goal trajectory is not in its pre-image (P = 0.5) but its contacts tell the states apart
    let cands = [
        Candidate {
            role: Role::Information,
            omega: &blind,
            result: &harmless,
            repeat: false,
        },
        Candidate {
            role: Role::Goal,
            omega: &tells,
            result: &goal,
            repeat: false,
        },
    ];
    let pick = |goals_inform| {
        let params = SelectionParams {
            delta: Delta::new(0.1).unwrap(),
            failure_penalty: 1.0,
            goals_inform,
        };
        select(&b, &cands, &exact(), &Transition::IDENTITY, &params).unwrap()
    };
    assert_eq!(pick(false).choice, Some(Choice::Information(0)));
    let sel = pick(true);
    assert_eq!(sel.choice, Some(Choice::Information(1)));
    assert!((sel.scores[1].info_gain.unwrap() - LN2).abs() < 1e-15);
}

/// `goals_inform` has no default: a selection that leaves it out is refused, naming the key, so
/// that no file can mean a value it does not state.
#[test]
fn a_selection_without_goals_inform_is_refused_naming_the_key() {
    let text = "delta = 0.1\nfailure_penalty = 1.0\n";
    let e = wrt::config::parse_toml::<SelectionParams>(text, "selection.toml").unwrap_err();
    assert_eq!(e.kind(), wrt::ErrorKind::Parse);
    assert!(e.to_string().contains("goals_inform"), "{e}");
    let stated = format!("{text}goals_inform = false\n");
    let p: SelectionParams = wrt::config::parse_toml(&stated, "selection.toml").unwrap();
    assert!(!p.goals_inform);
}

/// A repeat (a trajectory already run at this placement) is not scored for information: the
/// best information candidate loses its turn to the next best, and with every information
/// candidate a repeat nothing is chosen. A goal in its pre-image is still chosen when it repeats.
#[test]
fn repeats_are_not_candidates_for_information_but_a_goal_in_its_preimage_still_is() {
    use Outcome::*;
    let b = belief(&[0.5, 0.5]);
    let tells = omega(&[0.0, 1.0], &[0, 1], 3);
    let blind = omega(&[0.0], &[0], 3);
    let harmless = results(&[Ended { goal: false }; 3]);
    let cand = |omega, repeat| Candidate {
        role: Role::Information,
        omega,
        result: &harmless,
        repeat,
    };
    let sel = select_penalised(&b, &[cand(&blind, false), cand(&tells, true)], 1.0);
    assert_eq!(sel.choice, Some(Choice::Information(0)));
    assert_eq!(sel.scores[1].info_gain, None, "a repeat is not scored");
    let sel = select_penalised(&b, &[cand(&tells, true), cand(&blind, true)], 1.0);
    assert_eq!(sel.choice, None);

    let sure = belief(&[1.0, 0.0]);
    let goal = results(&[
        Ended { goal: true },
        Ended { goal: false },
        Ended { goal: false },
    ]);
    let again = Candidate {
        role: Role::Goal,
        omega: &blind,
        result: &goal,
        repeat: true,
    };
    let sel = select_penalised(&sure, &[again], 1.0);
    assert_eq!(sel.choice, Some(Choice::Goal(0)));
}

/// Four equally likely cells, a goal grasp that succeeds in cell 0 alone, and two harmless
/// probes: one that tells cells 2 and 3 apart from the rest (more about the pose), one that tells
/// cell 0 from the rest (all about the grasp). The paper's rule takes the first, the goal-directed
/// one the second, each by numbers worked out by hand.
#[test]
fn the_goal_directed_rule_prefers_what_tells_whether_the_grasp_will_hold() {
    use Outcome::*;
    let b = belief(&[0.25; 4]);
    let blind = omega(&[0.0], &[0], 4);
    let pose = omega(&[0.0, 0.0, 1.0, 2.0], &[0, 0, 1, 1], 4);
    let grasp = omega(&[0.0, 1.0, 1.0, 1.0], &[0, 1, 1, 1], 4);
    let mut goal_results = vec![Ended { goal: false }; 4];
    goal_results[0] = Ended { goal: true };
    let goal = results(&goal_results);
    let harmless = results(&[Ended { goal: false }; 4]);
    let cands = [
        Candidate {
            role: Role::Goal,
            omega: &blind,
            result: &goal,
            repeat: false,
        },
        Candidate {
            role: Role::Information,
            omega: &pose,
            result: &harmless,
            repeat: false,
        },
        Candidate {
            role: Role::Information,
            omega: &grasp,
            result: &harmless,
            repeat: false,
        },
    ];
    let params = SelectionParams {
        delta: Delta::new(0.1).unwrap(),
        failure_penalty: 1.0,
        goals_inform: false,
    };
    let run =
        |term| select_with(&b, &cands, &exact(), &Transition::IDENTITY, &params, term).unwrap();
    let h2 = |p: f64| -p * p.ln() - (1.0 - p) * (1.0 - p).ln();

    let paper = run(InformationTerm::InfoGain);
    assert_eq!(paper.choice, Some(Choice::Information(1)));
    // IG: the entropy of the partitions {0, 1 | 2 | 3} and {0 | 1, 2, 3}
    let ig_pose = -0.5 * 0.5f64.ln() - 2.0 * 0.25 * 0.25f64.ln();
    assert!((paper.scores[1].info_gain.unwrap() - ig_pose).abs() < 1e-12);
    assert!((paper.scores[2].info_gain.unwrap() - h2(0.25)).abs() < 1e-12);

    let directed = run(InformationTerm::GoalDirected);
    assert_eq!(directed.choice, Some(Choice::Information(2)));
    // GIG: H2(1/4) less what is left about "cell 0" after each reading: reading 0 of the pose
    // probe leaves cells 0 and 1 (H2(1/2) with weight 1/2); the grasp probe leaves nothing
    let gig_pose = h2(0.25) - 0.5 * h2(0.5);
    assert!((directed.scores[1].info_gain.unwrap() - gig_pose).abs() < 1e-12);
    assert!((directed.scores[2].info_gain.unwrap() - h2(0.25)).abs() < 1e-12);
    assert_eq!(directed.scores[0].info_gain, None);
}
