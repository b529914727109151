//! Benchmark workloads, shared by the criterion benches (`cargo bench`) and `wrt bench --json`,
//! so that both measure the same thing.
//!
//! The workloads use the point-probe model of [`crate::probe`] on the grid sizes the issue names:
//! a 41 x 41 x 61 grid (100 041 cells: 5 mm in x and y over +-10 cm, 1 degree in theta over +-30
//! degrees), beliefs on all of it or on a seeded random part of it.

mod baseline;
pub mod floor;

pub use baseline::{GaussianPass, exp_lanes};

use crate::belief::{
    AxisConfig, Belief, CellIndex, GaussianLikelihood, Grid, GridConfig, NeverFails, Observation,
    ObservationFn, SensorModel, TabulatedObservationFn, Transition,
};
use crate::policy::{info_gain, info_gain_naive};
use crate::probe::{Probe, ProbeWorld};
use crate::world::Pose2;
use rand::seq::index::sample;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// One belief with a trajectory's observation function and an observation to update on.
pub struct Workload {
    /// The belief.
    pub belief: Belief,
    /// `Omega` of the probe placed at the grid's nominal pose.
    pub omega: TabulatedObservationFn,
    /// The sensor model.
    pub sensor: SensorModel,
    /// An observation (the nominal one of a state near the middle of the support).
    pub observed: Observation,
}

impl Workload {
    /// One belief update on [`Workload::observed`], building the likelihood as a caller would.
    pub fn update(&self) -> Belief {
        let l = GaussianLikelihood::new(&self.omega, &self.sensor, &self.observed)
            .expect("workload shapes agree");
        self.belief
            .updated(&Transition::IDENTITY, &NeverFails, &l)
            .expect("the workload's observation is possible")
            .0
    }

    /// The fast information gain of the probe.
    pub fn info_gain(&self) -> f64 {
        info_gain(
            &self.belief,
            &self.omega,
            &self.sensor,
            &Transition::IDENTITY,
            &NeverFails,
        )
        .expect("workload shapes agree")
    }

    /// The naive (quadratic) information gain of the probe.
    pub fn info_gain_naive(&self) -> f64 {
        info_gain_naive(
            &self.belief,
            &self.omega,
            &self.sensor,
            &Transition::IDENTITY,
            &NeverFails,
        )
        .expect("workload shapes agree")
    }

    /// The [`GaussianPass`] baseline of this workload's update: one prediction per cell (the
    /// nominal reading, or one far beyond the cutoff where the nominal observation has none) and
    /// the same masses.
    pub fn gaussian_pass(&self) -> GaussianPass {
        let observed = self.observed.values().first().copied().unwrap_or(0.0);
        let far = observed + 1e3 * self.sensor.sigma[0];
        GaussianPass {
            predicted: self
                .belief
                .cells()
                .iter()
                .map(|&c| {
                    self.omega
                        .nominal(c)
                        .values()
                        .first()
                        .copied()
                        .unwrap_or(far)
                })
                .collect(),
            mass: self.belief.masses().to_vec(),
            observed,
            sigma: self.sensor.sigma[0],
        }
    }

    /// Number of distinct nominal observations among the belief's cells.
    pub fn observation_classes(&self) -> usize {
        let mut seen: Vec<usize> = self
            .belief
            .cells()
            .iter()
            .map(|&c| self.omega.nominal_index(c))
            .collect();
        seen.sort_unstable();
        seen.dedup();
        seen.len()
    }
}

/// The 41 x 41 x 61 benchmark grid around (0.6, 0, 0).
pub fn grid() -> Arc<Grid> {
    let xy = AxisConfig {
        resolution: 0.005,
        half_extent: 0.1,
    };
    Arc::new(
        Grid::new(&GridConfig {
            nominal: Pose2::new(0.6, 0.0, 0.0),
            x: xy,
            y: xy,
            theta: AxisConfig {
                resolution: 1f64.to_radians(),
                half_extent: 30f64.to_radians(),
            },
        })
        .expect("the benchmark grid is valid"),
    )
}

/// A workload on `support` cells of the grid chosen with `seed` (all of them when `support` is the
/// grid size, with equal masses; random masses otherwise).
pub fn workload(support: usize, seed: u64) -> Workload {
    let grid = grid();
    let n = grid.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (cells, mass): (Vec<CellIndex>, Vec<f64>) = if support >= n {
        ((0..n as CellIndex).collect(), vec![1.0; n])
    } else {
        let mut cells: Vec<CellIndex> = sample(&mut rng, n, support)
            .into_iter()
            .map(|c| c as CellIndex)
            .collect();
        cells.sort_unstable();
        let mass = (0..support).map(|_| rng.random_range(0.1..1.0)).collect();
        (cells, mass)
    };
    let belief = Belief::from_masses(grid.clone(), cells, mass, 0.0, 0.0).expect("positive masses");
    let world = ProbeWorld {
        size: [0.06, 0.20],
        quantum: 0.0005,
    };
    // A push along +x at the box's end: it touches the -x face, or misses past the end.
    let probe = Probe {
        name: "push_x_end".into(),
        start: [-0.25, 0.07],
        direction: [1.0, 0.0],
        length: 0.4,
        goal: None,
    };
    let e = Pose2::new(0.6, 0.0, 0.0);
    let (omega, _) = world
        .tables(&probe, &grid, &e)
        .expect("the benchmark probe is valid");
    let middle = belief.cells()[belief.cells().len() / 2];
    let observed = omega.nominal(middle).clone();
    Workload {
        belief,
        omega,
        sensor: SensorModel {
            sigma: vec![0.005],
            sensors: 1,
            error_rate: 0.02,
            cutoff: 5.0,
            failed_likelihood: 0.01,
        },
        observed,
    }
}

/// Median and spread of one measurement, nanoseconds per call.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Timing {
    /// Median.
    pub median_ns: f64,
    /// 10th percentile.
    pub p10_ns: f64,
    /// 90th percentile.
    pub p90_ns: f64,
    /// Number of timed calls.
    pub samples: usize,
}

/// Times `f` over at least `min_samples` calls and at least `budget` of wall time.
pub fn time<T>(budget: Duration, min_samples: usize, f: impl FnMut() -> T) -> Timing {
    let mut ns = Vec::new();
    time_into(&mut ns, budget, min_samples, f);
    timing_of(ns)
}

/// Adds to `ns` the durations (nanoseconds) of at least `min_samples` calls of `f` over at least
/// `budget` of wall time, after one untimed call: for callers that alternate several
/// measurements in rounds, so that a change in the machine's speed during the run reaches them
/// all alike.
pub fn time_into<T>(
    ns: &mut Vec<f64>,
    budget: Duration,
    min_samples: usize,
    mut f: impl FnMut() -> T,
) {
    std::hint::black_box(f());
    let start = Instant::now();
    let mut taken = 0;
    while taken < min_samples || start.elapsed() < budget {
        let t = Instant::now();
        std::hint::black_box(f());
        ns.push(t.elapsed().as_nanos() as f64);
        taken += 1;
    }
}

/// Adds to `ns` the durations of at least `min_samples` calls of `f` over at least `budget`, each
/// on a state that `fresh` makes of `on` outside the timed part (an update on a fresh copy of its
/// prior).
pub fn time_fresh_into<C: ?Sized, S, T>(
    ns: &mut Vec<f64>,
    budget: Duration,
    min_samples: usize,
    on: &mut C,
    mut fresh: impl FnMut(&mut C) -> S,
    mut f: impl FnMut(&mut C, S) -> T,
) {
    let start = Instant::now();
    let mut taken = 0;
    while taken < min_samples || start.elapsed() < budget {
        let state = fresh(on);
        let t = Instant::now();
        std::hint::black_box(f(on, state));
        ns.push(t.elapsed().as_nanos() as f64);
        taken += 1;
    }
}

/// The [`Timing`] of call durations `ns` (nanoseconds, any order, at least one), for callers
/// that time the calls themselves (one that needs a fresh state before each).
pub fn timing_of(mut ns: Vec<f64>) -> Timing {
    ns.sort_by(f64::total_cmp);
    let q = |p: f64| ns[((ns.len() - 1) as f64 * p).round() as usize];
    Timing {
        median_ns: q(0.5),
        p10_ns: q(0.1),
        p90_ns: q(0.9),
        samples: ns.len(),
    }
}

/// The figures `wrt bench --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Cells of the benchmark grid.
    pub grid_cells: usize,
    /// One update (likelihood construction included) on the dense belief.
    pub update_dense: Timing,
    /// The baseline of the dense update with the standard library's `exp`
    /// ([`GaussianPass::scalar`]).
    pub gaussian_pass_scalar: Timing,
    /// The baseline with a vectorised `exp` ([`GaussianPass::vectorised`]).
    pub gaussian_pass_vectorised: Timing,
    /// Median dense update over median vectorised baseline, both measured in this run.
    pub update_dense_over_vectorised: f64,
    /// One update on a belief with 10 % of the cells.
    pub update_sparse_10pct: Timing,
    /// Fast information gain on a 50 000-cell belief.
    pub info_gain_50k: Timing,
    /// Distinct nominal observations among those 50 000 cells.
    pub info_gain_50k_classes: usize,
    /// Fast information gain on a 2 000-cell belief.
    pub info_gain_fast_2k: Timing,
    /// The naive formula on the same belief.
    pub info_gain_naive_2k: Timing,
    /// Median naive time over median fast time, both measured in this run.
    pub naive_over_fast_2k: f64,
    /// `|fast - naive|` on the 2 000-cell belief, nats.
    pub info_gain_2k_abs_diff: f64,
}

/// Runs every workload for about `budget` each.
pub fn run(budget: Duration) -> Report {
    let n = grid().len();
    let dense = workload(n, 1);
    let sparse = workload(n / 10, 2);
    let fifty = workload(50_000, 3);
    let two = workload(2_000, 4);
    let pass = dense.gaussian_pass();
    let mut out = vec![0.0; n];
    let update_dense = time(budget, 10, || dense.update());
    let scalar = time(budget, 10, || pass.scalar(&mut out));
    let vectorised = time(budget, 10, || pass.vectorised(&mut out));
    let fast_2k = time(budget, 10, || two.info_gain());
    let naive_2k = time(budget, 3, || two.info_gain_naive());
    Report {
        grid_cells: n,
        update_dense,
        gaussian_pass_scalar: scalar,
        gaussian_pass_vectorised: vectorised,
        update_dense_over_vectorised: update_dense.median_ns / vectorised.median_ns,
        update_sparse_10pct: time(budget, 10, || sparse.update()),
        info_gain_50k: time(budget, 10, || fifty.info_gain()),
        info_gain_50k_classes: fifty.observation_classes(),
        info_gain_fast_2k: fast_2k,
        info_gain_naive_2k: naive_2k,
        naive_over_fast_2k: naive_2k.median_ns / fast_2k.median_ns,
        info_gain_2k_abs_diff: (two.info_gain() - two.info_gain_naive()).abs(),
    }
}
