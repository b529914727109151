//! Information gain of a trajectory (Section 3.6).
//!
//! `IG(tau, b) = H(b) - sum_j b(w_j) H(UB(b, tau(w*(b)), Omega_tau(w_j, w*(b))))`: the entropy of
//! the belief now minus the entropy it would have after the nominal first contact of each state,
//! weighted by that state's probability. Entropies in nats; the posteriors are not pruned.
//!
//! The sum runs over pose cells, as in the paper; when the belief has mass on `failed` the weights
//! are divided by `1 - b(failed)` so that they remain an expectation (the paper's beliefs never
//! carry failed mass: a failure ends the run). Without that, a trajectory that tells nothing
//! would score `H(b) b(failed)`.
//!
//! # Computing it fast, exactly
//! Written out, the formula is quadratic in the number of cells with mass: one full update per
//! state. But a posterior depends on the state `w_j` only through its nominal observation, and the
//! likelihood of an observation at a cell depends on the cell only through the cell's own nominal
//! observation. So group the predicted cells by nominal observation class `c` into
//! `B_c = sum m_s` and `E_c = sum m_s ln m_s`, and the observing states into weights `W_k`. With
//! `L_kc = P(o_k | o_c)` and the failed state's mass `F` and likelihood `L_f`:
//!
//! `Z_k = sum_c L_kc B_c + L_f F`,
//! `H_k = ln Z_k - (sum_c L_kc (B_c ln L_kc + E_c) + L_f F ln(L_f F)) / Z_k`,
//!
//! which is the posterior's entropy term for term, so `IG = H(b) - sum_k W_k H_k` is the same
//! number as the naive form (to rounding) at a cost of `O(n + K^2)` for `K` distinct nominal
//! observations. Tabulated observation functions have few: every state the trajectory misses
//! shares one, and so does every state it touches on the same face at the same place.
//!
//! # When an observation would be impossible
//! If a state's nominal observation has zero likelihood under the whole predicted belief (only
//! possible when that state is certain to fail), the update would be refused; the belief then
//! stays as it is, so that state contributes `H(b)`. Both forms do this.
//!
//! # Note on the range
//! `IG <= H(b)` always. `IG >= 0` holds when observations are noise-free (the likelihood is the
//! indicator of equal nominal observations: the gain is then the entropy of the partition), but
//! not always for the Gaussian model: the paper's formula plugs in the nominal observation of each
//! state instead of averaging over the noisy readings, and for strongly overlapping predictions
//! the sum can exceed `H(b)` by a little (see the regression test
//! `info_gain_of_overlapping_gaussians_can_be_negative`).

use crate::belief::{
    Belief, CellIndex, FailureFn, GaussianLikelihood, Observation, ObservationFn, SensorModel,
    Transition,
};
use crate::{ErrorKind, Result};
use rayon::prelude::*;

/// The information gain `IG(tau, b)` of a trajectory with observation function `omega`
/// (`Omega_tau(., w*(b))`), in nats. Exact; see the module documentation for how.
///
/// # Arguments
/// * `b`: the current belief.
/// * `omega`: the trajectory's observation function, placed at the estimate it will run at.
/// * `sensor`: the noise model that turns nominal observations into likelihoods.
/// * `transition`, `failure`: the action's transition model (light touch, and where it knocks).
///
/// # Errors
/// [`ErrorKind::ShapeMismatch`] when a nominal observation does not fit `sensor`,
/// [`ErrorKind::NonFiniteObservation`] for a failure probability outside [0, 1].
///
/// # Performance
/// `O(n + K^2)` for `n` cells with mass and `K` distinct nominal observations among them; with a
/// finite cutoff, only the pairs of classes whose first readings lie within the cutoff of each
/// other are visited, `O(n + K log K + K m)` for `m` such neighbours. The per-class posterior
/// entropies are computed in parallel (rayon) and summed in a fixed order.
pub fn info_gain(
    b: &Belief,
    omega: &(impl ObservationFn + ?Sized),
    sensor: &SensorModel,
    transition: &Transition,
    failure: &(impl FailureFn + ?Sized),
) -> Result<f64> {
    let (cells, mass, knocked) =
        transition.predict(b.grid(), b.cells(), b.masses(), b.failed(), failure)?;
    let observations = omega.observations();
    let mut slot = vec![usize::MAX; observations.len()];
    let mut classes = Classes::default();
    let mut predicted_class = Vec::with_capacity(cells.len());
    for (&c, &m) in cells.iter().zip(&mass) {
        let k = classes.slot(&mut slot, omega.nominal_index(c));
        predicted_class.push(k);
        classes.mass[k] += m;
        if m > 0.0 {
            classes.mlnm[k] += m * m.ln();
        }
    }
    // Without diffusion the predicted cells are the belief's own: their classes are known already,
    // and looking them up again (a relative transform and a table lookup per cell for placed
    // tables) would double the cost of this pass.
    if cells.as_slice() == b.cells() {
        for (&k, &m) in predicted_class.iter().zip(b.masses()) {
            classes.weight[k] += m;
        }
    } else {
        for (&c, &m) in b.cells().iter().zip(b.masses()) {
            let k = classes.slot(&mut slot, omega.nominal_index(c));
            classes.weight[k] += m;
        }
    }
    for &o in &classes.index {
        sensor.check(&observations[o])?;
    }

    let h = b.entropy();
    let lf = sensor.failed_likelihood;
    let failed_term = if lf * knocked > 0.0 {
        lf * knocked * (lf * knocked).ln()
    } else {
        0.0
    };
    // The classes with mass, sorted on the first reading in units of its sigma, in flat arrays.
    // An observation can only reach classes whose Mahalanobis distance is within the cutoff, and
    // that distance is at least the first reading's: they lie in a window of this order, and
    // skipping the rest is exact, since their likelihood is zero.
    let dims = sensor.sigma.len();
    let key = |o: &Observation| match (o.values().first(), sensor.sigma.first()) {
        (Some(v), Some(s)) => v / s,
        _ => 0.0,
    };
    let mut order: Vec<(f64, usize)> = (0..classes.index.len())
        .filter(|&c| classes.mass[c] > 0.0)
        .map(|c| (key(&observations[classes.index[c]]), c))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let keys: Vec<f64> = order.iter().map(|o| o.0).collect();
    let mut values = Vec::with_capacity(order.len() * dims);
    let mut touched = Vec::with_capacity(order.len());
    let (mut bm, mut em) = (
        Vec::with_capacity(order.len()),
        Vec::with_capacity(order.len()),
    );
    for &(_, c) in &order {
        let o = &observations[classes.index[c]];
        values.extend_from_slice(o.values());
        touched.push(o.touched());
        bm.push(classes.mass[c]);
        em.push(classes.mlnm[c]);
    }
    // A hair wider than the cutoff: the window must hold every class the exact test keeps, and
    // `v/s - u/s` rounds differently from `(v - u)/s`.
    let reach = if dims == 0 {
        f64::INFINITY
    } else {
        sensor.cutoff * (1.0 + 1e-9) + 1e-9
    };
    let prepared = sensor.prepare();
    let posterior_entropy = |k: usize| -> f64 {
        let observed = &observations[classes.index[k]];
        let kk = key(observed);
        let lo = keys.partition_point(|&v| v < kk - reach);
        let hi = keys.partition_point(|&v| v <= kk + reach);
        let (mut z, mut s) = (lf * knocked, failed_term);
        for j in lo..hi {
            let ll = prepared.log_likelihood_parts(
                observed.values(),
                observed.touched(),
                &values[j * dims..(j + 1) * dims],
                touched[j],
            );
            if ll == f64::NEG_INFINITY {
                continue;
            }
            let l = ll.exp();
            z += l * bm[j];
            s += l * (bm[j] * ll + em[j]);
        }
        if z > 0.0 { z.ln() - s / z } else { h }
    };
    let observing: Vec<usize> = (0..classes.index.len())
        .filter(|&k| classes.weight[k] > 0.0)
        .collect();
    // Each class's posterior entropy is independent of the others; summing them in a fixed order
    // afterwards keeps the result identical whatever the thread count.
    let entropies: Vec<f64> = observing
        .par_iter()
        .with_min_len(64)
        .map(|&k| posterior_entropy(k))
        .collect();
    let expected: f64 = observing
        .iter()
        .zip(&entropies)
        .map(|(&k, hk)| classes.weight[k] * hk)
        .sum();
    Ok(conditioned_gain(h, expected, b))
}

/// `H(b) - expected / (1 - b(failed))`: the paper sums over pose cells only, which is an
/// expectation only when no mass is on `failed`; conditioning on "not knocked" keeps the gain of
/// an uninformative trajectory at zero. With every state failed there is nothing to learn.
fn conditioned_gain(h: f64, expected: f64, b: &Belief) -> f64 {
    let alive = 1.0 - b.failed();
    if alive > 0.0 {
        h - expected / alive
    } else {
        0.0
    }
}

/// Per nominal-observation class sums, in first-seen order.
#[derive(Default)]
struct Classes {
    index: Vec<usize>,
    mass: Vec<f64>,
    mlnm: Vec<f64>,
    weight: Vec<f64>,
}

impl Classes {
    fn slot(&mut self, slot: &mut [usize], observation: usize) -> usize {
        if slot[observation] == usize::MAX {
            slot[observation] = self.index.len();
            self.index.push(observation);
            self.mass.push(0.0);
            self.mlnm.push(0.0);
            self.weight.push(0.0);
        }
        slot[observation]
    }
}

/// The information gain by the paper's formula as written: one full belief update per state.
/// The test oracle for [`info_gain`]; quadratic in the number of cells with mass.
///
/// # Errors
/// As [`info_gain`].
pub fn info_gain_naive(
    b: &Belief,
    omega: &(impl ObservationFn + ?Sized),
    sensor: &SensorModel,
    transition: &Transition,
    failure: &(impl FailureFn + ?Sized),
) -> Result<f64> {
    let unpruned = Belief::from_masses(
        b.grid().clone(),
        b.cells().to_vec(),
        b.masses().to_vec(),
        b.failed(),
        0.0,
    )?;
    let h = b.entropy();
    let mut expected = 0.0;
    for (&j, &bj) in b.cells().iter().zip(b.masses()) {
        let oj = omega.nominal(j as CellIndex);
        let likelihood = GaussianLikelihood::new(omega, sensor, oj)?;
        let hj = match unpruned.updated(transition, failure, &likelihood) {
            Ok((posterior, _)) => posterior.entropy(),
            Err(e) if e.kind() == ErrorKind::ImpossibleObservation => h,
            Err(e) => return Err(e),
        };
        expected += bj * hj;
    }
    Ok(conditioned_gain(h, expected, b))
}
