//! The point robot of the paper's Figure 1: guarded moves of a point in the table plane against
//! the rectangular footprint of a box, computed exactly.
//!
//! A [`Probe`] is the smallest world-relative trajectory: a straight guarded move defined in the
//! object's frame (a start point and a direction, with a length), placed in the world at an
//! estimate `e`. Run in true world `w`, it stops where it first touches the rectangle, or runs to
//! its end. Its observation is the touched flag of its one sensor and the distance travelled
//! (quantised to [`ProbeWorld::quantum`]); starting inside the rectangle knocks the object. Because
//! everything depends on `e^-1 * w` alone, this is an exact, cheap stand-in for the arm's
//! guarded-move simulator, used by the `wrt demo` command, the benchmarks and the tests of the
//! belief and the decision rules.

pub mod demo;
pub mod models;

use crate::belief::{CellIndex, Grid, Observation, TabulatedObservationFn};
use crate::policy::{Outcome, TabulatedResultFn};
use crate::world::Pose2;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// A straight guarded move of a point, in the object's frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// Name of the trajectory.
    pub name: String,
    /// Start point (x, y) in the object's frame, metres.
    pub start: [f64; 2],
    /// Direction of motion in the object's frame (normalised on use).
    pub direction: [f64; 2],
    /// Length of the move, metres.
    pub length: f64,
    /// For a goal probe: the goal holds when the contact point, in the true object's frame, lies
    /// within this distance of `target`.
    #[serde(default)]
    pub goal: Option<ProbeGoal>,
}

/// The goal predicate of a goal probe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeGoal {
    /// Intended contact point in the object's frame, metres.
    pub target: [f64; 2],
    /// Allowed distance from it, metres.
    pub tolerance: f64,
}

/// A rectangular footprint on the table and the quantisation of the distance reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeWorld {
    /// Size of the footprint along the object's x and y axes, metres.
    pub size: [f64; 2],
    /// Resolution of the distance reading, metres: nominal distances are rounded to it, so that
    /// states that touch at the same place share one nominal observation.
    pub quantum: f64,
}

/// What running a probe in one world gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbeRun {
    /// Touched the footprint after travelling `distance`; `point` is where, in the true object's frame.
    Contact {
        /// Distance travelled, metres.
        distance: f64,
        /// Contact point in the true object's frame.
        point: [f64; 2],
    },
    /// Ran its whole length without contact.
    Completed,
    /// Started inside the footprint: the object is knocked.
    Knocked,
}

impl ProbeWorld {
    /// Checks the world and a probe.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming the bad field.
    pub fn validate(&self, probe: &Probe) -> Result<()> {
        let positive = |field: String, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid_config(
                    field,
                    format!("must be positive and finite, got {v}"),
                ))
            }
        };
        positive("world.size[0]".into(), self.size[0])?;
        positive("world.size[1]".into(), self.size[1])?;
        positive("world.quantum".into(), self.quantum)?;
        let p = &probe.name;
        positive(format!("probe {p}: length"), probe.length)?;
        if !probe.start.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid_config(
                format!("probe {p}: start"),
                "must be finite",
            ));
        }
        let n = probe.direction[0].hypot(probe.direction[1]);
        if !(n.is_finite() && n > 0.0) {
            return Err(Error::invalid_config(
                format!("probe {p}: direction"),
                "must be a finite non-zero vector",
            ));
        }
        if let Some(g) = &probe.goal {
            positive(format!("probe {p}: goal.tolerance"), g.tolerance)?;
        }
        Ok(())
    }

    /// Runs `probe`, placed at estimate `e`, in true world `w`.
    pub fn run(&self, probe: &Probe, e: &Pose2, w: &Pose2) -> ProbeRun {
        // In the estimate's frame the probe is where the WRT says and the object sits at e^-1 w.
        let r = e.relative(w);
        self.run_relative(probe, &r, r.theta.sin_cos())
    }

    /// [`ProbeWorld::run`] with the object at `r = e^-1 w` in the estimate's frame, `sin_cos`
    /// being `r.theta.sin_cos()`: the tables compute that once per heading, not per cell.
    fn run_relative(&self, probe: &Probe, r: &Pose2, (s, c): (f64, f64)) -> ProbeRun {
        let to_obj = |x: f64, y: f64| (c * x + s * y, -s * x + c * y);
        let norm = probe.direction[0].hypot(probe.direction[1]);
        let (dx, dy) = (probe.direction[0] / norm, probe.direction[1] / norm);
        let (ox, oy) = to_obj(probe.start[0] - r.x, probe.start[1] - r.y);
        let (vx, vy) = to_obj(dx, dy);
        let (hx, hy) = (self.size[0] / 2.0, self.size[1] / 2.0);
        if ox.abs() < hx && oy.abs() < hy {
            return ProbeRun::Knocked;
        }
        let (mut enter, mut exit) = (f64::NEG_INFINITY, f64::INFINITY);
        for (o, v, h) in [(ox, vx, hx), (oy, vy, hy)] {
            if v == 0.0 {
                if o.abs() > h {
                    return ProbeRun::Completed;
                }
                continue;
            }
            let (t1, t2) = ((-h - o) / v, (h - o) / v);
            enter = enter.max(t1.min(t2));
            exit = exit.min(t1.max(t2));
        }
        if enter <= exit && enter >= 0.0 && enter <= probe.length {
            ProbeRun::Contact {
                distance: enter,
                point: [ox + enter * vx, oy + enter * vy],
            }
        } else {
            ProbeRun::Completed
        }
    }

    /// The nominal observation of a run: touched flag and quantised distance.
    pub fn observation(&self, probe: &Probe, run: &ProbeRun) -> Observation {
        let (touched, d) = match run {
            ProbeRun::Contact { distance, .. } => (1, *distance),
            ProbeRun::Completed | ProbeRun::Knocked => (0, probe.length),
        };
        let d = (d / self.quantum).round() * self.quantum;
        Observation::new(touched, vec![d]).expect("probe distances are finite")
    }

    /// The outcome of a run, with the probe's goal predicate applied.
    pub fn outcome(&self, probe: &Probe, run: &ProbeRun) -> Outcome {
        match (run, &probe.goal) {
            (ProbeRun::Knocked, _) => Outcome::Failed,
            (ProbeRun::Contact { point, .. }, Some(g)) => Outcome::Ended {
                goal: (point[0] - g.target[0]).hypot(point[1] - g.target[1]) <= g.tolerance,
            },
            _ => Outcome::Ended { goal: false },
        }
    }

    /// `Omega_probe(., e)` and `R_probe(e, .)` over every cell of `grid`.
    ///
    /// # Errors
    /// As [`ProbeWorld::validate`].
    pub fn tables(
        &self,
        probe: &Probe,
        grid: &Grid,
        e: &Pose2,
    ) -> Result<(TabulatedObservationFn, TabulatedResultFn)> {
        self.validate(probe)?;
        // The same arithmetic as `run(probe, e, &grid.center(c))` cell by cell, with what
        // depends on one axis only computed once: the axes' centres, and per heading the relative
        // heading and its sine and cosine (`e^-1 w` composed as `Pose2::compose` does).
        let inv = e.inverse();
        let (s, c) = inv.theta.sin_cos();
        let axis = |a: &crate::belief::Axis| (0..a.n).map(|i| a.center(i)).collect::<Vec<_>>();
        let (xs, ys, thetas) = (axis(&grid.x), axis(&grid.y), axis(&grid.theta));
        let headings: Vec<(f64, (f64, f64))> = thetas
            .iter()
            .map(|&t| {
                // `grid.center` wraps the heading as `Pose2::new` does, then `compose` again.
                let w_theta = Pose2::new(0.0, 0.0, t).theta;
                let theta = Pose2::new(0.0, 0.0, inv.theta + w_theta).theta;
                (theta, theta.sin_cos())
            })
            .collect();
        let mut outcomes = Vec::with_capacity(grid.len());
        let omega = TabulatedObservationFn::from_fn(grid.len(), |cell: CellIndex| {
            let (ix, iy, it) = grid.coords(cell);
            let (x, y) = (xs[ix], ys[iy]);
            let (theta, sin_cos) = headings[it];
            let r = Pose2 {
                x: inv.x + c * x - s * y,
                y: inv.y + s * x + c * y,
                theta,
            };
            let run = self.run_relative(probe, &r, sin_cos);
            outcomes.push(self.outcome(probe, &run));
            self.observation(probe, &run)
        });
        Ok((omega, TabulatedResultFn::new(outcomes, grid.len())?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> ProbeWorld {
        ProbeWorld {
            size: [0.06, 0.20],
            quantum: 1e-4,
        }
    }

    fn probe() -> Probe {
        Probe {
            name: "push_x".into(),
            start: [-0.2, 0.0],
            direction: [1.0, 0.0],
            length: 0.3,
            goal: None,
        }
    }

    /// The tables take the per-heading trigonometry out of the per-cell loop; every cell must
    /// still get exactly what `run` gives it, on a heading axis that wraps and on one that does
    /// not, with the estimate turned so that relative headings cross +-pi.
    #[test]
    fn tables_are_run_cell_by_cell() {
        use crate::belief::{AxisConfig, GridConfig, ObservationFn};
        use crate::policy::ResultFn;
        let axis = |resolution, half_extent| AxisConfig {
            resolution,
            half_extent,
        };
        for (theta, e) in [
            (axis(0.3, std::f64::consts::PI), Pose2::new(0.61, 0.02, 3.0)),
            (axis(0.07, 0.5), Pose2::new(0.58, -0.01, -0.2)),
        ] {
            let grid = Grid::new(&GridConfig {
                nominal: Pose2::new(0.6, 0.0, 0.0),
                x: axis(0.01, 0.08),
                y: axis(0.01, 0.08),
                theta,
            })
            .unwrap();
            let w = world();
            let p = probe();
            let (omega, result) = w.tables(&p, &grid, &e).unwrap();
            for c in 0..grid.len() as CellIndex {
                let run = w.run(&p, &e, &grid.center(c));
                assert_eq!(omega.nominal(c), &w.observation(&p, &run), "cell {c}");
                assert_eq!(result.outcome(c), w.outcome(&p, &run), "cell {c}");
            }
        }
    }

    #[test]
    fn contact_distance_follows_the_relative_pose() {
        let e = Pose2::new(0.6, 0.1, 0.3);
        match world().run(&probe(), &e, &e) {
            ProbeRun::Contact { distance, point } => {
                assert!((distance - 0.17).abs() < 1e-12);
                assert!((point[0] + 0.03).abs() < 1e-12 && point[1].abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
        // the object 1 cm further along the estimate's x axis: contact 1 cm later
        let w = e.compose(&Pose2::new(0.01, 0.0, 0.0));
        match world().run(&probe(), &e, &w) {
            ProbeRun::Contact { distance, .. } => assert!((distance - 0.18).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn misses_and_knocks() {
        let e = Pose2::new(0.0, 0.0, 0.0);
        let aside = Pose2::new(0.0, 0.5, 0.0);
        assert_eq!(world().run(&probe(), &e, &aside), ProbeRun::Completed);
        let on_start = Pose2::new(-0.2, 0.0, 0.0);
        assert_eq!(world().run(&probe(), &e, &on_start), ProbeRun::Knocked);
    }

    #[test]
    fn bad_probe_is_named() {
        let mut p = probe();
        p.direction = [0.0, 0.0];
        let e = world().validate(&p).unwrap_err();
        assert!(e.to_string().contains("push_x: direction"), "{e}");
    }
}
