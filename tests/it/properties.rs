//! Property tests on random beliefs, observation functions and sensor models.

use proptest::prelude::*;
use std::sync::Arc;
use wrt::belief::{
    AxisConfig, Belief, CellIndex, GaussianLikelihood, Grid, GridConfig, NeverFails, Observation,
    ObservationFn, SensorModel, TabulatedObservationFn, Transition,
};
use wrt::policy::{
    Outcome, ResultFn, goal_info_gain, goal_info_gain_naive, info_gain, info_gain_naive,
};
use wrt::world::Pose2;

const CELLS: usize = 3 * 3 * 3;

fn grid() -> Arc<Grid> {
    let a = AxisConfig {
        resolution: 0.01,
        half_extent: 0.01,
    };
    Arc::new(
        Grid::new(&GridConfig {
            nominal: Pose2::new(0.5, 0.0, 0.0),
            x: a,
            y: a,
            theta: AxisConfig {
                resolution: 0.1,
                half_extent: 0.1,
            },
        })
        .unwrap(),
    )
}

prop_compose! {
    /// A random belief over a random subset of the 27 cells.
    fn any_belief()(mass in prop::collection::vec(prop_oneof![Just(0.0), 1e-6..1.0f64], CELLS)
                      .prop_filter("some mass", |m| m.iter().any(|&x| x > 0.0)),
                    failed in prop_oneof![Just(0.0), 0.0..0.2f64]) -> Belief {
        Belief::from_masses(grid(), (0..CELLS as CellIndex).collect(), mass, failed, 0.0).unwrap()
    }
}

prop_compose! {
    /// A random observation function: readings drawn from a few values so that states share them.
    fn any_omega()(v in prop::collection::vec((0u32..4, 0u32..2), CELLS)) -> TabulatedObservationFn {
        TabulatedObservationFn::from_fn(CELLS, |c| {
            let (value, touched) = v[c as usize];
            Observation::new(touched, vec![value as f64 * 0.01]).unwrap()
        })
    }
}

/// An observation function whose cells each mix their own nominal observation with the next
/// cell's, as a table sampled over each cell's extent does where the reading changes inside it.
#[derive(Debug)]
struct Blurred {
    omega: TabulatedObservationFn,
    own: Vec<f64>,
}

impl ObservationFn for Blurred {
    fn observations(&self) -> &[Observation] {
        self.omega.observations()
    }

    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.omega.nominal_index(cell)
    }

    fn cell_nominals(&self, cell: CellIndex, each: &mut dyn FnMut(Option<usize>, f64)) {
        let own = self.own[cell as usize];
        each(Some(self.omega.nominal_index(cell)), own);
        if own < 1.0 {
            let next = (cell + 1) % CELLS as CellIndex;
            each(Some(self.omega.nominal_index(next)), 1.0 - own);
        }
    }
}

prop_compose! {
    /// [`any_omega`], with a random share of each cell (all of it for some) its own.
    fn any_blurred()(omega in any_omega(),
                     own in prop::collection::vec(prop_oneof![Just(1.0), Just(0.5), 0.0..1.0f64], CELLS))
                     -> Blurred {
        Blurred { omega, own }
    }
}

/// [`Blurred`] with, per cell, a share `unpredicted` of points the model cannot predict and a
/// probability `knocked` that the action knocks the object at each other point: the likelihood
/// leaves the knocked share out and the failure function returns it, over the same points, as a
/// table placed on a belief grid does.
#[derive(Debug)]
struct Knocking {
    blurred: Blurred,
    knocked: Vec<f64>,
    unpredicted: Vec<f64>,
}

impl Knocking {
    fn p_fail(&self) -> impl Fn(CellIndex) -> f64 + '_ {
        |c| self.knocked[c as usize] * (1.0 - self.unpredicted[c as usize])
    }
}

impl ObservationFn for Knocking {
    fn observations(&self) -> &[Observation] {
        self.blurred.observations()
    }

    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.blurred.nominal_index(cell)
    }

    fn cell_nominals(&self, cell: CellIndex, each: &mut dyn FnMut(Option<usize>, f64)) {
        let (k, u) = (self.knocked[cell as usize], self.unpredicted[cell as usize]);
        self.blurred
            .cell_nominals(cell, &mut |n, w| each(n, w * (1.0 - u) * (1.0 - k)));
        if u > 0.0 {
            each(None, u);
        }
    }
}

prop_compose! {
    /// [`any_blurred`] with random knocked and unpredicted shares (none, all, or between).
    fn any_knocking()(blurred in any_blurred(),
                      knocked in prop::collection::vec(prop_oneof![Just(0.0), Just(1.0), 0.0..1.0f64], CELLS),
                      unpredicted in prop::collection::vec(prop_oneof![Just(0.0), Just(1.0), 0.0..1.0f64], CELLS))
                      -> Knocking {
        Knocking { blurred, knocked, unpredicted }
    }
}

prop_compose! {
    fn any_sensor()(sigma in 0.002..0.05f64, error_rate in 0.0..0.3f64,
                    cutoff in prop_oneof![Just(f64::INFINITY), 1.0..6.0f64],
                    failed_likelihood in 0.0..1.0f64) -> SensorModel {
        SensorModel { sigma: vec![sigma], sensors: 1, error_rate, cutoff, failed_likelihood }
    }
}

/// A goal trajectory's result over the 27 cells: a random goal fraction per cell.
#[derive(Debug)]
struct Goal(Vec<f64>);

impl ResultFn for Goal {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        Outcome::Ended {
            goal: self.0[cell as usize] >= 0.5,
        }
    }

    fn goal_fraction(&self, cell: CellIndex) -> f64 {
        self.0[cell as usize]
    }
}

prop_compose! {
    /// One or two goals, each cell's goal fraction none, all, or between.
    fn any_goals()(fractions in prop::collection::vec(
        prop::collection::vec(prop_oneof![Just(0.0), Just(1.0), 0.0..1.0f64], CELLS), 1..3))
        -> Vec<Goal> {
        fractions.into_iter().map(Goal).collect()
    }
}

fn fail_prob(seed: u32) -> impl Fn(CellIndex) -> f64 {
    move |c| {
        if (c.wrapping_mul(2654435761) ^ seed).is_multiple_of(5) {
            0.3
        } else {
            0.0
        }
    }
}

/// The belief update as the paper writes it, one step per pass (predict, weigh, normalise, find
/// the most likely cell, prune, renormalise): the reference the library's one-pass update must
/// equal bit for bit. Cells, masses, failed mass, pruned mass and evidence; `None` when the
/// observation is impossible.
#[allow(clippy::type_complexity)]
fn update_pass_by_pass(
    b: &Belief,
    p_fail: &impl Fn(CellIndex) -> f64,
    l: &impl wrt::belief::Likelihood,
) -> Option<(Vec<CellIndex>, Vec<f64>, f64, f64, f64)> {
    let mut knocked = b.failed();
    let mut mass: Vec<f64> = Vec::new();
    for (&c, &m) in b.cells().iter().zip(b.masses()) {
        let p = p_fail(c);
        knocked += p * m;
        mass.push((1.0 - p) * m);
    }
    let mut total = 0.0;
    for (m, &c) in mass.iter_mut().zip(b.cells()) {
        *m *= l.likelihood(c);
        total += *m;
    }
    let mut failed = knocked * l.failed_likelihood();
    total += failed;
    if total <= 0.0 {
        return None;
    }
    let k = 1.0 / total;
    mass.iter_mut().for_each(|m| *m *= k);
    failed *= k;
    let mut keep: Option<usize> = None;
    for (i, &m) in mass.iter().enumerate() {
        if m > 0.0 && keep.is_none_or(|b| m > mass[b]) {
            keep = Some(i);
        }
    }
    let (mut cells, mut kept, mut pruned) = (Vec::new(), Vec::new(), 0.0);
    for (i, (&c, &m)) in b.cells().iter().zip(&mass).enumerate() {
        if m > 0.0 && (m >= b.prune_below() || Some(i) == keep) {
            cells.push(c);
            kept.push(m);
        } else {
            pruned += m;
        }
    }
    if pruned > 0.0 {
        let k = 1.0 / (1.0 - pruned);
        kept.iter_mut().for_each(|m| *m *= k);
        failed *= k;
    }
    Some((cells, kept, failed, pruned, total))
}

proptest! {
    #[test]
    fn the_one_pass_update_is_the_pass_by_pass_update_bit_for_bit(
        mass in prop::collection::vec(prop_oneof![Just(0.0), Just(0.25), 1e-6..1.0f64], CELLS)
            .prop_filter("some mass", |m| m.iter().any(|&x| x > 0.0)),
        failed in prop_oneof![Just(0.0), 0.0..0.2f64],
        prune_below in prop_oneof![Just(0.0), 0.0..0.05f64, 0.3..0.99f64],
        o in any_knocking(), s in any_sensor(), observed in 0usize..CELLS, in_place in any::<bool>()) {
        // Thresholds up to 0.99 make every cell fall below at times (the most likely one is
        // kept); masses of 0.25 make ties for the most likely cell.
        let b = Belief::from_masses(grid(), (0..CELLS as CellIndex).collect(), mass, failed, prune_below).unwrap();
        let obs = o.observations()[o.nominal_index(observed as CellIndex)].clone();
        let l = GaussianLikelihood::new(&o, &s, &obs).unwrap();
        let f = o.p_fail();
        let want = update_pass_by_pass(&b, &f, &l);
        let got = if in_place {
            let mut next = b.clone();
            next.update(&Transition::IDENTITY, &f, &l).map(|r| (next, r))
        } else {
            b.updated(&Transition::IDENTITY, &f, &l)
        };
        match (got, want) {
            (Ok((next, report)), Some((cells, kept, failed, pruned, evidence))) => {
                let bits = |v: &[f64]| v.iter().map(|m| m.to_bits()).collect::<Vec<_>>();
                prop_assert_eq!(next.cells(), &cells[..]);
                prop_assert_eq!(bits(next.masses()), bits(&kept));
                prop_assert_eq!(next.failed().to_bits(), failed.to_bits());
                prop_assert_eq!(report.pruned_mass.to_bits(), pruned.to_bits());
                prop_assert_eq!(report.evidence.to_bits(), evidence.to_bits());
                prop_assert_eq!(report.support, cells.len());
            }
            (Err(e), None) => prop_assert_eq!(e.kind(), wrt::ErrorKind::ImpossibleObservation),
            (got, want) => prop_assert!(false, "update {:?}, reference {:?}", got.map(|g| g.1), want),
        }
    }

    #[test]
    fn posterior_sums_to_one(b in any_belief(), o in any_omega(), s in any_sensor(),
                             observed in 0usize..CELLS, seed in any::<u32>()) {
        let obs = o.observations()[o.nominal_index(observed as CellIndex)].clone();
        let l = GaussianLikelihood::new(&o, &s, &obs).unwrap();
        match b.updated(&Transition::IDENTITY, &fail_prob(seed), &l) {
            Ok((post, _)) => {
                let total: f64 = post.masses().iter().sum::<f64>() + post.failed();
                prop_assert!((total - 1.0).abs() < 1e-12, "total {}", total);
                prop_assert!(post.masses().iter().all(|m| m.is_finite() && *m > 0.0));
            }
            Err(e) => prop_assert_eq!(e.kind(), wrt::ErrorKind::ImpossibleObservation),
        }
    }

    #[test]
    fn fast_info_gain_equals_the_naive_formula(b in any_belief(), o in any_omega(),
                                               s in any_sensor(), seed in any::<u32>()) {
        let f = fail_prob(seed);
        let fast = info_gain(&b, &o, &s, &Transition::IDENTITY, &f).unwrap();
        let naive = info_gain_naive(&b, &o, &s, &Transition::IDENTITY, &f).unwrap();
        prop_assert!((fast - naive).abs() < 1e-12, "fast {} naive {}", fast, naive);
        prop_assert!(fast <= b.entropy() + 1e-12);
    }

    #[test]
    fn fast_info_gain_equals_the_naive_formula_when_cells_are_knocked_or_unpredicted_in_part(
        b in any_belief(), o in any_knocking(), s in any_sensor()) {
        let f = o.p_fail();
        let fast = info_gain(&b, &o, &s, &Transition::IDENTITY, &f).unwrap();
        let naive = info_gain_naive(&b, &o, &s, &Transition::IDENTITY, &f).unwrap();
        prop_assert!((fast - naive).abs() < 1e-12, "fast {} naive {}", fast, naive);
    }

    #[test]
    fn fast_goal_info_gain_equals_the_naive_formula(
        b in any_belief(), o in any_knocking(), s in any_sensor(), goals in any_goals()) {
        let f = o.p_fail();
        let goals: Vec<&dyn ResultFn> = goals.iter().map(|g| g as &dyn ResultFn).collect();
        let fast = goal_info_gain(&b, &o, &s, &Transition::IDENTITY, &f, &goals).unwrap();
        let naive = goal_info_gain_naive(&b, &o, &s, &Transition::IDENTITY, &f, &goals).unwrap();
        prop_assert!((fast - naive).abs() < 1e-12, "fast {} naive {}", fast, naive);
        prop_assert!(fast <= std::f64::consts::LN_2 + 1e-12, "{}", fast);
    }

    #[test]
    fn noise_free_goal_info_gain_is_what_the_partition_tells_about_success(
        b in any_belief(), o in any_omega(), goal in prop::collection::vec(prop_oneof![Just(0.0), Just(1.0)], CELLS)) {
        // With the indicator likelihood, each reading leaves the cells of its class: the gain is
        // the mutual information between the class and the goal's success, never negative.
        let s = SensorModel { sigma: vec![1e-9], sensors: 1, error_rate: 0.0, cutoff: 1.0, failed_likelihood: 0.0 };
        let g = Goal(goal);
        let gig = goal_info_gain(&b, &o, &s, &Transition::IDENTITY, &NeverFails, &[&g]).unwrap();
        let alive: f64 = b.masses().iter().sum();
        let h2 = |p: f64| { let t = |q: f64| if q > 0.0 { -q * q.ln() } else { 0.0 }; t(p) + t(1.0 - p) };
        let mut by_class = std::collections::BTreeMap::<usize, (f64, f64)>::new();
        for (&c, &m) in b.cells().iter().zip(b.masses()) {
            let e = by_class.entry(o.nominal_index(c)).or_default();
            e.0 += m;
            e.1 += m * g.0[c as usize];
        }
        let p: f64 = b.cells().iter().zip(b.masses()).map(|(&c, &m)| m * g.0[c as usize]).sum();
        let expected: f64 = by_class.values().map(|&(m, s)| m * h2(s / m)).sum::<f64>() / alive;
        let mi = h2(p) - expected;
        prop_assert!((gig - mi).abs() < 1e-9, "gig {} mi {}", gig, mi);
        prop_assert!(gig >= -1e-12);
    }

    #[test]
    fn the_update_keeps_of_each_cell_the_mass_its_points_left_in_place_explain(
        b in any_belief(), o in any_knocking(), s in any_sensor(), observed in 0usize..CELLS) {
        // posterior(s) is proportional to b(s) (sum_i w_i (1 - f_i) N_i + u(s) L_f), and the
        // failed state to (b(failed) + sum_s b(s) p_fail(s)) L_f
        let obs = o.observations()[o.nominal_index(observed as CellIndex)].clone();
        let l = GaussianLikelihood::new(&o, &s, &obs).unwrap();
        let f = o.p_fail();
        let joint = |c: CellIndex| {
            let mut j = 0.0;
            o.cell_nominals(c, &mut |n, w| {
                j += w * n.map_or(s.failed_likelihood, |n| s.likelihood(&obs, &o.observations()[n]));
            });
            j
        };
        let knocked: f64 = b.failed() + b.cells().iter().zip(b.masses()).map(|(&c, m)| m * f(c)).sum::<f64>();
        let z: f64 = b.cells().iter().zip(b.masses()).map(|(&c, m)| m * joint(c)).sum::<f64>()
            + knocked * s.failed_likelihood;
        match b.updated(&Transition::IDENTITY, &f, &l) {
            Ok((post, report)) => {
                prop_assert!((report.evidence - z).abs() <= 1e-12 * z.max(1e-300), "{} {}", report.evidence, z);
                for (&c, &m) in b.cells().iter().zip(b.masses()) {
                    let want = m * joint(c) / z;
                    prop_assert!((post.prob(c) - want).abs() < 1e-9, "cell {}: {} {}", c, post.prob(c), want);
                }
                prop_assert!((post.failed() - knocked * s.failed_likelihood / z).abs() < 1e-9);
            }
            Err(e) => {
                prop_assert_eq!(e.kind(), wrt::ErrorKind::ImpossibleObservation);
                prop_assert!(z < 1e-300, "refused with evidence {}", z);
            }
        }
    }

    #[test]
    fn fast_info_gain_equals_the_naive_formula_when_cells_mix_observations(
        b in any_belief(), o in any_blurred(), s in any_sensor(), seed in any::<u32>()) {
        let f = fail_prob(seed);
        let fast = info_gain(&b, &o, &s, &Transition::IDENTITY, &f).unwrap();
        let naive = info_gain_naive(&b, &o, &s, &Transition::IDENTITY, &f).unwrap();
        prop_assert!((fast - naive).abs() < 1e-12, "fast {} naive {}", fast, naive);
    }

    #[test]
    fn noise_free_info_gain_lies_in_zero_to_entropy(b in any_belief(), o in any_omega()) {
        let s = SensorModel { sigma: vec![1.0], sensors: 1, error_rate: 0.0, cutoff: 1e-6,
                              failed_likelihood: 0.0 };
        let ig = info_gain(&b, &o, &s, &Transition::IDENTITY, &NeverFails).unwrap();
        prop_assert!(ig >= -1e-12 && ig <= b.entropy() + 1e-12, "ig {} H {}", ig, b.entropy());
    }

    #[test]
    fn uninformative_trajectory_has_zero_gain(b in any_belief(), mut s in any_sensor(),
                                              value in 0.0..0.1f64) {
        let o = TabulatedObservationFn::from_fn(CELLS, |_| Observation::new(1, vec![value]).unwrap());
        // Uninformative: every state, the failed one included, makes the reading equally likely.
        s.failed_likelihood = s.likelihood(&o.observations()[0], &o.observations()[0]);
        let ig = info_gain(&b, &o, &s, &Transition::IDENTITY, &NeverFails).unwrap();
        prop_assert!(ig.abs() < 1e-12, "{}", ig);
    }

    #[test]
    fn pruning_never_changes_the_most_likely_state_of_a_peaked_belief(
        b in any_belief(), o in any_omega(), s in any_sensor(), observed in 0usize..CELLS,
        peak in 0usize..CELLS, threshold in 0.0..0.9f64) {
        let mut mass = vec![0.0; CELLS];
        for (&c, &m) in b.cells().iter().zip(b.masses()) { mass[c as usize] = m; }
        mass[peak] += 10.0;
        let cells = (0..CELLS as CellIndex).collect::<Vec<_>>();
        let peaked = Belief::from_masses(grid(), cells.clone(), mass.clone(), 0.0, 0.0).unwrap();
        let pruning = Belief::from_masses(grid(), cells, mass, 0.0, threshold).unwrap();
        let obs = o.observations()[o.nominal_index(observed as CellIndex)].clone();
        let l = GaussianLikelihood::new(&o, &s, &obs).unwrap();
        let a = peaked.updated(&Transition::IDENTITY, &NeverFails, &l);
        let p = pruning.updated(&Transition::IDENTITY, &NeverFails, &l);
        match (a, p) {
            (Ok((a, _)), Ok((p, report))) => {
                prop_assert_eq!(a.most_likely(), p.most_likely());
                let total: f64 = p.masses().iter().sum::<f64>() + p.failed();
                prop_assert!((total - 1.0).abs() < 1e-12);
                prop_assert!(report.pruned_mass >= 0.0 && report.pruned_mass < 1.0);
            }
            (Err(a), Err(p)) => prop_assert_eq!(a.kind(), p.kind()),
            (a, p) => prop_assert!(false, "pruning changed success: {:?} vs {:?}", a.is_ok(), p.is_ok()),
        }
    }
}
