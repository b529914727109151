//! The arm's off-line models: what a simulated execution of a WRT observes and achieves, as an
//! observation ([`super::arm_observation`]) and an outcome ([`super::arm_outcome`]), tabulated
//! over relative transforms by the guarded-move simulator.
//!
//! # The observation
//! `<phi, c>` of the paper is expressed where it is invariant to the relative transform: the
//! tool position where the motion stopped, in the frame of the estimate the trajectory was placed
//! at (the forward kinematics of the reported joint angles), the hand's final proximal angles
//! (after closing, or the preshape), and which sensors touched (on the stop and after closing).
//! Values are quantised ([`ObservationSpec`]) so that states that stop at the same place share a
//! nominal observation.
//!
//! # Where the relative-transform assumption fails
//! The table is simulated with the trajectory placed at one reference estimate (the nominal
//! pose). The hand's motion relative to the object is then exact for every placement, but the
//! arm's posture is not: kinematic feasibility is checked on line for each placement by running
//! its path in an empty world (`ArmModels`' `feasible`), and arm-link contacts are modelled only
//! as they occur at the reference placement. The true world (the simulator) models them everywhere.

use super::RelativeTable;
use super::arm_observation::{ObservationSpec, SENSORS};
use super::arm_outcome::outcome;
use super::relative::KeptGroups;
use crate::belief::{CellIndex, Grid, ObservationFn, SensorModel};
use crate::policy::{KeptPlacements, Role, WrtModels};
use crate::sim::{Environment, MotionEnd, Simulator, Trajectory};
use crate::world::{Pose2, Scene};
use crate::wrt::Wrt;
use crate::{Error, Result};

/// Builds the relative table of one WRT: for each relative transform `r` of `grid`, the WRT placed
/// at `reference` runs in the world where the object is at `reference * r`.
///
/// # Errors
/// Errors of the simulator (not outcomes: an unreachable via-point is an outcome).
pub fn build_table(
    sim: &Simulator,
    scene: &Scene,
    wrt: &Wrt,
    reference: &Pose2,
    spec: &ObservationSpec,
    grid: Grid,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RelativeTable> {
    spec.validate()?;
    let height = scene.table().height();
    let placed = Trajectory::from_wrt(wrt, reference, height)?;
    let frame = reference.to_isometry(height);
    RelativeTable::build(
        grid,
        |r| {
            let w = reference.compose(r);
            let exec = sim.execute(&placed, &Environment::from_scene_at(scene, &w)?)?;
            let tool = sim.robot().tool_pose(&exec.joints);
            Ok((
                spec.observe(&exec, &tool, &frame),
                outcome(&exec, wrt, &w.to_isometry(height)),
            ))
        },
        progress,
    )
}

/// The roles of a library's WRTs, in order.
pub fn roles(wrts: &[Wrt]) -> Vec<Role> {
    wrts.iter().map(|w| w.role).collect()
}

/// The sensor model of the arm observation: `sigma` for the three tool coordinates (metres) and
/// the three finger angles (radians).
pub fn sensor_model(
    position_sigma: f64,
    angle_sigma: f64,
    error_rate: f64,
    cutoff: f64,
    failed_likelihood: f64,
) -> SensorModel {
    SensorModel {
        sigma: vec![
            position_sigma,
            position_sigma,
            position_sigma,
            angle_sigma,
            angle_sigma,
            angle_sigma,
        ],
        sensors: SENSORS,
        error_rate,
        cutoff,
        failed_likelihood,
    }
}

/// The arm's models of a WRT library: one relative table per WRT, placed on line at the estimate;
/// feasibility checked on line by inverse kinematics.
pub struct ArmModels {
    sim: Simulator,
    wrts: Vec<Wrt>,
    roles: Vec<Role>,
    tables: Vec<RelativeTable>,
    cells: std::sync::Arc<Grid>,
    table_height: f64,
    sensor: SensorModel,
    empty: Environment,
    kept: KeptPlacements<KeptGroups>,
}

impl ArmModels {
    /// Models from already built tables (one per WRT, in order).
    ///
    /// # Errors
    /// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) when the counts differ;
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a bad sensor model.
    pub fn new(
        sim: Simulator,
        wrts: Vec<Wrt>,
        tables: Vec<RelativeTable>,
        cells: std::sync::Arc<Grid>,
        table_height: f64,
        sensor: SensorModel,
    ) -> Result<ArmModels> {
        if wrts.len() != tables.len() {
            return Err(Error::shape_mismatch(
                "relative tables (one per WRT)",
                wrts.len(),
                tables.len(),
            ));
        }
        sensor.validate()?;
        Ok(ArmModels {
            roles: roles(&wrts),
            sim,
            wrts,
            tables,
            cells,
            table_height,
            sensor,
            empty: Environment::new(vec![])?,
            kept: KeptPlacements::new(0),
        })
    }

    /// The same models keeping the cell groups of their latest `capacity` placements (none by
    /// default): a trajectory placed again at the same estimate then finds the groups of the
    /// cells already asked about (on the widest prior, about 25 ms of work per trajectory). The
    /// estimator node keeps a few, so that a command's placement, made when the command arrives
    /// ([`WrtModels::place_ahead`]), serves the update with its reading. Memory: up to about
    /// 80 bytes per belief cell asked about, per kept placement.
    pub fn keeping_placements(mut self, capacity: usize) -> ArmModels {
        self.kept = KeptPlacements::new(capacity);
        self
    }

    /// The WRTs, in index order.
    pub fn wrts(&self) -> &[Wrt] {
        &self.wrts
    }

    /// The simulator the tables were built with.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The height of the table top the trajectories are placed on, metres.
    pub fn table_height(&self) -> f64 {
        self.table_height
    }
}

impl WrtModels for ArmModels {
    type Placed<'a> = super::Placed<'a>;

    fn roles(&self) -> &[Role] {
        &self.roles
    }

    fn placed(&self, wrt: usize, e: &Pose2) -> super::Placed<'_> {
        let table = &self.tables[wrt];
        if self.kept.capacity() == 0 {
            return table.placed(&self.cells, *e);
        }
        let groups = self
            .kept
            .get_or_insert_with(wrt, e, || KeptGroups::none_yet(&self.cells));
        table.placed_keeping(&self.cells, *e, Some(groups))
    }

    fn place_ahead(&self, wrt: usize, e: &Pose2, cells: &[CellIndex]) {
        if self.kept.capacity() > 0 {
            self.placed(wrt, e).prepare(cells);
        }
    }

    /// `F_tau(e)`: whether the arm can follow `tau(e)`'s Cartesian path from home, checked by
    /// running it in an empty world (the same inverse kinematics and branch-flip bound as any
    /// execution; contacts are not feasibility's business).
    fn feasible(&self, wrt: usize, e: &Pose2) -> bool {
        let Ok(t) = Trajectory::from_wrt(&self.wrts[wrt], e, self.table_height) else {
            return false;
        };
        match self.sim.execute(&t, &self.empty) {
            Ok(exec) => !matches!(exec.outcome, MotionEnd::Infeasible { .. }),
            Err(_) => false,
        }
    }

    fn sensor(&self) -> &SensorModel {
        &self.sensor
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::{AxisConfig, GridConfig, Observation};
    use crate::policy::{Outcome, ResultFn};
    use std::sync::Arc;

    /// Models of one trajectory whose table reads the relative x (in mm) and reaches the goal
    /// for x > 0, on a 5 x 5 x 5 belief grid, keeping `kept` placements.
    fn models(kept: usize) -> ArmModels {
        let axis = |resolution, half_extent| AxisConfig {
            resolution,
            half_extent,
        };
        let grid = |nominal| {
            Grid::new(&GridConfig {
                nominal,
                x: axis(0.01, 0.02),
                y: axis(0.01, 0.02),
                theta: axis(0.05, 0.1),
            })
            .unwrap()
        };
        let table = RelativeTable::build(
            grid(Pose2::IDENTITY),
            |r| {
                let o = Observation::new(
                    1,
                    vec![(r.x * 1000.0).round() / 1000.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                )?;
                Ok((o, Outcome::Ended { goal: r.x > 0.0 }))
            },
            &|_| {},
        )
        .unwrap();
        let library = crate::wrt::Library::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/wrts/pitcher.toml"),
        )
        .unwrap();
        let sensor = sensor_model(0.004, 0.05, 0.01, 5.0, 0.01);
        ArmModels::new(
            Simulator::wam_bh8(),
            library.wrts[..1].to_vec(),
            vec![table],
            Arc::new(grid(Pose2::new(0.6, 0.0, 0.0))),
            0.7,
            sensor,
        )
        .unwrap()
        .keeping_placements(kept)
    }

    /// A kept placement answers as a fresh one, shares the groups its first placement made,
    /// and no more than the capacity are kept.
    #[test]
    fn kept_placements_are_fresh_ones_sharing_their_groups_and_bounded() {
        let (kept, fresh) = (models(2), models(0));
        let at = |i: usize| Pose2::new(0.6 + 0.004 * i as f64, 0.001, 0.02 * i as f64);
        let cells: Vec<CellIndex> = (0..kept.cells.len() as CellIndex).collect();
        kept.place_ahead(0, &at(1), &cells);
        let (a, b) = (kept.placed(0, &at(1)), fresh.placed(0, &at(1)));
        let nominals = |p: &super::super::Placed<'_>, c| {
            let mut v = Vec::new();
            p.cell_nominals(c, &mut |k, w| v.push((k, w)));
            v
        };
        for &c in &cells {
            assert_eq!(nominals(&a, c), nominals(&b, c), "cell {c}");
            assert_eq!(a.goal_fraction(c), b.goal_fraction(c), "cell {c}");
            assert_eq!(a.failure_fraction(c), b.failure_fraction(c), "cell {c}");
        }
        assert!(a.kept().same(&kept.placed(0, &at(1)).kept()));
        assert!(
            !fresh.placed(0, &at(1)).kept().same(&b.kept()),
            "0 keeps none"
        );
        kept.placed(0, &at(2));
        kept.placed(0, &at(3));
        assert_eq!(kept.kept.len(), 2);
        assert!(
            !a.kept().same(&kept.placed(0, &at(1)).kept()),
            "the oldest went first"
        );
    }
}
