//! The transition model P(s' | s, a): the "light touch" of Section 3.3.
//!
//! A contact on a sensed surface does not move the object: the transition is the identity on
//! cells, optionally blurred by a small local diffusion kernel (an object that may slide a little).
//! A contact on an unsensed surface knocks the object: the action moves the state to the absorbing
//! `failed` state with a per-state probability, which the result function supplies.

use super::{CellIndex, Grid};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// How likely an action is to knock the object, per true state: `P(failed | s, a)`.
pub trait FailureFn {
    /// Probability in [0, 1] that executing the action in state `cell` knocks the object.
    fn p_fail(&self, cell: CellIndex) -> f64;
}

/// An action that never knocks the object.
#[derive(Debug, Clone, Copy, Default)]
pub struct NeverFails;

impl FailureFn for NeverFails {
    fn p_fail(&self, _cell: CellIndex) -> f64 {
        0.0
    }
}

impl<F: Fn(CellIndex) -> f64> FailureFn for F {
    fn p_fail(&self, cell: CellIndex) -> f64 {
        self(cell)
    }
}

/// A local diffusion kernel: each step, a cell passes `spread[a]` of its mass to each of its two
/// neighbours along axis `a` (x, y, theta) and keeps the rest. Mass that would leave a
/// non-wrapping axis stays in its cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Diffusion {
    /// Fraction of a cell's mass moved to each neighbour along x, y and theta.
    pub spread: [f64; 3],
}

/// The light-touch transition model of one action.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transition {
    /// Optional diffusion; `None` is the identity on cells.
    pub diffusion: Option<Diffusion>,
}

impl Transition {
    /// The identity on cells.
    pub const IDENTITY: Transition = Transition { diffusion: None };

    /// Whether the object stays put under the action (no diffusion): the same trajectory at the
    /// same placement then reads the same again, so a repeat tells nothing new.
    pub fn is_identity(&self) -> bool {
        self.diffusion.is_none()
    }

    /// Checks the kernel.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) when a spread is negative,
    /// not finite, or the spreads leave a cell less than nothing.
    pub fn validate(&self) -> Result<()> {
        if let Some(d) = &self.diffusion {
            for (axis, s) in ["x", "y", "theta"].iter().zip(d.spread) {
                if !(s.is_finite() && s >= 0.0) {
                    return Err(Error::invalid_config(
                        format!("transition.diffusion.spread.{axis}"),
                        format!("must be non-negative and finite, got {s}"),
                    ));
                }
            }
            let total = 2.0 * d.spread.iter().sum::<f64>();
            if total > 1.0 {
                return Err(Error::invalid_config(
                    "transition.diffusion.spread",
                    format!("twice their sum must be at most 1, got {total}"),
                ));
            }
        }
        Ok(())
    }

    /// `sum_s P(s' | s, a) b(s)`: the predicted distribution before the observation.
    ///
    /// `cells` and `mass` are a sparse belief over pose cells (sorted cells), `failed` the mass of
    /// the failed state. Returns the predicted sparse cells and masses, sorted, and the predicted
    /// failed mass.
    pub(crate) fn predict(
        &self,
        grid: &Grid,
        cells: &[CellIndex],
        mass: &[f64],
        failed: f64,
        failure: &(impl FailureFn + ?Sized),
    ) -> Result<(Vec<CellIndex>, Vec<f64>, f64)> {
        let mut knocked = failed;
        let mut kept = Vec::with_capacity(mass.len());
        for (&c, &m) in cells.iter().zip(mass) {
            let p = checked_p_fail(failure, c)?;
            knocked += p * m;
            kept.push((1.0 - p) * m);
        }
        match &self.diffusion {
            None => Ok((cells.to_vec(), kept, knocked)),
            Some(d) => {
                let (c, m) = diffuse(grid, d, cells, &kept);
                Ok((c, m, knocked))
            }
        }
    }
}

/// `failure.p_fail(cell)`, or the error naming a value outside [0, 1].
pub(super) fn checked_p_fail(failure: &(impl FailureFn + ?Sized), cell: CellIndex) -> Result<f64> {
    let p = failure.p_fail(cell);
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(bad_p_fail(cell, p))
    }
}

#[cold]
fn bad_p_fail(cell: CellIndex, p: f64) -> Error {
    Error::non_finite(
        format!("failure probability of cell {cell} (must be in [0, 1])"),
        p,
    )
}

fn diffuse(
    grid: &Grid,
    d: &Diffusion,
    cells: &[CellIndex],
    mass: &[f64],
) -> (Vec<CellIndex>, Vec<f64>) {
    let mut dense = vec![0.0; grid.len()];
    let mut touched: Vec<CellIndex> = Vec::with_capacity(cells.len() * 3);
    let mut add = |dense: &mut Vec<f64>, c: CellIndex, m: f64| {
        if dense[c as usize] == 0.0 {
            touched.push(c);
        }
        dense[c as usize] += m;
    };
    let axes = [grid.x, grid.y, grid.theta];
    for (&c, &m) in cells.iter().zip(mass) {
        let coords = grid.coords(c);
        let mut stay = m;
        for (a, axis) in axes.iter().enumerate() {
            let share = d.spread[a] * m;
            if share == 0.0 {
                continue;
            }
            for step in [-1isize, 1] {
                let i = coords_along(coords, a) as isize + step;
                let j = if axis.wraps {
                    Some(i.rem_euclid(axis.n as isize) as usize)
                } else if (0..axis.n as isize).contains(&i) {
                    Some(i as usize)
                } else {
                    None
                };
                if let Some(j) = j {
                    let mut n = coords;
                    set_along(&mut n, a, j);
                    add(&mut dense, grid.index(n.0, n.1, n.2), share);
                    stay -= share;
                }
            }
        }
        add(&mut dense, c, stay);
    }
    touched.sort_unstable();
    touched.dedup();
    let m = touched.iter().map(|&c| dense[c as usize]).collect();
    (touched, m)
}

fn coords_along(c: (usize, usize, usize), axis: usize) -> usize {
    [c.0, c.1, c.2][axis]
}

fn set_along(c: &mut (usize, usize, usize), axis: usize, v: usize) {
    match axis {
        0 => c.0 = v,
        1 => c.1 = v,
        _ => c.2 = v,
    }
}
