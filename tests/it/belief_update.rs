//! The belief update, entropy and queries on tiny grids, against hand-computed numbers.

use crate::support::*;
use wrt::ErrorKind;
use wrt::belief::{
    Belief, CellIndex, Delta, Diffusion, GaussianLikelihood, Likelihood, NeverFails, Observation,
    Transition,
};
use wrt::world::Pose2;

/// A likelihood given cell by cell.
struct Table(Vec<f64>, f64);

impl Likelihood for Table {
    fn likelihood(&self, cell: CellIndex) -> f64 {
        self.0[cell as usize]
    }
    fn failed_likelihood(&self) -> f64 {
        self.1
    }
}

#[test]
fn update_matches_bayes_rule_by_hand() {
    let b = belief(&[0.5, 0.3, 0.2]);
    let (post, report) = b
        .updated(
            &Transition::IDENTITY,
            &NeverFails,
            &Table(vec![0.1, 0.5, 1.0], 0.0),
        )
        .unwrap();
    // (0.05, 0.15, 0.2) / 0.4
    assert!((report.evidence - 0.4).abs() < 1e-15);
    for (c, p) in [(0, 0.125), (1, 0.375), (2, 0.5)] {
        assert!((post.prob(c) - p).abs() < 1e-15, "cell {c}");
    }
    let expected_h = 0.125 * 8f64.ln() + 0.375 * (8.0f64 / 3.0).ln() + 0.5 * 2f64.ln();
    assert!((post.entropy() - expected_h).abs() < 1e-15);
    assert_eq!(post.most_likely(), Some(2));
}

/// `most_likely` keeps the best mass as it goes instead of reading it back by index: ties must
/// still go to the lowest cell, cells without mass never count, and a belief whose mass is all on
/// `failed` has no most likely cell.
#[test]
fn most_likely_ties_go_to_the_lowest_cell_with_mass() {
    assert_eq!(belief(&[0.0, 0.3, 0.1, 0.3, 0.3]).most_likely(), Some(1));
    assert_eq!(belief(&[0.25, 0.25, 0.25, 0.25]).most_likely(), Some(0));
    assert_eq!(belief(&[0.0, 0.0, 1.0]).most_likely(), Some(2));
    let g = grid_with_cells(3);
    let knocked = Belief::from_masses(g, vec![0, 1, 2], vec![0.0; 3], 1.0, 0.0).unwrap();
    assert_eq!(knocked.most_likely(), None);
}

#[test]
fn failure_moves_mass_to_the_absorbing_state() {
    let b = belief(&[0.5, 0.3, 0.2]);
    let p_fail = |c: CellIndex| if c == 1 { 0.5 } else { 0.0 };
    let (post, report) = b
        .updated(
            &Transition::IDENTITY,
            &p_fail,
            &Table(vec![0.1, 0.5, 1.0], 0.2),
        )
        .unwrap();
    // predicted (0.5, 0.15, 0.2) and failed 0.15; times (0.1, 0.5, 1.0) and 0.2
    let z = 0.05 + 0.075 + 0.2 + 0.03;
    assert!((report.evidence - z).abs() < 1e-15);
    assert!((post.failed() - 0.03 / z).abs() < 1e-15);
    assert!((post.prob(1) - 0.075 / z).abs() < 1e-15);
    // absorbing: a second action that never fails keeps the failed mass, up to the likelihood
    let (again, _) = post
        .updated(
            &Transition::IDENTITY,
            &NeverFails,
            &Table(vec![1.0; 3], 1.0),
        )
        .unwrap();
    assert!((again.failed() - post.failed()).abs() < 1e-15);
}

#[test]
fn diffusion_spreads_to_neighbours_and_keeps_mass_at_the_edge() {
    let b = belief(&[0.0, 1.0, 0.0]);
    let t = Transition {
        diffusion: Some(Diffusion {
            spread: [0.1, 0.0, 0.0],
        }),
    };
    t.validate().unwrap();
    let (post, _) = b
        .updated(&t, &NeverFails, &Table(vec![1.0; 3], 0.0))
        .unwrap();
    for (c, p) in [(0, 0.1), (1, 0.8), (2, 0.1)] {
        assert!((post.prob(c) - p).abs() < 1e-15, "cell {c}");
    }
    let edge = belief(&[1.0, 0.0, 0.0]);
    let (post, _) = edge
        .updated(&t, &NeverFails, &Table(vec![1.0; 3], 0.0))
        .unwrap();
    assert!((post.prob(0) - 0.9).abs() < 1e-15 && (post.prob(1) - 0.1).abs() < 1e-15);
}

#[test]
fn pruning_reports_the_mass_it_removed() {
    let g = grid_with_cells(3);
    let b = Belief::from_masses(g, vec![0, 1, 2], vec![0.5, 0.3, 0.2], 0.0, 0.2).unwrap();
    let (post, report) = b
        .updated(
            &Transition::IDENTITY,
            &NeverFails,
            &Table(vec![0.1, 0.5, 1.0], 0.0),
        )
        .unwrap();
    // posterior (0.125, 0.375, 0.5): cell 0 falls below 0.2
    assert!((report.pruned_mass - 0.125).abs() < 1e-15);
    assert_eq!(post.cells(), &[1, 2]);
    assert_eq!(report.support, 2);
    assert!((post.prob(2) - 0.5 / 0.875).abs() < 1e-15);
}

#[test]
fn queries_on_a_tiny_belief() {
    let b = belief(&[0.25, 0.25, 0.5]);
    let m = b.marginals();
    assert_eq!(m.x, vec![0.25, 0.25, 0.5]);
    assert_eq!(m.y, vec![1.0]);
    let mom = b.moments().unwrap();
    // cells at x = -0.01, 0, 0.01
    assert!((mom.mean.x - 0.0025).abs() < 1e-15);
    let var = 0.25 * 0.0125f64.powi(2) + 0.25 * 0.0025f64.powi(2) + 0.5 * 0.0075f64.powi(2);
    assert!((mom.covariance[(0, 0)] - var).abs() < 1e-15);
    assert_eq!(mom.covariance[(1, 1)], 0.0);
    let right = b.probability(|_, p| p.x > 0.005);
    assert!((right - 0.5).abs() < 1e-15);
    let d = Delta::new(0.6).unwrap();
    assert!(b.goal_holds(d, |_, p| p.x > 0.005));
    assert!(!b.goal_holds(Delta::new(0.5).unwrap(), |_, p| p.x > 0.005));
    assert_eq!(b.most_likely_pose(), Some(Pose2::new(0.01, 0.0, 0.0)));
}

#[test]
fn circular_mean_of_theta_straddling_the_wrap() {
    use std::f64::consts::PI;
    use wrt::belief::{AxisConfig, Grid, GridConfig};
    let g = std::sync::Arc::new(
        Grid::new(&GridConfig {
            nominal: Pose2::new(0.0, 0.0, PI),
            x: AxisConfig {
                resolution: 0.01,
                half_extent: 0.0,
            },
            y: AxisConfig {
                resolution: 0.01,
                half_extent: 0.0,
            },
            theta: AxisConfig {
                resolution: 0.1,
                half_extent: 0.1,
            },
        })
        .unwrap(),
    );
    let b = Belief::from_masses(g, vec![0, 1, 2], vec![1.0, 0.0, 1.0], 0.0, 0.0).unwrap();
    let m = b.moments().unwrap();
    assert!((m.mean.theta.abs() - PI).abs() < 1e-12, "{}", m.mean.theta);
    assert!((m.covariance[(2, 2)] - 0.01).abs() < 1e-12);
}

#[test]
fn impossible_observation_leaves_the_belief_unchanged() {
    let mut b = belief(&[0.5, 0.5, 0.0]);
    let before = b.clone();
    let e = b
        .update(
            &Transition::IDENTITY,
            &NeverFails,
            &Table(vec![0.0, 0.0, 1.0], 0.0),
        )
        .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ImpossibleObservation);
    assert!(e.to_string().contains("unchanged"), "{e}");
    assert_eq!(b, before);
}

#[test]
fn non_finite_likelihood_is_refused_and_the_belief_unchanged() {
    for bad in [f64::NAN, f64::INFINITY, -1.0] {
        let mut b = belief(&[0.5, 0.5, 0.0]);
        let before = b.clone();
        let e = b
            .update(
                &Transition::IDENTITY,
                &NeverFails,
                &Table(vec![0.3, bad, 1.0], 0.0),
            )
            .unwrap_err();
        assert_eq!(e.kind(), ErrorKind::NonFiniteObservation, "{bad}");
        assert!(e.to_string().contains("cell 1"), "{e}");
        assert_eq!(b, before);
    }
}

#[test]
fn non_finite_observation_values_are_refused() {
    let e = Observation::new(0, vec![f64::NAN]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NonFiniteObservation);
    let e = Observation::new(0, vec![0.0, f64::NEG_INFINITY]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NonFiniteObservation);
}

#[test]
fn observation_of_the_wrong_shape_is_refused() {
    let o = omega(&[0.0], &[0], 3);
    let wrong = Observation::new(0, vec![0.0, 1.0]).unwrap();
    let e = GaussianLikelihood::new(&o, &sensor(1.0, 0.0, f64::INFINITY), &wrong).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ShapeMismatch);
}

#[test]
fn bad_failure_probability_is_refused() {
    let mut b = belief(&[0.5, 0.5, 0.0]);
    let before = b.clone();
    let e = b
        .update(&Transition::IDENTITY, &|_| 1.5, &Table(vec![1.0; 3], 0.0))
        .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NonFiniteObservation);
    assert_eq!(b, before);
}

#[test]
fn delta_outside_the_open_unit_interval_is_refused() {
    for d in [0.0, 1.0, -0.1, 1.5, f64::NAN] {
        let e = Delta::new(d).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{d}");
        assert!(e.to_string().contains("delta"));
    }
    assert!(Delta::new(0.05).is_ok());
}

#[test]
fn bad_belief_construction_is_refused() {
    let g = grid_with_cells(3);
    let cases = [
        (vec![0, 1], vec![0.5], 0.0, ErrorKind::ShapeMismatch),
        (vec![0, 7], vec![0.5, 0.5], 0.0, ErrorKind::ShapeMismatch),
        (vec![0, 0], vec![0.5, 0.5], 0.0, ErrorKind::InvalidConfig),
        (
            vec![0, 1],
            vec![0.5, f64::NAN],
            0.0,
            ErrorKind::InvalidConfig,
        ),
        (vec![0, 1], vec![0.0, 0.0], 0.0, ErrorKind::InvalidConfig),
        (vec![0, 1], vec![0.5, 0.5], 1.0, ErrorKind::InvalidConfig),
    ];
    for (cells, mass, prune, kind) in cases {
        let e = Belief::from_masses(g.clone(), cells.clone(), mass, 0.0, prune).unwrap_err();
        assert_eq!(e.kind(), kind, "{cells:?}: {e}");
    }
}

/// `Belief::moments` takes the per-axis work (centres, the heading's trigonometry and its offset
/// from the mean) out of the per-cell loop; on a heading axis that wraps and one that does not,
/// with headings across +-pi, it must give what `grid.center` per cell gave, bit for bit.
#[test]
fn moments_are_the_per_cell_sums_bit_for_bit() {
    use nalgebra::{Matrix3, Vector3};
    use std::f64::consts::PI;
    use wrt::belief::{AxisConfig, Grid, GridConfig};
    use wrt::world::pose::wrap_angle;
    let axis = |resolution, half_extent| AxisConfig {
        resolution,
        half_extent,
    };
    for (nominal, theta) in [
        (Pose2::new(0.6, -0.1, 3.0), axis(0.2, PI)),
        (Pose2::new(0.6, -0.1, 3.0), axis(0.05, 0.4)),
        (Pose2::new(0.6, 0.0, 0.0), axis(0.05, 0.5)),
    ] {
        let g = std::sync::Arc::new(
            Grid::new(&GridConfig {
                nominal,
                x: axis(0.01, 0.03),
                y: axis(0.01, 0.02),
                theta,
            })
            .unwrap(),
        );
        let n = g.len();
        let mass: Vec<f64> = (0..n).map(|i| ((i * 7919) % 101) as f64 + 0.5).collect();
        let b = Belief::from_masses(g.clone(), (0..n as u32).collect(), mass, 0.1, 0.0).unwrap();
        let total: f64 = b.masses().iter().sum();
        let (mut mx, mut my, mut s, mut c) = (0.0, 0.0, 0.0, 0.0);
        for (&cell, &p) in b.cells().iter().zip(b.masses()) {
            let pose = g.center(cell);
            mx += p * pose.x;
            my += p * pose.y;
            s += p * pose.theta.sin();
            c += p * pose.theta.cos();
        }
        let mean = Pose2::new(mx / total, my / total, s.atan2(c));
        let mut cov = Matrix3::zeros();
        for (&cell, &p) in b.cells().iter().zip(b.masses()) {
            let pose = g.center(cell);
            let d = Vector3::new(
                pose.x - mean.x,
                pose.y - mean.y,
                wrap_angle(pose.theta - mean.theta),
            );
            cov += d * d.transpose() * p;
        }
        let m = b.moments().unwrap();
        assert_eq!(m.mean, mean);
        assert_eq!(m.covariance, cov / total);
    }
}
