//! Outcome tables over relative transforms `r = e^-1 w`, and their placement at an estimate.
//!
//! When `tau(e)` is feasible and nothing else is near, what happens when `tau(e)` runs in world
//! `w` depends only on `e^-1 w` (Section 3.2): the trajectory is rigidly attached to `e`, so moving
//! `e` and `w` together moves the whole scene. One simulation per cell of a grid of relative
//! transforms, bounded by the initial uncertainty, then serves every (w, e) pair.
//!
//! Placed on a belief grid, the table answers for a whole belief cell, not its centre alone: the
//! cell's observations, goal fraction and failure fraction come from the table cells it covers,
//! each with its share, over the same sample points. The cell is sampled at the midpoints of
//! equal parts along each axis, twice as many as the table steps it spans (at most four); make
//! the table finer than the belief grid (the shipped one is twice as fine in x and y) for this to
//! see inside a cell.
//!
//! # Beyond the table
//! A sample point whose relative transform lies beyond the table's grid has no prediction: the
//! nearest edge cell's would be wrong, silently. Such a point reads with the uninformative
//! likelihood, counts as neither goal nor knocked ([`Placed`]'s [`ResultFn`]) and is reported
//! ([`ResultFn::uncovered_fraction`]). Only the cell-centre answers
//! ([`ObservationFn::nominal_index`], [`ResultFn::outcome`], [`RelativeTable::lookup`]) still
//! take the nearest cell: the information gain's hypothetical reading of each state, and callers
//! that want a single outcome.

use crate::Result;
use crate::belief::{CellIndex, Grid, Observation, ObservationFn, TabulatedObservationFn};
use crate::policy::{Outcome, ResultFn, TabulatedResultFn};
use crate::world::Pose2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use smallvec::SmallVec;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

/// `Omega_tau` and `R_tau` of one trajectory over a grid of relative transforms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RelativeTable {
    grid: Grid,
    omega: TabulatedObservationFn,
    result: TabulatedResultFn,
}

impl RelativeTable {
    /// Builds the table by running `simulate(r)` for the relative transform `r` at every cell of
    /// `grid` (in parallel), merging equal nominal observations.
    ///
    /// # Arguments
    /// * `grid`: the grid of relative transforms (centred on the identity).
    /// * `simulate`: the nominal observation and outcome of the trajectory placed at the identity
    ///   in world `r`; must be deterministic.
    /// * `progress`: called with the number of cells done so far, from any thread.
    ///
    /// # Errors
    /// The first error `simulate` returns (by cell order).
    pub fn build(
        grid: Grid,
        simulate: impl Fn(&Pose2) -> Result<(Observation, Outcome)> + Sync,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<RelativeTable> {
        let done = AtomicU64::new(0);
        let runs: Vec<(Observation, Outcome)> = (0..grid.len() as CellIndex)
            .into_par_iter()
            .map(|c| {
                let r = simulate(&grid.center(c));
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                r
            })
            .collect::<Result<_>>()?;
        let n = grid.len();
        let outcomes = runs.iter().map(|r| r.1).collect();
        let omega = TabulatedObservationFn::from_fn(n, |c| runs[c as usize].0.clone());
        Ok(RelativeTable {
            result: TabulatedResultFn::new(outcomes, n)?,
            grid,
            omega,
        })
    }

    /// The grid of relative transforms.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The distinct nominal observations.
    pub fn observations(&self) -> &[Observation] {
        self.omega.observations()
    }

    /// The nominal observation index and outcome for relative transform `r` (nearest cell).
    pub fn lookup(&self, r: &Pose2) -> (usize, Outcome) {
        let c = self.grid.nearest(r);
        (self.omega.nominal_index(c), self.result.outcome(c))
    }

    /// The table placed at estimate `e`, as `Omega_tau(., e)` and `R_tau(e, .)` over the cells of
    /// the belief grid `cells`.
    pub fn placed<'a>(&'a self, cells: &'a Grid, e: Pose2) -> Placed<'a> {
        self.placed_keeping(cells, e, None)
    }

    /// [`RelativeTable::placed`], its cells' groups held in `kept` when given: the groups of an
    /// earlier placement of this table at the same `e` on the same grid, so that the work it did
    /// is not done again.
    pub(crate) fn placed_keeping<'a>(
        &'a self,
        cells: &'a Grid,
        e: Pose2,
        kept: Option<KeptGroups>,
    ) -> Placed<'a> {
        let inv = e.inverse();
        let (s, c) = inv.theta.sin_cos();
        Placed {
            table: self,
            cells,
            inv,
            sin_cos: (s, c),
            stencil: [
                AxisStencil::new(cells.x.step, self.grid.x.step),
                AxisStencil::new(cells.y.step, self.grid.y.step),
                AxisStencil::new(cells.theta.step, self.grid.theta.step),
            ],
            shares: kept.unwrap_or_else(|| KeptGroups::none_yet(cells)).0,
        }
    }
}

/// The most points a cell is sampled at along one axis.
const MAX_POINTS_PER_AXIS: usize = 4;

/// Where along one axis a belief cell is sampled: the midpoints of `n` equal parts of the cell,
/// each of weight `1 / n`, as offsets from its centre.
///
/// `n` is twice the number of table steps the cell spans (at most [`MAX_POINTS_PER_AXIS`]): when
/// the grids are aligned, each part then lies within one table cell, so the weights are the exact
/// shares of the belief cell that the table's nearest-neighbour cells cover (a 1 cm cell over a
/// 5 mm table: 1/4, 1/2, 1/4). A cell no wider than a table step has `n = 2` points that both
/// fall in the table cell of its centre, as the centre alone does.
#[derive(Debug, Clone, Copy, PartialEq)]
struct AxisStencil {
    offsets: [f64; MAX_POINTS_PER_AXIS],
    n: usize,
}

impl AxisStencil {
    fn new(cell_step: f64, table_step: f64) -> AxisStencil {
        let spans = (cell_step / table_step - 1e-9).ceil().max(1.0);
        let n = ((2.0 * spans) as usize).min(MAX_POINTS_PER_AXIS);
        let mut offsets = [0.0; MAX_POINTS_PER_AXIS];
        for (i, o) in offsets.iter_mut().take(n).enumerate() {
            *o = cell_step * ((i as f64 + 0.5) / n as f64 - 0.5);
        }
        AxisStencil { offsets, n }
    }

    fn offsets(&self) -> &[f64] {
        &self.offsets[..self.n]
    }

    fn weight(&self) -> f64 {
        1.0 / self.n as f64
    }
}

/// A [`RelativeTable`] placed at one estimate: an [`ObservationFn`] and a [`ResultFn`] over the
/// belief's grid.
///
/// # Performance
/// A decision asks each placed trajectory about the same cells several times (goal and failure
/// probability, information gain, the update, the mass beyond the table), and each answer
/// integrates over up to 64 sample points. The first question about a cell groups its points
/// by what they predict (observation class and outcome) and keeps the groups; later ones read
/// them. A decision on a wide belief groups every cell first, a column of cells at a time and in
/// parallel ([`ObservationFn::prepare`]). Memory: a pointer per 64 belief-grid cells,
/// and for the chunks asked about a slot per cell holding up to four groups inline (16 bytes
/// each; more spill to the heap): a search that places the library at many estimates on a
/// narrow belief holds little for each.
#[derive(Debug)]
pub struct Placed<'a> {
    table: &'a RelativeTable,
    cells: &'a Grid,
    inv: Pose2,
    sin_cos: (f64, f64),
    stencil: [AxisStencil; 3],
    shares: std::sync::Arc<[OnceLock<ShareChunk>]>,
}

/// The kept groups of a [`Placed`], shared by the placements of one table at one estimate on one
/// grid.
#[derive(Clone)]
pub(crate) struct KeptGroups(std::sync::Arc<[OnceLock<ShareChunk>]>);

impl KeptGroups {
    /// The groups of a placement on `cells` before any cell is asked about.
    pub(crate) fn none_yet(cells: &Grid) -> KeptGroups {
        KeptGroups(
            (0..cells.len().div_ceil(SHARE_CHUNK))
                .map(|_| OnceLock::new())
                .collect(),
        )
    }

    /// Whether both are the groups of one placement.
    #[cfg(test)]
    pub(crate) fn same(&self, other: &KeptGroups) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

/// The kept groups of [`SHARE_CHUNK`] consecutive belief-grid cells, each filled when asked.
type ShareChunk = Box<[OnceLock<CellShares>]>;

/// The groups of one cell, inline up to four (most cells have one to four).
type CellShares = SmallVec<[Share; 4]>;

/// Belief-grid cells per chunk of [`Placed`]'s kept groups, allocated when one of its cells is
/// first asked about.
const SHARE_CHUNK: usize = 64;

/// Sample points of one belief cell that predict the same: the table's nominal observation
/// class and outcome (both none beyond the table), with their summed weight. Packed into 16
/// bytes: a decision reads the groups of every cell of the belief several times.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Share {
    class: u32,
    outcome: u8,
    weight: f64,
}

impl Share {
    /// The class of the points beyond the table.
    const NO_CLASS: u32 = u32::MAX;
    const NO_OUTCOME: u8 = 0;
    const FAILED: u8 = 1;
    const MISSED: u8 = 2;
    const GOAL: u8 = 3;

    fn new(class: Option<usize>, outcome: Option<Outcome>, weight: f64) -> Share {
        Share {
            class: class.map_or(Share::NO_CLASS, |c| {
                u32::try_from(c).expect("a table has fewer than 2^32 - 1 observations")
            }),
            outcome: match outcome {
                None => Share::NO_OUTCOME,
                Some(Outcome::Failed) => Share::FAILED,
                Some(Outcome::Ended { goal: false }) => Share::MISSED,
                Some(Outcome::Ended { goal: true }) => Share::GOAL,
            },
            weight,
        }
    }

    fn class(&self) -> Option<usize> {
        (self.class != Share::NO_CLASS).then_some(self.class as usize)
    }

    fn outcome(&self) -> Option<Outcome> {
        match self.outcome {
            Share::FAILED => Some(Outcome::Failed),
            Share::MISSED => Some(Outcome::Ended { goal: false }),
            Share::GOAL => Some(Outcome::Ended { goal: true }),
            _ => None,
        }
    }
}

impl Placed<'_> {
    /// The groups this placement keeps (tests compare them by identity).
    #[cfg(test)]
    pub(crate) fn kept(&self) -> KeptGroups {
        KeptGroups(self.shares.clone())
    }

    /// `e^-1 w` for the centre of belief cell `cell`.
    pub fn relative(&self, cell: CellIndex) -> Pose2 {
        self.relative_pose(&self.cells.center(cell))
    }

    /// `e^-1 w` for pose `w`.
    fn relative_pose(&self, w: &Pose2) -> Pose2 {
        let (s, c) = self.sin_cos;
        Pose2::new(
            self.inv.x + c * w.x - s * w.y,
            self.inv.y + s * w.x + c * w.y,
            self.inv.theta + w.theta,
        )
    }

    /// The cell's sample points grouped by prediction, in the order [`Placed::over_cell`] first
    /// meets each group, computed on the first call for the cell.
    fn shares(&self, cell: CellIndex) -> &[Share] {
        self.share_slot(cell)
            .get_or_init(|| self.group(&self.column(cell), cell))
    }

    /// Where the kept groups of `cell` live (its chunk allocated on first use).
    fn share_slot(&self, cell: CellIndex) -> &OnceLock<CellShares> {
        let (chunk, at) = (cell as usize / SHARE_CHUNK, cell as usize % SHARE_CHUNK);
        let slots =
            self.shares[chunk].get_or_init(|| (0..SHARE_CHUNK).map(|_| OnceLock::new()).collect());
        &slots[at]
    }

    /// Groups the sample points of `cell` (in column `xy`) by what they predict.
    fn group(&self, xy: &ColumnPoints, cell: CellIndex) -> CellShares {
        let mut groups = CellShares::new();
        self.over_cell(xy, cell, &mut |r, weight| {
            let (class, outcome) = match r {
                Some(r) => (
                    Some(self.table.omega.nominal_index(r)),
                    Some(self.table.result.outcome(r)),
                ),
                None => (None, None),
            };
            let share = Share::new(class, outcome, 0.0);
            match groups
                .iter_mut()
                .find(|g| g.class == share.class && g.outcome == share.outcome)
            {
                Some(g) => g.weight += weight,
                None => groups.push(Share { weight, ..share }),
            }
        });
        groups
    }

    /// Computes the kept groups of every cell of `cells` not yet asked about, in parallel: a
    /// decision on a wide belief asks about each of its cells, and the groups of one cell are
    /// independent of the others'.
    fn fill(&self, cells: &[CellIndex]) {
        cells
            .par_chunk_by(|a, b| *a as usize / SHARE_CHUNK == *b as usize / SHARE_CHUNK)
            .for_each(|chunk| {
                let mut column: Option<(usize, ColumnPoints)> = None;
                for &cell in chunk {
                    let slot = self.share_slot(cell);
                    if slot.get().is_some() {
                        continue;
                    }
                    let key = cell as usize / self.cells.theta.n;
                    let xy = match &column {
                        Some((k, xy)) if *k == key => xy,
                        _ => &column.insert((key, self.column(cell))).1,
                    };
                    let _ = slot.set(self.group(xy, cell));
                }
            });
    }

    fn relative_cell(&self, cell: CellIndex) -> CellIndex {
        self.table.grid.nearest(&self.relative(cell))
    }

    /// The table's (x, y) cells that the sample points of the belief cells of `cell`'s column
    /// (its x and y, any theta) fall in, merged, with their weights: `e^-1 w` changes x and y
    /// with w's x and y only, so every cell of a column shares them.
    fn column(&self, cell: CellIndex) -> ColumnPoints {
        let w = self.cells.center(cell);
        let [sx, sy, _] = &self.stencil;
        let g = &self.table.grid;
        let mut points = [(None, 0.0); MAX_POINTS_PER_AXIS * MAX_POINTS_PER_AXIS];
        let n = merge(
            &mut points,
            sx.offsets().iter().flat_map(|ox| {
                sy.offsets().iter().map(move |oy| {
                    let r = self.relative_pose(&Pose2::new(w.x + ox, w.y + oy, w.theta));
                    (
                        g.x.locate(r.x).zip(g.y.locate(r.y)),
                        sx.weight() * sy.weight(),
                    )
                })
            }),
        );
        ColumnPoints { points, n }
    }

    /// Calls `each(table cell, weight)` for the table cells that the sample points of belief cell
    /// `cell` fall in ([`AxisStencil`]), each once, with the summed weight of its points (the
    /// weights sum to 1), in a fixed order; `None` for the points beyond the table's grid (see
    /// [`Placed::uncovered_fraction`](ResultFn::uncovered_fraction)), merged into one. `xy` is
    /// the cell's column ([`Placed::column`]).
    ///
    /// # Performance
    /// `e^-1 w` changes x and y with w's x and y only, and theta with w's theta only, so the
    /// table's x-y and theta indices are found separately: at most 4 theta lookups per cell for up
    /// to 64 points, the x-y ones once per column.
    fn over_cell(
        &self,
        xy: &ColumnPoints,
        cell: CellIndex,
        each: &mut dyn FnMut(Option<CellIndex>, f64),
    ) {
        let w_theta = self.cells.center(cell).theta;
        let st = &self.stencil[2];
        let g = &self.table.grid;
        let mut thetas = [(None, 0.0); MAX_POINTS_PER_AXIS];
        let nt = merge(
            &mut thetas,
            st.offsets()
                .iter()
                .map(|o| (g.theta.locate(self.inv.theta + w_theta + o), st.weight())),
        );
        let mut outside = 0.0;
        for &(xy, wxy) in xy.points() {
            for &(t, wt) in &thetas[..nt] {
                match (xy, t) {
                    (Some((ix, iy)), Some(it)) => each(Some(g.index(ix, iy, it)), wxy * wt),
                    _ => outside += wxy * wt,
                }
            }
        }
        if outside > 0.0 {
            each(None, outside);
        }
    }
}

/// The sample points of a belief column ([`Placed::column`]): table (x, y) cells, `None` beyond
/// the table, with weights.
struct ColumnPoints {
    points: [(Option<(usize, usize)>, f64); MAX_POINTS_PER_AXIS * MAX_POINTS_PER_AXIS],
    n: usize,
}

impl ColumnPoints {
    fn points(&self) -> &[(Option<(usize, usize)>, f64)] {
        &self.points[..self.n]
    }
}

/// Collects `(key, weight)` pairs into `out`, summing the weights of equal keys in first-seen
/// order; returns how many distinct keys there are.
fn merge<K: PartialEq + Copy>(
    out: &mut [(K, f64)],
    items: impl Iterator<Item = (K, f64)>,
) -> usize {
    let mut n = 0;
    for (k, w) in items {
        match out[..n].iter_mut().find(|e| e.0 == k) {
            Some(e) => e.1 += w,
            None => {
                out[n] = (k, w);
                n += 1;
            }
        }
    }
    n
}

impl ObservationFn for Placed<'_> {
    fn observations(&self) -> &[Observation] {
        self.table.omega.observations()
    }

    fn nominal_index(&self, cell: CellIndex) -> usize {
        self.table.omega.nominal_index(self.relative_cell(cell))
    }

    /// Groups the sample points of every cell of `cells` now, in parallel ([`Placed`]'s
    /// performance notes).
    fn prepare(&self, cells: &[CellIndex]) {
        self.fill(cells);
    }

    /// The table's predictions over the cell's points that the trajectory does not knock, and
    /// `None` for its points beyond the table (see the module documentation). A reading can
    /// change abruptly within one belief cell (a finger closing on the handle, or just past it);
    /// the centre's prediction alone then rules out the true state's own cell.
    fn cell_nominals(&self, cell: CellIndex, each: &mut dyn FnMut(Option<usize>, f64)) {
        for g in self.shares(cell) {
            if g.outcome != Share::FAILED {
                each(g.class(), g.weight);
            }
        }
    }
}

/// `R_tau(e, w)` at the centre of the belief cell; the cell's goal and failure fractions are the
/// shares of the cell at which the table reaches the goal or knocks the object, over the same
/// sample points as the cell's observations (see the module documentation). The true pose may
/// lie anywhere in the cell: a cell-centre result alone counts cells on the tolerance's edge as
/// wholly good, which made confident beliefs grasp wrongly, and a cell whose centre knocks as
/// wholly knocked, which wiped out the true cell when its centre knocked but the true pose did
/// not.
///
/// Points beyond the table's grid have no outcome: they never count towards the goal (a
/// conservative choice: the goal probability never rests on what the table cannot say), nor
/// towards failure (the belief update would otherwise move their mass to the absorbing `failed`
/// state for good), and their likelihood is uninformative ([`ObservationFn::cell_nominals`]).
/// [`ResultFn::uncovered_fraction`] tells how much of a cell they are.
impl ResultFn for Placed<'_> {
    fn outcome(&self, cell: CellIndex) -> Outcome {
        self.table.result.outcome(self.relative_cell(cell))
    }

    fn goal_fraction(&self, cell: CellIndex) -> f64 {
        self.share(cell, |o| o == Some(Outcome::Ended { goal: true }))
    }

    fn failure_fraction(&self, cell: CellIndex) -> f64 {
        self.share(cell, |o| o == Some(Outcome::Failed))
    }

    fn uncovered_fraction(&self, cell: CellIndex) -> f64 {
        self.share(cell, |o| o.is_none())
    }
}

impl Placed<'_> {
    /// The summed weight of the sample points of `cell` whose outcome (`None` beyond the table)
    /// passes `pick`.
    fn share(&self, cell: CellIndex, pick: impl Fn(Option<Outcome>) -> bool) -> f64 {
        self.shares(cell)
            .iter()
            .filter(|g| pick(g.outcome()))
            .fold(0.0, |sum, g| sum + g.weight)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::{AxisConfig, GridConfig};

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

    /// The tests' relative grid: 5 mm over +-5 cm in x and y, 0.05 rad over +-0.2 rad.
    fn relative_grid() -> Grid {
        let a = AxisConfig {
            resolution: 0.005,
            half_extent: 0.05,
        };
        Grid::new(&GridConfig {
            nominal: Pose2::IDENTITY,
            x: a,
            y: a,
            theta: AxisConfig {
                resolution: 0.05,
                half_extent: 0.2,
            },
        })
        .unwrap()
    }

    /// A table whose goal holds where |x| <= `reach`, on [`relative_grid`].
    fn goal_band(reach: f64) -> RelativeTable {
        let o = Observation::new(0, vec![0.0]).unwrap();
        RelativeTable::build(
            relative_grid(),
            |r| {
                Ok((
                    o.clone(),
                    Outcome::Ended {
                        goal: r.x.abs() <= reach + 1e-9,
                    },
                ))
            },
            &|_| {},
        )
        .unwrap()
    }

    #[test]
    fn a_belief_cells_goal_fraction_is_the_share_of_the_cell_in_the_goal() {
        let cells = grid(Pose2::new(0.6, 0.0, 0.0), 0.03);
        let e = Pose2::new(0.6, 0.0, 0.0);
        let at_e = cells.nearest(&e);
        // The table is nearest-neighbour over 5 mm cells: a band of one table cell covers
        // [-2.5, 2.5] mm, half of the 1 cm belief cell; its centre alone would count it whole.
        let narrow = goal_band(0.0025);
        let placed = narrow.placed(&cells, e);
        assert_eq!(placed.outcome(at_e), Outcome::Ended { goal: true });
        assert_eq!(placed.goal_fraction(at_e), 0.5);
        // |x| <= 1 cm holds on the table cells out to +-12.5 mm: all of the cell at e, and 7.5 of
        // the 10 mm of the cell beside it, [5, 15] mm
        let wide = goal_band(0.01);
        let placed = wide.placed(&cells, e);
        assert_eq!(placed.goal_fraction(at_e), 1.0);
        let beside = cells.nearest(&Pose2::new(0.61, 0.0, 0.0));
        assert_eq!(placed.outcome(beside), Outcome::Ended { goal: true });
        assert_eq!(placed.goal_fraction(beside), 0.75);
        let far = cells.nearest(&Pose2::new(0.63, 0.0, 0.0));
        assert_eq!(placed.goal_fraction(far), 0.0);
    }

    /// The kept groups answer as the points they group: every cell's goal fraction from the
    /// groups equals the sum over its points, asked twice (once to fill, once to read), and a
    /// placement allocates slots only for the chunks of the cells asked about.
    #[test]
    fn kept_groups_answer_as_their_points_and_only_asked_chunks_are_allocated() {
        let cells = grid(Pose2::new(0.6, 0.0, 0.0), 0.1);
        assert!(cells.len() > 4 * SHARE_CHUNK, "{}", cells.len());
        let table = goal_band(0.01);
        let placed = table.placed(&cells, Pose2::new(0.605, 0.002, 0.03));
        let by_points = |c: CellIndex| {
            let mut goal = 0.0;
            placed.over_cell(&placed.column(c), c, &mut |r, w| {
                if r.is_some_and(|r| table.result.outcome(r) == Outcome::Ended { goal: true }) {
                    goal += w;
                }
            });
            goal
        };
        let asked: Vec<CellIndex> = vec![0, 1, 300, cells.len() as CellIndex - 1];
        for _ in 0..2 {
            for &c in &asked {
                assert!(
                    (placed.goal_fraction(c) - by_points(c)).abs() < 1e-15,
                    "cell {c}"
                );
            }
        }
        let allocated = placed.shares.iter().filter(|c| c.get().is_some()).count();
        assert_eq!(allocated, 3, "chunks of cells 0 and 1, 300, and the last");
    }

    /// A table on a 5 mm relative grid over +-5 cm and +-0.2 rad that reads one observation
    /// everywhere and knocks the object only in the table cell at (10 mm, 0).
    fn knocks_at_one_table_cell() -> RelativeTable {
        let o = Observation::new(0, vec![0.0]).unwrap();
        RelativeTable::build(
            relative_grid(),
            |r| {
                let knocked = (r.x - 0.01).abs() < 1e-9 && r.y.abs() < 1e-9;
                let outcome = if knocked {
                    Outcome::Failed
                } else {
                    Outcome::Ended { goal: false }
                };
                Ok((o.clone(), outcome))
            },
            &|_| {},
        )
        .unwrap()
    }

    fn sensor() -> crate::belief::SensorModel {
        crate::belief::SensorModel {
            sigma: vec![0.01],
            sensors: 0,
            error_rate: 0.0,
            cutoff: 5.0,
            failed_likelihood: 0.01,
        }
    }

    #[test]
    fn a_cell_whose_centre_knocks_keeps_the_mass_its_other_points_leave_in_place() {
        use crate::belief::{Belief, GaussianLikelihood, Likelihood, Transition};
        use crate::policy::{FailuresOf, failure_probability};
        let cells = std::sync::Arc::new(grid(Pose2::new(0.6, 0.0, 0.0), 0.03));
        let e = Pose2::new(0.6, 0.0, 0.0);
        let table = knocks_at_one_table_cell();
        let placed = table.placed(&cells, e);
        // The cell at 1 cm is sampled at 6.25, 8.75, 11.25, 13.75 mm in x and +-1.25, +-3.75 mm
        // in y: the knocking table cell ([7.5, 12.5] x [-2.5, 2.5] mm) holds 2 x 2 of its 16
        // points, a quarter, and its centre.
        let knocked = cells.nearest(&Pose2::new(0.61, 0.0, 0.0));
        let other = cells.nearest(&Pose2::new(0.63, 0.0, 0.0));
        assert_eq!(placed.outcome(knocked), Outcome::Failed);
        assert_eq!(placed.failure_fraction(knocked), 0.25);
        assert_eq!(placed.failure_fraction(other), 0.0);
        assert_eq!(placed.uncovered_fraction(knocked), 0.0);
        let mut shares = 0.0;
        placed.cell_nominals(knocked, &mut |k, w| {
            assert!(k.is_some());
            shares += w;
        });
        assert_eq!(shares, 0.75, "the points left in place");

        let b = Belief::from_masses(
            cells.clone(),
            vec![knocked, other],
            vec![0.5, 0.5],
            0.0,
            0.0,
        )
        .unwrap();
        assert_eq!(failure_probability(&b, &placed), 0.125);
        let s = sensor();
        let reading = Observation::new(0, vec![0.0]).unwrap();
        let likelihood = GaussianLikelihood::new(&placed, &s, &reading).unwrap();
        // P(o | s, not knocked): every point left in place reads o exactly
        assert_eq!(likelihood.likelihood(knocked), 1.0);
        let (post, _) = b
            .updated(&Transition::IDENTITY, &FailuresOf(&placed), &likelihood)
            .unwrap();
        // b(s) sum_i w_i (1 - f_i) N = 0.5 * 0.75 at the knocked cell, 0.5 at the other, and
        // the knocked quarter of the first, 0.125, reads with the failed state's likelihood.
        let z = 0.375 + 0.5 + 0.125 * 0.01;
        assert!((post.prob(knocked) - 0.375 / z).abs() < 1e-12, "{post:?}");
        assert!((post.failed() - 0.00125 / z).abs() < 1e-12);
    }

    #[test]
    fn points_beyond_the_table_read_uninformatively_and_count_neither_good_nor_knocked() {
        use crate::belief::{GaussianLikelihood, Likelihood};
        let cells = grid(Pose2::new(0.6, 0.0, 0.0), 0.08);
        // The table reaches 52.5 mm; placed at e, the cell at 5 cm spans [45, 55] mm: a quarter
        // of its points lie beyond, and the cell at 8 cm lies wholly beyond.
        let e = Pose2::new(0.6, 0.0, 0.0);
        let table = goal_band(1.0);
        let placed = table.placed(&cells, e);
        let edge = cells.nearest(&Pose2::new(0.65, 0.0, 0.0));
        let beyond = cells.nearest(&Pose2::new(0.68, 0.0, 0.0));
        assert_eq!(placed.uncovered_fraction(edge), 0.25);
        assert_eq!(placed.goal_fraction(edge), 0.75);
        assert_eq!(placed.failure_fraction(edge), 0.0);
        assert_eq!(placed.uncovered_fraction(beyond), 1.0);
        assert_eq!(placed.goal_fraction(beyond), 0.0);
        // The nearest edge cell still says "goal" at the centre: that clamp is what the
        // fractions no longer trust.
        assert_eq!(placed.outcome(beyond), Outcome::Ended { goal: true });
        let s = sensor();
        let reading = Observation::new(0, vec![0.0]).unwrap();
        let l = GaussianLikelihood::new(&placed, &s, &reading).unwrap();
        assert_eq!(l.likelihood(beyond), s.failed_likelihood);
        assert!((l.likelihood(edge) - (0.75 + 0.25 * s.failed_likelihood)).abs() < 1e-15);
    }

    #[test]
    fn a_cell_no_wider_than_a_table_step_is_sampled_in_its_own_table_cell() {
        let s = AxisStencil::new(0.01, 0.01);
        assert_eq!(s.offsets(), &[-0.0025, 0.0025]);
        let s = AxisStencil::new(0.01, 0.005);
        assert_eq!(s.offsets(), &[-0.00375, -0.00125, 0.00125, 0.00375]);
        // 3 degrees over 2-degree table cells spans two steps; capped at four points
        assert_eq!(AxisStencil::new(0.05236, 0.034907).n, 4);
        assert_eq!(AxisStencil::new(0.01, 0.001).n, MAX_POINTS_PER_AXIS);
    }
}
