//! Queries on a belief: most likely state, entropy, marginals, moments, predicate probabilities.

use super::{Belief, CellIndex};
use crate::world::Pose2;
use crate::world::pose::wrap_angle;
use crate::{Error, Result};
use nalgebra::Matrix3;

/// The marginal distribution of each axis, over its cells (excluding the `failed` state, so each
/// sums to `1 - b(failed)`).
#[derive(Debug, Clone, PartialEq)]
pub struct Marginals {
    /// Over the x cells.
    pub x: Vec<f64>,
    /// Over the y cells.
    pub y: Vec<f64>,
    /// Over the theta cells.
    pub theta: Vec<f64>,
}

/// Mean and covariance of the pose, conditioned on the object not being knocked.
///
/// Theta is a circular quantity: its mean is the circular mean `atan2(E[sin], E[cos])`, and its
/// deviations are wrapped to (-pi, pi] around that mean before forming the covariance, which is
/// what a ROS `PoseWithCovariance` expects for yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseMoments {
    /// The mean pose.
    pub mean: Pose2,
    /// Covariance of (x, y, theta), metres and radians.
    pub covariance: Matrix3<f64>,
}

impl Belief {
    /// The most likely cell `w*(b)` (ties go to the lowest cell index), or `None` when all the
    /// mass is on `failed`.
    pub fn most_likely(&self) -> Option<CellIndex> {
        self.most_likely_index().map(|i| self.cells[i])
    }

    /// The centre pose of [`Belief::most_likely`].
    pub fn most_likely_pose(&self) -> Option<Pose2> {
        self.most_likely().map(|c| self.grid.center(c))
    }

    pub(super) fn most_likely_index(&self) -> Option<usize> {
        // The best mass kept in a register, not read back through its index each cell.
        let (mut best, mut best_mass) = (None, 0.0);
        for (i, &m) in self.mass.iter().enumerate() {
            if m > best_mass {
                (best, best_mass) = (Some(i), m);
            }
        }
        best
    }

    /// The entropy `H(b) = -sum b log b` over the cells and the `failed` state, in nats.
    pub fn entropy(&self) -> f64 {
        entropy_of(self.mass.iter().copied().chain([self.failed]))
    }

    /// The marginal of each axis.
    pub fn marginals(&self) -> Marginals {
        let g = &self.grid;
        let mut m = Marginals {
            x: vec![0.0; g.x.n],
            y: vec![0.0; g.y.n],
            theta: vec![0.0; g.theta.n],
        };
        for (&c, &p) in self.cells.iter().zip(&self.mass) {
            let (ix, iy, it) = g.coords(c);
            m.x[ix] += p;
            m.y[iy] += p;
            m.theta[it] += p;
        }
        m
    }

    /// Mean and covariance of the pose given that the object was not knocked.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) when no mass is left on any
    /// pose cell (all of it is on `failed`).
    pub fn moments(&self) -> Result<PoseMoments> {
        // `grid.center(cell)` per cell, with what depends on one axis (the centres, and the
        // heading's sine, cosine and offset from the mean) computed once per axis cell, and the
        // cells decoded a row of headings at a time (`Grid::rows`): the same numbers, without two
        // divisions, three wraps and a sine and cosine per cell. The total rides the first pass
        // and the covariance's upper triangle the second, each sum in cell order, so every entry
        // is the per-cell sum's.
        let g = &self.grid;
        let centres = |a: &super::Axis| (0..a.n).map(|i| a.center(i)).collect::<Vec<_>>();
        let (xs, ys) = (centres(&g.x), centres(&g.y));
        let thetas: Vec<f64> = centres(&g.theta)
            .into_iter()
            .map(|t| Pose2::new(0.0, 0.0, t).theta)
            .collect();
        let trig: Vec<(f64, f64)> = thetas.iter().map(|t| (t.sin(), t.cos())).collect();
        let (mut total, mut mx, mut my, mut s, mut c) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let rows = g.rows(&self.cells);
        let mut from = 0;
        for row in &rows {
            let (x, y) = (xs[row.x], ys[row.y]);
            let (cells, mass) = (&self.cells[from..row.end], &self.mass[from..row.end]);
            for (&cell, &p) in cells.iter().zip(mass) {
                let (sin, cos) = trig[(cell - row.start) as usize];
                total += p;
                mx += p * x;
                my += p * y;
                s += p * sin;
                c += p * cos;
            }
            from = row.end;
        }
        if total.is_nan() || total <= 0.0 {
            return Err(Error::invalid_config(
                "belief",
                "has no mass on any pose cell: its moments are undefined",
            ));
        }
        let mean = Pose2::new(mx / total, my / total, s.atan2(c));
        let turns: Vec<f64> = thetas.iter().map(|t| wrap_angle(t - mean.theta)).collect();
        let mut upper = [0.0; 6];
        let mut from = 0;
        for row in &rows {
            let (dx, dy) = (xs[row.x] - mean.x, ys[row.y] - mean.y);
            let (cells, mass) = (&self.cells[from..row.end], &self.mass[from..row.end]);
            for (&cell, &p) in cells.iter().zip(mass) {
                let d = [dx, dy, turns[(cell - row.start) as usize]];
                for (sum, (r, k)) in upper.iter_mut().zip(UPPER) {
                    *sum += d[r] * d[k] * p;
                }
            }
            from = row.end;
        }
        let mut cov = Matrix3::zeros();
        for (&sum, (r, k)) in upper.iter().zip(UPPER) {
            cov[(r, k)] = sum;
            cov[(k, r)] = sum;
        }
        Ok(PoseMoments {
            mean,
            covariance: cov / total,
        })
    }

    /// `P_b(pred)`: the mass of the pose cells whose centre satisfies `pred` (the `failed` state
    /// satisfies no predicate on poses).
    pub fn probability(&self, mut pred: impl FnMut(CellIndex, &Pose2) -> bool) -> f64 {
        self.cells
            .iter()
            .zip(&self.mass)
            .filter(|(c, _)| pred(**c, &self.grid.center(**c)))
            // fold from +0.0: an empty f64 sum is -0.0, which prints as a negative probability
            .fold(0.0, |acc, (_, m)| acc + m)
    }

    /// The goal condition on beliefs, `G_delta(phi, b)`: `P_b(G(phi, w)) > 1 - delta`, for the goal
    /// predicate `goal` on states.
    pub fn goal_holds(&self, delta: Delta, goal: impl FnMut(CellIndex, &Pose2) -> bool) -> bool {
        delta.accepts(self.probability(goal))
    }
}

/// The confidence parameter `delta` of the goal condition, in (0, 1).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct Delta(f64);

impl Delta {
    /// A checked `delta`.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) unless `0 < delta < 1`.
    pub fn new(delta: f64) -> Result<Delta> {
        if delta > 0.0 && delta < 1.0 {
            Ok(Delta(delta))
        } else {
            Err(Error::invalid_config(
                "delta",
                format!("must be in (0, 1), got {delta}"),
            ))
        }
    }

    /// The value.
    pub fn get(self) -> f64 {
        self.0
    }

    /// Whether a probability of success `p` meets the bar `p > 1 - delta`.
    pub fn accepts(self, p: f64) -> bool {
        p > 1.0 - self.0
    }
}

impl TryFrom<f64> for Delta {
    type Error = Error;
    fn try_from(v: f64) -> Result<Delta> {
        Delta::new(v)
    }
}

impl From<Delta> for f64 {
    fn from(d: Delta) -> f64 {
        d.0
    }
}

/// The (row, column) of each entry of a symmetric 3 x 3 matrix's upper triangle.
const UPPER: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// `-sum p ln p` over the given probabilities, in nats (zeros contribute nothing).
pub(crate) fn entropy_of(p: impl IntoIterator<Item = f64>) -> f64 {
    p.into_iter()
        .filter(|&p| p > 0.0)
        .map(|p| -p * p.ln())
        .sum()
}
