//! Outcome tables over relative transforms `r = e^-1 w`, and their placement at an estimate.
//!
//! When `tau(e)` is feasible and nothing else is near, what happens when `tau(e)` runs in world
//! `w` depends only on `e^-1 w` (Section 3.2): the trajectory is rigidly attached to `e`, so moving
//! `e` and `w` together moves the whole scene. One simulation per cell of a grid of relative
//! transforms, bounded by the initial uncertainty, then serves every (w, e) pair. Relative
//! transforms beyond the table's grid take the nearest edge cell; size the grid so that this
//! only happens where the belief has no mass to speak of.

use crate::Result;
use crate::belief::{CellIndex, Grid, Observation, ObservationFn, TabulatedObservationFn};
use crate::policy::{Outcome, ResultFn, TabulatedResultFn};
use crate::world::Pose2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};

/// `Omega_tau` and `R_tau` of one trajectory over a grid of relative transforms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RelativeTable {
    grid: Grid,
    omega: TabulatedObservationFn,
    result: TabulatedResultFn,
}

impl RelativeTable {
    /// Builds the table by running `simulate(r)` for the relative transform `r` at every cell of
    /// `grid` (in parallel), merging equal nominal observations.
    ///
    /// # Arguments
    /// * `grid`: the grid of relative transforms (centred on the identity).
    /// * `simulate`: the nominal observation and outcome of the trajectory placed at the identity
    ///   in world `r`; must be deterministic.
    /// * `progress`: called with the number of cells done so far, from any thread.
    ///
    /// # Errors
    /// The first error `simulate` returns (by cell order).
    pub fn build(
        grid: Grid,
        simulate: impl Fn(&Pose2) -> Result<(Observation, Outcome)> + Sync,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<RelativeTable> {
        let done = AtomicU64::new(0);
        let runs: Vec<(Observation, Outcome)> = (0..grid.len() as CellIndex)
            .into_par_iter()
            .map(|c| {
                let r = simulate(&grid.center(c));
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                r
            })
            .collect::<Result<_>>()?;
        let n = grid.len();
        let outcomes = runs.iter().map(|r| r.1).collect();
        let omega = TabulatedObservationFn::from_fn(n, |c| runs[c as usize].0.clone());
        Ok(RelativeTable {
            result: TabulatedResultFn::new(outcomes, n)?,
            grid,
            omega,
        })
    }

    /// The grid of relative transforms.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The distinct nominal observations.
    pub fn observations(&self) -> &[Observation] {
        self.omega.observations()
    }

    /// The nominal observation index and outcome for relative transform `r` (nearest cell).
    pub fn lookup(&self, r: &Pose2) -> (usize, Outcome) {
        let c = self.grid.nearest(r);
        (self.omega.nominal_index(c), self.result.outcome(c))
    }

    /// The table placed at estimate `e`, as `Omega_tau(., e)` and `R_tau(e, .)` over the cells of
    /// the belief grid `cells`.
    pub fn placed<'a>(&'a self, cells: &'a Grid, e: Pose2) -> Placed<'a> {
        let inv = e.inverse();
        let (s, c) = inv.theta.sin_cos();
        Placed {
            table: self,
            cells,
            inv,
            sin_cos: (s, c),
        }
    }
}

/// A [`RelativeTable`] placed at one estimate: an [`ObservationFn`] and a [`ResultFn`] over the
/// belief's grid.
#[derive(Debug, Clone, Copy)]
pub struct Placed<'a> {
    table: &'a RelativeTable,
    cells: &'a Grid,
    inv: Pose2,
    sin_cos: (f64, f64),
}

impl Placed<'_> {
    /// `e^-1 w` for the centre of belief cell `cell`.
    pub fn relative(&self, cell: CellIndex) -> Pose2 {
        self.relative_pose(&self.cells.center(cell))
    }

    /// `e^-1 w` for pose `w`.
    fn relative_pose(&self, w: &Pose2) -> Pose2 {
        let (s, c) = self.sin_cos;
        Pose2::new(
            self.inv.x + c * w.x - s * w.y,
            self.inv.y + s * w.x + c * w.y,
            self.inv.theta + w.theta,
        )
    }

    fn relative_cell(&self, cell: CellIndex) -> CellIndex {
        self.table.grid.nearest(&self.relative(cell))
    }
}

impl ObservationFn for Placed<'_> {
    fn observations(&self) -> &[Observation] {
        self.table.omega.observations()
    }

    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.table.omega.nominal_index(self.relative_cell(cell))
    }
}

/// `R_tau(e, w)` at the centre of the belief cell; the cell's goal fraction is the share of its
/// centre and eight corners at which the table reaches the goal. The true pose may lie anywhere
/// in the cell, and a cell-centre result alone counts cells on the tolerance's edge as wholly
/// good, which made confident beliefs grasp wrongly.
impl ResultFn for Placed<'_> {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        self.table.result.outcome(self.relative_cell(cell))
    }

    fn goal_fraction(&self, cell: CellIndex) -> f64 {
        const GOAL: Outcome = Outcome::Ended { goal: true };
        let w = self.cells.center(cell);
        let half = [
            self.cells.x.step / 2.0,
            self.cells.y.step / 2.0,
            self.cells.theta.step / 2.0,
        ];
        let at = |p: &Pose2| {
            self.table
                .result
                .outcome(self.table.grid.nearest(&self.relative_pose(p)))
        };
        let corners = CORNERS
            .iter()
            .filter(|s| {
                at(&Pose2::new(
                    w.x + s[0] * half[0],
                    w.y + s[1] * half[1],
                    w.theta + s[2] * half[2],
                )) == GOAL
            })
            .count();
        let centre = usize::from(at(&w) == GOAL);
        (centre + corners) as f64 / (1 + CORNERS.len()) as f64
    }
}

/// The signs of a cell's eight corners.
const CORNERS: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, 1.0, 1.0],
    [1.0, -1.0, -1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, -1.0],
    [1.0, 1.0, 1.0],
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::{AxisConfig, GridConfig};
    use crate::probe::{Probe, ProbeWorld};

    fn grid(nominal: Pose2, half: f64) -> Grid {
        let a = AxisConfig {
            resolution: 0.01,
            half_extent: half,
        };
        Grid::new(&GridConfig {
            nominal,
            x: a,
            y: a,
            theta: AxisConfig {
                resolution: 0.05,
                half_extent: 0.2,
            },
        })
        .unwrap()
    }

    #[test]
    fn placed_table_agrees_with_direct_simulation_on_aligned_grids() {
        let world = ProbeWorld {
            size: [0.06, 0.2],
            quantum: 1e-4,
        };
        let probe = Probe {
            name: "p".into(),
            start: [-0.2, 0.05],
            direction: [1.0, 0.0],
            length: 0.3,
            goal: None,
        };
        let sim = |r: &Pose2| {
            let run = world.run(&probe, &Pose2::IDENTITY, r);
            Ok((world.observation(&probe, &run), world.outcome(&probe, &run)))
        };
        let rel = RelativeTable::build(grid(Pose2::IDENTITY, 0.1), sim, &|_| {}).unwrap();
        let cells = grid(Pose2::new(0.6, 0.0, 0.0), 0.05);
        // with e unrotated and on the belief grid, every e^-1 w is a relative cell centre
        for e_cell in [0, 17, 300, cells.len() as CellIndex - 1] {
            let e = cells.center(e_cell);
            let e = Pose2::new(e.x, e.y, 0.0);
            let placed = rel.placed(&cells, e);
            let (direct, direct_r) = world.tables(&probe, &cells, &e).unwrap();
            for w in 0..cells.len() as CellIndex {
                assert_eq!(placed.nominal(w), direct.nominal(w), "e {e:?} w {w}");
                assert_eq!(placed.outcome(w), direct_r.outcome(w));
            }
        }
    }

    /// A table whose goal holds where |x| <= `reach`, on a 5 mm relative grid.
    fn goal_band(reach: f64) -> RelativeTable {
        let a = |half: f64| AxisConfig {
            resolution: 0.005,
            half_extent: half,
        };
        let rel = Grid::new(&GridConfig {
            nominal: Pose2::IDENTITY,
            x: a(0.05),
            y: a(0.05),
            theta: AxisConfig {
                resolution: 0.05,
                half_extent: 0.2,
            },
        })
        .unwrap();
        let o = Observation::new(0, vec![0.0]).unwrap();
        RelativeTable::build(
            rel,
            |r| {
                Ok((
                    o.clone(),
                    Outcome::Ended {
                        goal: r.x.abs() <= reach + 1e-9,
                    },
                ))
            },
            &|_| {},
        )
        .unwrap()
    }

    #[test]
    fn a_belief_cells_goal_fraction_counts_its_centre_and_corners() {
        let cells = grid(Pose2::new(0.6, 0.0, 0.0), 0.03);
        let e = Pose2::new(0.6, 0.0, 0.0);
        let at_e = cells.nearest(&e);
        // a band narrower than the 1 cm cell: its centre is good, its corners are not
        let narrow = goal_band(0.0025);
        let placed = narrow.placed(&cells, e);
        assert_eq!(placed.outcome(at_e), Outcome::Ended { goal: true });
        assert_eq!(placed.goal_fraction(at_e), 1.0 / 9.0);
        // a band wider than the cell keeps all of it; the cell beside it straddles the edge
        let wide = goal_band(0.01);
        let placed = wide.placed(&cells, e);
        assert_eq!(placed.goal_fraction(at_e), 1.0);
        let beside = cells.nearest(&Pose2::new(0.61, 0.0, 0.0));
        assert_eq!(placed.outcome(beside), Outcome::Ended { goal: true });
        assert_eq!(placed.goal_fraction(beside), 5.0 / 9.0);
        let far = cells.nearest(&Pose2::new(0.63, 0.0, 0.0));
        assert_eq!(placed.goal_fraction(far), 0.0);
    }
}
