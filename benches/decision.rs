//! The opening decision of the belief-based controllers on the widest prior (5 cm, 30 degrees)
//! of each object, the costliest decision of a trial: the whole decision, and its parts per
//! trajectory (placing it on the belief, the goal and failure probabilities, the information
//! terms).
//!
//! `cargo bench --bench decision`. The tables come from the cache of `wrt tables`, built there
//! first when missing (a few minutes).

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use wrt::belief::{Belief, GaussianPrior, ObservationFn};
use wrt::experiment::{ArmFiles, Setup};
use wrt::policy::{
    FailuresOf, Mode, Robust, WrtModels, failure_probability, goal_info_gain, goal_probability,
    info_gain,
};

fn bench(c: &mut Criterion) {
    for object in ["box", "pitcher"] {
        let parts = ArmFiles::shipped(object).load().unwrap();
        let prepared = parts
            .prepare(&wrt::model::cache::default_dir(), &|_, _| {})
            .unwrap();
        let (setup, params) = (&prepared.setup, &prepared.params);
        let widest = params.levels.last().unwrap();
        let prior = Belief::gaussian(
            setup.grid().clone(),
            &GaussianPrior {
                mean: setup.estimate(),
                std: [widest.std_xy, widest.std_xy, widest.std_theta],
            },
            setup.prune_below(),
        )
        .unwrap();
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
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
