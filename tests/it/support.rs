//! Tiny hand-made grids, beliefs and models shared by the tests.

use std::sync::Arc;
use wrt::belief::{
    AxisConfig, Belief, CellIndex, Grid, GridConfig, Observation, SensorModel,
    TabulatedObservationFn,
};
use wrt::world::{Pose2, SceneConfig};

/// A grid with at least `n` cells along x (1 cm apart; the next odd count), one along y and theta.
pub fn grid_with_cells(n: usize) -> Arc<Grid> {
    let half = (n / 2) as f64 * 0.01;
    let g = Grid::new(&GridConfig {
        nominal: Pose2::new(0.0, 0.0, 0.0),
        x: AxisConfig {
            resolution: 0.01,
            half_extent: half,
        },
        y: AxisConfig {
            resolution: 0.01,
            half_extent: 0.0,
        },
        theta: AxisConfig {
            resolution: 0.1,
            half_extent: 0.0,
        },
    })
    .unwrap();
    assert!(g.len() >= n);
    Arc::new(g)
}

/// A belief with the given probabilities on cells 0, 1, ...
pub fn belief(p: &[f64]) -> Belief {
    let g = grid_with_cells(p.len());
    Belief::from_masses(g, (0..p.len() as CellIndex).collect(), p.to_vec(), 0.0, 0.0).unwrap()
}

/// A one-value observation function: cell `i` observes `values[i]` with `touched[i]`.
pub fn omega(values: &[f64], touched: &[u32], cells: usize) -> TabulatedObservationFn {
    TabulatedObservationFn::from_fn(cells, |c| {
        let i = (c as usize).min(values.len() - 1);
        Observation::new(touched[i], vec![values[i]]).unwrap()
    })
}

/// A Gaussian sensor model on one value with one touched flag.
pub fn sensor(sigma: f64, error_rate: f64, cutoff: f64) -> SensorModel {
    SensorModel {
        sigma: vec![sigma],
        sensors: 1,
        error_rate,
        cutoff,
        failed_likelihood: 0.0,
    }
}

/// The shipped `config/tables.toml` with its relative grid replaced by `xy` (x and y) and
/// `theta`, each `(resolution, half_extent)`, written to `dir/tables.toml`; returns the path.
/// Small grids keep the table builds of debug-build tests quick.
pub fn coarse_tables_config(dir: &std::path::Path, xy: (f64, f64), theta: (f64, f64)) -> String {
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/tables.toml");
    let mut cfg: toml::Table = std::fs::read_to_string(shipped).unwrap().parse().unwrap();
    let axis = |(resolution, half_extent): (f64, f64)| {
        let mut t = toml::Table::new();
        t.insert("resolution".into(), resolution.into());
        t.insert("half_extent".into(), half_extent.into());
        toml::Value::Table(t)
    };
    let relative = cfg["relative"].as_table_mut().unwrap();
    relative.insert("x".into(), axis(xy));
    relative.insert("y".into(), axis(xy));
    relative.insert("theta".into(), axis(theta));
    let path = dir.join("tables.toml");
    std::fs::write(&path, toml::to_string(&cfg).unwrap()).unwrap();
    path.to_str().unwrap().to_owned()
}

/// Runs the `wrt` binary with `args` from a fresh empty folder, without a user configuration
/// folder, so that every command is shown to work away from the repository.
pub fn run_wrt(args: &[&str]) -> std::process::Output {
    let cwd = tempfile::tempdir().unwrap();
    wrt_command(env!("CARGO_BIN_EXE_wrt").as_ref(), cwd.path())
        .args(args)
        .output()
        .expect("the wrt binary runs")
}

/// The `wrt` program `exe` to run in `cwd`, with no `WRT_CONFIG_DIR` from the caller's
/// environment.
pub fn wrt_command(exe: &std::path::Path, cwd: &std::path::Path) -> std::process::Command {
    let mut c = std::process::Command::new(exe);
    c.current_dir(cwd).env_remove(wrt::shipped::CONFIG_DIR_VAR);
    c
}

/// An RGB PNG's width, height and pixels.
pub fn decode_rgb_png(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    assert_eq!(info.color_type, png::ColorType::Rgb);
    (info.width, info.height, buf)
}

/// The shipped scene file `config/scene.toml` as the library parses it: the table and the
/// nominal object pose that the arm's tests place their trajectories at, read rather than
/// copied so that they follow the file.
pub fn shipped_scene() -> SceneConfig {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(wrt::shipped::SCENE);
    wrt::config::load_toml(&path).unwrap()
}
