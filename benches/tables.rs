//! The off-line phase: building one WRT's relative table over a 31 x 31 x 31 grid (5 mm over
//! +-7.5 cm, 2 degrees over +-30 degrees: 29 791 simulated executions, in parallel) and over the
//! shipped grid of config/tables.toml, against one execution of the same trajectory as the
//! baseline measured in the same run.
//!
//! `cargo bench --bench tables`; executions per second = cells / the build's median, and
//! (cells x one execution) / build is the parallel speed-up. The shipped grid has 793 881 cells
//! (one build about 85 s on 2 cores), so its 10 samples take some 15 minutes.

#![warn(missing_docs)]

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use wrt::belief::{AxisConfig, Grid, GridAxes};
use wrt::model::build_table;
use wrt::sim::{Environment, Simulator, Trajectory};
use wrt::world::Pose2;

fn bench(c: &mut Criterion) {
    let (tables, scene, library) = common::shipped_pitcher();
    let sim = Simulator::wam_bh8();
    let wrt = library
        .wrts
        .iter()
        .find(|w| w.name == "handle_grasp")
        .unwrap();
    let axis = |resolution: f64, half_extent: f64| AxisConfig {
        resolution,
        half_extent,
    };
    let cube = GridAxes {
        x: axis(0.005, 0.075),
        y: axis(0.005, 0.075),
        theta: axis(2f64.to_radians(), 30f64.to_radians()),
    };
    let cube = Grid::new(&cube.around(Pose2::IDENTITY)).unwrap();
    let shipped = tables.relative_grid().unwrap();
    let height = scene.table().height();

    let mut g = c.benchmark_group("tables");
    let placed = Trajectory::from_wrt(wrt, &scene.pose(), height).unwrap();
    let env = Environment::from_scene_at(&scene, &scene.pose()).unwrap();
    g.bench_function("one execution of handle_grasp (baseline)", |b| {
        b.iter(|| sim.execute(black_box(&placed), &env).unwrap())
    });
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(60));
    for (name, grid) in [("31x31x31", cube), ("shipped", shipped)] {
        let label = format!(
            "build handle_grasp table, {name} grid, {} cells",
            grid.len()
        );
        g.bench_function(label, |b| {
            b.iter(|| {
                build_table(
                    &sim,
                    &scene,
                    wrt,
                    &scene.pose(),
                    &tables.observation,
                    grid.clone(),
                    &|_| {},
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
