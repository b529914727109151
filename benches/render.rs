//! Criterion benchmarks of the belief pictures: the Gaussian prior of the arm experiment's grid
//! (25 x 25 x 31 cells, level 3) drawn as balls, plain and coloured by a second quantity.

#![warn(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;
use wrt::belief::{AxisConfig, Belief, GaussianPrior, Grid, GridConfig};
use wrt::render::belief::{BeliefPicture, CellValues, cells_rgb};
use wrt::world::Pose2;

fn prior() -> Belief {
    let nominal = Pose2::new(0.65, 0.0, 0.0);
    let xy = AxisConfig {
        resolution: 0.01,
        half_extent: 0.12,
    };
    let grid = Grid::new(&GridConfig {
        nominal,
        x: xy,
        y: xy,
        theta: AxisConfig {
            resolution: 0.05236,
            half_extent: std::f64::consts::FRAC_PI_4,
        },
    })
    .unwrap();
    let p = GaussianPrior {
        mean: nominal,
        std: [0.05, 0.05, 0.2618],
    };
    Belief::gaussian(Arc::new(grid), &p, 1e-9).unwrap()
}

fn belief_picture(c: &mut Criterion) {
    let b = prior();
    let size = CellValues::of_belief(&b);
    let opts = BeliefPicture::default();
    let mut g = c.benchmark_group("belief_picture_25x25x31");
    g.bench_function("balls", |bench| {
        bench.iter(|| black_box(cells_rgb(&size, None, &opts).unwrap()))
    });
    g.bench_function("balls_coloured", |bench| {
        bench.iter(|| black_box(cells_rgb(&size, Some(&size), &opts).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, belief_picture);
criterion_main!(benches);
