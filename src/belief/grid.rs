//! The discretised state space: a uniform grid of (x, y, theta) cells around a nominal pose.

use crate::world::Pose2;
use crate::world::pose::wrap_angle;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// The index of one cell of a [`Grid`], `(ix * ny + iy) * ntheta + itheta`.
pub type CellIndex = u32;

/// The largest grid the belief accepts: cell indices are `u32`, and far smaller grids already take
/// seconds per update.
pub const MAX_CELLS: usize = 1 << 26;

/// The discretisation of one axis, as written in a config file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisConfig {
    /// Cell width: metres for x and y, radians for theta. Must be positive.
    pub resolution: f64,
    /// How far the grid reaches on each side of the nominal pose, same unit. The axis has
    /// `2 * round(half_extent / resolution) + 1` cells, so that the nominal pose is a cell centre.
    /// For theta, `half_extent = pi` means a full turn: the axis then wraps and has
    /// `round(2 pi / resolution)` cells.
    pub half_extent: f64,
}

/// The grid of world states, as written in a config file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridConfig {
    /// The pose the grid is centred on (usually the nominal object placement).
    pub nominal: Pose2,
    /// Discretisation of x, metres.
    pub x: AxisConfig,
    /// Discretisation of y, metres.
    pub y: AxisConfig,
    /// Discretisation of theta, radians.
    pub theta: AxisConfig,
}

/// The three axes of a grid without its centre, as written in a config file whose grid is
/// centred on a pose given elsewhere (the scene's nominal object pose, or the identity for
/// relative transforms).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridAxes {
    /// Discretisation of x, metres.
    pub x: AxisConfig,
    /// Discretisation of y, metres.
    pub y: AxisConfig,
    /// Discretisation of theta, radians.
    pub theta: AxisConfig,
}

impl GridAxes {
    /// The grid of these axes centred on `nominal`.
    pub fn around(&self, nominal: Pose2) -> GridConfig {
        GridConfig {
            nominal,
            x: self.x,
            y: self.y,
            theta: self.theta,
        }
    }
}

/// One axis of a [`Grid`]: `n` cells of width `step`, the first centred at `first`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Centre of cell 0.
    pub first: f64,
    /// Cell width.
    pub step: f64,
    /// Number of cells.
    pub n: usize,
    /// Whether the axis is a full turn, so that cell `n - 1` neighbours cell 0.
    pub wraps: bool,
}

impl Axis {
    /// Centre of cell `i`.
    pub fn center(&self, i: usize) -> f64 {
        let c = self.first + self.step * i as f64;
        if self.wraps { wrap_angle(c) } else { c }
    }

    /// The cell containing coordinate `v`, or `None` outside a non-wrapping axis.
    pub fn locate(&self, v: f64) -> Option<usize> {
        if !v.is_finite() {
            return None;
        }
        let offset = if self.wraps {
            wrap_angle(v - self.first + self.step / 2.0).rem_euclid(TAU)
        } else {
            v - self.first + self.step / 2.0
        };
        let i = (offset / self.step).floor();
        if i < 0.0 {
            return None;
        }
        let i = i as usize;
        match (i < self.n, self.wraps) {
            (true, _) => Some(i),
            // Rounding can put a value a hair past the last cell of a full turn.
            (false, true) => Some(0),
            (false, false) => None,
        }
    }

    /// The cell containing `v`, or the nearest end cell when `v` lies beyond a non-wrapping
    /// axis (or is not finite).
    pub fn nearest(&self, v: f64) -> usize {
        self.locate(v)
            .unwrap_or_else(|| if v > self.first { self.n - 1 } else { 0 })
    }

    /// Lower and upper bound of cell `i` (for theta, unwrapped: `lo < hi` always).
    pub fn bounds(&self, i: usize) -> (f64, f64) {
        let c = self.first + self.step * i as f64;
        (c - self.step / 2.0, c + self.step / 2.0)
    }

    fn from_config(field: &str, cfg: &AxisConfig, centre: f64, angular: bool) -> Result<Axis> {
        let AxisConfig {
            resolution,
            half_extent,
        } = *cfg;
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Error::invalid_config(
                format!("{field}.resolution"),
                format!("must be a positive finite number, got {resolution}"),
            ));
        }
        if !(half_extent.is_finite() && half_extent >= 0.0) {
            return Err(Error::invalid_config(
                format!("{field}.half_extent"),
                format!("must be a non-negative finite number, got {half_extent}"),
            ));
        }
        if angular && half_extent > PI + 1e-9 {
            return Err(Error::invalid_config(
                format!("{field}.half_extent"),
                format!("must be at most pi (a full turn), got {half_extent}"),
            ));
        }
        let too_many = |n: f64| {
            Error::invalid_config(
                format!("{field}.resolution"),
                format!("gives {n} cells on this axis, more than the grid allows ({MAX_CELLS})"),
            )
        };
        if angular && half_extent >= PI - 1e-9 {
            let n = (TAU / resolution).round().max(1.0);
            if n > MAX_CELLS as f64 {
                return Err(too_many(n));
            }
            let step = TAU / n;
            return Ok(Axis {
                first: wrap_angle(centre - step * (n / 2.0).floor()),
                step,
                n: n as usize,
                wraps: true,
            });
        }
        let half = (half_extent / resolution).round();
        let n = 2.0 * half + 1.0;
        if n > MAX_CELLS as f64 {
            return Err(too_many(n));
        }
        Ok(Axis {
            first: centre - half * resolution,
            step: resolution,
            n: n as usize,
            wraps: false,
        })
    }
}

/// A uniform grid of (x, y, theta) cells: the discretised world states `w` of the method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// The x axis, metres.
    pub x: Axis,
    /// The y axis, metres.
    pub y: Axis,
    /// The theta axis, radians.
    pub theta: Axis,
}

impl Grid {
    /// Builds the grid a config describes.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the field when a
    /// resolution is not positive, an extent is negative, a value is not finite, theta reaches
    /// past a full turn, or the grid would have more than [`MAX_CELLS`] cells.
    pub fn new(cfg: &GridConfig) -> Result<Grid> {
        if !cfg.nominal.is_finite() {
            return Err(Error::invalid_config(
                "grid.nominal",
                format!("must be finite, got {:?}", cfg.nominal),
            ));
        }
        let grid = Grid {
            x: Axis::from_config("grid.x", &cfg.x, cfg.nominal.x, false)?,
            y: Axis::from_config("grid.y", &cfg.y, cfg.nominal.y, false)?,
            theta: Axis::from_config("grid.theta", &cfg.theta, cfg.nominal.theta, true)?,
        };
        let n = grid.x.n as f64 * grid.y.n as f64 * grid.theta.n as f64;
        if n > MAX_CELLS as f64 {
            return Err(Error::invalid_config(
                "grid",
                format!("has {n} cells, more than the belief allows ({MAX_CELLS})"),
            ));
        }
        Ok(grid)
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.x.n * self.y.n * self.theta.n
    }

    /// Whether the grid has no cells (never true for a grid built by [`Grid::new`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The linear index of cell `(ix, iy, itheta)`.
    pub fn index(&self, ix: usize, iy: usize, itheta: usize) -> CellIndex {
        ((ix * self.y.n + iy) * self.theta.n + itheta) as CellIndex
    }

    /// The per-axis coordinates `(ix, iy, itheta)` of a cell.
    pub fn coords(&self, cell: CellIndex) -> (usize, usize, usize) {
        // In u32, as the index is (every axis fits, MAX_CELLS < 2^32): a 32-bit division is
        // the cheaper one, and the per-cell passes (moments, placements) make two.
        let (tn, yn) = (self.theta.n as u32, self.y.n as u32);
        let it = cell % tn;
        let rest = cell / tn;
        ((rest / yn) as usize, (rest % yn) as usize, it as usize)
    }

    /// `cells` split into runs that share an (x, y) row of headings, each with its row's
    /// coordinates ([`CellRow`]): consecutive cells of a belief (kept in increasing order) mostly
    /// share their row, so a per-cell pass decodes a cell with a subtraction and divides only
    /// where a row begins. Any order gives the right coordinates; increasing order, the fewest
    /// runs.
    pub(crate) fn rows(&self, cells: &[CellIndex]) -> Vec<CellRow> {
        let tn = self.theta.n as CellIndex;
        let mut rows: Vec<CellRow> = Vec::new();
        for (i, &cell) in cells.iter().enumerate() {
            match rows.last_mut() {
                Some(r) if (r.start..r.start + tn).contains(&cell) => r.end = i + 1,
                _ => {
                    let (x, y, it) = self.coords(cell);
                    rows.push(CellRow {
                        end: i + 1,
                        x,
                        y,
                        start: cell - it as CellIndex,
                    });
                }
            }
        }
        rows
    }

    /// The pose at a cell's centre.
    pub fn center(&self, cell: CellIndex) -> Pose2 {
        let (ix, iy, it) = self.coords(cell);
        Pose2::new(self.x.center(ix), self.y.center(iy), self.theta.center(it))
    }

    /// The cell containing `pose`, or `None` when it lies outside the grid.
    pub fn locate(&self, pose: &Pose2) -> Option<CellIndex> {
        Some(self.index(
            self.x.locate(pose.x)?,
            self.y.locate(pose.y)?,
            self.theta.locate(pose.theta)?,
        ))
    }

    /// The cell containing `pose`, or the nearest cell of the grid when it lies outside.
    pub fn nearest(&self, pose: &Pose2) -> CellIndex {
        self.index(
            self.x.nearest(pose.x),
            self.y.nearest(pose.y),
            self.theta.nearest(pose.theta),
        )
    }
}

/// A run of cells in one (x, y) row of headings ([`Grid::rows`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CellRow {
    /// One past the run's last position in the cells it was made of (the next run starts here).
    pub end: usize,
    /// The row's x coordinate.
    pub x: usize,
    /// The row's y coordinate.
    pub y: usize,
    /// The row's cell of heading 0: a cell's heading coordinate is `cell - start`.
    pub start: CellIndex,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(res: f64, half: f64, theta_half: f64) -> GridConfig {
        GridConfig {
            nominal: Pose2::new(0.6, 0.1, 0.2),
            x: AxisConfig {
                resolution: res,
                half_extent: half,
            },
            y: AxisConfig {
                resolution: res,
                half_extent: half,
            },
            theta: AxisConfig {
                resolution: 0.1,
                half_extent: theta_half,
            },
        }
    }

    #[test]
    fn rows_give_the_coords_of_every_cell() {
        // Axis lengths of one (a single theta) and a full turn (63 headings) among them.
        for (half, theta_half) in [(0.05, 0.0), (0.2, 0.3), (0.01, std::f64::consts::PI)] {
            let g = Grid::new(&cfg(0.01, half, theta_half)).unwrap();
            let n = g.len() as CellIndex;
            let every: Vec<CellIndex> = (0..n).collect();
            // Skipping cells, and in no order at all.
            let scattered: Vec<CellIndex> = (0..n)
                .step_by(5)
                .chain((0..n).rev().step_by(3))
                .chain([0, n - 1, 0])
                .collect();
            for cells in [&every[..], &scattered[..], &[]] {
                let rows = g.rows(cells);
                let mut from = 0;
                for r in &rows {
                    assert!(r.end > from, "an empty run at {from}");
                    for &cell in &cells[from..r.end] {
                        let it = (cell - r.start) as usize;
                        assert_eq!((r.x, r.y, it), g.coords(cell), "cell {cell}");
                    }
                    from = r.end;
                }
                assert_eq!(from, cells.len(), "every cell is in a run");
            }
            assert_eq!(
                g.rows(&every).len(),
                g.x.n * g.y.n,
                "a run per row in order"
            );
        }
    }

    #[test]
    fn nominal_is_a_cell_centre_and_round_trips() {
        let g = Grid::new(&cfg(0.01, 0.05, 0.3)).unwrap();
        assert_eq!((g.x.n, g.y.n, g.theta.n), (11, 11, 7));
        let c = g.locate(&Pose2::new(0.6, 0.1, 0.2)).unwrap();
        assert_eq!(g.coords(c), (5, 5, 3));
        for cell in 0..g.len() as CellIndex {
            assert_eq!(g.locate(&g.center(cell)), Some(cell));
        }
        assert_eq!(g.locate(&Pose2::new(0.7, 0.1, 0.2)), None);
    }

    #[test]
    fn full_turn_wraps() {
        let g = Grid::new(&cfg(0.01, 0.0, PI)).unwrap();
        assert!(g.theta.wraps);
        assert_eq!(g.theta.n, 63);
        for cell in 0..g.len() as CellIndex {
            assert_eq!(g.locate(&g.center(cell)), Some(cell));
        }
        let c = g.center(0);
        let shifted = Pose2 {
            theta: c.theta + TAU,
            ..c
        };
        assert_eq!(g.locate(&shifted), Some(0));
    }

    #[test]
    fn bad_sizes_are_typed_errors() {
        for (res, half, th) in [
            (0.0, 0.1, 0.1),
            (-0.01, 0.1, 0.1),
            (f64::NAN, 0.1, 0.1),
            (0.01, -0.1, 0.1),
            (0.01, f64::INFINITY, 0.1),
            (0.01, 0.1, 4.0),
            (1e-9, 1.0, 0.1),
        ] {
            let e = Grid::new(&cfg(res, half, th)).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::InvalidConfig, "{e}");
            assert!(e.to_string().contains("grid."), "{e}");
        }
    }
}
