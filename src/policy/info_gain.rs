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
//! # Cells whose likelihood is a mixture
//! An observation function placed on a belief grid gives each cell the nominal observations over
//! its extent that the action leaves in place, with their shares, and a share without a
//! prediction ([`ObservationFn::cell_nominals`]): the update's likelihood at the cell is then
//! `(sum_n w_n P(o | o_n) + u L_f) / (sum_n w_n + u)` (the likelihood given not knocked; see
//! [`crate::belief`]'s observation model). Such a cell belongs to no single class; cells with
//! the same normalised shares of the same classes and the same unpredicted share form a mixture
//! `j`, with `L_kj = sum_n w_jn L_kn + u_j L_f`, and enter `Z_k` and `H_k` as a class does, so
//! the form stays exact. Each state still makes the reading of its own nominal observation (its
//! cell's centre, the nearest table cell's even beyond the table), as in the paper's formula. The
//! mixtures make the cost grow with the cells near a change of reading: for a wide belief,
//! nearly every cell a trajectory touches.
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

use super::readings::{Readings, by_reading};
use crate::belief::{
    Belief, CellIndex, FailureFn, GaussianLikelihood, ObservationFn, SensorModel, Transition,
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
/// finite cutoff, only the pairs of classes whose readings lie in buckets within the cutoff of
/// each other are visited, `O(n + K m)` for `m` such neighbours, plus, per pair, the
/// shares of the mixtures that hold the class. The per-class posterior entropies are computed in
/// parallel (rayon) and summed in a fixed order. [`info_gain_work`] counts this work.
pub fn info_gain(
    b: &Belief,
    omega: &(impl ObservationFn + ?Sized),
    sensor: &SensorModel,
    transition: &Transition,
    failure: &(impl FailureFn + ?Sized),
) -> Result<f64> {
    info_gain_counted::<false>(b, omega, sensor, transition, failure).map(|r| r.0)
}

/// The work [`info_gain`] does on one trajectory and belief: what its cost grows with.
///
/// The counts are exact for the computation (every pair of an observation and a class within
/// the sensor's cutoff, every mixture share it adds, every mixture term with its logarithm).
/// All but `tested` are the formula's own terms, not the implementation's, so they bound what
/// any exact method that visits each non-zero term once must do.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct InfoGainWork {
    /// Distinct nominal observations among the predicted cells and the observing states.
    pub classes: usize,
    /// Classes some state reads (the posteriors whose entropy is computed).
    pub observing: usize,
    /// Groups of cells with the same mixture of classes.
    pub mixtures: usize,
    /// Shares of all mixtures.
    pub shares: usize,
    /// Pairs of an observation and a class whose likelihood is tested (the buckets' candidates).
    pub tested: u64,
    /// Pairs of an observation and a class within the cutoff: one `exp` each.
    pub pairs: u64,
    /// Multiply-adds of mixture shares, summed over the observations.
    pub share_adds: u64,
    /// Pairs of an observation and a mixture it reaches: one `ln` each.
    pub mixture_terms: u64,
}

/// [`info_gain`] with the work it did ([`InfoGainWork`]); the same number, bit for bit.
///
/// # Errors
/// As [`info_gain`].
pub fn info_gain_work(
    b: &Belief,
    omega: &(impl ObservationFn + ?Sized),
    sensor: &SensorModel,
    transition: &Transition,
    failure: &(impl FailureFn + ?Sized),
) -> Result<(f64, InfoGainWork)> {
    info_gain_counted::<true>(b, omega, sensor, transition, failure)
}

/// [`info_gain`], counting its work when `COUNT` (the counters compile away otherwise).
fn info_gain_counted<const COUNT: bool>(
    b: &Belief,
    omega: &(impl ObservationFn + ?Sized),
    sensor: &SensorModel,
    transition: &Transition,
    failure: &(impl FailureFn + ?Sized),
) -> Result<(f64, InfoGainWork)> {
    let (cells, mass, knocked) =
        transition.predict(b.grid(), b.cells(), b.masses(), b.failed(), failure)?;
    let observations = omega.observations();
    let mut slot = vec![usize::MAX; observations.len()];
    let mut classes = Classes::default();
    let mut mixed = Mixed::default();
    let mut parts: Vec<(usize, f64)> = Vec::new();
    // The class of each predicted cell that predicts one observation alone, for the pass below.
    let mut sole_class = Vec::with_capacity(cells.len());
    for (&c, &m) in cells.iter().zip(&mass) {
        parts.clear();
        let mut unpredicted = 0.0;
        omega.cell_nominals(c, &mut |k, w| match k {
            None => unpredicted += w,
            Some(k) => match parts.iter_mut().find(|p| p.0 == k) {
                Some(p) => p.1 += w,
                None => parts.push((k, w)),
            },
        });
        let sole = match parts[..] {
            [(k, w)] if unpredicted == 0.0 && w > 0.0 => {
                let k = classes.slot(&mut slot, k);
                classes.mass[k] += m;
                if m > 0.0 {
                    classes.mlnm[k] += m * m.ln();
                }
                Some(k)
            }
            _ if m > 0.0 => {
                // The likelihood at the cell is the mean over its points left in place (the
                // shares are normalised as in `GaussianLikelihood`).
                let kept = parts.iter().map(|p| p.1).sum::<f64>() + unpredicted;
                let norm = if kept > 0.0 { 1.0 / kept } else { 0.0 };
                parts.sort_by_key(|p| p.0);
                for p in parts.iter_mut() {
                    p.0 = classes.slot(&mut slot, p.0);
                    p.1 *= norm;
                }
                // A share of no weight adds nothing to any likelihood.
                parts.retain(|p| p.1 > 0.0);
                mixed.add(&parts, unpredicted * norm, m);
                None
            }
            _ => None,
        };
        sole_class.push(sole);
    }
    // The reading each state makes is its own nominal observation, as in the paper's formula.
    // Without diffusion the predicted cells are the belief's own, and a cell that predicts one
    // observation alone has it at its centre: looking it up again (a relative transform and a
    // table lookup per cell for placed tables) would double the cost of this pass.
    let same_cells = cells.as_slice() == b.cells();
    for (i, (&c, &m)) in b.cells().iter().zip(b.masses()).enumerate() {
        let k = match sole_class.get(i) {
            Some(&Some(k)) if same_cells => k,
            _ => classes.slot(&mut slot, omega.nominal_index(c)),
        };
        classes.weight[k] += m;
    }
    for &o in &classes.index {
        sensor.check(&observations[o])?;
    }
    // The mixed cells' shares, grouped by class in insertion order (a counting sort).
    let n_classes = classes.index.len();
    let mut start = vec![0usize; n_classes + 1];
    for &(k, _, _) in &mixed.entries {
        start[k + 1] += 1;
    }
    for k in 0..n_classes {
        start[k + 1] += start[k];
    }
    let mut share_cell = vec![0u32; mixed.entries.len()];
    let mut share_weight = vec![0.0; mixed.entries.len()];
    let mut next = start.clone();
    for &(k, cell, w) in &mixed.entries {
        share_cell[next[k]] = cell;
        share_weight[next[k]] = w;
        next[k] += 1;
    }

    let h = b.entropy();
    let lf = sensor.failed_likelihood;
    let failed_term = if lf * knocked > 0.0 {
        lf * knocked * (lf * knocked).ln()
    } else {
        0.0
    };
    // What the mixtures' unpredicted parts alone add to every observation's `Z_k` and its sum.
    let (mut unpredicted_z, mut unpredicted_s) = (0.0, 0.0);
    for &cell in &mixed.unpredicted_cells {
        let c = cell as usize;
        let base = mixed.unpredicted[c] * lf;
        if base > 0.0 {
            unpredicted_z += base * mixed.mass[c];
            unpredicted_s += base * (mixed.mass[c] * base.ln() + mixed.mlnm[c]);
        }
    }
    // The classes some predicted mass reads, in the order of their readings ([`Readings`]).
    let order = by_reading(
        sensor,
        (0..n_classes)
            .filter(|&c| classes.mass[c] > 0.0 || start[c + 1] > start[c])
            .map(|c| (c, &observations[classes.index[c]])),
    );
    mixed.renumber_by_reading(&order, &start, &mut share_cell);
    let readings = Readings::new(
        sensor,
        order.iter().map(|&(_, c)| &observations[classes.index[c]]),
        order.iter().map(|o| o.0),
    );
    let (mut bm, mut em, mut share_range) = (
        Vec::with_capacity(order.len()),
        Vec::with_capacity(order.len()),
        Vec::with_capacity(order.len()),
    );
    for &(_, c) in &order {
        bm.push(classes.mass[c]);
        em.push(classes.mlnm[c]);
        share_range.push(start[c]..start[c + 1]);
    }
    let posterior_entropy = |scratch: &mut Scratch, k: usize| -> f64 {
        let observed = &observations[classes.index[k]];
        // Mixtures with points the model cannot predict read every observation with at least
        // their uninformative part, whether or not a class near the observation touches them:
        // that part of every such mixture is summed once, and the mixtures the observation
        // reaches trade it for their whole likelihood below.
        let (mut z, mut s) = (lf * knocked + unpredicted_z, failed_term + unpredicted_s);
        let Scratch {
            at_cell,
            written,
            candidates,
            work,
        } = scratch;
        // A slice, not the vector: a push to `written` could otherwise move what the loop
        // below reads, and the loop would reload the vectors' pointers at every share.
        let at_cell = at_cell.as_mut_slice();
        readings.for_each_within(observed, candidates, |j, ll| {
            if COUNT {
                work.pairs += 1;
                work.share_adds += share_range[j].len() as u64;
            }
            let l = ll.exp();
            if bm[j] > 0.0 {
                z += l * bm[j];
                s += l * (bm[j] * ll + em[j]);
            }
            // An underflowed likelihood adds nothing, and would leave a mixture it reached
            // looking unreached.
            if l == 0.0 {
                return;
            }
            let r = share_range[j].clone();
            for (&cell, &w) in share_cell[r.clone()].iter().zip(&share_weight[r]) {
                let at = &mut at_cell[cell as usize];
                if *at == 0.0 {
                    written.push(cell);
                }
                *at += w * l;
            }
        });
        if COUNT {
            work.mixture_terms += written.len() as u64;
            work.tested += readings.candidates(observed, candidates) as u64;
        }
        for &cell in written.iter() {
            let c = cell as usize;
            let base = mixed.unpredicted[c] * lf;
            let l = std::mem::take(&mut at_cell[c]) + base;
            if l > 0.0 {
                z += l * mixed.mass[c];
                s += l * (mixed.mass[c] * l.ln() + mixed.mlnm[c]);
            }
            if base > 0.0 {
                z -= base * mixed.mass[c];
                s -= base * (mixed.mass[c] * base.ln() + mixed.mlnm[c]);
            }
        }
        written.clear();
        if z > 0.0 { z.ln() - s / z } else { h }
    };
    let observing: Vec<usize> = (0..classes.index.len())
        .filter(|&k| classes.weight[k] > 0.0)
        .collect();
    // Each class's posterior entropy is independent of the others; summing them in a fixed order
    // afterwards keeps the result identical whatever the thread count.
    let entropies: Vec<(f64, InfoGainWork)> = observing
        .par_iter()
        .with_min_len(64)
        .map_init(
            || Scratch {
                at_cell: vec![0.0; mixed.mass.len()],
                ..Scratch::default()
            },
            |scratch, &k| {
                let before = scratch.work;
                let hk = posterior_entropy(scratch, k);
                let work = if COUNT {
                    scratch.work.minus(&before)
                } else {
                    InfoGainWork::default()
                };
                (hk, work)
            },
        )
        .collect();
    let expected: f64 = observing
        .iter()
        .zip(&entropies)
        .map(|(&k, hk)| classes.weight[k] * hk.0)
        .sum();
    let mut work = InfoGainWork {
        classes: n_classes,
        observing: observing.len(),
        mixtures: mixed.mass.len(),
        shares: mixed.entries.len(),
        ..InfoGainWork::default()
    };
    if COUNT {
        for (_, w) in &entropies {
            work.tested += w.tested;
            work.pairs += w.pairs;
            work.share_adds += w.share_adds;
            work.mixture_terms += w.mixture_terms;
        }
    }
    Ok((conditioned_gain(h, expected, b), work))
}

/// What one thread of [`info_gain`] keeps between observations.
#[derive(Default)]
struct Scratch {
    /// The likelihood so far at each mixture: zero where the observation has not reached it
    /// (every share and every likelihood within the cutoff is positive).
    at_cell: Vec<f64>,
    /// The mixtures the observation reached, in the order it reached them.
    written: Vec<u32>,
    /// The classes near the observation ([`Readings::for_each_within`]'s scratch).
    candidates: Vec<u32>,
    /// What [`info_gain_work`] counts, for the observations this thread took.
    work: InfoGainWork,
}

impl InfoGainWork {
    /// The per-observation counts of `self` beyond those of `earlier`.
    fn minus(&self, earlier: &InfoGainWork) -> InfoGainWork {
        InfoGainWork {
            tested: self.tested - earlier.tested,
            pairs: self.pairs - earlier.pairs,
            share_adds: self.share_adds - earlier.share_adds,
            mixture_terms: self.mixture_terms - earlier.mixture_terms,
            ..InfoGainWork::default()
        }
    }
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

/// The predicted cells whose likelihood mixes several nominal observations
/// ([`ObservationFn::cell_nominals`]), grouped by their mixture: cells with the same shares of
/// the same classes have the same likelihood for every observation, so one entry stands for all
/// of them, as a class does for the cells it alone predicts.
#[derive(Default)]
struct Mixed {
    mass: Vec<f64>,
    mlnm: Vec<f64>,
    /// The share of each mixture whose points have no prediction (likelihood `L_f`).
    unpredicted: Vec<f64>,
    /// The mixtures with an unpredicted share, in insertion order.
    unpredicted_cells: Vec<u32>,
    /// `(class, mixture, weight)` of every share.
    entries: Vec<(usize, u32, f64)>,
    by_shares: std::collections::HashMap<(Vec<(usize, u64)>, u64), u32>,
}

impl Mixed {
    /// Adds a cell of mass `m > 0` with `shares` of classes, in a canonical order (the one of
    /// their nominal observations), and a share `unpredicted` without a prediction, so that
    /// equal mixtures meet under one key.
    fn add(&mut self, shares: &[(usize, f64)], unpredicted: f64, m: f64) {
        let key = (
            shares.iter().map(|p| (p.0, p.1.to_bits())).collect(),
            unpredicted.to_bits(),
        );
        let next = self.mass.len() as u32;
        let mixture = *self.by_shares.entry(key).or_insert(next);
        if mixture == next {
            self.mass.push(0.0);
            self.mlnm.push(0.0);
            self.unpredicted.push(unpredicted);
            if unpredicted > 0.0 {
                self.unpredicted_cells.push(mixture);
            }
            self.entries
                .extend(shares.iter().map(|&(k, w)| (k, mixture, w)));
        }
        self.mass[mixture as usize] += m;
        self.mlnm[mixture as usize] += m * m.ln();
    }
}

impl Mixed {
    /// Renumbers the mixtures in the order of the first reading of their first class in `order`
    /// (the classes sorted on that reading) and rewrites `share_cell` (grouped by class by
    /// `start`) to the new numbers. An observation reaches classes of nearby readings, and so the
    /// mixtures of nearby numbers: the scratch likelihoods it writes stay in cache. Sums over
    /// mixtures run in the order they are met, so the result does not change.
    fn renumber_by_reading(
        &mut self,
        order: &[(f64, usize)],
        start: &[usize],
        share_cell: &mut [u32],
    ) {
        let n = self.mass.len();
        let mut first = vec![usize::MAX; n];
        for (rank, &(_, c)) in order.iter().enumerate() {
            for &m in &share_cell[start[c]..start[c + 1]] {
                let f = &mut first[m as usize];
                *f = (*f).min(rank);
            }
        }
        let mut by_first: Vec<u32> = (0..n as u32).collect();
        by_first.sort_by_key(|&m| (first[m as usize], m));
        let mut new_id = vec![0u32; n];
        for (new, &old) in by_first.iter().enumerate() {
            new_id[old as usize] = new as u32;
        }
        for m in share_cell.iter_mut() {
            *m = new_id[*m as usize];
        }
        for m in self.unpredicted_cells.iter_mut() {
            *m = new_id[*m as usize];
        }
        let permute = |v: &[f64]| by_first.iter().map(|&old| v[old as usize]).collect();
        self.mass = permute(&self.mass);
        self.mlnm = permute(&self.mlnm);
        self.unpredicted = permute(&self.unpredicted);
    }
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
    let unpruned = unpruned(b)?;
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

/// `b` as a belief that prunes nothing: the naive oracles' posteriors keep every cell, as the
/// fast forms do.
pub(super) fn unpruned(b: &Belief) -> Result<Belief> {
    Belief::from_masses(
        b.grid().clone(),
        b.cells().to_vec(),
        b.masses().to_vec(),
        b.failed(),
        0.0,
    )
}
