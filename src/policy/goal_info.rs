//! The goal-directed information gain: how much a trajectory's reading is expected to tell about
//! whether the goal will be reached, rather than about the pose.
//!
//! The paper's information gain ([`super::info_gain`]) rewards any sharpening of the belief; the
//! one-step rule can then spend executions on what does not matter to the grasp (its closing
//! remarks call for "gaining information that is relevant to the specific goal"). Javdani et
//! al. choose tests by what they tell about which decision will succeed (S. Javdani, Y. Chen,
//! A. Karbasi, A. Krause, J. A. Bagnell, S. Srinivasa, "Near Optimal Bayesian Active Learning for
//! Decision Making", AISTATS 2014, after the equivalence-class edge cutting of D. Golovin, A.
//! Krause, D. Ray, "Near-Optimal Bayesian Active Learning with Noisy Observations", NIPS 2010).
//! The form implemented here is the information-gain baseline of those papers over the decision
//! variable, with one decision region per goal trajectory: `S_g`, whether goal trajectory `g`
//! placed at `w*(b)` reaches the goal. Its gain is
//!
//! `GIG_g(tau, b) = H2(P_b(S_g)) - sum_j b(w_j) H2(P(S_g | UB(b, tau(w*(b)), Omega_tau(w_j, w*(b)))))`,
//!
//! with `H2` the binary entropy (nats) and, as in the paper's formula, each state `w_j` making the
//! reading of its own nominal observation; the weights are divided by `1 - b(failed)` as
//! [`super::info_gain`]'s are. The criterion is the largest over the goal trajectories:
//! `GIG(tau, b) = max_g GIG_g(tau, b)`, the most the reading tells about one way to succeed. It
//! lies in `[0, ln 2]` up to the plug-in's approximation (see [`super::info_gain`] on the range).
//!
//! # Computing it
//! Within a belief cell the reading and the goal's success are taken as independent: the cell's
//! success probability is its goal fraction `s(w)` ([`ResultFn::goal_fraction`]) and its
//! likelihood that of [`crate::belief`]'s cell-integrated model. Then
//! `P(S_g | o) = sum_w m(w) s(w) l_w(o) / sum_w m(w) l_w(o)` (the knocked state reads with the
//! failed likelihood and never succeeds), and both sums are linear in the likelihoods of the
//! nominal observations: a cell whose points read several of them adds its mass to each with
//! its share. So the cells collapse into per-reading sums `B_n` and `G_n`, and each observation
//! visits only the readings within the cutoff ([`super::readings`]): `O(n + K m)` for `n` cells,
//! `K` readings and `m` neighbours each, without the mixtures' per-cell entropy terms that make
//! the paper's gain cost more.

use super::readings::{Readings, by_reading};
use super::{ResultFn, goal_probability};
use crate::belief::{
    Belief, FailureFn, GaussianLikelihood, ObservationFn, SensorModel, Transition,
};
use crate::{ErrorKind, Result};
use rayon::prelude::*;

/// The goal-directed information gain `GIG(tau, b)` of a trajectory with observation function
/// `omega` (`Omega_tau(., w*(b))`) about the goal trajectories `goals` (their result functions
/// placed at `w*(b)`), in nats; 0 without goals. See the module documentation.
///
/// # Errors
/// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) when a nominal observation does
/// not fit `sensor`, [`ErrorKind::NonFiniteObservation`](crate::ErrorKind::NonFiniteObservation)
/// for a failure probability outside [0, 1].
///
/// # Performance
/// `O(n G + K m G)` for `n` cells with mass, `G` goals, `K` distinct nominal observations and `m`
/// readings within the cutoff of each; the observations' posteriors are computed in parallel
/// (rayon) and summed in a fixed order.
pub fn goal_info_gain(
    b: &Belief,
    omega: &(impl ObservationFn + ?Sized),
    sensor: &SensorModel,
    transition: &Transition,
    failure: &(impl FailureFn + ?Sized),
    goals: &[&dyn ResultFn],
) -> Result<f64> {
    if goals.is_empty() {
        return Ok(0.0);
    }
    let ng = goals.len();
    let (cells, mass, knocked) =
        transition.predict(b.grid(), b.cells(), b.masses(), b.failed(), failure)?;
    let observations = omega.observations();
    let mut slot = vec![usize::MAX; observations.len()];
    let mut index: Vec<usize> = Vec::new();
    let mut slot_of = |o: usize, index: &mut Vec<usize>| {
        if slot[o] == usize::MAX {
            slot[o] = index.len();
            index.push(o);
        }
        slot[o]
    };
    // Per reading: the predicted mass reading it (`reads`), and that mass times each goal's
    // success (`succeeds`, `ng` per reading); the mass read with the failed likelihood (points
    // beyond the tables, knocked states) and its successes.
    let (mut reads, mut succeeds): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut uninformed = knocked;
    let mut uninformed_succeeds = vec![0.0; ng];
    let mut parts: Vec<(usize, f64)> = Vec::new();
    let mut success = vec![0.0; ng];
    for (&c, &m) in cells.iter().zip(&mass) {
        if m <= 0.0 {
            continue;
        }
        parts.clear();
        let mut unpredicted = 0.0;
        omega.cell_nominals(c, &mut |k, w| match k {
            None => unpredicted += w,
            Some(k) => parts.push((k, w)),
        });
        let kept = parts.iter().map(|p| p.1).sum::<f64>() + unpredicted;
        if kept <= 0.0 {
            continue;
        }
        for (s, g) in success.iter_mut().zip(goals) {
            *s = g.goal_fraction(c);
        }
        for &(k, w) in &parts {
            let j = slot_of(k, &mut index);
            if j == reads.len() {
                reads.push(0.0);
                succeeds.extend(std::iter::repeat_n(0.0, ng));
            }
            let share = m * w / kept;
            reads[j] += share;
            for (acc, s) in succeeds[j * ng..(j + 1) * ng].iter_mut().zip(&success) {
                *acc += share * s;
            }
        }
        let share = m * unpredicted / kept;
        uninformed += share;
        for (acc, s) in uninformed_succeeds.iter_mut().zip(&success) {
            *acc += share * s;
        }
    }
    // The readings the states make: each its own nominal observation.
    let mut weight = vec![0.0; index.len()];
    for (&c, &m) in b.cells().iter().zip(b.masses()) {
        let j = slot_of(omega.nominal_index(c), &mut index);
        if j == weight.len() {
            weight.push(0.0);
            reads.push(0.0);
            succeeds.extend(std::iter::repeat_n(0.0, ng));
        }
        weight[j] += m;
    }
    for &o in &index {
        sensor.check(&observations[o])?;
    }
    let order = by_reading(
        sensor,
        (0..index.len())
            .filter(|&j| reads[j] > 0.0)
            .map(|j| (j, &observations[index[j]])),
    );
    let readings = Readings::new(
        sensor,
        order.iter().map(|&(_, j)| &observations[index[j]]),
        order.iter().map(|o| o.0),
    );
    let lf = sensor.failed_likelihood;
    let prior: Vec<f64> = goals.iter().map(|g| goal_probability(b, *g)).collect();
    // The binary entropy of each goal's success after reading observation `k`: the prior's
    // when the reading is impossible (the update would refuse it and keep the belief).
    let posterior_entropies = |scratch: &mut (Vec<u32>, Vec<f64>), k: usize| -> Vec<f64> {
        let (candidates, g_sum) = scratch;
        g_sum.clear();
        g_sum.extend(uninformed_succeeds.iter().map(|u| lf * u));
        let mut z = lf * uninformed;
        readings.for_each_within(&observations[index[k]], candidates, |r, ll| {
            let l = ll.exp();
            let j = order[r].1;
            z += l * reads[j];
            for (acc, s) in g_sum.iter_mut().zip(&succeeds[j * ng..(j + 1) * ng]) {
                *acc += l * s;
            }
        });
        g_sum
            .iter()
            .zip(&prior)
            .map(|(&g, &p)| binary_entropy(if z > 0.0 { g / z } else { p }))
            .collect()
    };
    let observing: Vec<usize> = (0..index.len()).filter(|&k| weight[k] > 0.0).collect();
    let entropies: Vec<Vec<f64>> = observing
        .par_iter()
        .with_min_len(64)
        .map_init(
            || (Vec::new(), Vec::new()),
            |scratch, &k| posterior_entropies(scratch, k),
        )
        .collect();
    let alive = 1.0 - b.failed();
    if alive <= 0.0 {
        return Ok(0.0);
    }
    let mut best = f64::NEG_INFINITY;
    for (g, &p) in prior.iter().enumerate() {
        let expected: f64 = observing
            .iter()
            .zip(&entropies)
            .map(|(&k, h)| weight[k] * h[g])
            .sum();
        best = best.max(binary_entropy(p) - expected / alive);
    }
    Ok(best)
}

/// The goal-directed information gain by its formula as written: one full belief update per
/// state, the goal's success probability read off each posterior. The test oracle for
/// [`goal_info_gain`]; quadratic in the number of cells with mass.
///
/// # Errors
/// As [`goal_info_gain`].
pub fn goal_info_gain_naive(
    b: &Belief,
    omega: &(impl ObservationFn + ?Sized),
    sensor: &SensorModel,
    transition: &Transition,
    failure: &(impl FailureFn + ?Sized),
    goals: &[&dyn ResultFn],
) -> Result<f64> {
    if goals.is_empty() {
        return Ok(0.0);
    }
    let unpruned = super::info_gain::unpruned(b)?;
    let prior: Vec<f64> = goals.iter().map(|g| goal_probability(b, *g)).collect();
    let mut expected = vec![0.0; goals.len()];
    for (&j, &bj) in b.cells().iter().zip(b.masses()) {
        let likelihood = GaussianLikelihood::new(omega, sensor, omega.nominal(j))?;
        let posterior = match unpruned.updated(transition, failure, &likelihood) {
            Ok((posterior, _)) => Some(posterior),
            Err(e) if e.kind() == ErrorKind::ImpossibleObservation => None,
            Err(e) => return Err(e),
        };
        for ((acc, g), &p) in expected.iter_mut().zip(goals).zip(&prior) {
            let after = posterior
                .as_ref()
                .map_or(p, |post| goal_probability(post, *g));
            *acc += bj * binary_entropy(after);
        }
    }
    let alive = 1.0 - b.failed();
    if alive <= 0.0 {
        return Ok(0.0);
    }
    Ok(prior
        .iter()
        .zip(&expected)
        .map(|(&p, e)| binary_entropy(p) - e / alive)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// `-p ln p - (1 - p) ln (1 - p)`, 0 at 0 and 1, with `p` clamped into [0, 1] (sums of shares can
/// round a hair past either end).
fn binary_entropy(p: f64) -> f64 {
    let p = p.clamp(0.0, 1.0);
    let term = |q: f64| if q > 0.0 { -q * q.ln() } else { 0.0 };
    term(p) + term(1.0 - p)
}

#[cfg(test)]
mod tests {
    use super::binary_entropy;

    #[test]
    fn binary_entropy_is_ln2_at_a_half_and_zero_at_the_ends() {
        assert!((binary_entropy(0.5) - std::f64::consts::LN_2).abs() < 1e-15);
        assert_eq!(binary_entropy(0.0), 0.0);
        assert_eq!(binary_entropy(1.0), 0.0);
        assert_eq!(binary_entropy(1.0 + 1e-16), 0.0);
    }
}
