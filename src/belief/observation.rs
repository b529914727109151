//! Observations and the observation model P(o | w, tau(e)).
//!
//! The method models the reading of a guarded move, `o = <phi, c>`, as a Gaussian around the
//! nominal observation `Omega_tau(w, e)` that an off-line simulation predicts for the true state `w`
//! (Section 3.3): `P(o | w, tau(e)) = N(o; Omega_tau(w, e), Sigma)`. Here an observation has a
//! continuous part (where the motion stopped, in a frame in which it is invariant) and a discrete
//! part (which sensors felt a contact); the discrete part matches each sensor's nominal reading
//! with probability `1 - error_rate`.
//!
//! A belief state is a grid cell, and the true pose may lie anywhere in it: where the nominal
//! observation changes inside a cell (a finger closing on the handle or just past it), the
//! likelihood at the cell is the mean over the cell of the nominal observations at points spread
//! over it ([`ObservationFn::cell_nominals`]). With the centre's prediction alone, a reading from
//! the true pose could be impossible under the true pose's own cell, and the belief then drifted
//! to a neighbour or to `failed`.
//!
//! # Knocked and not knocked, over the same points
//! Whether the action knocks the object changes inside a cell too, and it must be integrated over
//! the same points. Let the cell `s` be sampled at points `i` of weights `w_i` (summing to 1), at
//! which the action knocks the object with probability `f_i` and otherwise reads `Omega_i`. Then
//!
//! * `P(failed | s, a) = p_fail(s) = sum_i w_i f_i` (the transition,
//!   [`FailureFn`](super::FailureFn)), and
//! * `P(o, not knocked | s, a) = sum_i w_i (1 - f_i) N(o; Omega_i, Sigma)`.
//!
//! The update of Eq. 1 multiplies the mass the transition leaves at `s`, `(1 - p_fail(s)) b(s)`,
//! by the likelihood of `o` given that the object stayed, so that likelihood is the second line
//! divided by `1 - p_fail(s) = sum_i w_i (1 - f_i)`:
//!
//! `P(o | s, not knocked, a) = sum_i w_i (1 - f_i) N(o; Omega_i, Sigma) / sum_i w_i (1 - f_i)`,
//!
//! and the posterior at `s` is proportional to `b(s) sum_i w_i (1 - f_i) N(o; Omega_i, Sigma)`,
//! as it should. [`ObservationFn::cell_nominals`] gives the terms `w_i (1 - f_i)` and
//! [`GaussianLikelihood`] divides by their sum. Taking failure at the cell's centre instead
//! wiped out a true cell whose centre knocked while the true pose did not.
//!
//! A point where the model has no prediction (beyond an off-line table) reads with the
//! uninformative likelihood [`SensorModel::failed_likelihood`], the one the model gives any
//! reading it cannot predict.

use super::CellIndex;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The most sensors an observation can report (the touched flags are a `u32` bit set).
pub const MAX_SENSORS: u32 = 32;

/// One observation: which sensors were touched, and the continuous readings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    touched: u32,
    values: Box<[f64]>,
}

impl Observation {
    /// An observation with sensor bit set `touched` and continuous readings `values`.
    ///
    /// # Errors
    /// [`ErrorKind::NonFiniteObservation`](crate::ErrorKind::NonFiniteObservation) naming the
    /// first value that is NaN or infinite.
    pub fn new(touched: u32, values: impl Into<Box<[f64]>>) -> Result<Self> {
        let values = values.into();
        if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::non_finite(format!("observation value {i}"), *v));
        }
        Ok(Observation { touched, values })
    }

    /// The touched flags, bit `i` for sensor `i`.
    pub fn touched(&self) -> u32 {
        self.touched
    }

    /// The continuous readings.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// The sensor noise model: how likely an observation is, given the nominal one.
///
/// The continuous part is an axis-aligned Gaussian with standard deviations `sigma`, cut off at
/// `cutoff` standard deviations (Mahalanobis distance): beyond it the likelihood is zero, so that a
/// reading far from every prediction is reported as impossible instead of silently dominating
/// the belief through floating-point tails. Each of `sensors` touched flags is read correctly with
/// probability `1 - error_rate`.
///
/// Likelihoods are unnormalised: the Gaussian's peak is 1. Constant factors cancel in the belief
/// update and in the information gain, and [`SensorModel::failed_likelihood`] is on the same scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorModel {
    /// Standard deviation of each continuous reading, same units as the reading.
    pub sigma: Vec<f64>,
    /// Number of touched flags in an observation.
    pub sensors: u32,
    /// Probability that one touched flag reads wrong, in [0, 0.5).
    pub error_rate: f64,
    /// Mahalanobis distance beyond which the continuous likelihood is zero (may be infinite).
    pub cutoff: f64,
    /// Likelihood of any observation in the `failed` state (object knocked): whatever the sensors
    /// read then, the model cannot predict it. In [0, 1], on the scale of the Gaussian's peak.
    pub failed_likelihood: f64,
}

impl SensorModel {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the parameter.
    pub fn validate(&self) -> Result<()> {
        if let Some((i, s)) = self
            .sigma
            .iter()
            .enumerate()
            .find(|(_, s)| !(s.is_finite() && **s > 0.0))
        {
            return Err(Error::invalid_config(
                format!("sensor.sigma[{i}]"),
                format!("must be positive and finite, got {s}"),
            ));
        }
        if self.sensors > MAX_SENSORS {
            return Err(Error::invalid_config(
                "sensor.sensors",
                format!("at most {MAX_SENSORS}, got {}", self.sensors),
            ));
        }
        if !(0.0..0.5).contains(&self.error_rate) {
            return Err(Error::invalid_config(
                "sensor.error_rate",
                format!("must be in [0, 0.5), got {}", self.error_rate),
            ));
        }
        if self.cutoff.is_nan() || self.cutoff <= 0.0 {
            return Err(Error::invalid_config(
                "sensor.cutoff",
                format!("must be positive, got {}", self.cutoff),
            ));
        }
        if !(0.0..=1.0).contains(&self.failed_likelihood) {
            return Err(Error::invalid_config(
                "sensor.failed_likelihood",
                format!("must be in [0, 1], got {}", self.failed_likelihood),
            ));
        }
        Ok(())
    }

    /// Checks that an observation has the shape this model reads.
    ///
    /// # Errors
    /// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) when the number of values
    /// differs from `sigma`, or a touched flag names a sensor beyond `sensors`.
    pub fn check(&self, o: &Observation) -> Result<()> {
        if o.values.len() != self.sigma.len() {
            return Err(Error::shape_mismatch(
                "observation values",
                self.sigma.len(),
                o.values.len(),
            ));
        }
        if self.sensors < MAX_SENSORS && o.touched >> self.sensors != 0 {
            return Err(Error::shape_mismatch(
                "observation touched flags (highest sensor index + 1)",
                self.sensors as usize,
                (MAX_SENSORS - o.touched.leading_zeros()) as usize,
            ));
        }
        Ok(())
    }

    /// `ln P(o | nominal)`, `-inf` where the likelihood is zero.
    ///
    /// Both observations must have passed [`SensorModel::check`]. For many evaluations, use
    /// [`SensorModel::prepare`] once instead.
    pub fn log_likelihood(&self, o: &Observation, nominal: &Observation) -> f64 {
        self.prepare().log_likelihood(o, nominal)
    }

    /// The model with its constants (inverse sigmas, log error rates) computed once.
    pub fn prepare(&self) -> PreparedSensorModel {
        let ln_wrong = if self.error_rate > 0.0 {
            self.error_rate.ln()
        } else {
            f64::NEG_INFINITY
        };
        PreparedSensorModel {
            inv_sigma: self.sigma.iter().map(|s| 1.0 / s).collect(),
            cutoff2: self.cutoff * self.cutoff,
            ln_wrong,
            ln_right: (-self.error_rate).ln_1p(),
            sensors: self.sensors,
        }
    }

    /// `P(o | nominal)` on the unnormalised scale.
    pub fn likelihood(&self, o: &Observation, nominal: &Observation) -> f64 {
        self.log_likelihood(o, nominal).exp()
    }
}

/// A [`SensorModel`] ready for many evaluations (see [`SensorModel::prepare`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedSensorModel {
    inv_sigma: Box<[f64]>,
    cutoff2: f64,
    ln_wrong: f64,
    ln_right: f64,
    sensors: u32,
}

impl PreparedSensorModel {
    /// `ln P(o | nominal)`, `-inf` where the likelihood is zero; as
    /// [`SensorModel::log_likelihood`].
    #[inline]
    pub fn log_likelihood(&self, o: &Observation, nominal: &Observation) -> f64 {
        self.log_likelihood_parts(&o.values, o.touched, &nominal.values, nominal.touched)
    }

    /// [`PreparedSensorModel::log_likelihood`] on the parts of the two observations, for callers
    /// that keep observations in flat arrays. The arithmetic is the same, operation for
    /// operation, so that both give bit-identical results.
    #[inline]
    pub fn log_likelihood_parts(
        &self,
        values: &[f64],
        touched: u32,
        nominal_values: &[f64],
        nominal_touched: u32,
    ) -> f64 {
        let mut d2 = 0.0;
        for ((a, b), k) in values.iter().zip(nominal_values).zip(self.inv_sigma.iter()) {
            let z = (a - b) * k;
            d2 += z * z;
        }
        self.log_likelihood_of_distance(d2, touched, nominal_touched)
    }

    /// [`PreparedSensorModel::log_likelihood_parts`] for readings of `D` values: the same
    /// operations in the same order, so the same bits, with the loop unrolled when `D` is the
    /// model's width.
    #[inline(always)]
    pub fn log_likelihood_fixed<const D: usize>(
        &self,
        values: &[f64; D],
        touched: u32,
        nominal_values: &[f64; D],
        nominal_touched: u32,
    ) -> f64 {
        let Ok(inv_sigma) = <&[f64; D]>::try_from(&self.inv_sigma[..]) else {
            return self.log_likelihood_parts(values, touched, nominal_values, nominal_touched);
        };
        let mut d2 = 0.0;
        for d in 0..D {
            let z = (values[d] - nominal_values[d]) * inv_sigma[d];
            d2 += z * z;
        }
        self.log_likelihood_of_distance(d2, touched, nominal_touched)
    }

    #[inline(always)]
    fn log_likelihood_of_distance(&self, d2: f64, touched: u32, nominal_touched: u32) -> f64 {
        if d2 > self.cutoff2 {
            return f64::NEG_INFINITY;
        }
        let wrong = (touched ^ nominal_touched).count_ones();
        let right = self.sensors - wrong;
        let mut ll = -0.5 * d2;
        if wrong > 0 {
            ll += wrong as f64 * self.ln_wrong;
        }
        if right > 0 {
            ll += right as f64 * self.ln_right;
        }
        ll
    }
}

/// The likelihood `P(o | s', a)` of one fixed observation `o` after one action `a`, as a function
/// of the state. This is what the belief update consumes; the off-line tables implement it.
pub trait Likelihood {
    /// `P(o | s', a)` for the pose cell `cell`. Must be finite and non-negative.
    fn likelihood(&self, cell: CellIndex) -> f64;

    /// `P(o | failed, a)`.
    fn failed_likelihood(&self) -> f64;
}

/// The observation function `Omega_tau(., e)` of one trajectory placed at one estimate `e`: the
/// nominal observation for each true state.
///
/// The nominal observations are given as indices into a list of distinct observations, so that
/// states sharing a nominal observation (every state the trajectory misses, say) are recognised as
/// such; the fast information gain relies on it.
pub trait ObservationFn {
    /// The distinct nominal observations.
    fn observations(&self) -> &[Observation];

    /// The index in [`ObservationFn::observations`] of the nominal observation of true state `cell`.
    fn nominal_index(&self, cell: CellIndex) -> usize;

    /// The nominal observation of true state `cell`.
    fn nominal(&self, cell: CellIndex) -> &Observation {
        &self.observations()[self.nominal_index(cell)]
    }

    /// The nominal observations over the extent of cell `cell`, of the states the action leaves
    /// in place: for the points `i` spread over the cell with weights `w_i` (summing to 1), calls
    /// `each(Some(index), w_i (1 - f_i))` with `f_i` the probability that the action knocks the
    /// object there (knocked points may be left out), and `each(None, w_i)` for a point where the
    /// model has no prediction, in a fixed order (an index may come more than once). The
    /// likelihood of a reading at the cell is the weighted mean of its likelihoods at these
    /// points ([`GaussianLikelihood`]; see the module documentation for why), since the true
    /// state may lie anywhere in the cell.
    ///
    /// `f_i` must be the failure function's own: `p_fail(cell) = sum_i w_i f_i` over the same
    /// points and weights. The default is the cell's centre alone, of weight 1: right for
    /// functions that are constant over each cell, such as a table simulated at the cells'
    /// centres, where a knocked centre means a knocked cell.
    fn cell_nominals(&self, cell: CellIndex, each: &mut dyn FnMut(Option<usize>, f64)) {
        each(Some(self.nominal_index(cell)), 1.0);
    }

    /// Says that [`ObservationFn::cell_nominals`] (and what else the function answers per cell)
    /// is about to be asked of each of `cells`, so that a function which computes its answers
    /// once and keeps them can compute them now, all at once (in parallel, say). The answers are
    /// the same either way. The default does nothing.
    fn prepare(&self, cells: &[CellIndex]) {
        let _ = cells;
    }
}

/// The paper's observation likelihood: `P(o | w, tau(e)) = N(o; Omega_tau(w, e), Sigma)` times the
/// sensor-pattern match, for one observed `o`.
#[derive(Debug)]
pub struct GaussianLikelihood<'a, F: ObservationFn + ?Sized> {
    omega: &'a F,
    sensor: &'a SensorModel,
    observed: &'a Observation,
    // ln P(o | Omega) per distinct nominal observation, computed once: many cells share one.
    per_nominal: Vec<f64>,
}

impl<'a, F: ObservationFn + ?Sized> GaussianLikelihood<'a, F> {
    /// The likelihood of `observed` under the observation function `omega`.
    ///
    /// # Errors
    /// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) when `observed` or a
    /// nominal observation does not have the sensor model's shape.
    pub fn new(omega: &'a F, sensor: &'a SensorModel, observed: &'a Observation) -> Result<Self> {
        sensor.check(observed)?;
        let prepared = sensor.prepare();
        let per_nominal = omega
            .observations()
            .iter()
            .map(|n| {
                sensor.check(n)?;
                Ok(prepared.log_likelihood(observed, n).exp())
            })
            .collect::<Result<Vec<f64>>>()?;
        Ok(GaussianLikelihood {
            omega,
            sensor,
            observed,
            per_nominal,
        })
    }

    /// The observation this likelihood is for.
    pub fn observed(&self) -> &Observation {
        self.observed
    }
}

impl<F: ObservationFn + ?Sized> Likelihood for GaussianLikelihood<'_, F> {
    /// `P(o | s, not knocked) = sum_i w_i (1 - f_i) N(o; Omega_i, Sigma) / sum_i w_i (1 - f_i)`
    /// over the cell's points ([`ObservationFn::cell_nominals`]; the module documentation
    /// derives it), with [`SensorModel::failed_likelihood`] at points without a prediction; 0
    /// for a cell the action knocks wholly (it keeps no mass for the likelihood to weigh).
    fn likelihood(&self, cell: CellIndex) -> f64 {
        let (mut l, mut kept) = (0.0, 0.0);
        self.omega.cell_nominals(cell, &mut |k, w| {
            l += w * k.map_or(self.sensor.failed_likelihood, |k| self.per_nominal[k]);
            kept += w;
        });
        if kept > 0.0 { l / kept } else { 0.0 }
    }

    fn failed_likelihood(&self) -> f64 {
        self.sensor.failed_likelihood
    }
}

/// An observation function given as a table over the whole grid: one nominal index per cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TabulatedObservationFn {
    observations: Vec<Observation>,
    index: Vec<u32>,
}

impl TabulatedObservationFn {
    /// A table from the distinct observations and one index into them per grid cell.
    ///
    /// # Errors
    /// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) when an index points past
    /// the observations.
    pub fn new(observations: Vec<Observation>, index: Vec<u32>) -> Result<Self> {
        if let Some(&bad) = index.iter().find(|&&i| i as usize >= observations.len()) {
            return Err(Error::shape_mismatch(
                "observation table index (must be below the number of observations)",
                observations.len(),
                bad as usize,
            ));
        }
        Ok(TabulatedObservationFn {
            observations,
            index,
        })
    }

    /// Builds the table by evaluating `nominal` at every one of `cells` cells, merging equal
    /// observations.
    pub fn from_fn(cells: usize, mut nominal: impl FnMut(CellIndex) -> Observation) -> Self {
        // Keys inline (no allocation per cell for up to 8 values) under a fast hash: the probe
        // places its tables on line, one per decision candidate and update.
        let mut seen: std::collections::HashMap<_, _, foldhash::fast::FixedState> =
            Default::default();
        let mut observations = Vec::new();
        let index = (0..cells as CellIndex)
            .map(|c| {
                let o = nominal(c);
                let key = (
                    o.touched,
                    o.values
                        .iter()
                        .map(|v| v.to_bits())
                        .collect::<smallvec::SmallVec<[u64; 8]>>(),
                );
                *seen.entry(key).or_insert_with(|| {
                    observations.push(o);
                    (observations.len() - 1) as u32
                })
            })
            .collect();
        TabulatedObservationFn {
            observations,
            index,
        }
    }

    /// Number of cells the table covers.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// Whether the table covers no cell.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }
}

impl ObservationFn for TabulatedObservationFn {
    fn observations(&self) -> &[Observation] {
        &self.observations
    }

    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.index[cell as usize] as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> SensorModel {
        SensorModel {
            sigma: vec![0.01],
            sensors: 3,
            error_rate: 0.05,
            cutoff: 4.0,
            failed_likelihood: 0.01,
        }
    }

    #[test]
    fn gaussian_and_pattern_terms() {
        let m = model();
        let nominal = Observation::new(0b001, vec![0.10]).unwrap();
        let o = Observation::new(0b011, vec![0.11]).unwrap();
        // one sigma away, one flag wrong, two right
        let expected = (-0.5f64).exp() * 0.05 * 0.95 * 0.95;
        assert!((m.likelihood(&o, &nominal) - expected).abs() < 1e-15);
        let far = Observation::new(0b001, vec![0.15]).unwrap();
        assert_eq!(m.likelihood(&far, &nominal), 0.0);
    }

    #[test]
    fn non_finite_values_are_rejected() {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = Observation::new(0, vec![0.0, v]).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::NonFiniteObservation);
            assert!(e.to_string().contains("value 1"), "{e}");
        }
    }

    #[test]
    fn shapes_are_checked() {
        let m = model();
        let two = Observation::new(0, vec![0.0, 0.0]).unwrap();
        assert_eq!(
            m.check(&two).unwrap_err().kind(),
            crate::ErrorKind::ShapeMismatch
        );
        let sensor9 = Observation::new(1 << 9, vec![0.0]).unwrap();
        assert_eq!(
            m.check(&sensor9).unwrap_err().kind(),
            crate::ErrorKind::ShapeMismatch
        );
    }

    #[test]
    fn bad_parameters_are_named() {
        type Spoil = fn(&mut SensorModel);
        let cases: [(Spoil, &str); 5] = [
            (|m| m.sigma[0] = 0.0, "sigma[0]"),
            (|m| m.error_rate = 0.5, "error_rate"),
            (|m| m.cutoff = f64::NAN, "cutoff"),
            (|m| m.sensors = 40, "sensors"),
            (|m| m.failed_likelihood = -1.0, "failed_likelihood"),
        ];
        for (spoil, name) in cases {
            let mut m = model();
            spoil(&mut m);
            let e = m.validate().unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::InvalidConfig);
            assert!(e.to_string().contains(name), "{e}");
        }
    }

    #[test]
    fn table_merges_equal_observations() {
        let t = TabulatedObservationFn::from_fn(6, |c| {
            Observation::new(0, vec![(c / 2) as f64]).unwrap()
        });
        assert_eq!(t.observations().len(), 3);
        assert_eq!(t.nominal_index(4), t.nominal_index(5));
        assert_ne!(t.nominal_index(3), t.nominal_index(4));
    }
}
