//! The lookahead controller's opening decision on an object's widest prior: its time, the work of
//! its search (`policy::lookahead_work`: placements, updates and the cells they updated), and the
//! time those updates alone take at the measured cost of one update per cell.
//!
//! `cargo run --release --example lookahead_work -- [box|pitcher]` (the shipped tables, built
//! into the cache first when missing; `WRT_CONFIG_DIR` replaces the shipped configuration).

#![warn(missing_docs)]

use std::time::Instant;
use wrt::belief::ObservationFn;
use wrt::experiment::{ArmFiles, Setup};
use wrt::policy::{WrtModels, lookahead_work, observe_placed};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let object = std::env::args().nth(1).unwrap_or_else(|| "box".into());
    let prepared = ArmFiles::shipped(&object)
        .load()?
        .prepare(&wrt::model::cache::default_dir(), &|_, _| {})?;
    let (setup, params) = (&prepared.setup, &prepared.params);
    let la = params
        .lookahead
        .ok_or("the experiment configuration has no [lookahead] table")?;
    let widest = params.levels.last().ok_or("no uncertainty levels")?;
    let prior = wrt::experiment::prior(&setup, widest)?;
    let models = setup.models();
    let sel = &params.controller.selection;
    let start = Instant::now();
    let (choice, work) = lookahead_work(models, &prior, sel.delta, sel.failure_penalty, la, &[])?;
    let seconds = start.elapsed().as_secs_f64();

    // One update of the prior (the first feasible trajectory at w*, reading what the most likely
    // cell predicts), the fastest of five: an update's cost grows with its belief's cells.
    let e = prior.most_likely_pose().ok_or("an empty prior")?;
    let wrt = (0..models.roles().len())
        .find(|&i| models.feasible(i, &e))
        .ok_or("no trajectory is feasible at the prior's most likely pose")?;
    let placed = models.placed(wrt, &e);
    placed.prepare(prior.cells());
    let reading = placed
        .nominal(prior.most_likely().ok_or("an empty prior")?)
        .clone();
    let mut fastest = f64::INFINITY;
    for _ in 0..5 {
        let mut b = prior.clone();
        let t = Instant::now();
        observe_placed(models, &placed, &reading, &mut b)?;
        fastest = fastest.min(t.elapsed().as_secs_f64());
    }
    let per_cell = fastest / prior.cells().len() as f64;
    let updates_alone = work.updated_cells as f64 * per_cell;
    println!(
        "{object}: lookahead (depth {}) opening on the widest prior ({} cells): {:.2} s, chose {:?}",
        la.depth,
        prior.cells().len(),
        seconds,
        choice.map(|c| &models.wrts()[c.wrt].name)
    );
    println!(
        "{object}: {} placements, {} updates of {} cells in all; one update {:.2} ms ({:.1} ns a cell): the updates alone {:.2} s on one core, {:.2} s on two",
        work.placements,
        work.updates,
        work.updated_cells,
        fastest * 1e3,
        per_cell * 1e9,
        updates_alone,
        updates_alone / 2.0
    );
    Ok(())
}
