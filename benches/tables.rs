//! The off-line phase: building one WRT's relative table over the shipped 31 x 31 x 31 grid
//! (29 791 simulated executions, in parallel), against one execution of the same trajectory as
//! the baseline measured in the same run.
//!
//! `cargo bench --bench tables`; executions per second = 29 791 / the build's median, and the
//! ratio (29 791 x one execution) / build is the parallel speed-up.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use wrt::model::arm::build_table;
use wrt::model::tables::TablesConfig;
use wrt::sim::{Environment, Simulator, Trajectory};
use wrt::world::{Object, Scene, SceneConfig, Table};
use wrt::wrt::WrtLibrary;

fn config_file(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn bench(c: &mut Criterion) {
    let tables: TablesConfig = toml::from_str(&config_file("config/tables.toml")).unwrap();
    let scene_cfg: SceneConfig = toml::from_str(&config_file("config/scene.toml")).unwrap();
    let library = WrtLibrary::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/wrts/pitcher.toml"),
    )
    .unwrap();
    let scene = Scene::new(
        Table::try_from(scene_cfg.table).unwrap(),
        Object::load("pitcher").unwrap(),
        tables.reference,
    )
    .unwrap();
    let sim = Simulator::wam_bh8();
    let wrt = library
        .wrts
        .iter()
        .find(|w| w.name == "handle_grasp")
        .unwrap();
    let grid = tables.relative.grid().unwrap();
    let height = scene.table().height();

    let mut g = c.benchmark_group("tables");
    let placed = Trajectory::from_wrt(wrt, &tables.reference, height).unwrap();
    let env = Environment::from_scene_at(&scene, &tables.reference).unwrap();
    g.bench_function("one execution of handle_grasp (baseline)", |b| {
        b.iter(|| sim.execute(black_box(&placed), &env).unwrap())
    });
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(60));
    g.bench_function(
        format!(
            "build handle_grasp table, {} relative transforms",
            grid.len()
        ),
        |b| {
            b.iter(|| {
                build_table(
                    &sim,
                    &scene,
                    wrt,
                    &tables.reference,
                    &tables.observation,
                    grid.clone(),
                    &|_| {},
                )
                .unwrap()
            })
        },
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
