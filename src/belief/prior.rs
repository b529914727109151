//! Prior beliefs: a Gaussian around the initial (vision) estimate, or uniform.

use super::{Axis, Belief, CellIndex, Grid};
use crate::world::Pose2;
use crate::world::pose::wrap_angle;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::{SQRT_2, TAU};
use std::sync::Arc;

/// A Gaussian prior with independent axes around an initial estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussianPrior {
    /// The initial estimate (the vision estimate).
    pub mean: Pose2,
    /// Standard deviations of x, y (metres) and theta (radians); theta's is of a wrapped normal.
    pub std: [f64; 3],
}

/// What discretising a prior onto the grid did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PriorReport {
    /// Probability mass of the continuous prior that falls inside the grid (before normalising).
    pub mass_on_grid: f64,
}

impl Belief {
    /// The Gaussian prior discretised onto `grid` by integrating the density over each cell.
    ///
    /// # Behaviour
    /// Each cell gets the exact probability of the continuous Gaussian over the cell (a product of
    /// per-axis differences of the normal CDF; theta's density is the wrapped normal, summed over
    /// its turns). Mass beyond the grid is dropped and the rest renormalised: see
    /// [`Belief::gaussian_with_report`] for how much. Cells below `prune_below` after normalising
    /// are dropped (never the most likely one), which is what keeps a narrow prior sparse.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a non-finite mean, a
    /// standard deviation that is not positive and finite, a bad threshold, or a prior with no mass
    /// on the grid at all (the estimate lies far outside it).
    pub fn gaussian(grid: Arc<Grid>, prior: &GaussianPrior, prune_below: f64) -> Result<Belief> {
        Self::gaussian_with_report(grid, prior, prune_below).map(|(b, _)| b)
    }

    /// [`Belief::gaussian`], also reporting the mass that fell on the grid.
    ///
    /// # Errors
    /// As [`Belief::gaussian`].
    pub fn gaussian_with_report(
        grid: Arc<Grid>,
        prior: &GaussianPrior,
        prune_below: f64,
    ) -> Result<(Belief, PriorReport)> {
        if !prior.mean.is_finite() {
            return Err(Error::invalid_config(
                "prior.mean",
                format!("must be finite, got {:?}", prior.mean),
            ));
        }
        for (axis, s) in ["x", "y", "theta"].iter().zip(prior.std) {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::invalid_config(
                    format!("prior.std.{axis}"),
                    format!("must be positive and finite, got {s}"),
                ));
            }
        }
        let px = linear_cell_probs(&grid.x, prior.mean.x, prior.std[0]);
        let py = linear_cell_probs(&grid.y, prior.mean.y, prior.std[1]);
        let pt = angular_cell_probs(&grid.theta, prior.mean.theta, prior.std[2]);
        let on_grid = px.iter().sum::<f64>() * py.iter().sum::<f64>() * pt.iter().sum::<f64>();
        if on_grid.is_nan() || on_grid <= 0.0 {
            return Err(Error::invalid_config(
                "prior.mean",
                format!(
                    "the prior around {:?} puts no mass on the grid: the estimate is far outside it",
                    prior.mean
                ),
            ));
        }
        let mut cells = Vec::new();
        let mut mass = Vec::new();
        for (ix, &a) in px.iter().enumerate() {
            for (iy, &b) in py.iter().enumerate() {
                let ab = a * b;
                if ab == 0.0 {
                    continue;
                }
                for (it, &c) in pt.iter().enumerate() {
                    let m = ab * c;
                    if m > 0.0 {
                        cells.push(grid.index(ix, iy, it) as CellIndex);
                        mass.push(m);
                    }
                }
            }
        }
        let mut b = Belief::from_masses(grid, cells, mass, 0.0, prune_below)?;
        b.prune();
        Ok((
            b,
            PriorReport {
                mass_on_grid: on_grid,
            },
        ))
    }
}

fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / SQRT_2)
}

/// P(lo < X < hi) for X ~ N(mu, sigma), accurate in both tails.
fn interval(lo: f64, hi: f64, mu: f64, sigma: f64) -> f64 {
    let (a, b) = ((lo - mu) / sigma, (hi - mu) / sigma);
    // Difference of upper tails on the right side keeps precision far from the mean.
    if a > 0.0 {
        normal_cdf(-a) - normal_cdf(-b)
    } else {
        normal_cdf(b) - normal_cdf(a)
    }
    .max(0.0)
}

fn linear_cell_probs(axis: &Axis, mu: f64, sigma: f64) -> Vec<f64> {
    (0..axis.n)
        .map(|i| {
            let (lo, hi) = axis.bounds(i);
            interval(lo, hi, mu, sigma)
        })
        .collect()
}

fn angular_cell_probs(axis: &Axis, mu: f64, sigma: f64) -> Vec<f64> {
    // Turns of the wrapped normal beyond 12 sigma carry less than 1e-32.
    let turns = (12.0 * sigma / TAU).ceil() as i64 + 1;
    (0..axis.n)
        .map(|i| {
            let (lo, hi) = axis.bounds(i);
            // Measure the cell relative to the mean on the circle, then add every turn.
            let centre = (lo + hi) / 2.0;
            let offset = wrap_angle(centre - mu);
            let half = (hi - lo) / 2.0;
            (-turns..=turns)
                .map(|k| {
                    let c = offset + k as f64 * TAU;
                    interval(c - half, c + half, 0.0, sigma)
                })
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::{AxisConfig, GridConfig};
    use std::f64::consts::PI;

    fn grid(theta_half: f64) -> Arc<Grid> {
        Arc::new(
            Grid::new(&GridConfig {
                nominal: Pose2::new(0.0, 0.0, 0.0),
                x: AxisConfig {
                    resolution: 0.01,
                    half_extent: 0.1,
                },
                y: AxisConfig {
                    resolution: 0.01,
                    half_extent: 0.0,
                },
                theta: AxisConfig {
                    resolution: 0.1,
                    half_extent: theta_half,
                },
            })
            .unwrap(),
        )
    }

    #[test]
    fn cell_integrals_match_the_normal_cdf() {
        let g = grid(0.0);
        let prior = GaussianPrior {
            mean: Pose2::new(0.0, 0.0, 0.0),
            std: [0.01, 1.0, 1.0],
        };
        let (b, report) = Belief::gaussian_with_report(g.clone(), &prior, 0.0).unwrap();
        // x spans +-0.105 = 10.5 sigma: essentially everything; y and theta one cell of width 0.01/0.1.
        let expected_y = normal_cdf(0.005) - normal_cdf(-0.005);
        let expected_t = normal_cdf(0.05) - normal_cdf(-0.05);
        assert!((report.mass_on_grid - expected_y * expected_t).abs() < 1e-12);
        // The centre cell holds P(|X| < 0.5 sigma).
        let centre = g.locate(&Pose2::new(0.0, 0.0, 0.0)).unwrap();
        let p = normal_cdf(0.5) - normal_cdf(-0.5);
        assert!((b.prob(centre) - p).abs() < 1e-12);
    }

    #[test]
    fn wrapped_theta_sums_to_one_and_is_symmetric_across_the_wrap() {
        let g = grid(PI);
        let n = g.theta.n;
        // a mean one cell from the wrap point, so that its tails cross it
        let mean = g.theta.center(1);
        let theta = angular_cell_probs(&g.theta, mean, 2.0);
        assert!((theta.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        for k in 1..n / 2 {
            let (after, before) = ((1 + k) % n, (1 + n - k) % n);
            assert!((theta[after] - theta[before]).abs() < 1e-12, "k = {k}");
        }
    }

    #[test]
    fn bad_priors_are_typed_errors() {
        let g = grid(0.3);
        for (mean, std, field) in [
            (Pose2::new(f64::NAN, 0.0, 0.0), [0.01; 3], "prior.mean"),
            (Pose2::new(0.0, 0.0, 0.0), [0.0, 0.01, 0.01], "prior.std.x"),
            (Pose2::new(0.0, 0.0, 0.0), [0.01, -1.0, 0.01], "prior.std.y"),
            (
                Pose2::new(0.0, 0.0, 0.0),
                [0.01, 0.01, f64::INFINITY],
                "prior.std.theta",
            ),
            (Pose2::new(50.0, 0.0, 0.0), [0.01, 0.01, 0.01], "prior.mean"),
        ] {
            let e = Belief::gaussian(g.clone(), &GaussianPrior { mean, std }, 0.0).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::InvalidConfig);
            assert!(e.to_string().contains(field), "{e}");
        }
    }
}
