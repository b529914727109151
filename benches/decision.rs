//! The opening decision of the belief-based controllers on the widest prior (5 cm, 30 degrees)
//! of each object, the costliest decision of a trial: the whole decision, and its parts per
//! trajectory (placing it on the belief, the goal and failure probabilities, the information
//! terms), with the work each information gain does (`InfoGainWork`, printed before its time).
//!
//! `cargo bench --bench decision`. The tables come from the cache of `wrt tables`, built there
//! first when missing (a few minutes).

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use wrt::belief::ObservationFn;
use wrt::experiment::{ArmFiles, Setup};
use wrt::policy::{
    FailuresOf, InfoGainWork, Mode, Robust, WrtModels, failure_probability, goal_info_gain,
    goal_probability, info_gain, info_gain_work,
};

fn bench(c: &mut Criterion) {
    for object in ["box", "pitcher"] {
        let parts = ArmFiles::shipped(object).load().unwrap();
        let prepared = parts
            .prepare(&wrt::model::cache::default_dir(), &|_, _| {})
            .unwrap();
        let (setup, params) = (&prepared.setup, &prepared.params);
        let prior = wrt::experiment::prior(&setup, params.levels.last().unwrap()).unwrap();
        let models = setup.models();
        let e = prior.most_likely_pose().unwrap();
        let mut g = c.benchmark_group(format!("decision/{object}"));
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(3));
        for (name, mode) in [
            ("robust-ig", Mode::Information),
            ("goal-directed", Mode::GoalDirected),
        ] {
            g.bench_function(
                format!("{name} opening, {} cells", prior.cells().len()),
                |bch| {
                    bch.iter(|| {
                        let mut r = Robust::with_mode(models, params.controller, mode);
                        black_box(r.next(&prior).unwrap())
                    })
                },
            );
        }
        let goals: Vec<_> = (0..models.roles().len())
            .filter(|&i| models.roles()[i] == wrt::policy::Role::Goal)
            .map(|i| {
                let p = models.placed(i, &e);
                p.prepare(prior.cells());
                p
            })
            .collect();
        let goal_refs: Vec<&dyn wrt::policy::ResultFn> = goals
            .iter()
            .map(|p| p as &dyn wrt::policy::ResultFn)
            .collect();
        let mut total = InfoGainWork::default();
        for i in 0..models.roles().len() {
            let name = &models.wrts()[i].name;
            g.bench_function(format!("{name}: place"), |bch| {
                bch.iter(|| {
                    let p = models.placed(i, &e);
                    p.prepare(prior.cells());
                    black_box(p)
                })
            });
            let p = models.placed(i, &e);
            p.prepare(prior.cells());
            g.bench_function(format!("{name}: goal and failure probability"), |bch| {
                bch.iter(|| goal_probability(&prior, &p) + failure_probability(&prior, &p))
            });
            let failure = FailuresOf(&p);
            let (_, work) =
                info_gain_work(&prior, &p, models.sensor(), models.transition(), &failure).unwrap();
            // What the exact information gain's cost grows with, beside its time.
            println!("decision/{object}/{name}: info gain work {work:?}");
            total.classes = total.classes.max(work.classes);
            total.pairs += work.pairs;
            total.share_adds += work.share_adds;
            total.mixture_terms += work.mixture_terms;
            g.bench_function(format!("{name}: info gain"), |bch| {
                bch.iter(|| {
                    info_gain(&prior, &p, models.sensor(), models.transition(), &failure).unwrap()
                })
            });
            g.bench_function(format!("{name}: goal-directed info gain"), |bch| {
                bch.iter(|| {
                    goal_info_gain(
                        &prior,
                        &p,
                        models.sensor(),
                        models.transition(),
                        &failure,
                        &goal_refs,
                    )
                    .unwrap()
                })
            });
        }
        let floor = Floor::new(&total);
        g.bench_function(
            "floor: the information gains' terms alone, one thread",
            |bch| bch.iter(|| black_box(floor.run())),
        );
        g.finish();
    }
}

/// The arithmetic of the exact information gains of one decision ([`InfoGainWork`] summed over
/// its trajectories) and nothing else, in the most favourable layout: the share multiply-adds
/// gathered in runs of eight from one table of class likelihoods (mixtures read in order), one
/// `ln` per mixture term and one `exp` per pair, on one thread. An exact method that visits
/// each of the formula's terms once, summing them in the order the exact sums take and with the
/// standard library's `exp` and `ln` (what keeps the decisions bit for bit), does at least
/// this; half its time is a floor for the decision on two cores. Measured beside the decision
/// so that the two are compared on the same machine.
struct Floor {
    rounds: usize,
    ln_count: usize,
    exp_count: usize,
    share_class: Vec<u32>,
    share_weight: Vec<f64>,
    likelihood: Vec<f64>,
    ln_args: Vec<f64>,
    exp_args: Vec<f64>,
}

/// Arguments of [`Floor`]'s logarithms and exponentials, taken over and over (8 MB each).
const FLOOR_ARGS: usize = 1 << 20;

/// Shares per mixture in [`Floor`]'s layout (the box's and the pitcher's mixtures hold 9.4 and
/// 9.7 classes on average; each observation reaches about eight).
const FLOOR_RUN: usize = 8;

impl Floor {
    fn new(w: &InfoGainWork) -> Floor {
        let mixtures = 1 << 16;
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let classes = w.classes.max(1);
        let share_class = (0..mixtures * FLOOR_RUN)
            .map(|_| (next() % classes as u64) as u32)
            .collect();
        let share_weight = (0..mixtures * FLOOR_RUN)
            .map(|i| 0.1 + (i % 7) as f64 * 0.1)
            .collect();
        let likelihood = (0..classes)
            .map(|i| (-((i % 50) as f64) * 0.2).exp())
            .collect();
        let unit = |i: usize| (i as f64 * 0.618_033_988_749_894_9).fract();
        Floor {
            rounds: (w.share_adds as usize).div_ceil(mixtures * FLOOR_RUN),
            share_class,
            share_weight,
            likelihood,
            ln_count: w.mixture_terms as usize,
            exp_count: w.pairs as usize,
            ln_args: (0..FLOOR_ARGS).map(|i| 1e-6 + unit(i)).collect(),
            exp_args: (0..FLOOR_ARGS).map(|i| -12.5 * unit(i)).collect(),
        }
    }

    fn run(&self) -> f64 {
        let mut sum = 0.0;
        for _ in 0..self.rounds {
            for (cls, ws) in self
                .share_class
                .chunks_exact(FLOOR_RUN)
                .zip(self.share_weight.chunks_exact(FLOOR_RUN))
            {
                let mut l = 0.0;
                for (&c, &w) in cls.iter().zip(ws) {
                    l += w * self.likelihood[c as usize];
                }
                sum += l;
            }
        }
        for start in (0..self.ln_count).step_by(FLOOR_ARGS) {
            for &x in &self.ln_args[..FLOOR_ARGS.min(self.ln_count - start)] {
                sum += x * x.ln();
            }
        }
        for start in (0..self.exp_count).step_by(FLOOR_ARGS) {
            for &x in &self.exp_args[..FLOOR_ARGS.min(self.exp_count - start)] {
                sum += x.exp();
            }
        }
        sum
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
