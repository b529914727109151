//! Scoring a trajectory for information (Section 3.7, step 5): its information gain from a
//! uniform belief and from beliefs where one coordinate is already known, and its failure
//! probability, computed from its simulated table.

use crate::Result;
use crate::belief::{Belief, CellIndex, Grid, SensorModel, Transition};
use crate::model::{self, ObservationSpec};
use crate::policy::{FailuresOf, failure_probability, info_gain};
use crate::sim::Simulator;
use crate::world::{Pose2, Scene};
use crate::wrt::Wrt;
use serde::Serialize;
use std::sync::Arc;

/// The information scores of one trajectory, nats.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Scores {
    /// IG from the uniform belief over the region.
    pub uniform: f64,
    /// IG when x is known (the belief uniform over y and theta at the true x).
    pub x_known: f64,
    /// IG when y is known.
    pub y_known: f64,
    /// Failure probability under the uniform belief.
    pub failure_probability: f64,
}

/// Scores `wrt` placed at `reference` over the region `relative` (a grid centred on the
/// identity) around it: one table simulation per cell, then the information gains.
///
/// # Errors
/// Errors of the simulator and of the belief construction.
pub fn score(
    sim: &Simulator,
    scene: &Scene,
    wrt: &Wrt,
    reference: &Pose2,
    spec: &ObservationSpec,
    sensor: &SensorModel,
    relative: &Grid,
) -> Result<Scores> {
    let table = model::build_table(sim, scene, wrt, reference, spec, relative.clone(), &|_| {})?;
    // The belief grid is the region itself placed at the reference.
    let cells = Arc::new(Grid {
        x: shifted(relative.x, reference.x),
        y: shifted(relative.y, reference.y),
        theta: relative.theta,
    });
    let placed = table.placed(&cells, *reference);
    let slice = |keep: &dyn Fn(usize, usize) -> bool| -> Result<Belief> {
        let kept: Vec<CellIndex> = (0..cells.len() as CellIndex)
            .filter(|&c| {
                let (ix, iy, _) = cells.coords(c);
                keep(ix, iy)
            })
            .collect();
        let mass = vec![1.0; kept.len()];
        Belief::from_masses(cells.clone(), kept, mass, 0.0, 0.0)
    };
    let (cx, cy) = (cells.x.n / 2, cells.y.n / 2);
    let uniform = slice(&|_, _| true)?;
    let ig = |b: &Belief| {
        info_gain(
            b,
            &placed,
            sensor,
            &Transition::IDENTITY,
            &FailuresOf(&placed),
        )
    };
    Ok(Scores {
        uniform: ig(&uniform)?,
        x_known: ig(&slice(&|ix, _| ix == cx)?)?,
        y_known: ig(&slice(&|_, iy| iy == cy)?)?,
        failure_probability: failure_probability(&uniform, &placed),
    })
}

fn shifted(axis: crate::belief::Axis, by: f64) -> crate::belief::Axis {
    crate::belief::Axis {
        first: axis.first + by,
        ..axis
    }
}
