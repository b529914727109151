//! The arm's tables placed on the belief, on the 19 375-cell prior of the experiment's largest
//! level (5 cm, 30 degrees): a reading's likelihood integrated over every cell, against one
//! centre lookup per cell as the baseline in the same run; the belief update it feeds; and the
//! information gain of the handle grasp on that prior, the costliest part of an opening decision.
//!
//! `cargo bench --bench placed`. The pitcher's tables come from the cache of `wrt tables`
//! (`$XDG_CACHE_HOME/wrt`, else `~/.cache/wrt`), built there first when missing (about a minute).

#![warn(missing_docs)]

mod common;

use common::repo;
use criterion::{Criterion, criterion_group, criterion_main};
use serde::Deserialize;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;
use wrt::belief::{
    Belief, GaussianLikelihood, GaussianPrior, Grid, GridConfig, Likelihood, ObservationFn,
    Transition,
};
use wrt::model::tables::load_or_build;
use wrt::policy::{FailuresOf, info_gain};
use wrt::sim::Simulator;
use wrt::world::Pose2;

/// The parts of config/experiment.toml this benchmark reads.
#[derive(Deserialize)]
struct Experiment {
    estimate: Pose2,
    grid: GridConfig,
    prune_below: f64,
}

fn bench(c: &mut Criterion) {
    let (tables, scene, library) = common::shipped_pitcher();
    let exp: Experiment = wrt::config::load_toml(&repo("config/experiment.toml")).unwrap();
    let loaded = load_or_build(
        &Simulator::wam_bh8(),
        &scene,
        &library,
        &tables,
        &wrt::model::cache::default_dir(),
        &|_, _| {},
    )
    .unwrap();
    let handle = library
        .wrts
        .iter()
        .position(|w| w.name == "handle_grasp")
        .unwrap();
    let table = &loaded[handle].table;
    let grid = Arc::new(Grid::new(&exp.grid).unwrap());
    let e = exp.estimate;
    let prior = GaussianPrior {
        mean: e,
        std: [0.05, 0.05, 30f64.to_radians()],
    };
    let b = Belief::gaussian(grid.clone(), &prior, exp.prune_below).unwrap();
    let placed = table.placed(&grid, e);
    // A reading of the handle grasp closing on the handle, 2 cm aside and 17 degrees turned.
    let near = grid.nearest(&Pose2::new(e.x + 0.004, e.y + 0.022, e.theta - 0.305));
    let reading = placed.nominal(near).clone();
    let sensor = &tables.sensor;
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
