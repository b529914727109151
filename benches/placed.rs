//! The arm's tables placed on the belief, on the prior of the experiment's widest level (5 cm,
//! 30 degrees; 112 125 cells with the shipped files): a reading's likelihood integrated over
//! every cell, against one centre lookup per cell as the baseline in the same run; the belief
//! update it feeds; and the information gain of the handle grasp on that prior, the costliest part
//! of an opening decision.
//!
//! `cargo bench --bench placed`. The pitcher's tables come from the cache of `wrt tables`
//! (`$XDG_CACHE_HOME/wrt`, else `~/.cache/wrt`), built there first when missing (minutes);
//! `WRT_CONFIG_DIR` points it at other files, as it does `wrt`.

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use wrt::belief::{
    Belief, GaussianLikelihood, GaussianPrior, Likelihood, ObservationFn, Transition,
};
use wrt::experiment::ArmFiles;
use wrt::policy::{FailuresOf, info_gain};
use wrt::world::Pose2;

fn bench(c: &mut Criterion) {
    // The shipped files (or those of `WRT_CONFIG_DIR`), assembled as `wrt experiment` does.
    let parts = ArmFiles::shipped("pitcher").load().unwrap();
    let loaded = parts
        .load_tables(&wrt::model::cache::default_dir(), &|_, _| {})
        .unwrap();
    let handle = parts
        .library
        .wrts
        .iter()
        .position(|w| w.name == "handle_grasp")
        .unwrap();
    let table = &loaded[handle].table;
    let grid = parts.grid.clone();
    let e = parts.nominal();
    let widest = parts.experiment.levels.last().unwrap();
    let prior = GaussianPrior {
        mean: e,
        std: [widest.std_xy, widest.std_xy, widest.std_theta],
    };
    let b = Belief::gaussian(grid.clone(), &prior, parts.experiment.prune_below).unwrap();
    let placed = table.placed(&grid, e);
    // A reading of the handle grasp closing on the handle, 2 cm aside and 17 degrees turned.
    let near = grid.nearest(&Pose2::new(e.x + 0.004, e.y + 0.022, e.theta - 0.305));
    let reading = placed.nominal(near).clone();
    let sensor = &parts.tables.sensor;
    let likelihood = GaussianLikelihood::new(&placed, sensor, &reading).unwrap();

    let mut g = c.benchmark_group("placed");
    g.warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    let cells = b.cells().len();
    g.bench_function(format!("centre lookup, {cells} cells (baseline)"), |bch| {
        bch.iter(|| {
            b.cells()
                .iter()
                .map(|&c| placed.nominal_index(black_box(c)))
                .sum::<usize>()
        })
    });
    g.bench_function(format!("likelihood over the cell, {cells} cells"), |bch| {
        bch.iter(|| {
            b.cells()
                .iter()
                .map(|&c| likelihood.likelihood(black_box(c)))
                .sum::<f64>()
        })
    });
    g.bench_function("belief update", |bch| {
        bch.iter(|| {
            b.updated(&Transition::IDENTITY, &FailuresOf(&placed), &likelihood)
                .unwrap()
        })
    });
    g.sample_size(10);
    g.bench_function("information gain of handle_grasp on the prior", |bch| {
        bch.iter(|| {
            info_gain(
                &b,
                &placed,
                sensor,
                &Transition::IDENTITY,
                &FailuresOf(&placed),
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
