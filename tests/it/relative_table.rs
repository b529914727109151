//! A relative table placed on a belief grid against the simulation it replaces, on the point
//! robot (a cheap, exact simulator).

use wrt::belief::{AxisConfig, CellIndex, Grid, GridConfig, Observation, ObservationFn};
use wrt::model::RelativeTable;
use wrt::policy::ResultFn;
use wrt::probe::{Probe, ProbeWorld};
use wrt::world::Pose2;

fn grid(nominal: Pose2, half: f64) -> Grid {
    let a = AxisConfig {
        resolution: 0.01,
        half_extent: half,
    };
    Grid::new(&GridConfig {
        nominal,
        x: a,
        y: a,
        theta: AxisConfig {
            resolution: 0.05,
            half_extent: 0.2,
        },
    })
    .unwrap()
}

#[test]
fn placed_table_agrees_with_direct_simulation_on_aligned_grids() {
    let world = ProbeWorld {
        size: [0.06, 0.2],
        quantum: 1e-4,
    };
    let probe = Probe {
        name: "p".into(),
        start: [-0.2, 0.05],
        direction: [1.0, 0.0],
        length: 0.3,
        goal: None,
    };
    let sim = |r: &Pose2| {
        let run = world.run(&probe, &Pose2::IDENTITY, r);
        Ok((world.observation(&probe, &run), world.outcome(&probe, &run)))
    };
    let rel = RelativeTable::build(grid(Pose2::IDENTITY, 0.1), sim, &|_| {}).unwrap();
    let cells = grid(Pose2::new(0.6, 0.0, 0.0), 0.05);
    // with e unrotated and on the belief grid, every e^-1 w is a relative cell centre
    for e_cell in [0, 17, 300, cells.len() as CellIndex - 1] {
        let e = cells.center(e_cell);
        let e = Pose2::new(e.x, e.y, 0.0);
        let placed = rel.placed(&cells, e);
        let (direct, direct_r) = world.tables(&probe, &cells, &e).unwrap();
        for w in 0..cells.len() as CellIndex {
            assert_eq!(placed.nominal(w), direct.nominal(w), "e {e:?} w {w}");
            assert_eq!(placed.outcome(w), direct_r.outcome(w));
        }
    }
}

#[test]
fn a_cells_nominals_are_the_table_cells_it_covers_with_their_shares() {
    let world = ProbeWorld {
        size: [0.06, 0.2],
        quantum: 1e-4,
    };
    // the probe meets the +x face wherever it is: its stop tells x, to 5 mm table cells
    let probe = Probe {
        name: "p".into(),
        start: [0.2, 0.0],
        direction: [-1.0, 0.0],
        length: 0.3,
        goal: None,
    };
    let fine = |half: f64| AxisConfig {
        resolution: 0.005,
        half_extent: half,
    };
    let rel_grid = Grid::new(&GridConfig {
        nominal: Pose2::IDENTITY,
        x: fine(0.05),
        y: fine(0.05),
        theta: AxisConfig {
            resolution: 0.05,
            half_extent: 0.2,
        },
    })
    .unwrap();
    let sim = |r: &Pose2| {
        let run = world.run(&probe, &Pose2::IDENTITY, r);
        Ok((world.observation(&probe, &run), world.outcome(&probe, &run)))
    };
    let rel = RelativeTable::build(rel_grid, sim, &|_| {}).unwrap();
    let cells = grid(Pose2::new(0.6, 0.0, 0.0), 0.03);
    let e = Pose2::new(0.6, 0.0, 0.0);
    let placed = rel.placed(&cells, e);
    let cell = cells.nearest(&Pose2::new(0.61, 0.0, 0.0));
    // the share of the cell of each nominal observation (the stop does not depend on y)
    let mut seen: Vec<(Observation, f64)> = Vec::new();
    placed.cell_nominals(cell, &mut |k, w| {
        let o = &placed.observations()[k.expect("the cell lies within the table")];
        match seen.iter_mut().find(|s| &s.0 == o) {
            Some(s) => s.1 += w,
            None => seen.push((o.clone(), w)),
        }
    });
    // x over [5, 15] mm: the table cells at 5, 10 and 15 mm cover 1/4, 1/2 and 1/4 of it
    let at = |dx: f64| rel.lookup(&Pose2::new(0.01 + dx, 0.0, 0.0)).0;
    let expected: Vec<_> = [(-0.005, 0.25), (0.0, 0.5), (0.005, 0.25)]
        .iter()
        .map(|&(dx, w)| (rel.observations()[at(dx)].clone(), w))
        .collect();
    assert_eq!(seen, expected);
    assert_eq!(placed.nominal(cell), &rel.observations()[at(0.0)]);
}
