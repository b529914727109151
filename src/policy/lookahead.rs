//! Receding-horizon search in belief space over the WRT library, after Hsiao, Lozano-Pérez and
//! Kaelbling, "Robust grasping under object pose uncertainty", Autonomous Robots 31 (2011),
//! which replaced the one-step rule of the WAFR paper by a forward search.
//!
//! # The search
//! From belief `b`, every trajectory feasible at `w*(b)` is an action. An action's value is
//!
//! `Q(b, a, d) = - cost - c FP_a(b) + sum_k P(o_k | b, a) V_k`,
//!
//! over the nominal-observation classes `o_k` of the action placed at `w*(b)` (the classes the
//! fast information gain groups states by): `P(o_k | b, a)` is the predicted, not-knocked mass
//! of the states whose nominal reading is `o_k`, cell shares included; the knocked mass ends the
//! episode and is worth nothing. `b_k = UB(b, a, o_k)` is the update execution makes
//! ([`super::observe_placed`]). A goal action whose posterior satisfies the goal condition
//! `G_delta` ends the episode, believed a success, with value `P_{b_k}(G)`, the chance it really
//! is one. Otherwise `V_k = V(b_k, d - 1)`, the best action's value one step shallower, and at
//! depth 0 the leaf value `max(0, max_g P_b(G_g) - c FP_g(b) - cost)` over the goal
//! trajectories: what running the best goal WRT next (one more execution) would be worth.
//!
//! Branches less likely than `branch_below` are not expanded (their mass counts as worth
//! nothing, so pruning never overrates an action). The search returns the first action; the
//! controller re-plans after every observation.
//!
//! # Repeats
//! An action whose readings leave the belief where it is (every likely class has the prior as
//! its posterior) is worth `V(b, d - 1) - cost - c FP`: less than not running it. A trajectory
//! that already ran at the same placement, in the episode (`ran`) or earlier on the branch, is
//! such an action when the object stays put under the action (the identity transition): its
//! reading is known, the same as last time. The update would multiply that likelihood in again,
//! as if the reading were new evidence, so the search leaves repeats out rather than expand them.
//!
//! # Performance
//! `O((A K)^d)` updates for `A` feasible actions and `K` expanded classes. A node places the
//! library at its `w*` once, and its placements are dropped when its subtree is done, so that
//! memory follows one path of the tree rather than the whole of it. The root's branches are
//! searched in parallel.

use super::{Role, WrtModels, failure_probability, goal_probability, posterior_placed};
use crate::belief::{Belief, Delta, NeverFails, Observation, ObservationFn};
use crate::world::Pose2;
use crate::{Error, ErrorKind, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Deepest search accepted: the cost grows as `(A K)^d`.
pub const MAX_DEPTH: usize = 3;

/// The parameters of the search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookaheadParams {
    /// Executions searched ahead, 1 to [`MAX_DEPTH`].
    pub depth: usize,
    /// Value lost per execution (a success is worth 1): what makes a shorter plan better.
    pub execution_cost: f64,
    /// Observation classes predicted less likely than this are not expanded.
    pub branch_below: f64,
}

impl LookaheadParams {
    /// Checks every field; `at` names the table in errors.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`] naming the field.
    pub fn validate(&self, at: &str) -> Result<()> {
        if !(1..=MAX_DEPTH).contains(&self.depth) {
            return Err(Error::invalid_config(
                format!("{at}.depth"),
                format!("must be 1 to {MAX_DEPTH}, got {}", self.depth),
            ));
        }
        for (field, v) in [
            ("execution_cost", self.execution_cost),
            ("branch_below", self.branch_below),
        ] {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return Err(Error::invalid_config(
                    format!("{at}.{field}"),
                    format!("must be in [0, 1), got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// What the search chose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lookahead {
    /// The trajectory to execute now.
    pub wrt: usize,
    /// Its value `Q(b, a, depth)`.
    pub value: f64,
}

/// The work of one search ([`lookahead_work`]): what its time grows with.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LookaheadWork {
    /// Trajectories placed on a belief (each groups that belief's cells).
    pub placements: u64,
    /// Belief updates, one per expanded branch.
    pub updates: u64,
    /// Cells of the beliefs updated, summed over the updates (an update's cost grows with its
    /// belief's cells).
    pub updated_cells: u64,
}

impl LookaheadWork {
    fn add(&mut self, other: &LookaheadWork) {
        self.placements += other.placements;
        self.updates += other.updates;
        self.updated_cells += other.updated_cells;
    }
}

/// The rule's constants along one search.
struct Search<'m, M: WrtModels> {
    models: &'m M,
    delta: Delta,
    failure_penalty: f64,
    params: LookaheadParams,
    /// Placements already made: (trajectory, estimate) to its tables there (shared, so that a
    /// node reads its own while its children search).
    placed: Vec<(usize, Pose2, Arc<M::Placed<'m>>)>,
    /// Feasibility already checked (an inverse-kinematics run of the path for the arm).
    feasible: Vec<(usize, Pose2, bool)>,
    /// Whether the object stays put under the actions (the identity transition), so that a
    /// repeat's reading is known.
    repeats_known: bool,
    /// With `repeats_known`, the (trajectory, placement) pairs run in the episode, then along
    /// the branch being searched.
    ran: Vec<(usize, Pose2)>,
    /// What this search did so far.
    work: LookaheadWork,
}

/// The first action of the best plan of `params.depth` executions from belief `b`, every
/// trajectory placed at `w*(b)`, leaving out repeats of the (trajectory, placement) pairs in
/// `ran` (those executed in the episode so far); `None` when the belief is empty or no
/// trajectory is feasible that is not a repeat.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`] for bad parameters; the update's errors other than an
/// impossible reading (a branch whose reading is impossible is not expanded).
pub fn lookahead<M: WrtModels>(
    models: &M,
    b: &Belief,
    delta: Delta,
    failure_penalty: f64,
    params: LookaheadParams,
    ran: &[(usize, Pose2)],
) -> Result<Option<Lookahead>> {
    lookahead_work(models, b, delta, failure_penalty, params, ran).map(|r| r.0)
}

/// [`lookahead`] with the work the search did ([`LookaheadWork`]); the same choice.
///
/// # Errors
/// As [`lookahead`].
pub fn lookahead_work<M: WrtModels>(
    models: &M,
    b: &Belief,
    delta: Delta,
    failure_penalty: f64,
    params: LookaheadParams,
    ran: &[(usize, Pose2)],
) -> Result<(Option<Lookahead>, LookaheadWork)> {
    params.validate("lookahead")?;
    if !(failure_penalty.is_finite() && failure_penalty >= 0.0) {
        return Err(Error::invalid_config(
            "failure_penalty",
            format!("must be non-negative and finite, got {failure_penalty}"),
        ));
    }
    let repeats_known = models.transition().is_identity();
    let mut search = Search {
        models,
        delta,
        failure_penalty,
        params,
        placed: Vec::new(),
        feasible: Vec::new(),
        repeats_known,
        ran: if repeats_known {
            ran.to_vec()
        } else {
            Vec::new()
        },
        work: LookaheadWork::default(),
    };
    let best = search.best(b, params.depth)?;
    Ok((best, search.work))
}

impl<'m, M: WrtModels> Search<'m, M> {
    /// Index into `self.placed` of trajectory `wrt` placed at `e`, placing it if new (and
    /// preparing it for the cells of `b`, the belief it is first asked about).
    fn placement(&mut self, wrt: usize, e: &Pose2, b: &Belief) -> usize {
        if let Some(i) = self.placed.iter().position(|(w, p, _)| *w == wrt && p == e) {
            return i;
        }
        let placed = self.models.placed(wrt, e);
        placed.prepare(b.cells());
        self.work.placements += 1;
        self.placed.push((wrt, *e, Arc::new(placed)));
        self.placed.len() - 1
    }

    /// `F_tau(e)` of trajectory `wrt`, checked once per search.
    fn feasible(&mut self, wrt: usize, e: &Pose2) -> bool {
        if let Some(&(_, _, f)) = self.feasible.iter().find(|(w, p, _)| *w == wrt && p == e) {
            return f;
        }
        let f = self.models.feasible(wrt, e);
        self.feasible.push((wrt, *e, f));
        f
    }

    fn best(&mut self, b: &Belief, depth: usize) -> Result<Option<Lookahead>> {
        let Some(e) = b.most_likely_pose() else {
            return Ok(None);
        };
        // Placements made below this node are dropped when it is done: each keeps per-cell
        // groups for the belief it was placed on, and a search keeping all of them held gigabytes
        // on the widest prior. The root's stay for the whole search.
        let mark = self.placed.len();
        let mut best: Option<Lookahead> = None;
        for wrt in 0..self.models.roles().len() {
            if self.ran.contains(&(wrt, e)) || !self.feasible(wrt, &e) {
                continue;
            }
            let value = self.q(b, wrt, &e, depth)?;
            if best.is_none_or(|l| value > l.value) {
                best = Some(Lookahead { wrt, value });
            }
        }
        if depth < self.params.depth {
            self.placed.truncate(mark);
        }
        Ok(best)
    }

    /// `V(b, d)`: the leaf value at depth 0, else the best action's, never below the leaf's
    /// (stopping the search is always possible).
    fn value(&mut self, b: &Belief, depth: usize) -> Result<f64> {
        let leaf = self.leaf(b);
        if depth == 0 {
            return Ok(leaf);
        }
        Ok(self.best(b, depth)?.map_or(leaf, |l| l.value.max(leaf)))
    }

    /// [`Search::value`] of `b` reached by running `wrt` at `e`, with that run on the branch.
    fn value_after(&mut self, b: &Belief, depth: usize, wrt: usize, e: &Pose2) -> Result<f64> {
        let track = depth > 0 && self.repeats_known;
        if track {
            self.ran.push((wrt, *e));
        }
        let v = self.value(b, depth);
        if track {
            self.ran.pop();
        }
        v
    }

    /// `max(0, max_g P_b(G_g) - c FP_g(b) - cost)` over the goal trajectories feasible at
    /// `w*(b)`: one more execution, of the best goal WRT.
    fn leaf(&mut self, b: &Belief) -> f64 {
        let Some(e) = b.most_likely_pose() else {
            return 0.0;
        };
        let mut best = 0.0f64;
        for wrt in 0..self.models.roles().len() {
            if self.models.roles()[wrt] != Role::Goal || !self.feasible(wrt, &e) {
                continue;
            }
            let i = self.placement(wrt, &e, b);
            let p = &*self.placed[i].2;
            let value = goal_probability(b, p)
                - self.failure_penalty * failure_probability(b, p)
                - self.params.execution_cost;
            best = best.max(value);
        }
        best
    }

    /// `Q(b, wrt, d)` with the trajectory placed at `e = w*(b)`.
    ///
    /// # Performance
    /// At the root, the branches are independent subtrees: each is searched by a search of its
    /// own (with the root's feasibility known so far), in parallel, and their values are summed in
    /// branch order, so the value does not depend on the threads.
    fn q(&mut self, b: &Belief, wrt: usize, e: &Pose2, depth: usize) -> Result<f64> {
        let i = self.placement(wrt, e, b);
        let p = Arc::clone(&self.placed[i].2);
        let fp = failure_probability(b, &*p);
        let expanded: Vec<(Observation, f64)> = branches(self.models, b, &*p)?
            .into_iter()
            .filter(|(_, weight)| *weight >= self.params.branch_below)
            .collect();
        let goal = self.models.roles()[wrt] == Role::Goal;
        let values: Vec<Option<f64>> = if depth == self.params.depth && expanded.len() > 1 {
            let (feasible, ran) = (&self.feasible, &self.ran);
            let p: &M::Placed<'m> = &p;
            expanded
                .par_iter()
                .map(|(observation, _)| {
                    let mut sub = Search {
                        placed: Vec::new(),
                        feasible: feasible.clone(),
                        ran: ran.clone(),
                        work: LookaheadWork::default(),
                        ..*self
                    };
                    let v = sub.branch(b, p, goal, observation, depth, wrt, e)?;
                    Ok((v, sub.work))
                })
                .collect::<Result<Vec<_>>>()?
                .into_iter()
                .map(|(v, work)| {
                    self.work.add(&work);
                    v
                })
                .collect()
        } else {
            let mut values = Vec::with_capacity(expanded.len());
            for (observation, _) in &expanded {
                values.push(self.branch(b, &p, goal, observation, depth, wrt, e)?);
            }
            values
        };
        let mut q = -self.params.execution_cost - self.failure_penalty * fp;
        for ((_, weight), v) in expanded.iter().zip(values) {
            if let Some(v) = v {
                q += weight * v;
            }
        }
        Ok(q)
    }

    /// The value of the branch of `b` where trajectory `wrt`, placed at `e` as `p`, reads
    /// `observation`; `None` when the reading is impossible (the branch is not expanded).
    #[allow(clippy::too_many_arguments)]
    fn branch(
        &mut self,
        b: &Belief,
        p: &M::Placed<'m>,
        goal: bool,
        observation: &Observation,
        depth: usize,
        wrt: usize,
        e: &Pose2,
    ) -> Result<Option<f64>> {
        self.work.updates += 1;
        self.work.updated_cells += b.cells().len() as u64;
        let next = match posterior_placed(self.models, p, observation, b) {
            Ok((next, _)) => next,
            Err(err) if err.kind() == ErrorKind::ImpossibleObservation => return Ok(None),
            Err(err) => return Err(err),
        };
        let reached = goal.then(|| goal_probability(&next, p));
        Ok(Some(match reached {
            Some(pg) if self.delta.accepts(pg) => pg,
            _ => self.value_after(&next, depth - 1, wrt, e)?,
        }))
    }
}

/// The nominal-observation classes of `placed` under `b` and their predicted probabilities: the
/// mass of every cell after the models' transition, spread over the cell's sample points by
/// their weights less what the trajectory knocks there (`w_i (1 - f_i)`, as the update's
/// likelihood takes them). They sum to `1 - P(knocked) - P(beyond the table)`: points beyond the
/// table predict no reading, so their mass is in no branch (and is worth nothing to the search).
fn branches<M: WrtModels>(
    models: &M,
    b: &Belief,
    placed: &M::Placed<'_>,
) -> Result<Vec<(Observation, f64)>> {
    let (cells, mass, _) =
        models
            .transition()
            .predict(b.grid(), b.cells(), b.masses(), b.failed(), &NeverFails)?;
    let mut classes = vec![0.0; placed.observations().len()];
    for (&cell, &m) in cells.iter().zip(&mass) {
        placed.cell_nominals(cell, &mut |k, w| {
            if let Some(k) = k {
                classes[k] += m * w;
            }
        });
    }
    Ok(placed
        .observations()
        .iter()
        .zip(classes)
        .filter(|(_, m)| *m > 0.0)
        .map(|(o, m)| (o.clone(), m))
        .collect())
}
