//! The belief: a probability distribution over the discretised poses of the object.
//!
//! A [`Belief`] is a multinomial over the cells of a [`Grid`] of (x, y, theta) poses plus one
//! absorbing `failed` state (the object was knocked). It is stored sparsely, as the sorted list of
//! cells with mass, so that the update costs time linear in the number of cells with
//! non-negligible probability: cells whose posterior falls below the pruning threshold are dropped
//! and the rest renormalised, and the update reports how much mass that removed.
//!
//! Entropies are in nats everywhere.
//!
//! # Example
//! ```
//! use wrt::belief::{AxisConfig, Belief, GaussianPrior, Grid, GridConfig};
//! use wrt::world::Pose2;
//!
//! let axis = AxisConfig { resolution: 0.01, half_extent: 0.05 };
//! let grid = Grid::new(&GridConfig {
//!     nominal: Pose2::new(0.6, 0.0, 0.0),
//!     x: axis,
//!     y: axis,
//!     theta: AxisConfig { resolution: 0.05, half_extent: 0.2 },
//! })?;
//! let prior = GaussianPrior { mean: Pose2::new(0.6, 0.0, 0.0), std: [0.02, 0.02, 0.1] };
//! let b = Belief::gaussian(grid.into(), &prior, 1e-9)?;
//! assert_eq!(b.most_likely_pose(), Some(Pose2::new(0.6, 0.0, 0.0)));
//! # Ok::<(), wrt::Error>(())
//! ```

mod grid;
mod observation;
mod prior;
mod query;
mod transition;

pub use grid::{Axis, AxisConfig, CellIndex, Grid, GridAxes, GridConfig, MAX_CELLS};
pub use observation::{
    GaussianLikelihood, Likelihood, MAX_SENSORS, Observation, ObservationFn, PreparedSensorModel,
    SensorModel, TabulatedObservationFn,
};
pub use prior::{GaussianPrior, PriorReport};
pub use query::{Delta, Marginals, PoseMoments};
pub use transition::{Diffusion, FailureFn, NeverFails, Transition};

use crate::{Error, Result};
use std::sync::Arc;

/// A belief state: a distribution over the pose cells of a grid and the `failed` state.
#[derive(Debug, Clone, PartialEq)]
pub struct Belief {
    grid: Arc<Grid>,
    cells: Vec<CellIndex>,
    mass: Vec<f64>,
    failed: f64,
    prune_below: f64,
}

/// What one belief update did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateReport {
    /// `Pr(o | b, a)`, the normaliser of the update, on the likelihood's scale.
    pub evidence: f64,
    /// Mass removed by pruning (before the final renormalisation).
    pub pruned_mass: f64,
    /// Number of cells with mass after the update.
    pub support: usize,
}

impl Belief {
    /// A belief from explicit masses, normalised.
    ///
    /// # Arguments
    /// * `cells`, `mass`: cells with mass and their (unnormalised) masses, any order, no repeats.
    /// * `failed`: unnormalised mass of the `failed` state.
    /// * `prune_below`: cells whose probability falls below this after an update are dropped;
    ///   in [0, 1). The most likely cell is never pruned.
    ///
    /// # Errors
    /// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) for unequal lengths or a cell
    /// outside the grid, [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a
    /// repeated cell, a negative or non-finite mass, a total of zero, or a bad threshold.
    pub fn from_masses(
        grid: Arc<Grid>,
        cells: Vec<CellIndex>,
        mass: Vec<f64>,
        failed: f64,
        prune_below: f64,
    ) -> Result<Belief> {
        check_prune_threshold(prune_below)?;
        if cells.len() != mass.len() {
            return Err(Error::shape_mismatch(
                "belief masses (one per cell)",
                cells.len(),
                mass.len(),
            ));
        }
        if let Some(&c) = cells.iter().find(|&&c| c as usize >= grid.len()) {
            return Err(Error::shape_mismatch(
                "belief cell index (must be below the grid size)",
                grid.len(),
                c as usize,
            ));
        }
        if let Some(m) = mass
            .iter()
            .chain([&failed])
            .find(|m| !(m.is_finite() && **m >= 0.0))
        {
            return Err(Error::invalid_config(
                "belief mass",
                format!("must be non-negative and finite, got {m}"),
            ));
        }
        let mut pairs: Vec<(CellIndex, f64)> = cells.into_iter().zip(mass).collect();
        pairs.sort_unstable_by_key(|p| p.0);
        if let Some(w) = pairs.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(Error::invalid_config(
                "belief cells",
                format!("cell {} is given twice", w[0].0),
            ));
        }
        pairs.retain(|p| p.1 > 0.0);
        let total = pairs.iter().map(|p| p.1).sum::<f64>() + failed;
        if !(total > 0.0 && total.is_finite()) {
            return Err(Error::invalid_config(
                "belief mass",
                format!("must have a positive finite total, got {total}"),
            ));
        }
        let (cells, mass): (Vec<_>, Vec<_>) =
            pairs.into_iter().map(|(c, m)| (c, m / total)).unzip();
        Ok(Belief {
            grid,
            cells,
            mass,
            failed: failed / total,
            prune_below,
        })
    }

    /// The uniform belief over every cell of `grid` (no mass on `failed`).
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a bad threshold.
    pub fn uniform(grid: Arc<Grid>, prune_below: f64) -> Result<Belief> {
        check_prune_threshold(prune_below)?;
        let n = grid.len();
        Ok(Belief {
            cells: (0..n as CellIndex).collect(),
            mass: vec![1.0 / n as f64; n],
            failed: 0.0,
            grid,
            prune_below,
        })
    }

    /// The grid the belief is over.
    pub fn grid(&self) -> &Arc<Grid> {
        &self.grid
    }

    /// The cells with mass, sorted.
    pub fn cells(&self) -> &[CellIndex] {
        &self.cells
    }

    /// The probabilities of [`Belief::cells`], in the same order.
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }

    /// The probability of the `failed` state.
    pub fn failed(&self) -> f64 {
        self.failed
    }

    /// The pruning threshold.
    pub fn prune_below(&self) -> f64 {
        self.prune_below
    }

    /// The probability of one cell.
    pub fn prob(&self, cell: CellIndex) -> f64 {
        self.cells
            .binary_search(&cell)
            .map_or(0.0, |i| self.mass[i])
    }

    /// The belief update `UB(b, a, o)` (Eq. 1 of the paper), as a new belief.
    ///
    /// `UB(b, a, o)(s') ∝ P(o | s', a) · Σ_s P(s' | s, a) b(s)`, with the transition given by
    /// `transition` and `failure` and the observation's likelihood by `likelihood`.
    ///
    /// # Behaviour
    /// Computes the posterior, then drops cells below the pruning threshold (never the most
    /// likely one) and renormalises. `self` is not touched.
    ///
    /// # Errors
    /// * [`ErrorKind::NonFiniteObservation`](crate::ErrorKind::NonFiniteObservation) when the
    ///   likelihood is NaN, infinite or negative at a cell with mass, or a failure probability is
    ///   outside [0, 1].
    /// * [`ErrorKind::ImpossibleObservation`](crate::ErrorKind::ImpossibleObservation) when the
    ///   likelihood is zero on every state with mass: the observation cannot have happened under
    ///   this belief. The caller should keep the current belief and treat the reading as an
    ///   outlier (or as evidence that the model is wrong: a moved object, a sensor fault), for
    ///   example by re-executing, or by restarting from a wider prior.
    ///
    /// # Performance
    /// Linear in the number of cells with mass (times the kernel size with diffusion).
    pub fn updated(
        &self,
        transition: &Transition,
        failure: &(impl FailureFn + ?Sized),
        likelihood: &(impl Likelihood + ?Sized),
    ) -> Result<(Belief, UpdateReport)> {
        let posterior = self.posterior(transition, failure, likelihood)?;
        let mut next = Belief {
            grid: self.grid.clone(),
            cells: posterior.cells.unwrap_or_else(|| self.cells.clone()),
            mass: posterior.mass,
            failed: posterior.failed,
            prune_below: self.prune_below,
        };
        let report = next.normalise(posterior.evidence);
        Ok((next, report))
    }

    /// [`Belief::updated`] in place: on error the belief is left exactly as it was.
    ///
    /// # Errors
    /// As [`Belief::updated`].
    ///
    /// # Performance
    /// As [`Belief::updated`], without copying the cells.
    pub fn update(
        &mut self,
        transition: &Transition,
        failure: &(impl FailureFn + ?Sized),
        likelihood: &(impl Likelihood + ?Sized),
    ) -> Result<UpdateReport> {
        let posterior = self.posterior(transition, failure, likelihood)?;
        if let Some(cells) = posterior.cells {
            self.cells = cells;
        }
        self.mass = posterior.mass;
        self.failed = posterior.failed;
        Ok(self.normalise(posterior.evidence))
    }

    /// The unnormalised posterior of [`Belief::updated`], checked; `self` is not touched. Its
    /// cells are `None` when they are `self`'s (no diffusion).
    fn posterior(
        &self,
        transition: &Transition,
        failure: &(impl FailureFn + ?Sized),
        likelihood: &(impl Likelihood + ?Sized),
    ) -> Result<Posterior> {
        let lf = likelihood.failed_likelihood();
        if !(lf.is_finite() && lf >= 0.0) {
            return Err(Error::non_finite("likelihood of the failed state", lf));
        }
        let weigh = |c: CellIndex| {
            let l = likelihood.likelihood(c);
            if l.is_finite() && l >= 0.0 {
                Ok(l)
            } else {
                Err(bad_likelihood(c, l))
            }
        };
        let mut total = 0.0;
        let (cells, mass, knocked) = if transition.diffusion.is_none() {
            // The prediction and the weighing in one pass, writing into a buffer of its final
            // size: a growing `Vec` would make the loop call out, and its sums would then live
            // in memory instead of registers (about 3x slower on a 100 000-cell belief).
            let mut knocked = self.failed;
            let mut mass = vec![0.0; self.mass.len()];
            for ((&c, &m), out) in self.cells.iter().zip(&self.mass).zip(&mut mass) {
                let p = transition::checked_p_fail(failure, c)?;
                knocked += p * m;
                *out = (1.0 - p) * m * weigh(c)?;
                total += *out;
            }
            (None, mass, knocked)
        } else {
            let (cells, mut mass, knocked) =
                transition.predict(&self.grid, &self.cells, &self.mass, self.failed, failure)?;
            for (m, &c) in mass.iter_mut().zip(&cells) {
                *m *= weigh(c)?;
                total += *m;
            }
            (Some(cells), mass, knocked)
        };
        let failed = knocked * lf;
        total += failed;
        if total <= 0.0 {
            return Err(Error::impossible_observation(self.cells.len()));
        }
        if !total.is_finite() {
            return Err(Error::non_finite("evidence Pr(o | b, a)", total));
        }
        Ok(Posterior {
            cells,
            mass,
            failed,
            evidence: total,
        })
    }

    /// Divides the masses by `evidence`, their total, then prunes as [`Belief::prune`] does.
    fn normalise(&mut self, evidence: f64) -> UpdateReport {
        let pruned_mass = self.scale_and_prune(1.0 / evidence);
        UpdateReport {
            evidence,
            pruned_mass,
            support: self.cells.len(),
        }
    }

    fn scale(&mut self, k: f64) {
        self.mass.iter_mut().for_each(|m| *m *= k);
        self.failed *= k;
    }

    /// Drops zero cells and cells below the threshold (keeping the most likely one), then
    /// renormalises. Returns the mass dropped.
    fn prune(&mut self) -> f64 {
        self.scale_and_prune(1.0)
    }

    /// Multiplies every mass by `k`, then drops zero cells and cells below the threshold
    /// (keeping the most likely one) and renormalises; returns the mass dropped. One pass: the
    /// most likely cell needs no pass of its own, since it can fall below the threshold only
    /// when every cell does.
    fn scale_and_prune(&mut self, k: f64) -> f64 {
        self.failed *= k;
        let threshold = self.prune_below;
        let mut pruned = 0.0;
        let mut w = 0;
        // The first of the largest positive masses, as `most_likely_index` finds it.
        let mut best: Option<(usize, f64)> = None;
        for r in 0..self.cells.len() {
            let m = self.mass[r] * k;
            if m > 0.0 && best.is_none_or(|(_, b)| m > b) {
                best = Some((r, m));
            }
            if m > 0.0 && m >= threshold {
                self.cells[w] = self.cells[r];
                self.mass[w] = m;
                w += 1;
            } else {
                pruned += m;
            }
        }
        if let (0, Some((keep, m))) = (w, best) {
            // Every cell fell below the threshold and none was written over: the most likely
            // one stays, and the dropped mass is summed again without it, in the same order.
            pruned = 0.0;
            for (r, &other) in self.mass.iter().enumerate() {
                if r != keep {
                    pruned += other * k;
                }
            }
            self.cells[0] = self.cells[keep];
            self.mass[0] = m;
            w = 1;
        }
        self.cells.truncate(w);
        self.mass.truncate(w);
        if pruned > 0.0 {
            self.scale(1.0 / (1.0 - pruned));
        }
        pruned
    }
}

#[cold]
fn bad_likelihood(cell: CellIndex, l: f64) -> Error {
    Error::non_finite(format!("likelihood at cell {cell}"), l)
}

/// What [`Belief::posterior`] computes.
struct Posterior {
    cells: Option<Vec<CellIndex>>,
    mass: Vec<f64>,
    failed: f64,
    evidence: f64,
}

fn check_prune_threshold(t: f64) -> Result<()> {
    if (0.0..1.0).contains(&t) {
        Ok(())
    } else {
        Err(Error::invalid_config(
            "belief.prune_below",
            format!("must be in [0, 1), got {t}"),
        ))
    }
}
